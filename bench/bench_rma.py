"""Benchmark of the identification and stability steps for a Sharpe-sized case.

8 multiblade coordinates (flap1, lag1, flap2, torsion1 x collective, differential),
aerodynamic time step 5 deg of azimuth at 1000 rpm, default chirps (8 s), and a known
Eq. (9) system with 6 poles standing in for the aerodynamic solver (its simulation is not
timed: in a study the aerodynamic runs are the marching step's cost).  Timed:
``identify()`` (H1, coherence, integral coherence, automatic-pole-count vector fitting,
realisation, validation simulation) and ``poles()`` + ``track()`` over a 7-case sweep.

Goal: identify + poles below 10 s per case on one core (the aerodynamic runs of a case take
minutes, so the identification must not matter).  Run: ``python bench/bench_rma.py``.
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np
import xarray as xr
from scipy import linalg, signal

from rotorstab import OperatingCondition
from rotorstab_eigen.method import EigenStability
from rotorstab_rma.identifier import RMAIdentifier

GOAL_S = 10.0


def main() -> None:
    rng = np.random.default_rng(0)
    modes = ["flap1", "lag1", "flap2", "torsion1"]
    coords = [f"{m}_{k}" for k in ("collective", "differential") for m in modes]
    n = len(coords)
    omega = 1000 * 2 * np.pi / 60
    dt = np.radians(5.0) / omega
    # block-diagonal (collective / differential) aerodynamics with 3 real lags per block
    blocks = []
    for lags in ([18.0, 45.0, 120.0], [25.0, 70.0, 160.0]):
        a = -np.diag(lags)
        b = rng.normal(size=(3, 4))
        c = 100.0 * rng.normal(size=(4, 3))
        blocks.append((a, b, c))
    A = linalg.block_diag(*[b[0] for b in blocks])
    B = linalg.block_diag(*[b[1] for b in blocks])
    C = linalg.block_diag(*[b[2] for b in blocks])
    A0 = linalg.block_diag(*(50.0 * rng.normal(size=(4, 4)) for _ in range(2)))
    A1 = linalg.block_diag(*(-np.abs(rng.normal(size=(4, 4))) for _ in range(2)))
    A2 = np.zeros((n, n))
    configs = {"defaults (welch, auto pole count)": {},
               "transient estimate, 3 poles per block": {"estimator": "transient", "n_poles": 3}}
    runs = {}
    for label, opts in configs.items():
        ident = RMAIdentifier(**opts)
        inputs = ident.design(coords, dt, OperatingCondition(rotor_speed=omega, collective_pitch=np.radians(6.0)))
        t = inputs["time"].values
        lti = signal.StateSpace(A, B, C, np.zeros((n, n)))
        force = []
        for r in range(inputs.sizes["run"]):
            q = inputs["q"].values[r]
            force.append(signal.lsim(lti, q, t)[1] + q @ A0.T + inputs["q_dot"].values[r] @ A1.T
                         + inputs["q_ddot"].values[r] @ A2.T)
        forces = xr.Dataset({"force": (("run", "time", "output"), np.array(force), {"units": "N m"})},
                            coords={"output": coords})
        t0 = time.perf_counter()
        out = ident.identify(inputs, forces)
        runs[label] = (time.perf_counter() - t0, out, inputs)
    t_ident, out, inputs = runs["defaults (welch, auto pole count)"]
    t = inputs["time"].values

    mass = np.eye(n)
    freq = np.array([17.0, 25.0, 45.0, 60.0] * 2)
    structure = xr.Dataset({v: (("coordinate", "coordinate_"), m, {"units": "1", "long_name": v}) for v, m in
                            (("mass", mass), ("damping", np.diag(0.01 * 2 * np.pi * freq)),
                             ("stiffness", np.diag((2 * np.pi * freq) ** 2)))},
                           coords={"coordinate": coords, "coordinate_": coords})
    method = EigenStability()
    t0 = time.perf_counter()
    cases = [method.poles(structure * (1.0 + 0.02 * k), out) for k in range(7)]
    method.track(cases)
    t_stab = (time.perf_counter() - t0) / 7

    total = t_ident + t_stab
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, python {platform.python_version()}")
    print(f"case: {n} coordinates, {inputs.sizes['run']} runs x {t.size} samples (dt {dt * 1e3:.3f} ms)")
    exact = np.sort(np.diag(A))
    for label, (t_i, o, _) in runs.items():
        found = np.sort(np.unique(np.round(o["lag_pole_real"].values + 1j * o["lag_pole_imag"].values, 6)))
        print(f"{label}: identify() {t_i:.3f} s, poles {o.attrs['n_poles']}, states {o.attrs['n_states']}, "
              f"fit error {float(o['fit_error_overall']):.2e}, validation error "
              f"{float(o['validation_error_overall']):.2e}")
        print(f"    RMA poles {np.round(found, 2).tolist()} (1/s); exact {np.round(exact, 2).tolist()}")
    print(f"poles() + track() per case: {t_stab:.3f} s")
    print(f"identify (defaults) + stability per case: {total:.3f} s; goal {GOAL_S:.0f} s; "
          f"ratio to goal {total / GOAL_S:.3f}")

if __name__ == "__main__":
    main()
