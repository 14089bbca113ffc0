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

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import xarray as xr
from rotorstab import hookimpl
from rotorstab.kinematics import OperatingCondition, SectionMotion
from rotorstab.memo import Memo, digest
from rotorstab.roles import AerodynamicFidelity
from rotorstab.rotor import Rotor

from .free_wake_simulation import FreeWakeSimulation, WakeSettings
from .frozen_wake import FrozenWakeGeometry, symmetric_wake
from .lifting_line import BladeGeometry, section_state
from .reference_run import ReferenceRun, TwinSimulation, steady_loads
from .wake import CoreModel, WakeState

__all__ = ["LiftingLineFreeWake", "TwinSimulation", "rotorstab_aerodynamic_fidelities"]

_OPTIONS: dict[str, Any] = {
    "n_panels": {"type": "integer", "minimum": 2, "default": 12,
                 "description": "spanwise lifting-line panels per blade"},
    "spacing": {"type": "string", "enum": ["uniform", "cosine", "tip"], "default": "uniform",
                "description": "spanwise panel spacing: uniform, cosine (refined at root and tip) or tip (half "
                               "cosine). Refined panels put control points next to the rolling-up trailed "
                               "filaments: their loads become erratic and the response nonlinear"},
    "azimuth_step": {"type": "number", "exclusiveMinimum": 0, "maximum": 45, "default": 10.0,
                     "description": "azimuth step of the steady (hover) time marching (degree)"},
    "near_wake_revolutions": {"type": "number", "minimum": 0, "default": 4.0,
                              "description": "age at which lattice panels become particles (revolutions)"},
    "panels_per_particle": {"type": "integer", "minimum": 1, "default": 3,
                            "description": "adjacent spanwise lattice panels merged into one particle (3 of "
                                           "12: particles a fifth of the radius wide; docs/llfw.md)"},
    "particle_max_age_revolutions": {"type": "number", "minimum": 0, "default": 20.0,
                                     "description": "particles older than this are removed (revolutions); with "
                                                    "the far-wake closure a backstop for wakes that descend "
                                                    "too slowly to reach far_wake_depth (near zero thrust)"},
    "far_wake": {"type": "string", "enum": ["cylinder", "none"], "default": "cylinder",
                 "description": "hover far-wake closure: particles deeper than far_wake_depth are removed and a "
                                "semi-infinite vortex cylinder of momentum-theory strength continues the wake "
                                "below (docs/llfw.md); none: the wake ends where particles reach their age limit"},
    "far_wake_depth": {"type": "number", "exclusiveMinimum": 0, "default": 2.0,
                       "description": "depth below the disk where the free wake ends and the far-wake cylinder "
                                      "starts (rotor radii)"},
    "free_wake_revolutions": {"type": "number", "minimum": 0, "default": 4.0,
                              "description": "with far_wake: cylinder, particles older than this leave free "
                                             "convection and descend with the far-wake slipstream, blended over "
                                             "one revolution (revolutions)"},
    "far_wake_contraction": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.78,
                             "description": "far-wake cylinder radius over the rotor radius (Landgrebe 1972: 0.78)"},
    "particle_core_factor": {"type": "number", "exclusiveMinimum": 0, "default": 1.0,
                             "description": "particle core size over the size of its panel group (1)"},
    "particle_stretching": {"type": "boolean", "default": True,
                            "description": "integrate the vortex stretching of the particles"},
    "core_radius": {"type": "number", "exclusiveMinimum": 0, "default": 0.5,
                    "description": "initial Vatistas core radius of the wake filaments (fraction of chord); 0.5: "
                                   "the returning tip vortex passes the next blade smoothly at low thrust and 10 "
                                   "degree steps (docs/llfw.md)"},
    "turbulence_coefficient": {"type": "number", "minimum": 0, "default": 1e-4,
                               "description": "Squire's a1 in the core growth delta = 1 + a1 Gamma/nu (1)"},
    "wake_integration": {"type": "string", "enum": ["heun", "euler"], "default": "heun",
                         "description": "wake convection scheme: Heun predictor-corrector or explicit Euler"},
    "circulation_tolerance": {"type": "number", "exclusiveMinimum": 0, "default": 1e-6,
                              "description": "relative tolerance of the nonlinear circulation solve (1)"},
    "circulation_max_iterations": {"type": "integer", "minimum": 1, "default": 40,
                                   "description": "Newton iterations of the circulation solve per step"},
    "non_circulatory": {"type": "boolean", "default": True,
                        "description": "apparent-mass (non-circulatory) loads in time marching"},
    "steady_min_revolutions": {"type": "number", "minimum": 0, "default": 6.0,
                               "description": "minimum revolutions of the steady (hover) marching from rest"},
    "steady_max_revolutions": {"type": "number", "exclusiveMinimum": 0, "default": 40.0,
                               "description": "maximum revolutions of the steady marching"},
    "steady_warm_revolutions": {"type": "number", "minimum": 0, "default": 2.0,
                                "description": "with steady_warm_mode: march, minimum revolutions of the march "
                                               "of a deformed blade from the undeformed blade's wake"},
    "steady_remove_starting_vortex": {"type": "boolean", "default": True,
                                      "description": "march the steady state without the starting vortex of the "
                                                     "impulsive start (the lattice ends open, semi-infinite)"},
    "steady_warm_mode": {"type": "string", "enum": ["frozen", "march"], "default": "frozen",
                         "description": "steady() of a deformed blade starts from the free wake marched for the "
                                        "undeformed blade at the same condition: 'frozen' re-solves the bound "
                                        "circulation in that wake (strengths rescaled blade by blade, "
                                        "deterministic and smooth in the deformation, for the trim loop); 'march' "
                                        "marches the free wake again from it"},
    "steady_average_revolutions": {"type": "integer", "minimum": 1, "default": 2,
                                   "description": "revolutions at the end of the marching the steady loads are "
                                                  "averaged over (the free wake scatters by ~1 % per revolution)"},
    "steady_tolerance": {"type": "number", "exclusiveMinimum": 0, "default": 2e-3,
                         "description": "relative change of the revolution-mean thrust that ends the marching"},
    "reference_subtraction": {"type": "boolean", "default": True,
                              "description": "simulation() also marches an unperturbed twin from the same wake and "
                                             "returns steady + (perturbed - twin) loads: removes the aperiodic "
                                             "free-wake scatter from the response (one twin per worker, shared by "
                                             "the runs of an identification)"},
    "perturbation_wake": {"type": "string", "enum": ["free", "reference", "frozen"], "default": "frozen",
                          "description": "the wake geometry of the identification runs: 'frozen' takes the periodic "
                                         "hover wake of the steady state, turning with the rotor (the frozen-wake "
                                         "linearisation; needs identification steps equal to azimuth_step); "
                                         "'reference' the free-wake geometry of an unperturbed twin marched from "
                                         "it; 'free' convects it freely. The strengths always respond to the "
                                         "motion (docs/llfw.md)"},
    "wake_update_interval": {"type": "integer", "minimum": 1, "default": 1,
                             "description": "full Biot-Savart update of the wake convection every this many steps; "
                                            "in between, lattice rows older than wake_update_fresh_revolutions move "
                                            "with their last velocity (1: every step, exact)"},
    "wake_update_fresh_revolutions": {"type": "number", "minimum": 0, "default": 0.5,
                                      "description": "age below which lattice rows are convected afresh every step "
                                                     "when wake_update_interval > 1 (revolutions)"},
    "fast_summation": {"type": "string", "enum": ["direct", "tree"], "default": "direct",
                       "description": "Biot-Savart sums: direct, or Barnes-Hut tree code"},
    "tree_opening_angle": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.4,
                           "description": "Barnes-Hut opening criterion theta = cell size / distance"},
}


