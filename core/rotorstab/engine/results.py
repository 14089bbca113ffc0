"""Reading and writing rotorstab datasets as netCDF4 files.

netCDF has no complex type: a complex variable ``H`` is stored as the pair
``H_real`` / ``H_imag`` with the attribute ``rotorstab_complex = "real"`` /
``"imag"`` and read back as one complex variable by :func:`open_dataset`.
Every file is written atomically (a temporary file in the same directory,
then a rename), so a killed run never leaves a truncated file behind, with
the permissions of any other file the process creates (``0666`` less the
umask).

Every file also carries, in the global attribute ``rotorstab_checksum``, the
SHA-256 of its content as stored (:func:`file_checksum`: every variable's
name, dimensions, type and bytes, every attribute, in a canonical order), so
that a reader can tell an intact file from a damaged or edited one
(:func:`verify_file`); the step cache checks it before reusing a result.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import dask
import netCDF4
import numpy as np
import xarray as xr

from rotorstab.errors import no_space_error

__all__ = ["write_dataset", "open_dataset", "split_complex", "merge_complex", "dataset_hash", "check_attrs",
           "CHECKSUM_ATTR", "file_checksum", "stored_checksum", "verify_file", "output_mode"]

#: Global attribute holding the content checksum (``sha256:<hex>``) of the file it is in.
CHECKSUM_ATTR = "rotorstab_checksum"


def split_complex(ds: xr.Dataset) -> xr.Dataset:
    """Replace each complex variable ``v`` by ``v_real`` and ``v_imag``."""
    out = ds.copy()
    for name in list(out.data_vars):
        var = out[name]
        if np.iscomplexobj(var.values):
            for part, values in (("real", var.real), ("imag", var.imag)):
                attrs = dict(var.attrs, rotorstab_complex=part)
                attrs["long_name"] = f"{var.attrs.get('long_name', name)} ({part} part)"
                out[f"{name}_{part}"] = values.assign_attrs(attrs)
            out = out.drop_vars(name)
    return out


def merge_complex(ds: xr.Dataset) -> xr.Dataset:
    """Inverse of :func:`split_complex`."""
    out = ds.copy()
    for name in list(out.data_vars):
        if name in out and out[name].attrs.get("rotorstab_complex") == "real":
            base = name[: -len("_real")]
            imag = f"{base}_imag"
            if imag in out:
                attrs = {k: v for k, v in out[name].attrs.items() if k != "rotorstab_complex"}
                attrs["long_name"] = attrs.get("long_name", base).removesuffix(" (real part)")
                out[base] = (out[name] + 1j * out[imag]).assign_attrs(attrs)
                out = out.drop_vars([name, imag])
    return out


def _netcdf_ready(ds: xr.Dataset) -> xr.Dataset:
    ds = split_complex(ds)
    for name in list(ds.variables):
        var = ds[name]
        if var.dtype == bool:
            ds[name] = var.astype("i1").assign_attrs(var.attrs, rotorstab_bool=1)
        elif var.dtype.kind in "OU":
            ds[name] = var.astype(str)
    attrs = {}
    for key, value in ds.attrs.items():
        if isinstance(value, bool):
            value = int(value)
        elif isinstance(value, (dict, list, tuple)) or value is None:
            value = json.dumps(value, default=str)
        attrs[key] = value
    ds.attrs = attrs
    return ds


class _Checksum:
    """SHA-256 of a file's content in a canonical form that both the writer and a reader can compute.

    The writer feeds the arrays and attributes it hands to netCDF4, a reader
    those netCDF4 gives back (raw: no masking or scaling), so both see the
    same things: the dimensions, each variable (dimensions, kind, shape,
    bytes, attributes), the global attributes except the checksum itself;
    variables and attributes in sorted order, whatever order they were
    written in.  Every item is framed with its length so that no two
    different contents hash alike.  ``_FillValue`` is left out: it is how
    netCDF marks a missing value, not content, and readers report it
    inconsistently.
    """

    def __init__(self) -> None:
        self._sizes: dict[str, int] = {}
        self._variables: dict[str, bytes] = {}
        self._attrs: dict = {}

    @staticmethod
    def _put(h: Any, data: bytes) -> None:
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)

    def dims(self, sizes: dict) -> None:
        self._sizes = {str(k): int(v) for k, v in sizes.items()}

    def variable(self, name: str, dims: tuple, values: np.ndarray, attrs: dict) -> None:
        h = hashlib.sha256()
        values = np.asarray(values)
        self._put(h, f"{','.join(map(str, dims))}|{values.shape}".encode())
        if values.dtype.kind in "OUS":
            self._put(h, b"str")
            for item in values.ravel():
                self._put(h, _text(item).encode("utf-8", "surrogatepass"))
        else:
            if values.dtype.kind == "b":
                values = values.astype("i1")
            little = values.dtype.newbyteorder("<")  # the same bytes whatever the machine or file byte order
            self._put(h, f"{values.dtype.kind}{values.dtype.itemsize}".encode())
            self._put(h, np.ascontiguousarray(values, dtype=little).tobytes())
        self._put_attrs(h, attrs)
        self._variables[str(name)] = h.digest()

    def attrs(self, attrs: dict) -> None:
        self._attrs = dict(attrs)

    def _put_attrs(self, h: Any, attrs: dict) -> None:
        items = sorted((str(k), v) for k, v in attrs.items() if k not in ("_FillValue", CHECKSUM_ATTR))
        self._put(h, f"attrs|{len(items)}".encode())
        for key, value in items:
            self._put(h, key.encode())
            self._put(h, _attr_bytes(value))

    def hexdigest(self) -> str:
        h = hashlib.sha256(b"rotorstab-checksum-1")
        self._put(h, json.dumps(sorted(self._sizes.items())).encode())
        for name in sorted(self._variables):
            self._put(h, name.encode())
            self._put(h, self._variables[name])
        self._put_attrs(h, self._attrs)
        return "sha256:" + h.hexdigest()


def _text(item: object) -> str:
    return item.decode("utf-8", "surrogateescape") if isinstance(item, bytes) else str(item)


def _attr_bytes(value: object) -> bytes:
    """An attribute value by what it says, not how netCDF typed it (a Python int comes back as numpy.int64)."""
    if isinstance(value, (str, bytes)):
        return b"s" + _text(value).encode("utf-8", "surrogatepass")
    arr = np.asarray(value)
    if arr.dtype.kind in "OUS":
        return b"S" + json.dumps([_text(v) for v in arr.ravel()]).encode()
    if arr.dtype.kind == "b":
        arr = arr.astype("i1")
    return b"n" + json.dumps(arr.ravel().tolist()).encode()  # repr of floats: exact, NaN included


def _write_netcdf4(ds: xr.Dataset, path: str) -> str:
    """Write a netCDF-ready dataset (see :func:`_netcdf_ready`) with netCDF4-python directly; return its checksum.

    Our datasets are plain (numeric, string and flag variables, no time
    encoding, no chunking), and ``Dataset.to_netcdf`` spends 5-25 ms per step
    file on general-purpose encoding; this writes the same file (read back
    identical by xarray, tested) in about 40 % less time.  Non-index coordinates are listed in the global
    ``coordinates`` attribute (CF), which xarray decodes back into coordinates.  The content checksum
    (:data:`CHECKSUM_ATTR`) is computed from the very arrays and attributes handed to netCDF4, so writing
    costs no second pass over the file.
    """
    coords = [str(n) for n in ds.coords if n not in ds.dims]
    checksum = _Checksum()
    checksum.dims(ds.sizes)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        attrs = {k: v for k, v in ds.attrs.items() if k != CHECKSUM_ATTR}  # a re-written file gets a new one
        if coords:
            attrs["coordinates"] = " ".join(coords)
        nc.setncatts(attrs)
        for dim, size in ds.sizes.items():
            nc.createDimension(str(dim), size)
        for name, var in ds.variables.items():
            name = str(name)
            values = var.values
            if values.dtype.kind == "U":
                out = nc.createVariable(name, str, var.dims)
                values = values.astype(object)
            else:
                fill = np.nan if values.dtype.kind == "f" else None  # as xarray writes floats
                out = nc.createVariable(name, values.dtype, var.dims, fill_value=fill)
            var_attrs = {k: v for k, v in var.attrs.items() if k != "_FillValue"}
            out.setncatts(var_attrs)
            if values.ndim == 0 and values.dtype == object:
                out[0] = values.item()  # netCDF4-python indexes a scalar string variable as [0]
            else:
                out[...] = values
            checksum.variable(name, var.dims, values, var_attrs)
        checksum.attrs(attrs)
        digest = checksum.hexdigest()
        nc.setncattr(CHECKSUM_ATTR, digest)
    return digest


def file_checksum(nc: netCDF4.Dataset) -> str:
    """The content checksum of an open netCDF file, as :func:`_write_netcdf4` computes it when writing.

    Reads every variable (raw, without masking or scaling); raises what
    netCDF4 raises for a damaged file.
    """
    nc.set_auto_maskandscale(False)
    checksum = _Checksum()
    checksum.dims({name: len(dim) for name, dim in nc.dimensions.items()})
    for name in sorted(nc.variables):
        var = nc.variables[name]
        checksum.variable(name, var.dimensions, np.asarray(var[...]), {k: var.getncattr(k) for k in var.ncattrs()})
    checksum.attrs({k: nc.getncattr(k) for k in nc.ncattrs()})
    return checksum.hexdigest()


def stored_checksum(nc: netCDF4.Dataset) -> str | None:
    """The checksum recorded in an open file when it was written (None for a file without one)."""
    return str(nc.getncattr(CHECKSUM_ATTR)) if CHECKSUM_ATTR in nc.ncattrs() else None


def verify_file(path: str | Path) -> str | None:
    """Why the file at ``path`` cannot be trusted, or None when its content matches its recorded checksum."""
    try:
        with netCDF4.Dataset(path) as nc:
            recorded = stored_checksum(nc)
            if recorded is None:
                return "it records no content checksum (written by an older rotorstab or another program)"
            actual = file_checksum(nc)
    except Exception as exc:  # HDF5 reports damage as many kinds of error; all mean the file is unusable
        return f"it cannot be read ({type(exc).__name__}: {exc})"
    if actual != recorded:
        return f"its content does not match its checksum (recorded {recorded[7:19]}, found {actual[7:19]})"
    return None


def output_mode() -> int:
    """Permission bits of a new output file: ``0666`` less the process umask, as ``open()`` would give.

    The temporary files that make writes atomic come from ``mkstemp`` (mode
    0600); without this a result file would be unreadable to the group and
    others while the log and figures beside it are not.
    """
    mask = None
    try:  # /proc reads the umask without changing it (os.umask sets it, for every thread, for a moment)
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    mask = int(line.split()[1], 8)
                    break
    except (OSError, ValueError):
        pass
    if mask is None:
        mask = os.umask(0o022)
        os.umask(mask)
    return 0o666 & ~mask


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` (netCDF4) atomically; complex variables split."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        _write_netcdf4(_netcdf_ready(ds), tmp)
        os.chmod(tmp, output_mode())
        os.replace(tmp, path)
    except BaseException as exc:
        full = no_space_error(exc, path)  # before the unlink: the partial file holds the space that ran out
        Path(tmp).unlink(missing_ok=True)
        if full is not None:
            raise full from exc
        raise
    return path


def open_dataset(path: str | Path) -> xr.Dataset:
    """Open a rotorstab netCDF file fully into memory, complex variables restored."""
    with dask.config.set(scheduler="synchronous"), xr.open_dataset(path, engine="netcdf4") as ds:
        ds = ds.load()
    for name in list(ds.variables):
        if ds[name].attrs.get("rotorstab_bool"):
            attrs = {k: v for k, v in ds[name].attrs.items() if k != "rotorstab_bool"}
            ds[name] = ds[name].astype(bool).assign_attrs(attrs)
    return merge_complex(ds)


def dataset_hash(ds: xr.Dataset) -> str:
    """SHA-256 of a dataset's data and coordinates (names, dims, dtypes and values; not attributes)."""
    h = hashlib.sha256()
    for name in sorted(map(str, ds.variables)):
        var = ds[name]
        values = np.asarray(var.values)
        h.update(f"{name}|{var.dims}|{values.dtype.str}|{values.shape}".encode())
        if values.dtype.kind in "OU":
            h.update("\x1f".join(map(str, values.ravel())).encode())
        else:
            h.update(np.ascontiguousarray(values).tobytes())
    return h.hexdigest()


def check_attrs(ds: xr.Dataset) -> list[str]:
    """Names of variables or coordinates lacking ``units`` or ``long_name``."""
    missing = []
    for name in ds.variables:
        attrs = ds[name].attrs
        if "units" not in attrs or "long_name" not in attrs:
            missing.append(str(name))
    return missing
