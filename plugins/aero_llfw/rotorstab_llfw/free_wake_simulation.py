"""Time marching of the lifting line with its free wake.

One step ``t_k -> t_k+1``:

1. convect the wake (all lattice node rows, including the one leaving the
   blade, and the particles) with the local velocity, by Heun's
   predictor-corrector (second order; the corrector velocity is evaluated on
   the predicted wake with the blades at ``t_k+1``) or explicit Euler; or
   take the geometry of this step from elsewhere: a twin's recorded step
   (:class:`RecordedStep`) or the frozen periodic wake
   (:class:`~rotorstab_llfw.frozen_wake.FrozenWakeGeometry`);
2. stretch the particles, ``d alpha/dt = (alpha . grad) u`` (explicit Euler);
3. emit a new node row at the blades' lifting lines, age the rows;
4. turn ring rows older than the near-wake age into particles and drop
   particles older than their maximum age or deeper below the disk than the
   far-wake depth; attach the far-wake closure (:mod:`rotorstab_llfw.far_wake`)
   below the kept wake, its strength from the bound circulation;
5. solve the bound circulation at ``t_k+1`` (nonlinear, with the polar) and
   evaluate the section loads.

The circulation solve: with ``G`` the bound circulations of all panels of
all blades, the control-point velocity is ``u = u_rest + A G`` (``A`` the
velocity of unit ring-0 panels, i.e. bound vortex plus the newest trailed
and shed filaments), and ``G = c |w| cl(alpha(u)) / 2`` is solved by Newton
iterations with the Jacobian of the linear lift curve.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion

from . import biot_savart as bs
from .far_wake import VortexCylinder, hub_circulation, momentum_strength
from .frozen_wake import FrozenWakeGeometry
from .lifting_line import (
    BladeGeometry,
    SectionState,
    angle_of_attack,
    free_stream_vector,
    relative_velocity,
    section_loads,
    section_state,
)
from .wake import (
    CoreModel,
    WakeState,
    convert_oldest_rows,
    drop_particles,
    particle_stretching_rate,
    particles_to_keep,
    wake_velocity,
)

__all__ = ["WakeSettings", "FreeWakeSimulation", "RecordedStep", "slipstream_acceleration"]

Coefficients = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class WakeSettings:
    """Numerical settings of the free wake (SI units; see the plugin options)."""

    near_wake_age: float
    particle_max_age: float
    panels_per_particle: int
    particle_core_factor: float
    particle_stretching: bool
    integration: str
    circulation_tolerance: float
    circulation_max_iterations: int
    non_circulatory: bool
    update_interval: int = 1
    fresh_age: float = 0.0
    #: depth below the disk (m) where particles are removed and the far-wake cylinder starts; None: neither
    far_wake_depth: float | None = None
    #: radius of the far-wake cylinder (m)
    far_wake_radius: float = 0.0
    #: age (s) after which particles leave free convection for the far-wake descent, blended over
    #: ``far_wake_blend`` (s); None: all particles free
    free_age: float | None = None
    far_wake_blend: float = 0.0
    #: depth below the disk (m) of the lattice's end: the lattice is kept to the age at which its rows'
    #: mean height first reaches this depth (``near_wake_age`` is then a backstop; see
    #: ``FreeWakeSimulation.lattice_age``); None: by age only
    near_wake_depth: float | None = None
    #: depth below the disk (m) where particles leave free convection for the far-wake descent, blended
    #: over ``free_blend_depth`` (m; ``free_age`` is then a backstop); None: by age only
    free_depth: float | None = None
    free_blend_depth: float = 0.0
    #: age (s) from which the lattice's root vortex (node column 0) is drawn onto the rotor axis, the
    #: Joukowski hub vortex, with e-folding time ``root_merge_time`` (s); the far-wake closure then
    #: carries the hub vortex below the kept wake; None: the root vortex is left free
    root_merge_age: float | None = None
    root_merge_time: float = 0.0
    #: the descent of the prescribed particles: ``"slipstream"``, the far wake's tip-vortex speed
    #: ``gamma / 2`` for all; ``"local"``, per panel group the mean axial velocity of that group's free
    #: particles in their last free revolution (the free wake's own descent continued)
    far_wake_descent: str = "slipstream"
    #: with the local or accelerating descent, the time constant (s) of the exponential mean of each band's
    #: hand-over rate; 0: the rate of the step
    descent_relaxation_time: float = 0.0
    #: forward flight (a skewed wake swept out of the disk): particles farther than this (m) from the hub centre
    #: are removed, downstream; None (hover, axial flight): no removal by distance
    removal_distance: float | None = None


def slipstream_acceleration(depth: np.ndarray, handover_depth: np.ndarray, radius: float) -> np.ndarray:
    """Factor by which the slipstream's axial velocity grows from ``handover_depth`` to ``depth`` (1).

    The axial velocity on the axis of a semi-infinite vortex cylinder of radius ``radius`` (m) starting at
    the disk, ``gamma/2 (1 + z / sqrt(z^2 + R_w^2))`` at a depth ``z`` (m) below it (Branlard & Gaunaa 2015,
    eq. 15; momentum theory's ``v`` at the disk, ``2 v`` far below): ``g(depth) / g(handover_depth)``.
    Depths above the disk count as the disk (no deceleration above it).
    """
    def g(z: np.ndarray) -> np.ndarray:
        z = np.maximum(np.asarray(z, float), 0.0)
        return 1.0 + z / np.sqrt(z * z + radius * radius)

    return g(depth) / g(handover_depth)


@dataclass(frozen=True)
class RecordedStep:
    """The wake geometry of one step of a run, for runs that follow it (``perturbation_wake: reference``).

    Attributes
    ----------
    lattice : ndarray (n_blade, A + 2, n + 1, 3)
        The convected lattice nodes before the conversion into particles (m).
    keep : ndarray (p,) of bool
        The particles kept after the conversion (removal by age and depth).
    positions : ndarray (k, 3)
        Their positions (m).
    kept_rows : int
        Lattice node rows after the conversion (the lattice length, which a run that follows keeps).
    """

    lattice: np.ndarray
    keep: np.ndarray
    positions: np.ndarray
    kept_rows: int

    def nodes(self, time: float) -> np.ndarray:
        """The lattice (the step's own: ``time`` is not needed)."""
        return self.lattice

    def particles(self, age: np.ndarray, tag: np.ndarray, time: float) -> tuple[np.ndarray, np.ndarray]:
        """The particles kept and their positions, for a run whose particles have ``age`` and ``tag``."""
        if self.keep.shape != np.shape(age):
            raise ValueError("the followed geometry does not match this wake (another run's steps?)")
        return self.keep, self.positions.copy()


@dataclass
class StepResult:
    """Outputs of one step (all blades), rotating-frame components."""

    force: np.ndarray
    moment: np.ndarray
    gamma: np.ndarray
    alpha: np.ndarray
    induced: np.ndarray  # inertial components at the control points (m/s)
    cl: np.ndarray
    iterations: int


class FreeWakeSimulation:
    """A running lifting-line / free-wake simulation (implements ``AeroSimulation``).

    Parameters
    ----------
    geom : BladeGeometry
        Blade panels.
    condition : OperatingCondition
        Flight condition.
    coefficients : callable
        ``(alpha, reynolds, mach) -> (cl, cd, cm)`` of the airfoil.
    lift_slope : float
        Lift-curve slope (1/rad) for the Newton Jacobian.
    core : CoreModel
        Filament core model.
    settings : WakeSettings
        Wake settings.
    time_step : float
        Step (s).
    motion : SectionMotion
        Blade motion at the start time.
    wake : WakeState, optional
        Initial wake (default: none, an impulsive start).
    bound_gamma : ndarray (n_blade, n), optional
        Bound circulation at the start (m^2/s).
    time : float
        Start time (s).
    summation : object, optional
        Fast summation (see :func:`~rotorstab_llfw.wake.wake_velocity`).
    """

    def __init__(self, geom: BladeGeometry, condition: OperatingCondition, coefficients: Coefficients,
                 lift_slope: float, core: CoreModel, settings: WakeSettings, time_step: float,
                 motion: SectionMotion, wake: WakeState | None = None, bound_gamma: np.ndarray | None = None,
                 time: float = 0.0, summation=None) -> None:
        self.geom = geom
        self.condition = condition
        self.coefficients = coefficients
        self.lift_slope = lift_slope
        self.core = core
        self.settings = settings
        self.time_step = float(time_step)
        self.time = float(time)
        self.summation = summation
        self.section = section_state(geom, condition, motion, self.time)
        self.wake = WakeState.start(self.section.nodes_inertial) if wake is None else wake
        nb = motion.n_blade
        self.bound_gamma = np.zeros((nb, geom.n_panels)) if bound_gamma is None else np.array(bound_gamma)
        self._normal_velocity = self._kinematic_normal(self.section)
        self.last: StepResult | None = None
        # node velocities of the last full wake update (for update_interval > 1), and the steps since
        self._node_velocity: np.ndarray | None = None
        self._stale_steps = 0
        #: if a list: the wake geometry of every step is appended, for runs that follow this one's
        self.record_geometry: list[RecordedStep] | None = None
        #: if set: the convected geometry of this step, taken from a reference run instead of
        #: convecting this wake (see ``TwinSimulation``, ``perturbation_wake: reference``)
        self.follow_geometry: RecordedStep | None = None
        #: if set: every step takes the geometry of this periodic wake (``perturbation_wake: frozen``)
        self.frozen: FrozenWakeGeometry | None = None
        #: the far-wake closure follows the bound circulation and the kept wake at every step; False
        #: holds it at the start wake's (for perturbation runs: the far wake, many revolutions of
        #: convection below the disk, does not respond within the identification band)
        self.update_far_wake = True
        #: particles have reached the far-wake depth: the kept wake is complete
        self.wake_reached_depth = False
        #: particles have reached their age limit
        self.particles_aged_out = False
        #: forward flight: particles have reached the removal distance (the kept wake is swept out)
        self.wake_reached_distance = False
        #: the lattice's length as an age (s): with ``near_wake_depth``, the age at which the rows reach
        #: that depth, followed at most one step per step (see :meth:`_follow_lattice_depth`)
        self.lattice_age = float(self.wake.row_age[-1]) if wake is not None else 0.0
        self._far_gamma: np.ndarray | None = None  # the circulation the far wake sees (see _far_wake)
        self._band_rate: np.ndarray | None = None  # the relaxed hand-over descent rates (see _local_descent)

    # -- the AeroSimulation protocol -------------------------------------------
    def advance(self, time: float, motion: SectionMotion) -> SectionLoads:
        """Advance to ``time`` (s) with the blades at ``motion``; loads of all blades (rotating frames)."""
        dt = float(time) - self.time
        if dt <= 0:
            raise ValueError(f"time must increase: {time} after {self.time}")
        res = self.step(motion, dt)
        return SectionLoads(res.force, res.moment)

    # -- stepping ----------------------------------------------------------------
    @staticmethod
    def _kinematic_normal(sec: SectionState) -> np.ndarray:
        return -np.einsum("bni,bni->bn", sec.v_mid, sec.e_normal)

    def _free_stream(self) -> np.ndarray:
        """The free stream the wake convects with (inertial, m/s): the full vector in forward flight."""
        return free_stream_vector(self.condition)

    def step(self, motion: SectionMotion, dt: float) -> StepResult:
        """One time step of length ``dt`` (s) to the blades at ``motion``."""
        s = self.settings
        t_new = self.time + dt
        self.core.reference_circulation = float(np.abs(self.bound_gamma).max())
        sec_new = section_state(self.geom, self.condition, motion, t_new)
        # where the wake goes: convected here, or taken from a geometry (a twin's recorded step, or the
        # frozen periodic wake), whose lattice, particle removals and positions this run then shares
        source, self.follow_geometry = self.frozen or self.follow_geometry, None
        if source is None:
            new = self._convected(sec_new, dt)
        else:
            if self.frozen is not None and not np.isclose(dt, self.frozen.time_step, rtol=1e-9, atol=0.0):
                raise ValueError(f"a run in the frozen periodic wake must step {self.frozen.time_step} s, not {dt} s")
            new = self._followed(sec_new, dt, source.nodes(t_new))
        nodes_before = new.nodes.copy() if self.record_geometry is not None else None
        # the lattice length: by depth (and age) when convecting, the followed geometry's otherwise
        if source is None:
            self._follow_lattice_depth(new, dt)
        convert_oldest_rows(new, self._near_wake_age(), s.panels_per_particle, self.core, s.particle_core_factor,
                            keep_rows=None if source is None else source.kept_rows)
        if source is None:
            keep, aged, deep = particles_to_keep(new, s.particle_max_age, s.far_wake_depth)
            self.particles_aged_out |= aged
            self.wake_reached_depth |= deep
            if s.removal_distance is not None:
                # forward flight: the wake leaves downstream; removed by distance from the rotor, not by age
                near = np.einsum("pi,pi->p", new.particle_position, new.particle_position) <= s.removal_distance**2
                self.wake_reached_distance |= bool((keep & ~near).any())
                keep &= near
            drop_particles(new, keep)
        else:
            # every particle where the geometry has it, also those just made (at the impulse centre of
            # this run's strengths, which for a group of small net circulation can lie far from the
            # reference's): the runs share one geometry
            keep, positions = source.particles(new.particle_age, new.particle_tag, t_new)
            drop_particles(new, keep)
            new.particle_position = positions
        if s.far_wake_depth is not None and self.update_far_wake:
            new.far_wake = self._far_wake(new)
        if self.record_geometry is not None:
            self.record_geometry.append(RecordedStep(nodes_before, keep, new.particle_position.copy(),
                                                     int(new.nodes.shape[1])))
        if self._node_velocity is not None:
            self._node_velocity = self._node_velocity[:, :new.nodes.shape[1]]
        self.wake = new
        res = self.solve(sec_new, dt)
        self.time = t_new
        self.section = sec_new
        return res

    def _near_wake_age(self) -> float:
        """The age (s) at which lattice rows turn into particles: the depth's, at most the backstop age."""
        s = self.settings
        return s.near_wake_age if s.near_wake_depth is None else min(s.near_wake_age, self.lattice_age)

    def _follow_lattice_depth(self, wake: WakeState, dt: float) -> None:
        """Move :attr:`lattice_age` towards the age at which the rows of ``wake`` first reach the lattice depth.

        The rows' mean height is not monotonic in age (a hover free wake's
        turns bunch and overtake one another), so the first age at which it
        passes the depth jumps from step to step; cut there at once, the
        lattice length flickered by tens of rows and converted them in bursts
        (Sharpe rotor, 12 deg).  The lattice age follows that target by at
        most one step per step: the lattice grows or shrinks by one row a
        step at most.  Without the depth reached, the target is the
        backstop ``near_wake_age``.
        """
        s = self.settings
        if s.near_wake_depth is None:
            return
        depth = -wake.nodes[..., 2].mean(axis=(0, 2))  # per node row (m, positive down)
        deep = np.flatnonzero(depth > s.near_wake_depth)
        target = float(wake.row_age[deep[0]]) if deep.size else s.near_wake_age
        self.lattice_age = float(np.clip(target, self.lattice_age - dt, self.lattice_age + dt))

    def _particle_convection(self, wake: WakeState):
        """Weight of free convection of each particle (1 free, 0 prescribed) and the blending function.

        Free near wake, prescribed far wake (Landgrebe 1972; Bhagwat & Leishman
        2001): below ``free_depth`` (blended linearly over ``free_blend_depth``)
        or past ``free_age`` (blended over ``far_wake_blend``; a backstop),
        whichever comes first, the particles descend with the far-wake
        slipstream's tip-vortex speed ``gamma / 2`` (momentum theory with the
        contracted slipstream).  Left free, the old turns of a truncated hover
        wake slow down, bunch and spread into a ring a radius or so below the
        rotor, and the inflow follows how long the wake is kept.
        """
        s = self.settings
        n = wake.n_particles
        if s.free_age is None or wake.far_wake is None:
            return np.ones(n), lambda u: u
        free_age = s.free_age
        if s.near_wake_depth is not None:
            # counted from the lattice's end: free for free_age - near_wake_age after leaving the lattice
            free_age = min(s.free_age, self._near_wake_age() + max(s.free_age - s.near_wake_age, 0.0))
        free = np.clip(1.0 - (wake.particle_age - free_age) / max(s.far_wake_blend, 1e-300), 0.0, 1.0)
        if s.free_depth is not None:
            depth = -wake.particle_position[:, 2]
            free = np.minimum(free, np.clip(1.0 - (depth - s.free_depth) / max(s.free_blend_depth, 1e-300),
                                            0.0, 1.0))
        descent = self._free_stream() + np.array([0.0, 0.0, -0.5 * wake.far_wake.strength])
        if s.far_wake_descent in ("local", "accelerating") and n:
            return free, self._local_descent(wake, free, free_age, descent)

        def blend(u: np.ndarray) -> np.ndarray:
            return np.where(free[:, None] > 0.0, free[:, None] * u, 0.0) + (1.0 - free[:, None]) * descent

        return free, blend

    def _local_descent(self, wake: WakeState, free: np.ndarray, free_age: float, slipstream: np.ndarray):
        """The blending of ``far_wake_descent: local``: the prescribed particles continue the free wake's descent.

        The inboard sheet of a hover free wake descends far more slowly than
        the tip vortices (Landgrebe 1972: the sheet's descent varies along
        the radius), and prescribing every handed-over particle at the tip
        vortices' ``gamma / 2`` made the inboard inflow follow the age of the
        hand-over (docs/llfw.md).  Here each panel group (a radial band,
        all blades together: hover is axisymmetric) descends at the mean
        free (Biot-Savart) axial velocity of its particles in the hand-over:
        their last free revolution and the blend (ages ``free_age -
        far_wake_blend`` to ``free_age + far_wake_blend``), evaluated on the
        same velocities the step convects with; never upwards against the
        free stream, and at ``gamma / 2`` for a group without such particles
        (the start).  No horizontal motion, as for the slipstream descent.

        With ``far_wake_descent: accelerating`` that rate is the band's at
        its hand-over depth, and below it grows as the slipstream of
        momentum theory accelerates: in the vortex-cylinder model of a
        hover wake (Joukowski; Branlard & Gaunaa 2015, eq. 15) the axial
        velocity at a depth ``z`` below the disk, on the axis, is ``gamma/2
        g(z)`` with ``g(z) = 1 + z / sqrt(z^2 + R_w^2)``, from ``v`` at the
        disk to ``2 v`` far below, so a particle at depth ``z`` descends at
        ``rate_band g(z) / g(z_band)``, ``z_band`` the mean depth of the
        band's particles in the hand-over (:func:`slipstream_acceleration`).
        The free wake's inboard sheet speeds up as it descends, and a rate
        held at its hand-over value left the prescribed inboard sheet too
        close to the disk by an amount that depended on the hand-over age.

        The band's rate is relaxed: an exponential mean over
        ``descent_relaxation_time`` of the hand-over's rates, as a prescribed
        wake iterated to consistency with its own induced velocity is
        under-relaxed.  Taken afresh every step, the rate moved the whole
        prescribed column at once, the column's induced velocity fed back on
        the hand-over, and the revolution-mean thrust oscillated by about 6 %
        with a period of 10-15 revolutions, about twice the transit time to
        the far-wake depth (Sharpe rotor, 6 deg; docs/llfw.md).  The mean
        starts from the first rate of each band; a run started from a given
        wake starts it afresh.
        """
        s = self.settings
        groups = wake.particle_groups
        group = wake.particle_tag % groups
        # the free velocity (Biot-Savart, before blending) of the particles of the hand-over: those in
        # their last free revolution and those being blended.  With the defaults the lattice turns into
        # particles at the free age, so the hand-over is the blend alone
        window = (free > 0.0) & (wake.particle_age > free_age - s.far_wake_blend)
        count = np.bincount(group[window], minlength=groups)
        factor = np.ones(free.size)
        if s.far_wake_descent == "accelerating":
            depth = -wake.particle_position[:, 2]
            band = np.bincount(group[window], weights=depth[window], minlength=groups) / np.maximum(count, 1)
            factor = np.where(count[group] > 0,
                              slipstream_acceleration(depth, band[group], s.far_wake_radius), 1.0)

        previous = self._band_rate if self._band_rate is not None and self._band_rate.size == groups else None
        weight = min(1.0, self.time_step / s.descent_relaxation_time) if s.descent_relaxation_time > 0 else 1.0

        def blend(u: np.ndarray) -> np.ndarray:
            w = np.bincount(group[window], weights=u[window, 2], minlength=groups)
            rate = np.where(count > 0, w / np.maximum(count, 1), np.nan)
            if previous is not None:
                relaxed = np.where(np.isfinite(previous), previous + weight * (rate - previous), rate)
                rate = np.where(count > 0, relaxed, previous)
            # the last call of a step (Heun's corrector) sets the mean the next step starts from
            self._band_rate = rate
            # a band without a rate yet (the start) descends at the tip vortices' speed
            rate = np.where(np.isfinite(rate), rate, slipstream[2])
            descent = np.zeros((free.size, 3))
            descent[:, :2] = slipstream[:2]
            # no ascent of the prescribed wake
            descent[:, 2] = np.minimum(rate[group] * factor, self._free_stream()[2])
            return np.where(free[:, None] > 0.0, free[:, None] * u, 0.0) + (1.0 - free[:, None]) * descent

        return blend

    def _merge_root_vortex(self, nodes: np.ndarray, age: np.ndarray, dt: float) -> None:
        """Draw the root vortex (node column 0) of rows older than the merge age onto the axis, in place.

        The root vortices of the blades merge into one hub vortex on the
        rotor axis (Joukowski's rotor: tip vortices and a hub vortex; the
        root vortices of a real rotor are diffuse, far weaker structures
        than the tip vortices, and mix with the hub's wake).  Left free, the root helix of a hover
        lifting line (its azimuthal vorticity, opposite to the tip vortices')
        induces an upwash on the axis that balances the tip vortices'
        downwash: it stays near the disk plane, piles up turn after turn and
        the inboard inflow follows the length of the kept wake (docs/llfw.md).
        Each step, the horizontal position of those nodes is scaled by
        ``exp(-dt / root_merge_time)``: on the axis the root vortex carries
        axial vorticity only (swirl, no axial velocity), and it descends with
        the slipstream on the axis.
        """
        s = self.settings
        if s.root_merge_age is None:
            return
        rows = age > s.root_merge_age * (1.0 + 1e-9)
        nodes[:, rows, 0, :2] *= np.exp(-dt / max(s.root_merge_time, 1e-300))

    def _far_wake(self, wake: WakeState) -> VortexCylinder:
        """The closure below ``wake``: at the far-wake depth, or at the wake's lowest point above it.

        While the young wake of a start from rest has not reached the depth,
        the cylinder continues it from its lowest point, so that the marching
        starts from a closed slipstream.
        """
        s = self.settings
        top = -s.far_wake_depth
        if not self.wake_reached_depth:
            top = max(top, float(wake.nodes[..., 2].min()))
            if wake.n_particles:
                top = max(-s.far_wake_depth, min(top, float(wake.particle_position[:, 2].min())))
        # the far wake, revolutions of convection below the disk, sees the circulation averaged over
        # about a revolution (an exponential mean): the instantaneous value of a low-thrust wake,
        # scattering by its own order from step to step, made the closure, and through it the
        # marching, jump
        weight = min(1.0, self.time_step * self.condition.rotor_speed / (2.0 * np.pi))
        previous = self.bound_gamma if self._far_gamma is None else self._far_gamma
        self._far_gamma = (1.0 - weight) * previous + weight * self.bound_gamma
        strength = momentum_strength(self._far_gamma, self.geom.edges, self.condition.rotor_speed,
                                     s.far_wake_radius)
        big_r = float(self.geom.edges[-1])
        hub = 0.0 if s.root_merge_age is None else hub_circulation(self._far_gamma)
        return VortexCylinder(top=top, radius=s.far_wake_radius, strength=strength, rotor_radius=big_r,
                              hub_circulation=hub, hub_core=0.05 * big_r)

    def _followed(self, sec_new: SectionState, dt: float, nodes: np.ndarray) -> WakeState:
        """The wake after a step on a given lattice (a twin's, or the frozen periodic wake's), this run's strengths.

        Row 0 follows this run's blades; the older rows take the given
        positions of this step (``nodes``, before the conversion to
        particles), the particles theirs after it (in :meth:`step`);
        circulations shift with the rows and the particles stretch in this
        run's own velocity field.  The linearisation about the reference with
        the geometry perturbation left out: no free convection here, so no
        chaotic parting of two wakes.
        """
        s = self.settings
        wake = self.wake
        if nodes.shape[1] != wake.nodes.shape[1] + 1:
            raise ValueError("the followed geometry does not match this wake (another run's steps?)")
        alpha = wake.particle_alpha
        if s.particle_stretching and wake.n_particles:
            free = self._particle_convection(wake)[0]
            alpha = alpha + dt * free[:, None] * particle_stretching_rate(wake, self.core, self.summation,
                                                                         where=free > 0.0)
        return WakeState(
            nodes=np.concatenate([sec_new.nodes_inertial[:, None], nodes[:, 1:]], axis=1),
            gamma=np.concatenate([self.bound_gamma[:, None], wake.gamma], axis=1),
            row_age=np.concatenate([[0.0], wake.row_age + dt]),
            gamma_converted=wake.gamma_converted.copy(),
            particle_position=wake.particle_position.copy(),  # replaced after the conversion
            particle_alpha=alpha,
            particle_sigma=wake.particle_sigma.copy(),
            particle_age=wake.particle_age + dt,
            particle_tag=wake.particle_tag.copy(),
            far_wake=wake.far_wake,
        )

    def _convected(self, sec_new: SectionState, dt: float) -> WakeState:
        """The wake after a step of free convection (before the oldest rows turn into particles)."""
        s = self.settings
        wake = self.wake
        nb, nrow, nn, _ = wake.nodes.shape
        n_nodes = nb * nrow * nn
        pts = np.concatenate([wake.nodes.reshape(-1, 3), wake.particle_position])
        # Full update: every target.  Otherwise (update_interval > 1) the lattice rows older than
        # fresh_age move with their velocity of the last full update (the wake's velocity field
        # changes slowly), the young rows and the particles are evaluated afresh.
        cache = self._node_velocity
        full = (s.update_interval <= 1 or cache is None or cache.shape != wake.nodes.shape
                or self._stale_steps + 1 >= s.update_interval)
        if full:
            fresh = np.ones(pts.shape[0], bool)
        else:
            young = np.broadcast_to((wake.row_age <= s.fresh_age)[None, :, None], (nb, nrow, nn)).ravel()
            fresh = np.concatenate([young, np.ones(wake.n_particles, bool)])
        free, blend = self._particle_convection(wake)
        fresh[n_nodes:] &= free > 0.0  # particles in the prescribed far wake need no Biot-Savart sum
        u0 = np.empty_like(pts)
        u0[fresh] = wake_velocity(wake, pts[fresh], self.core, self.summation) + self._free_stream()
        if not full:
            u0[:n_nodes][~fresh[:n_nodes]] = cache.reshape(-1, 3)[~fresh[:n_nodes]]
        u0[n_nodes:] = blend(u0[n_nodes:])
        stretch = None
        if full and s.particle_stretching and wake.n_particles:
            # the stretching skipped on stale steps is applied here (explicit Euler over those steps);
            # none in the prescribed far wake, which translates rigidly
            stretch = (1 + self._stale_steps) * free[:, None] * particle_stretching_rate(
                wake, self.core, self.summation, where=free > 0.0)
        if s.integration == "heun":
            pred = WakeState(
                nodes=np.concatenate([sec_new.nodes_inertial[:, None],
                                      (pts[:n_nodes] + dt * u0[:n_nodes]).reshape(wake.nodes.shape)], axis=1),
                gamma=np.concatenate([self.bound_gamma[:, None], wake.gamma], axis=1),
                row_age=np.concatenate([[0.0], wake.row_age + dt]),
                gamma_converted=wake.gamma_converted,
                particle_position=pts[n_nodes:] + dt * u0[n_nodes:],
                particle_alpha=wake.particle_alpha if stretch is None else wake.particle_alpha + dt * stretch,
                particle_sigma=wake.particle_sigma,
                particle_age=wake.particle_age + dt,
                particle_tag=wake.particle_tag,
                far_wake=wake.far_wake,
            )
            u1 = np.empty_like(pts)
            u1[fresh] = wake_velocity(pred, (pts + dt * u0)[fresh], self.core, self.summation) + self._free_stream()
            u1[~fresh] = u0[~fresh]
            u1[n_nodes:] = blend(u1[n_nodes:])
            u_eff = 0.5 * (u0 + u1)
        elif s.integration == "euler":
            u_eff = u0
        else:
            raise ValueError(f"unknown wake integration {s.integration!r}")
        new_pts = pts + dt * u_eff
        self._merge_root_vortex(new_pts[:n_nodes].reshape(wake.nodes.shape), wake.row_age + dt, dt)
        self._stale_steps = 0 if full else self._stale_steps + 1
        u_nodes = u_eff[:n_nodes].reshape(wake.nodes.shape)
        # shift with the rows; row 0 (new, at the blade) is always young
        self._node_velocity = np.concatenate([u_nodes[:, :1], u_nodes], axis=1)
        new = WakeState(
            nodes=np.concatenate([sec_new.nodes_inertial[:, None], new_pts[:n_nodes].reshape(wake.nodes.shape)],
                                 axis=1),
            gamma=np.concatenate([self.bound_gamma[:, None], wake.gamma], axis=1),
            row_age=np.concatenate([[0.0], wake.row_age + dt]),
            gamma_converted=wake.gamma_converted.copy(),
            particle_position=new_pts[n_nodes:],
            particle_alpha=wake.particle_alpha if stretch is None else wake.particle_alpha + dt * stretch,
            particle_sigma=wake.particle_sigma.copy(),
            particle_age=wake.particle_age + dt,
            particle_tag=wake.particle_tag.copy(),
            far_wake=wake.far_wake,
        )
        return new

    def solve(self, sec: SectionState, dt: float | None) -> StepResult:
        """Bound circulation and loads for the current wake with the blades at ``sec``.

        ``dt`` (s) is the step just taken, for the apparent-mass rate; ``None``
        for a steady evaluation (no non-circulatory loads, state unchanged).
        """
        s = self.settings
        wake = self.wake
        geom = self.geom
        cond = self.condition
        nb, n = self.bound_gamma.shape
        cps = sec.cp_inertial.reshape(-1, 3)
        # direct sums on the blade: few targets, and the loads need the full accuracy
        u_rest = wake_velocity(wake, cps, self.core, None, bound_gamma_zero=True).reshape(nb, n, 3)
        amat = self._unit_ring_influence(wake, cps)  # (nb, n, nb*n, 3)
        # d(w . e_n)/dG in the rotating frame of the target blade
        dwn = np.einsum("bji,bnmj,bni->bnm", sec.rot, amat, sec.e_normal).reshape(nb * n, nb * n)
        half_c = 0.5 * np.tile(geom.chord, nb)
        g = wake.gamma[:, 0].reshape(-1).copy() if wake.n_rings else self.bound_gamma.reshape(-1).copy()
        nu, a_sound = cond.kinematic_viscosity, cond.speed_of_sound
        it = 0
        eye = np.eye(nb * n)
        for it in range(1, s.circulation_max_iterations + 1):
            u = u_rest + np.einsum("bnmi,m->bni", amat, g)
            w = relative_velocity(sec, u, cond, sec.v_34)
            wmag = np.linalg.norm(w, axis=-1)
            alpha = angle_of_attack(sec, w)
            re, mach = wmag * geom.chord / nu, wmag / a_sound
            coeffs = self.coefficients(alpha, re, mach)
            g_target = (0.5 * geom.chord * wmag * coeffs[0]).reshape(-1)
            res = g - g_target
            scale = max(np.abs(g_target).max(), 1e-12)
            if np.abs(res).max() <= s.circulation_tolerance * scale:
                break
            # local lift slope of the polar (clipped at 0 past stall, where Newton becomes fixed-point)
            da = 1e-3
            slope = (self.coefficients(alpha + da, re, mach)[0] - self.coefficients(alpha - da, re, mach)[0]) / (2 * da)
            slope = np.clip(slope, 0.0, 1.5 * self.lift_slope).reshape(-1)
            jac = eye - (half_c * slope)[:, None] * dwn
            step = np.linalg.solve(jac, res)
            g = g - (step if it <= 10 else 0.5 * step)
        gamma = g.reshape(nb, n)
        # final evaluation with the converged circulation
        u = u_rest + np.einsum("bnmi,m->bni", amat, g)
        w = relative_velocity(sec, u, cond, sec.v_34)
        wmag = np.linalg.norm(w, axis=-1)
        alpha = angle_of_attack(sec, w)
        coeffs = self.coefficients(alpha, wmag * geom.chord / nu, wmag / a_sound)
        rate = None
        if dt is not None:
            wn = self._kinematic_normal(sec)
            if s.non_circulatory:
                rate = (wn - self._normal_velocity) / dt
            self._normal_velocity = wn
            if wake.n_rings:
                wake.gamma[:, 0] = gamma
            self.bound_gamma = gamma
        force, moment = section_loads(geom, sec, cond, w, gamma, coeffs, rate)
        self.last = StepResult(force, moment, gamma, alpha, u, coeffs[0], it)
        return self.last

    def _unit_ring_influence(self, wake: WakeState, cps: np.ndarray) -> np.ndarray:
        """Velocity (inertial) at the control points per unit circulation of each ring-0 panel."""
        nb, nrow, nn, _ = wake.nodes.shape
        n = nn - 1
        p0 = wake.nodes[:, 0]
        if nrow > 1:
            p1 = wake.nodes[:, 1]
            age1 = wake.row_age[1]
        else:  # no wake yet: the ring has zero length behind the line
            p1 = p0
            age1 = 0.0
        # four filaments per panel: bound +1, shed at row 1 -1, trailed root -1, trailed tip +1
        start = np.stack([p0[:, :-1], p1[:, :-1], p0[:, :-1], p0[:, 1:]], axis=2)  # (nb, n, 4, 3)
        end = np.stack([p0[:, 1:], p1[:, 1:], p1[:, :-1], p1[:, 1:]], axis=2)
        sign = np.array([1.0, -1.0, -1.0, 1.0])
        ages = np.array([0.0, age1, 0.5 * age1, 0.5 * age1])
        rc = np.broadcast_to(self.core.radius(ages), (nb, n, 4))
        infl = bs.filament_influence(cps, start.reshape(-1, 3), end.reshape(-1, 3), rc.reshape(-1))
        infl = (infl.reshape(cps.shape[0], nb * n, 4, 3) * sign[None, None, :, None]).sum(axis=2)
        return infl.reshape(nb, n, nb * n, 3)
