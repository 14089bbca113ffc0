"""The ``llfw`` aerodynamic fidelity: lifting line with a free vortex wake.

Near wake as a vortex-ring lattice kept for ``near_wake_revolutions``, then
merged (``panels_per_particle`` panels at a time) into regularised vortex
particles (paper sec. 5: 4 revolutions, 12 panels, 10 degree steps); in hover
the particles descend freely to ``free_wake_revolutions``, then with the far
wake, and leave at ``far_wake_depth`` below the disk, where a semi-infinite
vortex cylinder continues the wake (:mod:`rotorstab_llfw.far_wake`).  See
``docs/llfw.md``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import xarray as xr

from rotorstab import hookimpl
from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.memo import Memo, digest
from rotorstab.roles import AerodynamicFidelity
from rotorstab.rotor import Rotor

from .forward_flight import (
    FORWARD_OPTIONS,
    MOTION_FIELDS,
    forward_wake_settings,
    fourier_interpolation,
    in_forward_flight,
    march_periodic,
    marching_azimuths,
    require_swept_wake,
)
from .free_wake_simulation import FreeWakeSimulation
from .frozen_strengths import solve_trim_factors
from .frozen_wake import FrozenWakeGeometry, symmetric_wake
from .lifting_line import BladeGeometry, section_state
from .options import OPTIONS, core_model, summation, wake_settings
from .reference_run import ReferenceRun, TwinSimulation, steady_loads
from .steady_state import SteadyState, SteadyStates, march_to_periodic
from .wake import WakeState

__all__ = ["LiftingLineFreeWake", "TwinSimulation", "rotorstab_aerodynamic_fidelities"]

#: Why steady() refuses forward flight (the loads vary round the azimuth: the forward-flight trim calls periodic()).
_LACKS_FORWARD_FLIGHT = ("a steady solution (in forward flight the loads vary with azimuth: the forward-flight "
                         "trim calls periodic(), the free wake marched with every blade on the periodic motion)")
#: Periodic states kept per plugin instance (the trim's last solution is asked for again when its dataset is built).
KEEP_PERIODIC = 2


def _thin_airfoil(alpha: np.ndarray, reynolds: np.ndarray, mach: np.ndarray):
    """2 pi alpha lift, no drag or moment (only when the rotor names no usable polar)."""
    a = np.asarray(alpha)
    return 2.0 * np.pi * a, np.zeros_like(a), np.zeros_like(a)


class LiftingLineFreeWake(AerodynamicFidelity):
    """Lifting line on the quarter chord with a free vortex-lattice / vortex-particle wake."""

    name: ClassVar[str] = "llfw"
    version: ClassVar[str] = "0.5.0"
    options_schema: ClassVar[dict[str, Any]] = {
        "type": "object",
        "additionalProperties": False,
        "description": "lifting line / free wake aerodynamics (vortex lattice near wake, vortex particles)",
        "properties": {**OPTIONS, **FORWARD_OPTIONS},
    }

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)  # the schema's defaults are filled in by Plugin
        # memos of pure functions of their keys: the marched states and the twins (see steady_state)
        self._states = SteadyStates()
        self._periodic: Memo[str, xr.Dataset] = Memo(KEEP_PERIODIC)  # forward flight: periodic() by its inputs
        # forward flight: the periodic wake of a held deformation, where simulation() starts, by its inputs
        self._forward_starts: Memo[str, tuple[WakeState, np.ndarray]] = Memo(KEEP_PERIODIC)

    # -- setup -------------------------------------------------------------------
    def stations(self, rotor: Rotor) -> np.ndarray:
        return self._geometry(rotor).stations

    def _geometry(self, rotor: Rotor) -> BladeGeometry:
        return BladeGeometry.from_rotor(rotor, int(self.options["n_panels"]), self.options["spacing"])

    def _polar(self, rotor: Rotor):
        try:
            from rotorstab.airfoil import load_polar
        except ImportError:  # the core without polars: thin-airfoil theory
            return None
        return load_polar(rotor.airfoil)

    def _airfoil(self, rotor: Rotor):
        polar = self._polar(rotor)
        if polar is None:
            return _thin_airfoil, 2.0 * np.pi
        return polar.coefficients, float(polar.lift_slope)

    def new_simulation(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                       time_step: float, wake=None, bound_gamma=None) -> FreeWakeSimulation:
        """A simulation from rest (or from a given wake) at time 0."""
        geom = self._geometry(rotor)
        coeffs, slope = self._airfoil(rotor)
        o = self.options
        settings = wake_settings(o, rotor, condition)
        if in_forward_flight(condition):  # the skewed wake: no hover far-wake closure, removal by distance
            settings = forward_wake_settings(settings, condition, rotor, o)
        return FreeWakeSimulation(geom, condition, coeffs, slope, core_model(o, geom, condition),
                                  settings, time_step, _all_blades(motion, rotor.blades),
                                  wake=wake, bound_gamma=bound_gamma, summation=summation(o))

    # -- role methods ------------------------------------------------------------
    def _base_key(self, rotor: Rotor, condition: OperatingCondition) -> str:
        """Key of everything the undeformed blade's marched wake depends on.

        The rotor by its fields (not only ``rotor.hash``, which hashes the
        definition as read and is the same for every rotor built without one),
        the polar's tables (the file may change between two runs of a worker),
        the condition and all options, floats exactly.
        """
        return digest("llfw", self.version, rotor, self._polar(rotor), condition, self.options)

    def _steady_time_step(self, condition: OperatingCondition) -> float:
        return np.radians(float(self.options["azimuth_step"])) / condition.rotor_speed

    def _steady_state(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                      time_step: float | None = None) -> tuple[str, SteadyState]:
        """The periodic state of the static part of ``motion`` and its key (base key plus deformation).

        Marched at ``azimuth_step``, or at ``time_step`` (s) if given and
        different (a run in the frozen periodic wake needs the state of its
        own step).

        A function of its arguments alone: the undeformed blade's wake is
        marched from rest (or taken from the memo, where it was marched from
        rest), and a deformed blade's state is made from it, in the frozen
        wake or by marching on.  (Starting a deformed blade from whatever wake
        the instance marched last made the result depend on the steps before:
        the 3 deg lag decay of the Sharpe llfw study was 0.52 to 1.12 1/s.)
        """
        static = _static(_all_blades(motion, rotor.blades))
        base = self._base_key(rotor, condition)
        dt = self._steady_time_step(condition)
        if time_step is not None and not np.isclose(float(time_step), dt, rtol=1e-9, atol=0.0):
            dt = float(time_step)
            base = digest(base, dt)
        key = digest(base, static.displacement, static.rotation)
        undeformed = SectionMotion.zeros(rotor.blades, static.displacement.shape[1])
        marched = self._states.marched.get(base, lambda: self._march(rotor, condition, undeformed, dt))
        if not (np.any(static.displacement) or np.any(static.rotation)):
            return key, marched
        if self.options["steady_warm_mode"] == "frozen":
            return key, self._frozen_steady(rotor, condition, static, marched, dt)
        return key, self._march(rotor, condition, static, dt, start=marched)

    def steady(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion) -> xr.Dataset:
        """Periodic hover state by time marching of the free wake.

        The undeformed blade's wake is marched from rest; the marching stops
        when the thrust averaged over one revolution changes by less than
        ``steady_tolerance`` (relative) from the previous revolution, after
        ``steady_min_revolutions`` and at most ``steady_max_revolutions``.
        Loads are averaged over the last ``steady_average_revolutions`` and
        over the blades.  A deformed blade starts from that wake: with
        ``steady_warm_mode`` "frozen" (default) it is solved in the frozen
        wake (see :meth:`_frozen_steady`), so that the trim loop sees a
        deterministic, smooth load-deformation map rather than the
        revolution-to-revolution scatter of a free wake; with "march" the wake
        marches on with the deformed blade for at least
        ``steady_warm_revolutions``.  The result is a function of the
        arguments alone, whatever the instance computed before.
        """
        condition.require_axial_flight("aerodynamics plugin 'llfw' (steady)", _LACKS_FORWARD_FLIGHT)
        return self._steady_state(rotor, condition, motion)[1].dataset.copy(deep=True)

    def _march(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion, dt: float,
               start: SteadyState | None = None) -> SteadyState:
        """March the blades held at ``static`` from rest (``start`` None) or from the wake of ``start``."""
        o = self.options
        omega = condition.rotor_speed
        if start is not None:
            sim = self.new_simulation(rotor, condition, static, dt, wake=start.wake.copy(),
                                      bound_gamma=start.bound_gamma)
            min_revs = float(o["steady_warm_revolutions"])
        else:
            sim = self.new_simulation(rotor, condition, static, dt)
            min_revs = float(o["steady_min_revolutions"])
        run = march_to_periodic(sim, static, rotor.blades, omega, dt, min_revs, start is None, o)
        ds = self._dataset(rotor, condition, sim.geom, sim, *run.fields)
        ds.attrs.update(converged=int(run.converged), revolutions=run.revolutions,
                        thrust_history=np.array(run.thrust_history), time_step=dt,
                        lattice_rings=int(sim.wake.n_rings), particles=int(sim.wake.n_particles))
        # the wake as seen from t = 0 (blade b at 2 pi (b+1)/N): hover is axisymmetric
        return SteadyState(dataset=ds, wake=sim.wake.rotated(-omega * sim.time), bound_gamma=sim.bound_gamma.copy(),
                           fields=run.fields, motion=SectionMotion(static.displacement.copy(), static.rotation.copy()))

    def _frozen_solve(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion,
                      ref: SteadyState, dt: float) -> FreeWakeSimulation:
        """Bound circulation of the blades at ``static`` in the reference wake, strengths rescaled blade by blade.

        See :func:`~rotorstab_llfw.frozen_strengths.solve_trim_factors`.
        """
        sim = self.new_simulation(rotor, condition, static, dt, wake=ref.wake.copy(), bound_gamma=ref.bound_gamma)
        return solve_trim_factors(sim, ref.wake, ref.bound_gamma)

    def _frozen_steady(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion,
                       ref: SteadyState, dt: float) -> SteadyState:
        """Steady state at a new deformation in the frozen wake of the marched state ``ref``.

        Returned: the reference's revolution-mean fields plus the change of the
        instantaneous frozen-wake solution from the reference deformation to
        this one, so that the result equals the marched one at the reference
        and is a smooth, deterministic function of the deformation.
        """
        if ref.frozen_reference is None:
            r0 = self._frozen_solve(rotor, condition, ref.motion, ref, dt).last
            ref.frozen_reference = (r0.force, r0.moment, r0.gamma, r0.alpha, r0.induced, r0.cl)
        sim = self._frozen_solve(rotor, condition, static, ref, dt)
        r = sim.last
        now = (r.force, r.moment, r.gamma, r.alpha, r.induced, r.cl)
        fields = tuple(m + (a - b).mean(axis=0) for m, a, b in zip(ref.fields, now, ref.frozen_reference,
                                                                    strict=True))
        ds = self._dataset(rotor, condition, sim.geom, sim, *fields)
        ds.attrs.update(converged=int(ref.dataset.attrs["converged"]), revolutions=0.0, time_step=dt,
                        frozen_wake=1, lattice_rings=int(sim.wake.n_rings), particles=int(sim.wake.n_particles))
        return SteadyState(dataset=ds, wake=sim.wake, bound_gamma=sim.bound_gamma.copy(), fields=fields,
                           motion=static)

    def simulation(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                   time_step: float) -> FreeWakeSimulation | TwinSimulation:
        """A time-marching simulation from the steady state of ``motion`` (as :meth:`steady` makes it).

        With ``reference_subtraction`` (default) a :class:`TwinSimulation` whose
        unperturbed twin is shared by all simulations from the same state and
        time step (see :mod:`rotorstab_llfw.reference_run`): the twin is a
        function of that state and the time step, so a shared one replays bit
        for bit what a fresh one marches.
        """
        if not condition.is_axial:
            return self._forward_simulation(rotor, condition, motion, time_step)
        frozen_mode = self.options["perturbation_wake"] == "frozen"
        # the frozen periodic wake must be the state of this very step: marched at it if it is not azimuth_step
        key, state = self._steady_state(rotor, condition, motion, time_step if frozen_mode else None)
        start = _all_blades(motion, rotor.blades)
        wake, bound_gamma = state.wake, state.bound_gamma
        frozen = None
        if frozen_mode:
            wake, bound_gamma = symmetric_wake(wake, bound_gamma)
            frozen = FrozenWakeGeometry(wake, float(time_step), condition.rotor_speed)
        sim = self.new_simulation(rotor, condition, start, time_step, wake=wake.copy(), bound_gamma=bound_gamma)
        sim.update_far_wake = False  # the far wake does not respond within the identification band
        sim.frozen = frozen
        if not self.options["reference_subtraction"]:
            return sim
        static = _static(start)
        follow = self.options["perturbation_wake"] == "reference"

        def new_reference() -> ReferenceRun:
            twin = self.new_simulation(rotor, condition, static, time_step, wake=wake.copy(),
                                       bound_gamma=bound_gamma)
            twin.update_far_wake = False
            twin.frozen = frozen
            return ReferenceRun(twin, static, record_geometry=follow)

        # every identification run of a case starts from this state at this step: one twin serves them all
        twin = self._states.twins.get((key, float(time_step)), new_reference)
        # the loads are those of steady() plus the perturbation, also when the wake is another step's
        ds = self._steady_state(rotor, condition, motion)[1].dataset
        steady = steady_loads(ds["force"].transpose("station", "component").values,
                              ds["moment"].transpose("station", "component").values, start.displacement.shape)
        return TwinSimulation(sim, twin, new_reference, steady, follow_geometry=follow)

    def _forward_simulation(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                            time_step: float) -> FreeWakeSimulation:
        """Forward flight: a free-wake simulation from the periodic wake of the blades held at ``motion``.

        The start is the skewed wake of the blades held at the (static part of the) motion, marched from rest at
        ``time_step`` as :meth:`periodic` marches (whole revolutions, so the blades are back at their t = 0
        azimuths), memoised by every input.  No twin here: about a periodic trim the engine marches the twin
        itself (``rotorstab.engine.marching``: a second simulation from the same start, the blades on the
        reference motion, subtracted), and the perturbed run convects its own wake (``perturbation_wake`` and
        ``reference_subtraction`` are hover options).  The far wake needs no hold: there is no closure.
        """
        require_swept_wake(condition, rotor, self.options, "simulation")
        nb = rotor.blades
        start = _all_blades(motion, nb)
        static = _static(start)
        if not (np.all(static.displacement == static.displacement[:1])
                and np.all(static.rotation == static.rotation[:1])):
            raise ValueError("simulation() in forward flight starts from one deformation held by every blade")
        steps = 2.0 * np.pi / (condition.rotor_speed * float(time_step))
        m = int(round(steps))
        if abs(steps - m) > 1e-6 * m or m % nb:
            raise ValueError(f"simulation() in forward flight: the time step {time_step:g} s must divide a "
                             f"revolution into a whole multiple of the {nb} blades' steps (got {steps:.6g} steps)")
        dt = float(time_step)
        key = digest("llfw-forward-start", self.version, rotor, self._polar(rotor), condition, self.options,
                     static.displacement[0], static.rotation[0], dt)

        def march() -> tuple[WakeState, np.ndarray]:
            held = SectionMotion(np.repeat(static.displacement[:1], m, axis=0),
                                 np.repeat(static.rotation[:1], m, axis=0))
            sim = self.new_simulation(rotor, condition, static, dt)
            march_periodic(sim, held, nb, dt, self.options)
            return sim.wake, sim.bound_gamma.copy()

        wake, bound_gamma = self._forward_starts.get(key, march)
        return self.new_simulation(rotor, condition, start, dt, wake=wake.copy(), bound_gamma=bound_gamma)

    def periodic(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                 azimuth: np.ndarray) -> xr.Dataset:
        """Periodic loads of the reference blade in forward flight (:meth:`AerodynamicFidelity.periodic`).

        The free wake is marched from rest with blade ``b`` following ``motion`` at its own azimuth
        ``psi_b = Omega t + 2 pi (b + 1) / N`` (the rows Fourier-interpolated onto the marching grid of
        ``azimuth_step``, raised to a multiple of ``N`` steps a revolution), the free stream convecting the skewed
        wake (no hover far-wake closure; particles removed beyond ``forward_wake_distance``), until the rotor
        thrust and its 1/rev cosine and sine change by less than ``steady_tolerance`` from one revolution to the
        next (after ``steady_min_revolutions``, with the wake swept out to the removal distance; at most
        ``steady_max_revolutions``).  The last ``steady_average_revolutions`` are averaged azimuth by azimuth over
        the blades and interpolated back onto ``azimuth``.  A function of its arguments alone (memoised by all
        of them).  Refused below ``forward_min_advance_ratio``.

        Returns
        -------
        xarray.Dataset
            ``force``, ``moment`` (azimuth, station, component; N/m, N m/m, hub frame of the rotating blade),
            ``induced_velocity`` (down the shaft, m/s), ``angle_of_attack`` (rad), ``circulation`` (m^2/s),
            ``lift_coefficient`` (azimuth, station), ``station_width`` (m), the rotor's azimuth-mean ``thrust``
            (N), ``thrust_coefficient``, ``torque`` (N m), ``power`` (W); attributes ``converged``,
            ``revolutions``, ``thrust_history`` (N per revolution), ``time_step`` (s), ``marching_azimuths``.
        """
        psi = np.asarray(azimuth, dtype=float).reshape(-1)
        if motion.n_blade != psi.size:
            raise ValueError(f"periodic(): the motion has {motion.n_blade} rows; expected one per azimuth "
                             f"({psi.size})")
        require_swept_wake(condition, rotor, self.options, "periodic")
        key = digest("llfw-periodic", self.version, rotor, self._polar(rotor), condition, self.options,
                     [getattr(motion, f) for f in MOTION_FIELDS], psi)
        return self._periodic.get(key, lambda: self._march_periodic(rotor, condition, motion, psi)).copy(deep=True)

    def _march_periodic(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                        psi: np.ndarray) -> xr.Dataset:
        nb = rotor.blades
        n = psi.size
        if not np.allclose(psi, 2.0 * np.pi * np.arange(n) / n, rtol=0.0, atol=1e-12):
            raise ValueError("periodic(): azimuth must be the uniform grid 2 pi k / n (rad)")
        m = marching_azimuths(float(self.options["azimuth_step"]), nb)
        grid = 2.0 * np.pi * np.arange(m) / m
        rows = SectionMotion(*(fourier_interpolation(getattr(motion, f), grid) for f in MOTION_FIELDS))
        dt = 2.0 * np.pi / (m * condition.rotor_speed)
        offset = (np.arange(nb) + 1) * (m // nb)
        start = SectionMotion(*(getattr(rows, f)[offset % m] for f in MOTION_FIELDS))
        sim = self.new_simulation(rotor, condition, start, dt)
        run = march_periodic(sim, rows, nb, dt, self.options)
        geom = sim.geom

        def back(a: np.ndarray) -> np.ndarray:  # marching grid -> the requested azimuths
            return fourier_interpolation(a, psi)

        force, moment = back(run.force), back(run.moment)
        x = section_state(geom, condition, motion, 0.0).x_pa  # (n, station, 3): the rows' own positions
        w = geom.width
        thrust = nb * float(np.mean(force[..., 2] @ w))
        torque = -nb * float(np.mean((np.cross(x, force)[..., 2] + moment[..., 2]) @ w))
        radius = float(rotor.radius)
        scale = condition.air_density * np.pi * radius**2 * (condition.rotor_speed * radius) ** 2

        def var(data, dims, units, long_name):
            return xr.Variable(dims, data, {"units": units, "long_name": long_name})

        acs, az = ("azimuth", "station", "component"), ("azimuth", "station")
        return xr.Dataset(
            {
                "force": var(force, acs, "N/m", "section force per unit span, reference blade, hub frame"),
                "moment": var(moment, acs, "N m/m", "section moment per unit span about the pitch axis, hub frame"),
                "induced_velocity": var(back(run.induced_velocity), az, "m/s",
                                        "induced velocity at the lifting line, positive down the shaft"),
                "angle_of_attack": var(back(run.angle_of_attack), az, "rad", "section angle of attack"),
                "circulation": var(back(run.circulation), az, "m^2/s", "bound circulation"),
                "lift_coefficient": var(back(run.lift_coefficient), az, "1", "section lift coefficient"),
                "station_width": var(w, ("station",), "m", "spanwise integration weight (panel width)"),
                "thrust": var(thrust, (), "N", "rotor thrust, azimuth mean"),
                "thrust_coefficient": var(thrust / scale, (), "1",
                                          "C_T = T / (rho pi R^2 (Omega R)^2), azimuth mean"),
                "torque": var(torque, (), "N m", "rotor shaft torque, azimuth mean"),
                "power": var(torque * condition.rotor_speed, (), "W", "rotor shaft power, azimuth mean"),
            },
            coords={
                "azimuth": ("azimuth", psi, {"units": "rad", "long_name": "azimuth of the reference blade, 0 aft"}),
                "station": ("station", geom.stations, {"units": "m", "long_name": "radius of the station"}),
                "component": ("component", ["x", "y", "z"], {"units": "1", "long_name": "hub-frame component"}),
            },
            attrs={"plugin": self.name, "plugin_version": self.version, "converged": int(run.converged),
                   "revolutions": run.revolutions, "thrust_history": run.history[:, 0], "time_step": dt,
                   "marching_azimuths": m, "lattice_rings": int(sim.wake.n_rings),
                   "particles": int(sim.wake.n_particles)},
        )

    def _dataset(self, rotor, condition, geom, sim, force, moment, gamma, alpha, induced, cl) -> xr.Dataset:
        r = geom.stations
        sec = section_state(geom, condition, _static(SectionMotion.zeros(1, r.size)), 0.0)
        x = sec.x_pa[0]
        dm = np.cross(x, force)[:, 2]  # moment about the shaft of the section forces (N m/m)
        thrust = rotor.blades * float(force[:, 2] @ geom.width)
        torque = -rotor.blades * float((dm + moment[:, 2]) @ geom.width)
        comp = ["x", "y", "z"]

        def var(data, dims, units, long_name):
            return xr.Variable(dims, data, {"units": units, "long_name": long_name})

        return xr.Dataset(
            {
                "force": var(force, ("station", "component"), "N/m", "section force per unit span, hub frame"),
                "moment": var(moment, ("station", "component"), "N m/m",
                              "section moment per unit span about the pitch axis, hub frame"),
                "induced_velocity": var(-induced[:, 2], ("station",), "m/s",
                                        "induced velocity at the lifting line, positive down the shaft"),
                "angle_of_attack": var(alpha, ("station",), "rad", "section angle of attack"),
                "circulation": var(gamma, ("station",), "m^2/s", "bound circulation"),
                "lift_coefficient": var(cl, ("station",), "1", "section lift coefficient"),
                "thrust": var(thrust, (), "N", "rotor thrust"),
                "torque": var(torque, (), "N m", "rotor torque"),
                "power": var(torque * condition.rotor_speed, (), "W", "rotor power"),
            },
            coords={
                "station": xr.Variable(("station",), r, {"units": "m", "long_name": "radius of the station"}),
                "component": xr.Variable(("component",), comp, {"units": "1", "long_name": "hub-frame component"}),
            },
            attrs={"plugin": self.name, "plugin_version": self.version},
        )


def _all_blades(motion: SectionMotion, n_blade: int) -> SectionMotion:
    """The motion of every blade (a reference-blade motion is copied to all)."""
    if motion.n_blade == n_blade:
        return motion
    if motion.n_blade != 1:
        raise ValueError(f"motion has {motion.n_blade} blades, the rotor {n_blade}")
    rep = {k: np.repeat(getattr(motion, k), n_blade, axis=0) for k in
           ("displacement", "rotation", "velocity", "angular_velocity", "acceleration", "angular_acceleration")}
    return SectionMotion(**rep)


def _static(motion: SectionMotion) -> SectionMotion:
    """The same deformation with all rates zero."""
    return SectionMotion(motion.displacement, motion.rotation)


@hookimpl
def rotorstab_aerodynamic_fidelities() -> list[type]:
    return [LiftingLineFreeWake]
