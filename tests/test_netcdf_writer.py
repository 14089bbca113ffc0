"""The step-file writer (netCDF4-python directly) against the original data and xarray's own writer."""

from __future__ import annotations

import numpy as np
import xarray as xr
from rotorstab.results import _netcdf_ready, open_dataset, write_dataset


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
        xr.testing.assert_identical(b.load(), a.load())
