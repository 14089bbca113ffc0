"""Section loads from the static polar plus Theodorsen's non-circulatory terms.

Given the in-plane relative velocity ``(w_c, w_n)`` at the pitch axis (see
:mod:`rotorstab_bem.section_kinematics`), the circulatory loads use the
polar at an effective angle ``alpha_E``: ``alpha_E = alpha_34`` in the
quasi-steady model, the Wagner-lagged angle in the unsteady one
(:mod:`rotorstab_bem.section_unsteady`).  The 3/4-chord angle adds the pitch
rate (Theodorsen's ``b (1/2 - a) alpha_dot``):

    alpha_34 = alpha + theta_dot c (3/4 - x_pa) / V.

Circulatory lift and drag (per unit span, dynamic pressure ``q = rho V^2 / 2``)
act at the quarter chord, perpendicular and parallel to the in-plane
relative wind; ``cm`` about the quarter chord.  The non-circulatory
(apparent-mass) loads are Theodorsen's (Theodorsen 1935, NACA Report 496;
Bisplinghoff, Ashley & Halfman 1955, eq. 5-311), written with the upwash
``w`` at the pitch axis (``w = h_dot + V alpha`` for plunge ``h`` down),
``b = c/2`` and ``a = 2 x_pa - 1`` (pitch axis aft of mid-chord in semichords):

    L_nc = pi rho b^2 (w_dot - a b theta_ddot)                      (along the section normal)
    M_nc = pi rho b^2 (a b w_dot - V b theta_dot / 2 - b^2 (1/8 + a^2) theta_ddot)   (nose up, about the axis)

which is the exact non-circulatory part of Theodorsen's lift and moment
about the pitch axis for constant V.  These terms are incompressible (the
compressible impulsive loads of Leishman-Beddoes are not modelled; the
Prandtl-Glauert factor acts on the circulatory polar only), adequate for the
section Mach numbers of the Sharpe rotor (tip Mach about 0.3).
"""

from __future__ import annotations

import math

import numba

from .polar_lookup import coefficients

__all__ = ["alpha_three_quarter", "section_loads"]


@numba.njit(cache=True)
def alpha_three_quarter(w_c, w_n, theta_dot, chord, x_pa):
    """``(alpha, alpha_34, V)``: pitch-axis and 3/4-chord angles of attack (rad), in-plane speed (m/s)."""
    speed = math.sqrt(w_c * w_c + w_n * w_n)
    alpha = math.atan2(w_n, -w_c)
    alpha_34 = alpha + theta_dot * chord * (0.75 - x_pa) / max(speed, 1e-12)
    return alpha, alpha_34, speed


@numba.njit(cache=True)
def section_loads(w_c, w_n, wdot_n, theta_dot, theta_ddot, alpha_e, speed, chord, x_pa,
                  rho, nu, sound_speed, compressible, apparent_mass, p_alpha, p_logre, p_cl, p_cd, p_cm, p_stall):
    """Loads per unit span of one section in its own axes (apparent mass on or off).

    Returns
    -------
    tuple
        ``(f_c, f_n, m_p, cl, cd, cm, mach, reynolds)``: force along the
        chord (towards the leading edge) and along the normal (N/m),
        pitching moment about the pitch axis, nose up (N m/m), and the
        polar coefficients and flow parameters used.
    """
    v = max(speed, 1e-12)
    reynolds = v * chord / nu
    mach = v / sound_speed if compressible else 0.0
    cl, cd, cm = coefficients(alpha_e, reynolds, mach, p_alpha, p_logre, p_cl, p_cd, p_cm, p_stall)
    q = 0.5 * rho * v * v
    # drag along (w_c, w_n)/V, lift along (w_n, -w_c)/V in the (chord, normal) axes
    f_c = q * chord * (cl * w_n + cd * w_c) / v
    f_n = q * chord * (-cl * w_c + cd * w_n) / v
    m_p = q * chord * chord * cm + (x_pa - 0.25) * chord * f_n
    if not apparent_mass:
        return f_c, f_n, m_p, cl, cd, cm, mach, reynolds
    b = 0.5 * chord
    a = 2.0 * x_pa - 1.0
    k = math.pi * rho * b * b
    u_t = -w_c
    f_n += k * (wdot_n - a * b * theta_ddot)
    m_p += k * (a * b * wdot_n - 0.5 * u_t * b * theta_dot - b * b * (0.125 + a * a) * theta_ddot)
    return f_c, f_n, m_p, cl, cd, cm, mach, reynolds
