"""Biot-Savart kernels of the llfw plugin against analytic solutions."""

from __future__ import annotations

import numpy as np
import pytest

from rotorstab_llfw import biot_savart as bs


def test_infinite_line():
    # Reference: infinite straight vortex, u = Gamma / (2 pi h), direction e_gamma x e_h (Biot-Savart law).
    gamma, h, length = 2.5, 0.3, 1e5
    u = bs.filament_velocity(np.array([[0.0, h, 0.0]]), np.array([[-length, 0, 0]]), np.array([[length, 0, 0]]),
                             np.array([gamma]), 0.0)
    assert u[0] == pytest.approx([0.0, 0.0, gamma / (2 * np.pi * h)], rel=1e-9, abs=1e-12)


def test_semi_infinite_line():
    # Reference: semi-infinite vortex, point on the normal through its end: u = Gamma / (4 pi h).
    gamma, h = 1.0, 0.2
    u = bs.filament_velocity(np.array([[0.0, 0.0, h]]), np.array([[0.0, 0, 0]]), np.array([[1e6, 0, 0]]),
                             np.array([gamma]), 0.0)
    assert u[0] == pytest.approx([0.0, -gamma / (4 * np.pi * h), 0.0], rel=1e-6, abs=1e-12)


def test_ring_of_filaments_centre():
    # Reference: vortex ring, velocity at the centre Gamma / (2 R) along the axis; an inscribed
    # n-gon gives Gamma n tan(pi/n) / (2 pi R) exactly (sum of n segments, Katz & Plotkin eq. 10.115).
    gamma, radius, n = 1.3, 0.7, 360
    th = np.linspace(0.0, 2 * np.pi, n + 1)
    p = np.stack([radius * np.cos(th), radius * np.sin(th), np.zeros_like(th)], -1)
    u = bs.filament_velocity(np.zeros((1, 3)), p[:-1], p[1:], np.full(n, gamma), 0.0)[0]
    exact_polygon = gamma * n * np.tan(np.pi / n) / (2 * np.pi * radius)
    assert u[2] == pytest.approx(exact_polygon, rel=1e-12)
    assert u[2] == pytest.approx(gamma / (2 * radius), rel=1e-4)
    assert np.abs(u[:2]).max() < 1e-12


def test_vatistas_core_profile():
    # Reference: Vatistas n=2 swirl Gamma/(2 pi) h / sqrt(rc^4 + h^4) (Bhagwat & Leishman 2002, eq. 4).
    gamma, rc = 1.0, 0.05
    h = np.array([0.01, 0.05, 0.2])
    t = np.stack([np.zeros(3), h, np.zeros(3)], -1)
    u = bs.filament_velocity(t, np.array([[-1e5, 0, 0]]), np.array([[1e5, 0, 0]]), np.array([gamma]), rc)
    assert u[:, 2] == pytest.approx(bs.vatistas_swirl(h, gamma, rc), rel=1e-8)
    # on the axis: zero, no nan
    u0 = bs.filament_velocity(np.zeros((1, 3)), np.array([[-1.0, 0, 0]]), np.array([[1.0, 0, 0]]),
                              np.array([gamma]), rc)
    assert np.all(u0 == 0.0)


def test_particle_far_field_equals_filament():
    # Reference: far from it, a particle alpha = Gamma dl induces what the short filament does
    # (both tend to the point-vortex kernel, Winckelmans & Leonard 1993); relative difference
    # O((dl/r)^2 + (sigma/r)^4) ~ 1e-4 here.
    gamma, dl, sigma = 1.0, 0.05, 0.02
    a, b = np.array([[-dl / 2, 0, 0]]), np.array([[dl / 2, 0, 0]])
    t = np.array([[0.0, 2.0, 0.3], [1.0, -1.5, 0.5], [0.2, 0.1, -3.0]])
    uf = bs.filament_velocity(t, a, b, np.array([gamma]), 0.0)
    up = bs.particle_velocity(t, np.zeros((1, 3)), np.array([[gamma * dl, 0, 0]]), sigma)
    assert np.abs(up - uf).max() < 1e-3 * np.abs(uf).max()


