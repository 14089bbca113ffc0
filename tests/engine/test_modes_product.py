"""The study product modes.nc (rotorstab.engine.modes): written when a study is assembled, reused while its
inputs are unchanged, the same computation as `rotorstab modes`."""

from __future__ import annotations

import json

import numpy as np
import pytest

import rotorstab
from rotorstab.cli import main
from rotorstab.engine import provenance
from rotorstab.engine.cache import file_bytes_sha256
from rotorstab.engine.modes import modes_key_parts, study_modes, study_speeds
from rotorstab.engine.results import open_dataset
from rotorstab.engine.workflow import load_workflow


def test_run_writes_modes_nc_and_reuses_it(toy_workflow, tmp_path):
    study = rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False)
    path = study.files["modes"]
    assert path == tmp_path / "out" / "modes.nc"
    ds = open_dataset(path)
    doc = provenance.read(ds)
    assert doc["kind"] == "modes" and doc["plugins"]["structure"]["name"] == "rigid_hinge"
    # from rest to the workflow's rotor speed (1000 rpm), the operating speed included
    np.testing.assert_allclose(ds["rotor_speed"].values, study_speeds(study.workflow))
    assert float(ds["rotor_speed_rpm"].max()) == pytest.approx(1000.0)
    assert float(ds.attrs["operating_rotor_speed"]) == pytest.approx(1000 * 2 * np.pi / 60)
    before = path.stat().st_mtime_ns
    again = rotorstab.run(toy_workflow, out=tmp_path / "out", workers=0, plots=False)
    assert again.files["modes"].stat().st_mtime_ns == before  # reused, not written again
    assert "modes.nc reused" in (tmp_path / "out" / "rotorstab.log").read_text().replace(str(path), "modes.nc")


def test_modes_nc_recomputed_when_its_inputs_change(toy_workflow, tmp_path):
    wf = load_workflow(toy_workflow)
    path = study_modes(wf, tmp_path)
    first = open_dataset(path).attrs["rotorstab_key"]
    assert study_modes(wf, tmp_path, n_speeds=11) == path  # another speed grid: another key
    ds = open_dataset(path)
    assert ds.attrs["rotorstab_key"] != first and ds.sizes["rotor_speed"] == 11
    side = json.loads(path.with_suffix(".key.json").read_text())
    assert side["parts"] == modes_key_parts(wf, study_speeds(wf, 11))
    path.write_bytes(path.read_bytes() + b"\0")  # damaged bytes: never trusted, computed again
    study_modes(wf, tmp_path, n_speeds=11)
    assert file_bytes_sha256(path) == json.loads(path.with_suffix(".key.json").read_text())["file_sha256"]
    assert open_dataset(path).sizes["rotor_speed"] == 11


def test_modes_command_is_the_same_computation(toy_workflow, tmp_path, capsys):
    wf = load_workflow(toy_workflow)
    modes = open_dataset(study_modes(wf, tmp_path / "study"))
    assert main(["modes", str(toy_workflow), "--out", str(tmp_path / "m"), "--speeds", "11"]) == 0
    capsys.readouterr()
    campbell = open_dataset(tmp_path / "m" / "campbell.nc")
    top = float(campbell["rotor_speed"].values[-1])
    np.testing.assert_allclose(campbell["frequency"].isel(rotor_speed=-1).values,
                               modes["frequency"].sel(rotor_speed=top, method="nearest").values, rtol=1e-12)


def test_modes_command_writes_the_study_product(toy_workflow, tmp_path, capsys):
    # for a study directory made before modes.nc existed: the same function as the run
    assert main(["modes", str(toy_workflow), "--study", str(tmp_path / "old")]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {tmp_path / 'old' / 'modes.nc'}"
    ds = open_dataset(tmp_path / "old" / "modes.nc")
    assert provenance.read(ds)["kind"] == "modes"
    np.testing.assert_allclose(ds["rotor_speed"].values, study_speeds(load_workflow(toy_workflow)))
