"""Time marching of the BEM aerodynamics: dynamic inflow and section lag states.

Each :meth:`BEMSimulation.advance` evaluates the loads of all blades at the
new time with the compiled kernel (:mod:`.blade_loads`).  With Pitt-Peters
inflow the inflow states and the loads are coupled; a predictor-corrector
resolves that without iteration: the states are predicted with the forcing of
the previous step held, the loads evaluated (states not committed), then the
states are advanced exactly with the forcing varying linearly from the old to
the predicted value (first-order hold) and the loads evaluated again,
committing the section lag states.  The simulation starts at the steady
state (steady inflow, lag states at equilibrium), so a motion held at the
initial deformation keeps the initial (steady) loads exactly.
"""

from __future__ import annotations

import numpy as np

from rotorstab.kinematics import SectionLoads, SectionMotion

from .blade_geometry import BladeGeometry, blade_frame, frame_arrays
from .blade_loads import AUX_NAMES, N_AUX, blade_loads
from .inflow_coupling import coupled_step
from .pitt_peters import PittPeters, rotor_forcing

__all__ = ["BEMSimulation"]


class BEMSimulation:
    """A running BEM simulation (satisfies :class:`rotorstab.roles.AeroSimulation`).

    Parameters
    ----------
    geometry : BladeGeometry
        Stations, polar and flow constants.
    induced_velocity : ndarray (n_station,)
        Steady induced velocity (m/s, positive down) about which the inflow is perturbed.
    motion : SectionMotion
        Blade motion at t = 0 (normally the trimmed deformation).
    time_step : float
        Nominal step (s); the actual step is taken from the ``time`` of each call.
    dynamic_inflow : bool
        Pitt-Peters states on, or the inflow frozen at its steady distribution.
    unsteady : bool
        Wagner lag states (True) or quasi-steady sections.
    compressible : bool
        Prandtl-Glauert correction of the polar and of the lag time scales.
    apparent_mass : bool
        Theodorsen's non-circulatory loads.
    swirl : ndarray (n_station,) or None
        Steady tangential induced velocity (m/s, towards +y), held during the run.
    """

    def __init__(self, geometry: BladeGeometry, induced_velocity: np.ndarray, motion: SectionMotion,
                 time_step: float, dynamic_inflow: bool = True, unsteady: bool = True,
                 compressible: bool = True, apparent_mass: bool = True, swirl: np.ndarray | None = None) -> None:
        g = geometry
        self.geometry = g
        self.time_step = float(time_step)
        self.dynamic_inflow = bool(dynamic_inflow)
        self.unsteady = bool(unsteady)
        self.compressible = bool(compressible)
        self.apparent_mass = bool(apparent_mass)
        n_b, n_s = g.n_blade, g.r.size
        self._swirl = np.zeros(n_s) if swirl is None else np.ascontiguousarray(swirl, dtype=float)
        self._shape = (n_b, n_s)
        self.states = np.zeros((n_b, n_s, 2))
        self.alpha34_prev = np.zeros((n_b, n_s))
        self.force = np.zeros((n_b, n_s, 3))
        self.moment = np.zeros((n_b, n_s, 3))
        self.aux = np.zeros((n_b, n_s, N_AUX))
        self._axial_steady = np.ascontiguousarray(
            np.broadcast_to(g.climb + np.asarray(induced_velocity, float), (n_b, n_s)))
        self._zero_rate = np.zeros((n_b, n_s))
        self._rate_buf = np.zeros((n_b, n_s))
        self._axial_buf = np.zeros((n_b, n_s))
        self._phase = 2.0 * np.pi * (np.arange(n_b) + 1) / n_b
        self._r_over_R = g.r / g.radius
        self._thrust_weight = g.width / g.coefficient_scale
        self.time = 0.0
        self._evaluate(frame_arrays(blade_frame(g, motion, n_b)), self._axial_steady, self._zero_rate, 0, True)
        thrust_coefficient = float(self._forcing(0.0)[0])
        self._forcing_ref = np.array([thrust_coefficient, 0.0, 0.0])
        self.inflow = PittPeters(thrust_coefficient, g.climb / (g.omega * g.radius))
        self.inflow_states = np.zeros(3)
        self._forcing_prev = np.zeros(3)
        self.initial_loads = SectionLoads(self.force.copy(), self.moment.copy())

    # -- pieces ---------------------------------------------------------------
    def _evaluate(self, m: tuple[np.ndarray, ...], axial: np.ndarray, axial_rate: np.ndarray,
                  mode: int, commit: bool) -> None:
        g = self.geometry
        p = g.polar
        blade_loads(g.chord, g.x_pa, self._swirl, axial, axial_rate, *m,
                    g.rho, g.nu, g.sound_speed, self.compressible, self.unsteady, self.apparent_mass, mode, commit,
                    self.time_step if mode == 0 else self._dt,
                    self.states, self.alpha34_prev,
                    p.alpha, p.log_reynolds, p.cl, p.cd, p.cm, p.stall,
                    self.force, self.moment, self.aux)

    def _forcing(self, time: float) -> np.ndarray:
        """``(C_T, C_s, C_c)`` of the current loads (1)."""
        psi = self.geometry.omega * time + self._phase
        out = np.empty(3)
        rotor_forcing(self.force, self._thrust_weight, self._r_over_R, np.sin(psi), np.cos(psi),
                      np.zeros(3), out)
        return out

    # -- the protocol -----------------------------------------------------------
    def advance(self, time: float, motion: SectionMotion) -> SectionLoads:
        """Advance to ``time`` (s) with the blades at ``motion``; the section loads of all blades."""
        self._dt = float(time) - self.time
        if self._dt <= 0.0:
            raise ValueError(f"advance() needs increasing times; got {time} after {self.time}")
        m = frame_arrays(blade_frame(self.geometry, motion, self._shape[0]))
        if self.dynamic_inflow:
            g = self.geometry
            p = g.polar
            psi = g.omega * float(time) + self._phase
            lam = np.empty(3)
            forcing = np.empty(3)
            coupled_step(g.chord, g.x_pa, g.omega, self._swirl, self._axial_steady, self._rate_buf, *m,
                         g.rho, g.nu, g.sound_speed, self.compressible, self.unsteady, self.apparent_mass, self._dt,
                         self.states, self.alpha34_prev, p.alpha, p.log_reynolds, p.cl, p.cd, p.cm, p.stall,
                         self.force, self.moment, self.aux,
                         self.inflow_states, self._forcing_prev, self.inflow.mass, self.inflow.gain_inverse,
                         np.sin(psi), np.cos(psi), self._r_over_R, g.omega * g.radius,
                         self._thrust_weight, self._forcing_ref, self._axial_buf, lam, forcing)
            self.inflow_states = lam
            self._forcing_prev = forcing
        else:
            self._evaluate(m, self._axial_steady, self._zero_rate, 1, True)
        self.time = float(time)
        return SectionLoads(self.force.copy(), self.moment.copy())

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Current section quantities (``alpha``, ``cl``, ... per blade and station) and inflow states."""
        out = {name: self.aux[:, :, i].copy() for i, name in enumerate(AUX_NAMES)}
        out["inflow_states"] = self.inflow_states.copy()
        return out