def test_stretching_matches_finite_difference_gradient():
    # Reference: (alpha_t . grad) u from a central difference of the particle velocity (independent method).
    rng = np.random.default_rng(1)
    pos = rng.standard_normal((30, 3))
    alpha = rng.standard_normal((30, 3))
    sigma = np.full(30, 0.4)
    tpos = rng.standard_normal((5, 3)) + 0.5
    talpha = rng.standard_normal((5, 3))
    u, s = bs.particle_stretching(pos, alpha, sigma, tpos, talpha)
    assert u == pytest.approx(bs.particle_velocity(tpos, pos, alpha, sigma), rel=1e-10, abs=1e-13)
    h = 1e-5
    fd = np.zeros_like(s)
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        up = bs.particle_velocity(tpos + e, pos, alpha, sigma)
        du = (up - bs.particle_velocity(tpos - e, pos, alpha, sigma)) / (2 * h)
        fd += talpha[:, j:j + 1] * du
    assert np.abs(s - fd).max() < 1e-6 * np.abs(fd).max()


def test_parallel_and_single_thread_paths_agree():
    # Both builds compute the same sums (reordering only): agreement to round-off.
    rng = np.random.default_rng(2)
    src = rng.standard_normal((2100, 3))
    tgt = rng.standard_normal((1000, 3))
    g = rng.standard_normal(2100)
    big = bs.filament_velocity(tgt, src, src + 0.1, g, 0.01)  # 2.1e6 interactions: parallel
    small = np.concatenate([bs.filament_velocity(tgt[i:i + 100], src, src + 0.1, g, 0.01)
                            for i in range(0, 1000, 100)])
    assert np.abs(big - small).max() < 1e-12 * np.abs(big).max()


def test_filament_influence_matches_velocity():
    rng = np.random.default_rng(3)
    a, b = rng.standard_normal((7, 3)), rng.standard_normal((7, 3))
    g = rng.standard_normal(7)
    t = rng.standard_normal((4, 3))
    infl = bs.filament_influence(t, a, b, 0.05)
    assert np.einsum("mki,k->mi", infl, g) == pytest.approx(bs.filament_velocity(t, a, b, g, 0.05), rel=1e-10)


def test_reciprocal_square_root_to_double_precision():
    # Reference: 1/sqrt(x) of numpy (correctly rounded).  The kernels' estimate plus Householder step
    # must agree to a few units in the last place over its whole range, 1e-37 .. 3e38.
    x = np.concatenate([np.logspace(-37, 38, 4001), np.random.default_rng(4).uniform(0.5, 2.0, 4001)])
    got = np.array([bs._rsqrt(v) for v in x])
    assert np.abs(got * np.sqrt(x) - 1.0).max() < 1e-15


def test_filament_far_from_and_close_to_a_long_segment():
    # Reference: straight segment of half-length a, point on its bisector at distance h:
    # u = Gamma / (4 pi h) (cos t1 - cos t2) = Gamma / (4 pi h) 2 a / sqrt(a^2 + h^2) (Biot-Savart law), h = 1e-4 to
    # 1e3 of a 2e6 m segment: far outside the single-precision range of |r1 x r2|^4 = (2 a h)^4.
    gamma, a = 1.0, 1e6
    h = np.logspace(-4, 3, 8)
    t = np.stack([np.zeros_like(h), h, np.zeros_like(h)], -1)
    u = bs.filament_velocity(t, np.array([[-a, 0, 0]]), np.array([[a, 0, 0]]), np.array([gamma]), 0.0)
    assert u[:, 2] == pytest.approx(gamma / (4 * np.pi * h) * 2 * a / np.sqrt(a**2 + h**2), rel=1e-9)


def test_squire_core_growth():
    # Reference: Squire (1965) / Bhagwat & Leishman (2002) eq. 9, rc^2 = rc0^2 + 4 alpha_L delta nu t.
    nu, a1, gamma, t, r0 = 1.5e-5, 1e-4, 0.8, 0.3, 0.004
    delta = 1 + a1 * gamma / nu
    rc = bs.squire_core_radius(t, r0, gamma, nu, a1)
    assert rc**2 - r0**2 == pytest.approx(4 * 1.25643 * delta * nu * t, rel=1e-12)
