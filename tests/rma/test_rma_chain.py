"""The rma identifier and eigen stability method inside the engine, on the toy rotor of the engine tests.

Reference: the same study with the toy package's independent identifier (time-domain least squares
on multisine records) and its direct eigenvalue solver (tests/third_party/rotorstab_toy).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import rotorstab

WORKFLOWS = Path(__file__).resolve().parents[1] / "workflows"


def _study(tmp_path: Path, identifier: str, stability: str, name: str):
    d = tmp_path / name
    d.mkdir()
    shutil.copy(WORKFLOWS / "toy_rotor.yaml", d / "toy_rotor.yaml")
    text = (WORKFLOWS / "toy.yaml").read_text()
    text = text.replace("identifier: {plugin: least_squares, duration: 0.5}", f"identifier: {identifier}")
    text = text.replace("stability: {plugin: direct_eigen}", f"stability: {stability}")
    (d / "toy.yaml").write_text(text)
    rotorstab.run(d / "toy.yaml", out=d / "out", workers=0, plots=False)
    return rotorstab.open_results(d / "out" / "results.nc")


@pytest.mark.slow
@pytest.mark.usefixtures("toy_plugins")
def test_toy_study_matches_independent_identifier(tmp_path: Path) -> None:
    ours = _study(tmp_path, "{plugin: rma, duration: 4.0, frequency_max: 30.0}", "{plugin: eigen}", "rma")
    ref = _study(tmp_path, "{plugin: least_squares, duration: 0.5}", "{plugin: direct_eigen}", "ref")
    for k in range(ours.sizes["collective_pitch"]):
        o = ours.isel(collective_pitch=k)
        r = ref.isel(collective_pitch=k)
        lam_r = r["eigenvalue_real"].values + 1j * r["eigenvalue_imag"].values
        lam_r = lam_r[np.isfinite(lam_r) & (lam_r.imag > 1.0)]
        lam_o = o["eigenvalue_real"].values + 1j * o["eigenvalue_imag"].values
        lam_o = lam_o[np.isfinite(lam_o) & (lam_o.imag > 1.0)]
        assert lam_o.size == lam_r.size
        for lam in lam_r:
            near = lam_o[np.argmin(np.abs(lam_o - lam))]
            # measured: frequencies within 0.01 %, decay rates within 0.1 % (flap) and 0.01 % (lag)
            assert abs(near.imag - lam.imag) / lam.imag < 1e-3
            assert abs(near.real - lam.real) / abs(lam.real) < 1e-2
        labels = sorted(str(v) for v in o["mode_label"].values if str(v) != "nan")
        assert labels == ["flap1_collective", "flap1_differential", "lag1_collective", "lag1_differential"]
