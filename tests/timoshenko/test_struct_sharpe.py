"""The shipped Sharpe rotor file: schema, calibration to the paper's Table 2, re-runnable calibration."""

from __future__ import annotations

import shutil
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from rotorstab.rotor import ROTOR_SCHEMA, Rotor
from rotorstab_timoshenko import calibrate
from rotorstab_timoshenko.rotor_schema import STRUCTURE_SCHEMA

SHARPE = Path(__file__).resolve().parents[2] / "workflows" / "rotors" / "sharpe.yaml"
#: paper Table 2, experimental non-rotating frequencies (Hz)
TABLE_2 = {"flap1": 5.22, "lag1": 23.79, "flap2": 30.05, "torsion1": 45.89}


def _data():
    return yaml.safe_load(SHARPE.read_text())


def test_sharpe_file_is_valid_and_has_table_1_geometry():
    data = _data()
    jsonschema.validate(data, ROTOR_SCHEMA)
    jsonschema.validate(data["structure"], STRUCTURE_SCHEMA)
    rotor = Rotor.from_dict(data)
    # paper Table 1: diameter 1.923 m, blade length 0.87 m, hub offset 0.091 m, chord 0.0864 m
    assert rotor.blades == 2 and rotor.airfoil == "naca0012"
    assert abs(2 * rotor.radius - 1.923) < 2e-3 and rotor.blade_length == 0.87 and rotor.hub_radius == 0.091
    assert float(rotor.chord(0.5)) == 0.0864
    assert data["structure"]["root_joint"]["pitch"]["stiffness"] == 41.21  # paper sec. 5
    assert data["measured_frequencies"]["nonrotating"] == TABLE_2
    for key in ("mass_per_length", "inertia", "pitch_axis", "calibrated", "damping"):
        assert key in data["sources"]


def test_sharpe_nonrotating_frequencies_within_1_percent_of_table_2():
    # reference: paper Table 2 (experimental); the calibration targets these
    f = calibrate.frequencies(_data())
    for mode, measured in TABLE_2.items():
        assert abs(f[mode] / measured - 1) < 0.01, (mode, f[mode], measured)


def test_sharpe_rotating_frequencies_at_1000_rpm():
    """Southwell coefficients K = (w^2 - w0^2) / Omega^2 at 1000 rpm.

    References: flap1 of a cantilever has K = 1.19 without hub offset (Hodges & Rutkowski
    1981, Table 1: 3.6816^2 - 3.5160^2 at lambda = 1) and more with one (Wright et al. 1982);
    torsion with uniform section inertia has exactly the propeller-moment coefficient
    (I_lag - I_flap) / (I_lag + I_flap) (Bielawa 2006, eq. 6.51), the pitch spring in series
    notwithstanding.
    """
    data = _data()
    omega = 1000 * 2 * np.pi / 60
    f0, f1 = calibrate.frequencies(data), calibrate.frequencies(data, omega)

    def southwell(mode):
        return ((2 * np.pi * f1[mode]) ** 2 - (2 * np.pi * f0[mode]) ** 2) / omega**2

    assert 1.19 < southwell("flap1") < 1.5
    inertia = data["structure"]["inertia"]
    np.testing.assert_allclose(southwell("torsion1"),
                               (inertia["lag"] - inertia["flap"]) / (inertia["lag"] + inertia["flap"]), rtol=2e-3)
    assert f1["flap2"] > f0["flap2"] and f1["lag1"] > f0["lag1"]


@pytest.mark.slow
def test_calibration_rewrites_only_the_calibrated_lines(tmp_path):
    path = tmp_path / "sharpe.yaml"
    shutil.copy(SHARPE, path)
    text = path.read_text().replace("GJ: ", "GJ: 1.5 #", 1)  # spoil GJ (torsion1 moves ~30 %)
    path.write_text(text)
    assert abs(calibrate.frequencies(yaml.safe_load(text))["torsion1"] / 45.89 - 1) > 0.1
    assert calibrate.main([str(path)]) == 0
    new = path.read_text()
    f = calibrate.frequencies(yaml.safe_load(new))
    for mode, measured in TABLE_2.items():
        assert abs(f[mode] / measured - 1) < 0.01
    changed = [a for a, b in zip(text.splitlines(), new.splitlines(), strict=True) if a != b]
    assert len(changed) <= 3 and all(line.strip().split(":")[0] in ("EI_flap", "EI_lag", "GJ") for line in changed)
