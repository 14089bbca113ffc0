"""Multiblade (Coleman) transform, paper Eq. (4)-(7): round trip and Eq. (5)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from rotorstab import coleman


def _blade_system(n_modes: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n_modes, n_modes))
    m = np.eye(n_modes) + 0.1 * (a @ a.T)
    k = np.diag(np.linspace(30.0, 400.0, n_modes) ** 2) + 50.0 * (a + a.T)
    g = rng.normal(size=(n_modes, n_modes)) * 3.0
    c = 0.5 * (g - g.T) + 0.2 * np.eye(n_modes)  # gyroscopic + damping
    return m, c, k


@pytest.mark.parametrize("n_blades", [1, 2, 3, 4, 5])
def test_names_and_count(n_blades):
    names = coleman.multiblade_names(n_blades, ["flap1", "lag1"])
    assert len(names) == 2 * n_blades  # N multiblade coordinates per mode
    assert names[:2] == ["flap1_collective", "lag1_collective"]
    if n_blades == 2:
        assert names == ["flap1_collective", "lag1_collective", "flap1_differential", "lag1_differential"]
    if n_blades == 3:
        assert names[2:] == ["flap1_cyclic_cos1", "lag1_cyclic_cos1", "flap1_cyclic_sin1", "lag1_cyclic_sin1"]


@pytest.mark.parametrize("n_blades", [2, 3, 4, 5])
def test_round_trip_and_eq7(n_blades):
    # reference: paper Eq. (7), the explicit sums, evaluated here independently
    rng = np.random.default_rng(1)
    n_modes = 3
    psi = 0.83
    q_g = rng.normal(size=(n_blades, n_modes))
    q_m = coleman.multiblade_coordinates(q_g, psi)
    back, _, _ = coleman.blade_coordinates(q_m, psi, n_blades)
    np.testing.assert_allclose(back, q_g, atol=1e-13)  # round trip, exact to round-off
    i = np.arange(1, n_blades + 1)
    psi_i = psi + 2 * np.pi * i / n_blades
    q_m = q_m.reshape(n_blades, n_modes)
    np.testing.assert_allclose(q_m[0], q_g.mean(axis=0), atol=1e-13)
    np.testing.assert_allclose(q_m[1], 2 / n_blades * (np.cos(psi_i) @ q_g) if n_blades > 2
                               else q_g.T @ (-1.0) ** i / n_blades, atol=1e-13)
    if n_blades % 2 == 0:
        np.testing.assert_allclose(q_m[-1], q_g.T @ (-1.0) ** i / n_blades, atol=1e-13)


def test_rates_against_finite_differences():
    # reference: central differences of q_G(t) = T(Omega t) q_M(t)
    n_blades, n_modes, omega = 3, 2, 7.0
    t = 0.21
    def q_m(t):
        return np.array([np.sin(3 * t + k) for k in range(n_blades * n_modes)])
    h = 1e-4
    q, qd, qdd = coleman.blade_coordinates(q_m(t), omega * t, n_blades, omega,
                                           (q_m(t + h) - q_m(t - h)) / (2 * h),
                                           (q_m(t + h) - 2 * q_m(t) + q_m(t - h)) / h**2)
    def q_g(t):
        return coleman.blade_coordinates(q_m(t), omega * t, n_blades)[0]
    np.testing.assert_allclose(qd, (q_g(t + h) - q_g(t - h)) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(qdd, (q_g(t + h) - 2 * q_g(t) + q_g(t - h)) / h**2, atol=1e-4)


@pytest.mark.parametrize("n_blades", [2, 3, 4])
def test_eq5_against_time_varying_direct(n_blades):
    """Eq. (5): the multiblade coordinates of exact blade motions satisfy M0 q'' + C0 q' + K0 q = 0.

    Reference: each blade (rotating frame, constant M, C, K) moves along an exact
    free response q_b(t) = Re(sum c v exp(lambda t)); the multiblade motion is
    q_M = T^-1 q_G with rates from the time-varying T(t) (direct computation).
    """
    n_modes, omega = 3, 11.0
    m, c, k = _blade_system(n_modes)
    m0, c0, k0 = coleman.multiblade_matrices(m, c, k, n_blades, omega)
    # direct time-varying mean with many samples equals the exact mean
    n = 400
    psi = 2 * np.pi * np.arange(n) / n
    t_, td, tdd = coleman.transform(n_blades, n_modes, psi, omega)
    ti = np.linalg.inv(t_)
    kb = np.kron(np.eye(n_blades), k)
    mb = np.kron(np.eye(n_blades), m)
    cb = np.kron(np.eye(n_blades), c)
    np.testing.assert_allclose(k0, np.mean(ti @ (mb @ tdd + cb @ td + kb @ t_), axis=0), atol=1e-9)
    # exact blade free responses (first-order form eigen-solution)
    a = np.block([[np.zeros((n_modes, n_modes)), np.eye(n_modes)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam, vec = np.linalg.eig(a)
    rng = np.random.default_rng(3)
    coef = rng.normal(size=(n_blades, 2 * n_modes)) + 1j * rng.normal(size=(n_blades, 2 * n_modes))
    for time in (0.013, 0.2, 0.77):
        e = np.exp(lam * time)
        z = (coef * e) @ vec.T  # (blade, 2 n_modes)
        zd = (coef * e * lam) @ vec.T
        q_g, qd_g, qdd_g = z[:, :n_modes].real, z[:, n_modes:].real, zd[:, n_modes:].real
        tt, ttd, ttdd = coleman.transform(n_blades, n_modes, omega * time, omega)
        tinv = np.linalg.inv(tt)
        q_m = tinv @ q_g.ravel()
        qd_m = tinv @ (qd_g.ravel() - ttd @ q_m)
        qdd_m = tinv @ (qdd_g.ravel() - 2 * ttd @ qd_m - ttdd @ q_m)
        residual = m0 @ qdd_m + c0 @ qd_m + k0 @ q_m
        scale = np.abs(k0 @ q_m).max()
        assert np.abs(residual).max() < 1e-10 * scale


def test_multiblade_eigenvalues_shift_by_harmonics():
    """Reference: for N = 3 the cyclic eigenvalues are the rotating ones shifted by +-i Omega
    (Johnson 1980, Helicopter Theory, sec. 12.3), the collective ones unchanged."""
    n_modes, omega, n_blades = 2, 9.0, 3
    m, c, k = _blade_system(n_modes, seed=5)
    def eig(m, c, k):
        n = m.shape[0]
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
        return scipy.linalg.eigvals(a)
    blade = eig(m, c, k)
    multi = eig(*coleman.multiblade_matrices(m, c, k, n_blades, omega))
    expected = np.concatenate([blade, blade + 1j * omega, blade - 1j * omega])
    for value in expected:
        assert np.min(np.abs(multi - value)) < 1e-8 * np.abs(value)