#: Marched free wakes kept per plugin instance: the undeformed blade's periodic state of the latest
#: rotors and conditions (a worker may take the steps of several cases in turn).
_KEEP_MARCHED = 4
#: Twins kept per plugin instance (each holds a wake, and with perturbation_wake: reference the geometry
#: of every step: 20-110 MB for the Sharpe runs).
_KEEP_TWINS = 2

@dataclass
class _SteadyState:
    """A periodic hover state of a blade deformation: what ``steady()`` returns and ``simulation()`` starts from.

    Attributes
    ----------
    dataset : xarray.Dataset
        The steady dataset (kept in a memo: copied before it is handed out).
    wake : WakeState
        The wake as seen from t = 0 (blade ``b`` at azimuth 2 pi (b+1)/N), inertial frame (m, m^2/s).
    bound_gamma : ndarray (n_blade, n_panel)
        Bound circulation (m^2/s).
    fields : tuple of ndarray
        Revolution-mean force (N/m), moment (N m/m), circulation (m^2/s), angle of attack (rad),
        induced velocity (m/s) and lift coefficient (1) of the reference blade.
    motion : SectionMotion
        The static deformation of the state (all blades, rates zero).
    frozen_reference : tuple of ndarray or None
        The frozen-wake solution at ``motion`` in ``wake`` (made once, when a deformed blade is first
        solved in this wake; a function of this state alone).
    """

    dataset: xr.Dataset
    wake: WakeState
    bound_gamma: np.ndarray
    fields: tuple[np.ndarray, ...]
    motion: SectionMotion
    frozen_reference: tuple[np.ndarray, ...] | None = None


