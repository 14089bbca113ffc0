"""Unsteady attached-flow section model: Wagner indicial lift with two lag states.

The circulatory lift follows the 3/4-chord angle of attack ``alpha_34``
through Wagner's indicial function in R. T. Jones's two-exponential
approximation (Jones 1940, NACA Report 681; Leishman 2006, *Principles of
Helicopter Aerodynamics*, 2nd ed., eq. 8.154 and 8.170):

    phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s),   s = 2 V t / c,
    A1 = 0.165, b1 = 0.0455, A2 = 0.335, b2 = 0.3.

In state-space form (Leishman & Nguyen 1990, AIAA J. 28(5)) the effective
angle is ``alpha_E = (1 - A1 - A2) alpha_34 + z1 + z2`` with

    dz_i/dt = beta_i (A_i alpha_34 - z_i),   beta_i = b_i (2 V / c) (1 - M^2),

the ``(1 - M^2)`` being the Prandtl-Glauert time-scale factor of the
Leishman-Beddoes model (1 without compressibility).  In steady flow
``z_i = A_i alpha_34`` and ``alpha_E = alpha_34``, so the steady loads are
those of the static polar.  These two states per station are the section's
hidden aerodynamic states that the rational matrix approximation must
capture.  The frequency response of ``alpha_E / alpha_34`` is the
approximation of Theodorsen's function
``C(k) ~ 1 - A1 ik/(ik + b1) - A2 ik/(ik + b2)``.

The states are advanced exactly for an input varying linearly over the step
(first-order hold), unconditionally stable for any step.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["WAGNER_A", "WAGNER_B", "theodorsen_jones", "lag_rates", "wagner_step"]

#: Jones's coefficients of the Wagner function (amplitudes, exponents per semichord of travel).
WAGNER_A = (0.165, 0.335)
WAGNER_B = (0.0455, 0.3)


def theodorsen_jones(k: np.ndarray | float) -> np.ndarray:
    """The model's Theodorsen function at reduced frequency ``k = omega b / V`` (1, complex)."""
    ik = 1j * np.asarray(k, dtype=float)
    return 1.0 - WAGNER_A[0] * ik / (ik + WAGNER_B[0]) - WAGNER_A[1] * ik / (ik + WAGNER_B[1])


@numba.njit(cache=True)
def lag_rates(speed, chord, mach):
    """Rates ``beta_1, beta_2`` (1/s) of the two Wagner states at section speed ``speed`` (m/s)."""
    m = min(mach, 0.9)  # as the polar's Prandtl-Glauert factor, frozen above M = 0.9
    scale = 2.0 * speed / chord * (1.0 - m * m)
    return WAGNER_B[0] * scale, WAGNER_B[1] * scale


@numba.njit(cache=True)
def _foh(z, u0, u1, gain, x):
    """Exact step of dz/dt = beta (gain u - z) over beta*dt = x, u linear from u0 to u1."""
    if x < 1e-9:
        return z + x * gain * 0.5 * (u0 + u1) - x * z
    e = math.exp(-x)
    return e * z + gain * (u1 - e * u0 - (u1 - u0) * (1.0 - e) / x)


@numba.njit(cache=True)
def wagner_step(z1, z2, alpha_prev, alpha_new, beta1, beta2, dt):
    """Advance the two lag states over ``dt`` (s); returns ``(z1, z2, alpha_E)`` (rad)."""
    z1 = _foh(z1, alpha_prev, alpha_new, WAGNER_A[0], beta1 * dt)
    z2 = _foh(z2, alpha_prev, alpha_new, WAGNER_A[1], beta2 * dt)
    alpha_e = (1.0 - WAGNER_A[0] - WAGNER_A[1]) * alpha_new + z1 + z2
    return z1, z2, alpha_e
