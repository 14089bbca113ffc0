"""Verification (a) and (a2) of issue 5: the RMA of a known Eq. (9) system.

Reference: the exact H(s) = s^2 A2 + s A1 + A0 + C (sI - A)^-1 B of chosen
matrices (analytic); its poles are the eigenvalues of A.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy import signal

from rotorstab import OperatingCondition
from rotorstab_rma.fit_error import relative_rms_error
from rotorstab_rma.identifier import RMAIdentifier
from rotorstab_rma.realisation import RationalModel, StateSpaceRMA, realise, simulate
from rotorstab_rma.rma_common_poles import vector_fit
from rotorstab_rma.rma_roger import roger_fit

FREQ = np.arange(0.5, 60.0001, 0.25)
S = 2j * np.pi * FREQ


def _system(n: int, seed: int):
    """A known Eq. (9) system with 2 real lags and one lightly damped pair (4 poles)."""
    rng = np.random.default_rng(seed)
    a = np.zeros((4, 4))
    a[0, 0], a[1, 1] = -25.0, -90.0
    a[2:, 2:] = [[-12.0, -2 * np.pi * 14], [2 * np.pi * 14, -12.0]]
    b = rng.normal(size=(4, n))
    c = 50.0 * rng.normal(size=(n, 4))
    a0 = 100.0 * rng.normal(size=(n, n))
    a1 = rng.normal(size=(n, n))
    a2 = 1e-3 * rng.normal(size=(n, n))
    return StateSpaceRMA(a, b, c, a0, a1, a2)


def _rel_pole_error(found: np.ndarray, exact: np.ndarray) -> float:
    found = np.sort_complex(found)
    exact = np.sort_complex(exact)
    assert found.size == exact.size
    return float(np.max(np.abs(found - exact) / np.abs(exact)))


@pytest.mark.parametrize("n", [2, 4])
def test_vector_fitting_recovers_poles(n: int) -> None:
    sysm = _system(n, seed=n)
    h = sysm(S)
    model = vector_fit(S, h, np.ones(h.shape), n_poles=4)
    # reference: eig(A) of the known system; issue 5 (a) asks for 0.1 %
    assert _rel_pole_error(model.poles, np.linalg.eigvals(sysm.A)) < 1e-3
    # the polynomial part is recovered too (exact data): A2, A1, A0 of the system
    np.testing.assert_allclose(model.a2, sysm.a2, atol=1e-6 * np.abs(sysm.a2).max() + 1e-9)
    np.testing.assert_allclose(model.a0, sysm.a0, rtol=1e-6, atol=1e-6 * np.abs(sysm.a0).max())
    _, err = relative_rms_error(h, model(S))
    assert err < 1e-8


def test_realisation_reproduces_model_and_is_minimal() -> None:
    sysm = _system(2, seed=7)
    model = vector_fit(S, sysm(S), np.ones((S.size, 2, 2)), n_poles=4)
    rma = realise(model)
    # the residues of C (sI-A)^-1 B with distinct poles have rank 1: one state per pole (Gilbert 1963)
    assert rma.A.shape == (4, 4)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(rma.A)), np.sort_complex(model.poles), rtol=1e-9)
    np.testing.assert_allclose(rma(S), model(S), rtol=1e-9, atol=1e-9 * np.abs(model(S)).max())


def test_roger_exact_with_true_lags() -> None:
    rng = np.random.default_rng(3)
    n = 3
    lags = np.array([20.0, 80.0, 250.0])
    d = rng.normal(size=(3, n, n)) * 30
    a0, a1, a2 = rng.normal(size=(n, n)) * 100, rng.normal(size=(n, n)), rng.normal(size=(n, n)) * 1e-3
    sk = S[:, None, None]
    h = sk**2 * a2 + sk * a1 + a0 + sum(sk / (sk + lags[k]) * d[k] for k in range(3))
    model = roger_fit(S, h, np.ones(h.shape), lags)
    # reference: Roger's form rewritten as Eq. (9): A0 + sum D_k, residues -b_k D_k (algebra, rma_roger docstring)
    np.testing.assert_allclose(model.a0, a0 + d.sum(axis=0), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(model.residues.real, -lags[:, None, None] * d, rtol=1e-7, atol=1e-6)
    np.testing.assert_allclose(model(S), h, rtol=1e-9, atol=1e-9 * np.abs(h).max())


def test_unstable_start_is_flipped_stable() -> None:
    sysm = _system(2, seed=5)
    h = sysm(S)
    start = np.array([5.0 + 60j, 5.0 - 60j, 30.0, 200.0])
    model = vector_fit(S, h, np.ones(h.shape), 4, start_poles=start)
    assert np.all(model.poles.real < 0.0)
    assert _rel_pole_error(model.poles, np.linalg.eigvals(sysm.A)) < 1e-3


def test_simulate_matches_scipy_lsim() -> None:
    """Own FOH matrix-exponential integrator vs scipy.signal.lsim (independent implementation)."""
    sysm = _system(2, seed=9)
    t = np.arange(2001) * 5e-4
    rng = np.random.default_rng(0)
    q = np.cumsum(rng.normal(size=(t.size, 2)), axis=0) * 1e-3
    zeros = np.zeros_like(q)
    ref = signal.lsim(signal.StateSpace(sysm.A, sysm.B, sysm.C, sysm.a0), q, t)[1]
    mine = simulate(sysm, t, q, zeros, zeros)
    np.testing.assert_allclose(mine, ref, rtol=1e-7, atol=1e-9 * np.abs(ref).max())


# -- (a2): time-domain records through the identifier ---------------------------------------------------

A_TD = np.diag([-20.0, -70.0])
B_TD = np.array([[1.0, 0.4], [-0.3, 1.0]])
C_TD = np.array([[-800.0, 300.0], [200.0, -1500.0]])
A0_TD = np.array([[100.0, 20.0], [-30.0, 150.0]])
A1_TD = np.array([[2.0, 0.3], [0.2, 1.5]])
A2_TD = np.array([[1e-3, 0.0], [0.0, 2e-3]])
COORDS = ["flap1_collective", "lag1_collective"]


def _records(ident: RMAIdentifier, dt: float = 5e-4):
    inputs = ident.design(COORDS, dt, OperatingCondition(rotor_speed=104.72, collective_pitch=0.1))
    t = inputs["time"].values
    lti = signal.StateSpace(A_TD, B_TD, C_TD, np.zeros((2, 2)))
    forces = []
    for r in range(inputs.sizes["run"]):
        q = inputs["q"].values[r]
        y = signal.lsim(lti, q, t)[1]
        forces.append(y + q @ A0_TD.T + inputs["q_dot"].values[r] @ A1_TD.T + inputs["q_ddot"].values[r] @ A2_TD.T)
    fds = xr.Dataset({"force": (("run", "time", "output"), np.array(forces), {"units": "N m"})},
                     coords={"output": COORDS})
    return inputs, fds


def _exact(freq: np.ndarray) -> np.ndarray:
    return StateSpaceRMA(A_TD, B_TD, C_TD, A0_TD, A1_TD, A2_TD)(2j * np.pi * freq)


@pytest.mark.parametrize("estimator", ["welch", "transient"])
def test_time_domain_h1_matches_analytic(estimator: str) -> None:
    ident = RMAIdentifier(n_poles=2, estimator=estimator)
    out = ident.identify(*_records(ident))
    f = out["frequency"].values
    exact = _exact(f)
    scale = np.abs(exact).max()
    # reference: analytic H of the simulated system.  Welch (2 s Hann segments, 75 % overlap, records
    # padded by a segment) carries a small window bias for the non-stationary chirp: measured 3e-4 in
    # 5-55 Hz, 2e-3 in 2-60 Hz; the transient (whole-record) estimate is exact up to the simulation (1e-5)
    for lo, hi, tol_welch in ((5.0, 55.0, 1e-3), (2.0, 60.0, 5e-3)):
        band = (f >= lo) & (f <= hi)
        err = np.abs(out["H"].values - exact)[band].max() / scale
        assert err < (tol_welch if estimator == "welch" else 1e-4)
    # coherence of a noise-free linear system: 1 (Bendat & Piersol, 2010, eq. 6.44) where the chirp has power
    assert np.nanmin(out["coherence"].values[(f >= 5.0) & (f <= 55.0)]) > 0.99


def test_time_domain_welch_fit_poles() -> None:
    ident = RMAIdentifier(n_poles=2, segment_duration=4.0)
    out = ident.identify(*_records(ident))
    poles = out["lag_pole_real"].values + 1j * out["lag_pole_imag"].values
    # reference: eig(A_TD) = -20, -70 1/s; the heavily damped lags are sensitive to the Welch bias
    # (measured 2.3 % and 1.3 % with 4 s segments), so 5 % here; validation error measured 4e-4
    for p in poles:
        assert np.min(np.abs(p - np.array([-20.0, -70.0])) / np.array([20.0, 70.0])) < 0.05
    assert float(out["validation_error_overall"]) < 5e-3


def test_time_domain_fit_poles_and_validation() -> None:
    ident = RMAIdentifier(n_poles=2, estimator="transient")
    out = ident.identify(*_records(ident))
    poles = out["lag_pole_real"].values + 1j * out["lag_pole_imag"].values
    # every state's pole is one of the exact ones, eig(A_TD) = -20, -70 1/s, within 0.1 %
    for p in poles:
        assert np.min(np.abs(p - np.array([-20.0, -70.0])) / np.array([20.0, 70.0])) < 1e-3
    # Fig. 7 check: the RMA simulation of the validation input reproduces the simulated forces
    assert float(out["validation_error_overall"]) < 1e-2
    for name in list(out.data_vars) + list(out.coords):
        assert "units" in out[name].attrs and "long_name" in out[name].attrs, name


def test_quasi_steady_system_needs_no_poles() -> None:
    """A pure polynomial H (quasi-steady aerodynamics) is met by the auto pole count at 0 poles."""
    rng = np.random.default_rng(11)
    a0, a1, a2 = rng.normal(size=(2, 2)) * 100, rng.normal(size=(2, 2)), rng.normal(size=(2, 2)) * 1e-3
    sk = S[:, None, None]
    h = sk**2 * a2 + sk * a1 + a0
    from rotorstab_rma.pole_count import select_pole_count

    model, n, hist = select_pole_count(lambda k: vector_fit(S, h, np.ones(h.shape), k), S, h,
                                       np.ones(h.shape), "auto", 0.01, 4)
    assert n == 0 and hist[0][1] < 1e-10
    assert isinstance(model, RationalModel)
    np.testing.assert_allclose(model.a1, a1, rtol=1e-9)


def _block_records(ident: RMAIdentifier, a, b, c, a0, coords, dt: float = 5e-4):
    inputs = ident.design(coords, dt, OperatingCondition(rotor_speed=104.72, collective_pitch=0.1))
    t = inputs["time"].values
    lti = signal.StateSpace(a, b, c, np.zeros((len(coords), len(coords))))
    forces = [signal.lsim(lti, inputs["q"].values[r], t)[1] + inputs["q"].values[r] @ a0.T
              for r in range(inputs.sizes["run"])]
    return inputs, xr.Dataset({"force": (("run", "time", "output"), np.array(forces), {"units": "N m"})},
                              coords={"output": coords})


BLOCK_COORDS = ["flap1_collective", "lag1_collective", "flap1_differential", "lag1_differential"]


def _block_system(coupling: float):
    # collective block: one real lag at -25 1/s; differential block: a pair -50 +- 100j 1/s
    a = np.array([[-25.0, 0, 0], [0, -50.0, -100.0], [0, 100.0, -50.0]])
    b = np.array([[1.0, 0.5, 0, 0], [0, 0, 1.0, 0.3], [0, 0, -0.4, 1.0]])
    c = np.array([[-600.0, 0, 0], [300.0, 0, 0], [0, 400.0, 100.0], [0, -200.0, 300.0]])
    a0 = np.array([[100.0, 20, 0, 0], [-30, 150, 0, 0], [0, 0, 90, 10], [0, 0, -20, 140]])
    a0[0, 2] = coupling  # collective force from differential motion: breaks the block structure
    return a, b, c, a0


def test_multiblade_blocks_recover_each_block_poles() -> None:
    a, b, c, a0 = _block_system(0.0)
    ident = RMAIdentifier(estimator="transient", blocks="multiblade", validation=False)
    out = ident.identify(*_block_records(ident, a, b, c, a0, BLOCK_COORDS))
    # reference: eig of each diagonal block of A (the system is block diagonal by construction)
    exact = np.array([-25.0, -50 + 100j, -50 - 100j])
    poles = out["lag_pole_real"].values + 1j * out["lag_pole_imag"].values
    assert poles.size == 3
    for p in poles:
        assert np.min(np.abs(p - exact) / np.abs(exact)) < 1e-3
    assert list(out["pole_count_block"].values[-2:]) == ["collective", "differential"] or \
        set(out["pole_count_block"].values) == {"collective", "differential"}
    assert float(out["cross_block_coupling"]) < 1e-12
    # the realisation keeps the blocks: no collective state is driven by differential motion
    bmat = out["B"].sel(coordinate=["flap1_differential", "lag1_differential"]).values
    cmat = out["C"].sel(output=["flap1_collective", "lag1_collective"]).values
    assert np.all((np.abs(bmat).sum(axis=1) == 0) | (np.abs(cmat).sum(axis=0) == 0))


def test_multiblade_blocks_report_neglected_coupling() -> None:
    a, b, c, a0 = _block_system(60.0)
    ident = RMAIdentifier(estimator="transient", blocks="multiblade", validation=False, n_poles=1)
    out = ident.identify(*_block_records(ident, a, b, c, a0, BLOCK_COORDS))
    # reference: the neglected element is the constant 60 N m against a largest element of O(1e3) N m
    rms = np.sqrt(np.mean(np.abs(out["H"].values) ** 2, axis=0))
    assert float(out["cross_block_coupling"]) == pytest.approx(60.0 / rms.max(), rel=0.05)


@pytest.mark.parametrize("estimator", ["transient", "welch"])
def test_time_domain_records_of_system_a(estimator: str) -> None:
    """(a2) on the system of (a): 2 real lags and a lightly damped pair, simulated under the chirps."""
    sysm = _system(2, seed=2)
    ident = RMAIdentifier(n_poles=4, estimator=estimator)
    inputs = ident.design(COORDS, 5e-4, OperatingCondition(rotor_speed=104.72, collective_pitch=0.1))
    t = inputs["time"].values
    lti = signal.StateSpace(sysm.A, sysm.B, sysm.C, np.zeros((2, 2)))
    forces = [signal.lsim(lti, inputs["q"].values[r], t)[1] + inputs["q"].values[r] @ sysm.a0.T
              + inputs["q_dot"].values[r] @ sysm.a1.T + inputs["q_ddot"].values[r] @ sysm.a2.T
              for r in range(inputs.sizes["run"])]
    out = ident.identify(inputs, xr.Dataset({"force": (("run", "time", "output"), np.array(forces),
                                                       {"units": "N m"})}, coords={"output": COORDS}))
    f = out["frequency"].values
    exact_h = sysm(2j * np.pi * f)
    band = (f >= 2.0) & (f <= 58.0)
    # reference: analytic H of the known system; coherence 1 for a noise-free linear system
    assert np.abs(out["H"].values - exact_h)[band].max() / np.abs(exact_h).max() < 5e-3
    assert np.nanmin(out["coherence"].values[band]) > 0.99
    poles = out["lag_pole_real"].values + 1j * out["lag_pole_imag"].values
    exact = np.linalg.eigvals(sysm.A)  # -25, -90, -12 +- 88j 1/s
    pair = exact[exact.imag > 0][0]
    if estimator == "transient":
        # every exact pole found within 0.1 % (issue 5 (a) tolerance), no other pole
        assert _rel_pole_error(np.unique(np.round(poles, 6)), exact) < 1e-3
    else:
        # Welch: the lightly damped pair within 1 % in |p| and 10 % in its real part (measured 0.9 %, 5 %);
        # the heavily damped real lags are sensitive to the H1 bias (tested with 4 s segments above)
        near = poles[np.argmin(np.abs(poles - pair))]
        assert abs(abs(near) - abs(pair)) / abs(pair) < 1e-2
        assert abs(near.real - pair.real) / abs(pair.real) < 0.1
    assert float(out["validation_error_overall"]) < 5e-3
