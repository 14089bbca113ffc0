"""Reference solutions and rotor builders for the structural tests (analytic, cited)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from rotorstab.rotor import Rotor

#: Euler-Bernoulli cantilever roots beta_n L of cos(bL) cosh(bL) = -1
#: (Blevins 1979, Formulas for Natural Frequency and Mode Shape, Table 8-1).
EB_CANTILEVER_BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382])


def uniform_rotor(length=1.0, hub=0.0, ei_flap=1.0, ei_lag=4.0, mass=1.0, ga=1e8, gj=1.0,
                  inertia_flap=1e-9, inertia_lag=1e-9, elements=20, **structure) -> Rotor:
    """A uniform blade (SI), isotropic shear stiffness ``ga``, EA = 1e8."""
    st = dict(elements=elements, mass_per_length=mass,
              stiffness=dict(EA=1e8, GA2=ga, GA3=ga, GJ=gj, EI_flap=ei_flap, EI_lag=ei_lag),
              inertia=dict(flap=inertia_flap, lag=inertia_lag))
    st.update(structure)
    return Rotor.from_dict(dict(blades=2, hub_radius=hub, blade_length=length, chord=0.1,
                                airfoil="naca0012", structure=st))


def _timoshenko_det(omega, ei, kga, m, rho_i, length):
    # Timoshenko (1921) equations, uniform clamped-free beam:
    #   kGA (w'' - psi') + m w^2 w = 0,  EI psi'' + kGA (w' - psi) + rho I w^2 psi = 0.
    # w ~ exp(lambda x): kGA EI mu^2 + w^2 (kGA rho I + m EI) mu + m w^2 (rho I w^2 - kGA) = 0, mu = lambda^2
    w2 = omega**2
    roots = np.roots([kga * ei, w2 * (kga * rho_i + m * ei), m * w2 * (rho_i * w2 - kga)])
    alpha = np.sqrt(roots.real.max())
    beta = np.sqrt(-roots.real.min())
    ka = (kga * alpha**2 + m * w2) / (kga * alpha)
    kb = (m * w2 - kga * beta**2) / (kga * beta)
    x = length
    ch, sh, c, s = np.cosh(alpha * x), np.sinh(alpha * x), np.cos(beta * x), np.sin(beta * x)
    # unknowns C1..C4: w = C1 cosh + C2 sinh + C3 cos + C4 sin; psi = ka(C1 sinh + C2 cosh) + kb(C3 sin - C4 cos)
    a = np.array([
        [1.0, 0.0, 1.0, 0.0],                                                   # w(0) = 0
        [0.0, ka, 0.0, -kb],                                                    # psi(0) = 0
        [ka * alpha * ch, ka * alpha * sh, kb * beta * c, kb * beta * s],       # EI psi'(L) = 0
        [alpha * sh - ka * sh, alpha * ch - ka * ch, -beta * s - kb * s, beta * c + kb * c],  # w' - psi = 0
    ])
    return np.linalg.det(a / np.abs(a).max(axis=1, keepdims=True))


def timoshenko_cantilever(ei, kga, m, rho_i, length, n=3, omega_max=None):
    """Lowest ``n`` natural frequencies (rad/s) of the analytic Timoshenko cantilever.

    Roots of the exact frequency determinant of the Timoshenko beam equations
    (Huang 1961, J. Appl. Mech. 28, 579-584, clamped-free case), found by a
    scan and Brent's method; valid below the second spectrum cut-off
    ``sqrt(kGA / rho I)``.
    """
    cutoff = np.sqrt(kga / rho_i)
    top = 0.999 * cutoff if omega_max is None else min(omega_max, 0.999 * cutoff)
    grid = np.linspace(1e-3, top, 3000)
    vals = np.array([_timoshenko_det(w, ei, kga, m, rho_i, length) for w in grid])
    out = []
    for i in np.nonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))[0]:
        out.append(brentq(_timoshenko_det, grid[i], grid[i + 1], args=(ei, kga, m, rho_i, length), xtol=1e-12))
        if len(out) == n:
            break
    return np.array(out)


def shaft_with_root_spring(gj, polar_inertia, length, spring, n=2):
    """Torsion frequencies (rad/s) of a uniform shaft, root spring ``spring``, free tip.

    theta = cos(b (L - x)) satisfies the free tip; the root condition
    GJ theta'(0) = k theta(0) gives GJ b tan(b L) = k (Rao 2007, Vibration of
    Continuous Systems, sec. 12.4), omega = b sqrt(GJ / I_p).  ``spring = inf``
    is the clamped shaft, b L = (2n - 1) pi / 2.
    """
    out = []
    for k in range(1, n + 1):
        lo, hi = (k - 1) * np.pi / length + 1e-9, (k - 0.5) * np.pi / length - 1e-9
        if np.isinf(spring):
            b = (k - 0.5) * np.pi / length
        else:
            b = brentq(lambda b: gj * b * np.tan(b * length) - spring, lo, hi)
        out.append(b * np.sqrt(gj / polar_inertia))
    return np.array(out)


def rotating_flap_frobenius(rotation, hub_ratio, n=3, omega_max=120.0, terms=160, centrifugal=True):
    """Nondimensional flap frequencies w sqrt(m L^4 / EI) of a uniform rotating cantilever.

    Frobenius (power-series) solution of
    ``w'''' - lambda^2 [(delta (1 - x) + (1 - x^2) / 2) w']' = w_bar^2 w`` on
    ``0 <= x <= 1``, clamped root, free tip (w'' = w''' = 0), the method of
    Wright, Smith, Thresher & Wang (1982), "Vibration modes of centrifugally
    stiffened beams", J. Appl. Mech. 49, 197-202.  The coefficients are
    polynomial, so the series is entire and converges on the whole span.
    Lag frequencies follow as ``w_lag^2 = w_flap^2 - lambda^2`` (spin
    softening is mass proportional for a uniform beam).  With
    ``centrifugal=False`` the tension is ``lambda^2 delta (1 - x)`` only: a
    non-rotating beam under a uniform axial load ``q = lambda^2 delta EI / L^3``.
    """
    lam2, d = rotation**2, hub_ratio
    c = 1.0 if centrifugal else 0.0
    t0, t1, t2 = d + 0.5 * c, -d, -0.5 * c  # T = t0 + t1 x + t2 x^2
    s0, s1 = -d, -1.0 * c                   # T' = s0 + s1 x

    def tip(w_bar):
        w_bar = np.atleast_1d(np.asarray(w_bar, dtype=float))
        cols = []
        for a2, a3 in ((1.0, 0.0), (0.0, 1.0)):
            a = np.zeros((terms + 4, w_bar.size))
            a[2], a[3] = a2, a3
            for k in range(terms):
                rhs = lam2 * (t0 * (k + 2) * (k + 1) * a[k + 2] + t1 * (k + 1) * k * a[k + 1]
                              + t2 * k * (k - 1) * a[k] + s0 * (k + 1) * a[k + 1] + s1 * k * a[k]) + w_bar**2 * a[k]
                a[k + 4] = rhs / ((k + 4) * (k + 3) * (k + 2) * (k + 1))
            k = np.arange(terms + 4)[:, None]
            cols.append((np.sum(k * (k - 1) * a, axis=0), np.sum(k * (k - 1) * (k - 2) * a, axis=0)))
        (b1, b2), (c1, c2) = cols  # w''(1), w'''(1) of the two fundamental solutions
        det = b1 * c2 - b2 * c1
        return det if det.size > 1 else float(det[0])

    grid = np.linspace(0.5, omega_max, 3000)
    vals = tip(grid)
    roots = []
    for i in np.nonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))[0]:
        roots.append(brentq(tip, grid[i], grid[i + 1], xtol=1e-12))
        if len(roots) == n:
            break
    return np.array(roots)
