"""The step-file writer (netCDF4-python directly) against the original data and xarray's own writer."""

from __future__ import annotations

import os
import stat

import netCDF4
import numpy as np
import xarray as xr

from rotorstab.engine.results import (
    CHECKSUM_ATTR,
    _netcdf_ready,
    file_checksum,
    open_dataset,
    verify_file,
    write_dataset,
)


def _every_kind() -> xr.Dataset:
    """One variable of each kind rotorstab writes: float with NaN, int, complex, bool, strings, scalars."""
    rng = np.random.default_rng(0)
    h = rng.standard_normal((3, 2, 2)) + 1j * rng.standard_normal((3, 2, 2))
    force = rng.standard_normal((2, 4))
    force[0, 1] = np.nan
    return xr.Dataset(
        {
            "H": (("frequency", "output", "input"), h, {"units": "N m", "long_name": "transfer matrix"}),
            "force": (("run", "time"), force, {"units": "N", "long_name": "force"}),
            "count": (("run",), np.array([3, 4]), {"units": "1", "long_name": "count"}),
            "ok": (("run",), np.array([True, False]), {"units": "1", "long_name": "flag"}),
            "label": (("run",), np.array(["lag1_collective", "flap1"]), {"units": "1", "long_name": "label"}),
            "status": ((), "ok", {"units": "1", "long_name": "case status"}),
            "thrust": ((), 12.5, {"units": "N", "long_name": "thrust"}),
        },
        coords={
            "frequency": ("frequency", [1.0, 2.0, 3.0], {"units": "Hz", "long_name": "frequency"}),
            "output": ("output", ["a", "b"], {"units": "1", "long_name": "output"}),
            "input": ("input", ["a", "b"], {"units": "1", "long_name": "input"}),
            "run": ("run", [0, 1], {"units": "1", "long_name": "run"}),
            "time": ("time", np.arange(4) * 0.1, {"units": "s", "long_name": "time"}),
            "purpose": ("run", ["fit", "validation"], {"units": "1", "long_name": "use of the run"}),
        },
        attrs={"plugin": "toy", "converged": True, "history_list": [1.0, 2.0], "note": None},
    )


def test_round_trip_restores_every_variable_kind(tmp_path):
    ds = _every_kind()
    back = open_dataset(write_dataset(ds, tmp_path / "step.nc"))
    # attributes are JSON-encoded on the way (lists, None, bools), so compare data and coordinates
    xr.testing.assert_equal(back, ds)
    assert back["purpose"].dims == ("run",) and "purpose" in back.coords
    assert back["H"].dtype == complex and back["ok"].dtype == bool
    assert back["H"].attrs["long_name"] == "transfer matrix"


def test_same_file_content_as_xarray_writer(tmp_path):
    # Independent writer: xarray's own to_netcdf of the same netCDF-ready dataset must read back identical.
    ready = _netcdf_ready(_every_kind())
    ready.to_netcdf(tmp_path / "xarray.nc", engine="netcdf4", format="NETCDF4")
    write_dataset(_every_kind(), tmp_path / "ours.nc")
    with xr.open_dataset(tmp_path / "xarray.nc") as a, xr.open_dataset(tmp_path / "ours.nc") as b:
        ours = b.load()
        assert ours.attrs.pop(CHECKSUM_ATTR).startswith("sha256:")  # the one thing ours adds
        xr.testing.assert_identical(ours, a.load())


def test_checksum_written_is_the_checksum_read(tmp_path):
    """The writer hashes what it hands to netCDF4; a reader of the file must find the same checksum."""
    path = write_dataset(_every_kind(), tmp_path / "step.nc")
    with netCDF4.Dataset(path) as nc:
        assert file_checksum(nc) == nc.getncattr(CHECKSUM_ATTR)
    assert verify_file(path) is None
    # written again from what was read (attributes JSON-encoded now, the old checksum among them): a new checksum
    again = write_dataset(open_dataset(path), tmp_path / "again.nc")
    assert verify_file(again) is None


def test_checksum_catches_an_edited_value_and_damage(tmp_path):
    path = write_dataset(_every_kind(), tmp_path / "step.nc")
    with netCDF4.Dataset(path, "a") as nc:  # a valid netCDF file after the edit
        nc.variables["count"][0] = 5
    assert "does not match its checksum" in verify_file(path)
    path = write_dataset(_every_kind(), tmp_path / "attr.nc")
    with netCDF4.Dataset(path, "a") as nc:
        nc.variables["force"].setncattr("units", "kN")
    assert "does not match its checksum" in verify_file(path)
    path = write_dataset(_every_kind(), tmp_path / "old.nc")
    with netCDF4.Dataset(path, "a") as nc:
        nc.delncattr(CHECKSUM_ATTR)
    assert "no content checksum" in verify_file(path)
    (tmp_path / "junk.nc").write_bytes(b"not netCDF at all")
    assert "cannot be read" in verify_file(tmp_path / "junk.nc")


def test_files_get_the_permissions_the_umask_gives(tmp_path):
    """mkstemp makes 0600 files; results must be readable like the log and the figures beside them."""
    old = os.umask(0o027)
    try:
        path = write_dataset(_every_kind(), tmp_path / "step.nc")
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o640
    finally:
        os.umask(old)
    path = write_dataset(_every_kind(), tmp_path / "again.nc")
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o666 & ~old
