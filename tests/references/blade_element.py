"""Blade-element thrust of an untwisted hovering rotor from a given inflow distribution.

The strip theory of any rotor textbook (Leishman 2006, *Principles of Helicopter Aerodynamics*, sec. 3.2,
eq. 3.6-3.9; Johnson 2013, ch. 6): at radius ``r`` the section sees ``U_T = Omega r`` in the plane and the
inflow ``U_P = v`` through it, the inflow angle is ``phi = atan(v / (Omega r))``, the angle of attack
``theta - phi``, and the thrust per unit span of one blade is ``rho/2 U^2 c (cl cos phi - cd sin phi)``
with ``U^2 = U_T^2 + U_P^2``.  It knows nothing of how the inflow was obtained (momentum annuli, a free
wake), so it compares two aerodynamic models through their inflow alone.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["blade_element_thrust"]


def blade_element_thrust(radius: np.ndarray, width: np.ndarray, inflow: np.ndarray, collective: float,
                         rotor_speed: float, chord: float, blades: int, coefficients: Callable,
                         air_density: float = 1.225, kinematic_viscosity: float = 1.46e-5,
                         speed_of_sound: float = 340.3) -> float:
    """Rotor thrust (N) of the strips at ``radius`` (m) of ``width`` (m) in the inflow ``inflow`` (m/s, down).

    ``collective`` (rad) is the pitch of the untwisted blade, ``coefficients(alpha, reynolds, mach)`` the
    section polar returning ``(cl, cd, cm)``.
    """
    r = np.asarray(radius, float)
    v = np.asarray(inflow, float)
    phi = np.arctan2(v, rotor_speed * r)
    u = np.hypot(rotor_speed * r, v)
    cl, cd, _ = coefficients(collective - phi, u * chord / kinematic_viscosity, u / speed_of_sound)
    dt = 0.5 * air_density * u**2 * chord * (cl * np.cos(phi) - cd * np.sin(phi))
    return float(blades * dt @ np.asarray(width, float))