def _thin_airfoil(alpha: np.ndarray, reynolds: np.ndarray, mach: np.ndarray):
    """2 pi alpha lift, no drag or moment (only when the rotor names no usable polar)."""
    a = np.asarray(alpha)
    return 2.0 * np.pi * a, np.zeros_like(a), np.zeros_like(a)


class LiftingLineFreeWake(AerodynamicFidelity):
    """Lifting line on the quarter chord with a free vortex-lattice / vortex-particle wake."""

    name: ClassVar[str] = "llfw"
    version: ClassVar[str] = "0.4.0"
    options_schema: ClassVar[dict[str, Any]] = {
        "type": "object",
        "additionalProperties": False,
        "description": "lifting line / free wake aerodynamics (vortex lattice near wake, vortex particles)",
        "properties": _OPTIONS,
    }

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)  # the schema's defaults are filled in by Plugin
        # Memos of pure functions of their keys (rotor, polar, condition, options, deformation, time step):
        # a result never depends on which steps this instance ran before (tests/core/test_stateless.py).
        self._marched: Memo[str, _SteadyState] = Memo(_KEEP_MARCHED)
        self._twins: Memo[tuple[str, float], ReferenceRun] = Memo(_KEEP_TWINS)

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

    def _settings(self, rotor: Rotor, condition: OperatingCondition) -> WakeSettings:
        o = self.options
        rev = 2.0 * np.pi / condition.rotor_speed
        radius = float(rotor.radius)
        return WakeSettings(
            near_wake_age=float(o["near_wake_revolutions"]) * rev,
            particle_max_age=float(o["particle_max_age_revolutions"]) * rev,
            panels_per_particle=int(o["panels_per_particle"]),
            particle_core_factor=float(o["particle_core_factor"]),
            particle_stretching=bool(o["particle_stretching"]),
            integration=str(o["wake_integration"]),
            circulation_tolerance=float(o["circulation_tolerance"]),
            circulation_max_iterations=int(o["circulation_max_iterations"]),
            non_circulatory=bool(o["non_circulatory"]),
            update_interval=int(o["wake_update_interval"]),
            fresh_age=float(o["wake_update_fresh_revolutions"]) * rev,
            far_wake_depth=None if o["far_wake"] == "none" else float(o["far_wake_depth"]) * radius,
            far_wake_radius=float(o["far_wake_contraction"]) * radius,
            free_age=None if o["far_wake"] == "none" else float(o["free_wake_revolutions"]) * rev,
            far_wake_blend=rev,
        )

    def _core(self, rotor: Rotor, geom: BladeGeometry, condition: OperatingCondition) -> CoreModel:
        c_ref = float(np.mean(geom.chord))
        return CoreModel(float(self.options["core_radius"]) * c_ref, condition.kinematic_viscosity,
                         float(self.options["turbulence_coefficient"]))

    def _summation(self):
        if self.options["fast_summation"] == "tree":
            from .tree_code import TreeSummation

            return TreeSummation(theta=float(self.options["tree_opening_angle"]))
        return None

    def new_simulation(self, rotor: Rotor, condition: OperatingCondition, motion: SectionMotion,
                       time_step: float, wake=None, bound_gamma=None) -> FreeWakeSimulation:
        """A simulation from rest (or from a given wake) at time 0."""
        geom = self._geometry(rotor)
        coeffs, slope = self._airfoil(rotor)
        return FreeWakeSimulation(geom, condition, coeffs, slope, self._core(rotor, geom, condition),
                                  self._settings(rotor, condition), time_step, _all_blades(motion, rotor.blades),
                                  wake=wake, bound_gamma=bound_gamma, summation=self._summation())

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
                      time_step: float | None = None) -> tuple[str, _SteadyState]:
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
        marched = self._marched.get(base, lambda: self._march(rotor, condition, undeformed, dt))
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
        return self._steady_state(rotor, condition, motion)[1].dataset.copy(deep=True)

    def _march(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion, dt: float,
               start: _SteadyState | None = None) -> _SteadyState:
        """March the blades held at ``static`` from rest (``start`` None) or from the wake of ``start``."""
        o = self.options
        omega = condition.rotor_speed
        steps_rev = max(int(round(2.0 * np.pi / omega / dt)), 1)
        if start is not None:
            sim = self.new_simulation(rotor, condition, static, dt, wake=start.wake.copy(),
                                      bound_gamma=start.bound_gamma)
            min_revs = float(o["steady_warm_revolutions"])
        else:
            sim = self.new_simulation(rotor, condition, static, dt)
            min_revs = float(o["steady_min_revolutions"])
        max_revs = float(o["steady_max_revolutions"])
        geom = sim.geom
        thrust_rev: list[float] = []
        rev_means: list[list[np.ndarray]] = []
        acc = None
        step = 0
        converged = False
        while True:
            step += 1
            res = sim.step(static, dt)
            if step == 1 and start is None and o["steady_remove_starting_vortex"]:
                # Kelvin's starting vortex of the impulsive start is an artefact for the periodic
                # state: it drifts down only slowly and its particles live for the particle age.
                sim.wake.gamma_converted = sim.wake.gamma[:, -1].copy()
            snap = [res.force, res.moment, res.gamma, res.alpha, res.induced, res.cl]
            if acc is None or (step - 1) % steps_rev == 0:
                acc = snap
            else:
                acc = [a + b for a, b in zip(acc, snap, strict=True)]
            if step % steps_rev == 0:
                mean = [a / steps_rev for a in acc]
                rev_means.append(mean)
                thrust_rev.append(float(rotor.blades * np.mean(mean[0][..., 2] @ geom.width)))
                revs = step / steps_rev
                if len(thrust_rev) >= 2 and revs >= min_revs and _wake_complete(sim):
                    change = abs(thrust_rev[-1] - thrust_rev[-2]) / max(abs(thrust_rev[-1]), 1e-12)
                    if change <= float(o["steady_tolerance"]):
                        converged = True
                        break
                if revs >= max_revs:
                    break
        last = rev_means[-max(int(o["steady_average_revolutions"]), 1):]
        mean = [sum(parts) / len(last) for parts in zip(*last, strict=True)]
        fields = tuple(a.mean(axis=0) for a in mean)
        ds = self._dataset(rotor, condition, geom, sim, *fields)
        ds.attrs.update(converged=int(converged), revolutions=float(step / steps_rev),
                        thrust_history=np.array(thrust_rev), time_step=dt,
                        lattice_rings=int(sim.wake.n_rings), particles=int(sim.wake.n_particles))
        # the wake as seen from t = 0 (blade b at 2 pi (b+1)/N): hover is axisymmetric
        return _SteadyState(dataset=ds, wake=sim.wake.rotated(-omega * sim.time), bound_gamma=sim.bound_gamma.copy(),
                            fields=fields, motion=SectionMotion(static.displacement.copy(), static.rotation.copy()))

    def _frozen_solve(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion,
                      ref: _SteadyState, dt: float) -> FreeWakeSimulation:
        """Bound circulation of the blades at ``static`` in the reference wake, strengths rescaled.

        The wake geometry is the reference one (row 0 follows the blades); the
        circulation of every ring, of the converted row and of the particles of
        blade ``b`` is scaled by one factor ``x_b``, and ``x_b = sum|Gamma_new| /
        sum|Gamma_ref|`` of that blade is solved by the secant method.  (A plain
        fixed-point iteration diverges at low thrust: where the induced angle
        is a large part of the pitch, 0.6 of it at 1 degree on the Sharpe rotor,
        its gain is -0.6/0.4.)  One factor per blade rather than per panel: the
        inboard panels carry little circulation and per-panel ratios there are
        ill-conditioned.
        """
        sim = self.new_simulation(rotor, condition, static, dt, wake=ref.wake.copy(), bound_gamma=ref.bound_gamma)
        g_ref = ref.bound_gamma
        w_ref = ref.wake
        sim.core.reference_circulation = float(np.abs(g_ref).max())
        sec = sim.section
        sim.wake.nodes[:, 0] = sec.nodes_inertial
        nb = g_ref.shape[0]
        blade_of = w_ref.particle_tag // w_ref.particle_groups
        norm = np.maximum(np.abs(g_ref).sum(axis=1), 1e-300)

        def residual(x: np.ndarray):
            sim.wake.gamma = w_ref.gamma * x[:, None, None]
            sim.wake.gamma_converted = w_ref.gamma_converted * x[:, None]
            sim.wake.particle_alpha = w_ref.particle_alpha * x[blade_of][:, None]
            if w_ref.far_wake is not None:  # momentum theory: gamma ~ sqrt(thrust) ~ sqrt(circulation)
                sim.wake.far_wake = w_ref.far_wake.scaled(np.sqrt(max(float(x.mean()), 0.0)))
            res = sim.solve(sec, None)
            return np.abs(res.gamma).sum(axis=1) / norm - x, res

        x0 = np.ones(nb)
        f0, res = residual(x0)
        x1 = x0 + 0.5 * f0
        for _ in range(50):
            f1, res = residual(x1)
            if np.abs(f1).max() < 1e-12:
                break
            df = f1 - f0
            slope = np.where(np.abs(df) > 1e-14, df / np.where(x1 != x0, x1 - x0, 1.0), -1.0)
            x0, f0 = x1, f1
            x1 = np.clip(x1 - f1 / np.where(slope < -0.05, slope, -1.0), 0.05, 20.0)
        sim.wake.gamma[:, 0] = res.gamma
        sim.bound_gamma = res.gamma.copy()
        return sim

    def _frozen_steady(self, rotor: Rotor, condition: OperatingCondition, static: SectionMotion,
                       ref: _SteadyState, dt: float) -> _SteadyState:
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
        return _SteadyState(dataset=ds, wake=sim.wake, bound_gamma=sim.bound_gamma.copy(), fields=fields,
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
        twin = self._twins.get((key, float(time_step)), new_reference)
        # the loads are those of steady() plus the perturbation, also when the wake is another step's
        ds = self._steady_state(rotor, condition, motion)[1].dataset
        steady = steady_loads(ds["force"].transpose("station", "component").values,
                              ds["moment"].transpose("station", "component").values, start.displacement.shape)
        return TwinSimulation(sim, twin, new_reference, steady, follow_geometry=follow)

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


def _wake_complete(sim: FreeWakeSimulation) -> bool:
    """The kept wake is complete: particles reached the far-wake depth or their age limit (or no closure)."""
    return sim.settings.far_wake_depth is None or sim.wake_reached_depth or sim.particles_aged_out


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
