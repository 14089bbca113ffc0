"""Steady inflow: annular blade-element momentum with Prandtl losses, or uniform momentum.

Annular BEM (hover and axial flight; Leishman 2006, *Principles of
Helicopter Aerodynamics*, 2nd ed., section 3.5): in each annulus the thrust
of the ``N`` blade elements equals the momentum thrust of the annulus,

    N f_z(v) = 4 pi rho r F(v) v |V_c + v|                     (per unit radius),

with ``f_z`` the hub-frame vertical force per unit span of a blade at
induced velocity ``v`` (the blade deformation included) and the Prandtl
tip and root loss (Leishman 2006 eq. 3.120; root form as in AeroDyn,
Moriarty & Hansen 2005, NREL/TP-500-36881, eq. 15)

    F = (2/pi) acos(exp(-f_tip)) (2/pi) acos(exp(-f_root)),
    f_tip = N (R - r) / (2 r |sin phi|),  f_root = N (r - r_0) / (2 r_0 |sin phi|),
    phi = atan((V_c + v) / (Omega r)).

The residual ``momentum - blade thrust`` increases monotonically with ``v``
(more inflow, less angle of attack and more momentum flux), so each station
is solved by bisection to machine precision; stations are independent and
the bisection is vectorised over them.

Swirl (tangential induction): the circulation ``Gamma`` of the ``N`` blades
leaves a wake that turns with the rotor; by Kelvin's theorem the far-wake
swirl at radius ``r`` is ``N Gamma / (2 pi r)``, and at the disk half of it
(Glauert 1935, in Durand, *Aerodynamic Theory* IV, div. L, ch. VII; the
angular-momentum balance of the annulus gives the same), with the loss
factor as in the thrust equation:

    v_t = N Gamma / (4 pi r F),     Gamma = c V cl / 2,

in the direction of rotation, so the section sees ``Omega r - v_t``.  Swirl
and inflow are solved together by fixed-point iteration on ``v_t`` (the
annular inflow re-solved for each), which contracts fast because ``v_t`` is
a few per cent of ``Omega r``.  Profile drag turns its own viscous wake and is
left out, so ``v_t`` vanishes with the lift.

Uniform momentum: one induced velocity for the whole disk with
``T(v) = 2 rho pi R^2 v |V_c + v|`` (no losses).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["prandtl_loss", "solve_annular", "solve_uniform", "swirl_velocity"]

BISECTION_STEPS = 80


def prandtl_loss(r: np.ndarray, axial: np.ndarray, omega: float, n_blade: int, tip: float,
                 root: float, tip_loss: bool, root_loss: bool) -> np.ndarray:
    """Prandtl loss factor ``F`` (1) at radii ``r`` (m) for axial velocity ``axial = V_c + v`` (m/s)."""
    sin_phi = np.abs(np.sin(np.arctan2(axial, omega * r)))
    sin_phi = np.maximum(sin_phi, 1e-9)
    factor = np.ones_like(r)
    if tip_loss:
        f = 0.5 * n_blade * (tip - r) / (r * sin_phi)
        factor = factor * (2.0 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))
    if root_loss and root > 0.0:
        f = 0.5 * n_blade * (r - root) / (root * sin_phi)
        factor = factor * (2.0 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))
    return factor


def solve_annular(blade_thrust: Callable[[np.ndarray], np.ndarray], r: np.ndarray, omega: float,
                  climb: float, rho: float, n_blade: int, tip: float, root: float,
                  tip_loss: bool, root_loss: bool) -> tuple[np.ndarray, np.ndarray]:
    """Induced velocity per station (m/s, positive down) and the loss factor.

    ``blade_thrust(v)`` returns the vertical force per unit span of one blade
    (N/m) at the stations for induced velocities ``v`` (m/s).
    """
    lo = np.full(r.shape, -omega * tip)
    hi = np.full(r.shape, omega * tip)

    def residual(v: np.ndarray) -> np.ndarray:
        axial = climb + v
        f = prandtl_loss(r, axial, omega, n_blade, tip, root, tip_loss, root_loss)
        return 4.0 * np.pi * rho * r * f * v * np.abs(axial) - n_blade * blade_thrust(v)

    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        positive = residual(mid) > 0.0
        hi = np.where(positive, mid, hi)
        lo = np.where(positive, lo, mid)
    v = 0.5 * (lo + hi)
    return v, prandtl_loss(r, climb + v, omega, n_blade, tip, root, tip_loss, root_loss)


def solve_uniform(rotor_thrust: Callable[[float], float], omega: float, climb: float, rho: float,
                  tip: float) -> float:
    """Uniform induced velocity (m/s) with ``rotor_thrust(v)`` the blade-element thrust (N)."""
    area = np.pi * tip * tip
    lo, hi = -omega * tip, omega * tip
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if 2.0 * rho * area * mid * abs(climb + mid) - rotor_thrust(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def swirl_velocity(annular: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                   circulation: Callable[[np.ndarray, np.ndarray], np.ndarray], r: np.ndarray, n_blade: int,
                   tip_speed: float, v: np.ndarray, loss: np.ndarray, tolerance: float = 1e-11,
                   max_iterations: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inflow, loss factor and swirl ``v_t = N Gamma / (4 pi r F)`` (m/s), solved together.

    ``annular(v_t)`` returns the annular inflow and loss factor for a swirl;
    ``circulation(v, v_t)`` the bound circulation (m^2/s) at the stations;
    ``v, loss`` the solution without swirl (the start).  The annuli are
    independent, so each station's swirl is a scalar root of
    ``g(v_t) - v_t = 0``, found by the secant method (vectorised; near the
    root cutout the loss factor makes the plain fixed point contract slowly)
    to ``tolerance * tip_speed``.
    """
    def g(vt: np.ndarray, v: np.ndarray, loss: np.ndarray) -> np.ndarray:
        return n_blade * circulation(v, vt) / (4.0 * np.pi * r * np.maximum(loss, 1e-6))

    x_old = np.zeros_like(r)
    f_old = g(x_old, v, loss) - x_old
    x = x_old + f_old
    for _ in range(max_iterations):
        v, loss = annular(x)
        f = g(x, v, loss) - x
        if np.max(np.abs(f)) < tolerance * tip_speed:
            return v, loss, x
        slope = (f - f_old) / np.where(x == x_old, 1.0, x - x_old)
        ok = (x != x_old) & (np.abs(slope) > 1e-12)
        step = np.where(ok, -f / np.where(ok, slope, 1.0), f)  # secant, or a fixed-point step
        x_old, f_old = x, f
        x = x + step
    raise RuntimeError(f"the BEM swirl did not converge in {max_iterations} iterations (largest residual "
                       f"{np.max(np.abs(f)) / tip_speed:.3g} of the tip speed)")
