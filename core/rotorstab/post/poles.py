"""Pole analysis of assembled result files: case selection, critical pole, poles tracked along a sweep.

Compute only: every function takes datasets (``results.nc``, ``identification.nc``, ... as opened by
:func:`rotorstab.engine.results.open_dataset`) and returns datasets, dicts or arrays; the drawing is in
:mod:`rotorstab.post.plots`, in the style of python-control's ``root_locus_map`` / ``root_locus_plot``.

Conventions:

* a pole is given by its real part ``Re λ`` (1/s) and its frequency ``Im λ / 2π`` (Hz); its decay rate
  is ``σ = -Re λ`` (1/s) and its damping ratio ``-Re λ / |λ|`` (1);
* the critical pole of a (sub)system is its least damped structural pole (smallest decay rate among
  the poles not labelled ``aero<k>``, the identified aerodynamics' hidden states);
* a single-case figure or table shows the case nearest to a given sweep value, by default the case
  nearest to the middle of the sweep range (:func:`select_case`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

__all__ = ["sweep_dim", "ok_cases", "select_case", "case_text", "unit", "sweep_label", "system_prefix",
           "subsystem_poles", "structural_mask", "critical_pole", "lag_poles", "root_locus_points", "SYSTEMS"]

#: the systems of a results file: the complete system, its multiblade subsystems, the structure alone
SYSTEMS = ("complete", "collective", "differential", "structural")


def sweep_dim(ds: xr.Dataset) -> str | None:
    """The sweep dimension of an assembled result file (the dimension of ``case_status``)."""
    if "case_status" in ds and ds["case_status"].ndim == 1:
        return str(ds["case_status"].dims[0])
    for name in ("collective_pitch", "rotor_speed"):
        if name in ds.dims:
            return name
    return None


def ok_cases(ds: xr.Dataset) -> xr.Dataset:
    """The cases of the sweep whose status is ``ok`` (all of them without ``case_status``)."""
    dim = sweep_dim(ds)
    if dim is None or "case_status" not in ds:
        return ds
    ok = np.array([str(s) == "ok" for s in ds["case_status"].values])
    return ds.isel({dim: np.flatnonzero(ok)})


def select_case(ds: xr.Dataset, value: float | None = None) -> xr.Dataset:
    """The successful case nearest to the sweep value ``value``; the sweep dimension is dropped.

    Parameters
    ----------
    ds : xarray.Dataset
        An assembled result file (or a single case, returned as is).
    value : float, optional
        Sweep value in the units of the sweep coordinate (degree for a collective sweep); default the
        middle of the successful cases' range.

    Raises
    ------
    LookupError
        No successful case.
    """
    ds = ok_cases(ds)
    dim = sweep_dim(ds)
    if dim is None:
        return ds
    if ds.sizes.get(dim, 0) == 0:
        raise LookupError("no successful case in the sweep")
    if dim not in ds.coords:
        return ds.isel({dim: 0})
    values = np.asarray(ds[dim].values, dtype=float)
    target = 0.5 * (values.min() + values.max()) if value is None else float(value)
    return ds.isel({dim: int(np.argmin(np.abs(values - target)))})


def unit(da: xr.DataArray) -> str:
    """The ``units`` attribute of a variable, ``degree`` written ``deg``."""
    u = str(da.attrs.get("units", ""))
    return "deg" if u == "degree" else u


def sweep_label(ds: xr.Dataset, dim: str) -> str:
    """Axis label of a sweep coordinate: ``collective pitch (deg)``."""
    return f"{dim.replace('_', ' ')} ({unit(ds[dim])})" if dim in ds.coords else dim


def case_text(ds: xr.Dataset) -> str:
    """The sweep value of a single case in words: ``collective pitch 8 deg``."""
    for name in ("collective_pitch", "rotor_speed"):
        if name in ds.coords and ds[name].ndim == 0:
            return f"{name.replace('_', ' ')} {float(ds[name]):.3g} {unit(ds[name])}"
    return ""


def system_prefix(system: str) -> str:
    """Variable prefix of a system in ``results.nc``: ``""`` for the complete system, else ``<system>_``."""
    return "" if system == "complete" else f"{system}_"


def subsystem_poles(case: xr.Dataset, system: str = "complete") -> dict[str, np.ndarray] | None:
    """Poles of one system of a single-case ``results`` dataset.

    Parameters
    ----------
    case : xarray.Dataset
        One case of ``results.nc`` (see :func:`select_case`).
    system : str
        ``complete``, ``collective``, ``differential`` or ``structural``.

    Returns
    -------
    dict or None
        ``real`` (1/s), ``frequency`` (Hz), ``decay_rate`` (1/s), ``damping_ratio`` (1), ``label``
        (str), finite poles only; None if the system is not in the dataset.
    """
    p = system_prefix(system)
    names = {"real": f"{p}eigenvalue_real", "frequency": f"{p}frequency", "decay_rate": f"{p}decay_rate",
             "damping_ratio": f"{p}damping_ratio", "label": f"{p}mode_label"}
    if names["real"] not in case or names["frequency"] not in case:
        return None
    out = {key: np.asarray(case[var].values).ravel() for key, var in names.items() if var in case}
    n = out["real"].size
    out.setdefault("decay_rate", -out["real"])
    out.setdefault("label", np.array([f"pole{k}" for k in range(n)]))
    if "damping_ratio" not in out:
        lam = np.abs(out["real"] + 2j * np.pi * out["frequency"])
        out["damping_ratio"] = np.where(lam > 0, -out["real"] / np.where(lam > 0, lam, 1.0), np.nan)
    keep = np.isfinite(out["real"]) & np.isfinite(out["frequency"])
    out = {k: v[keep] for k, v in out.items()}
    out["label"] = np.array([str(s) for s in out["label"]])
    return out


def structural_mask(poles: dict[str, np.ndarray]) -> np.ndarray:
    """Poles of structural modes: not labelled ``aero<k>`` (the identified aerodynamics' hidden states)."""
    return np.array([not lab.startswith("aero") for lab in poles["label"]], dtype=bool)


def critical_pole(case: xr.Dataset, system: str = "complete") -> dict[str, Any] | None:
    """The least damped structural pole of one system of a single case.

    Returns
    -------
    dict or None
        ``label``, ``real`` (1/s), ``frequency`` (Hz), ``decay_rate`` (1/s), ``damping_ratio`` (1);
        None if the system has no structural pole.
    """
    poles = subsystem_poles(case, system)
    if poles is None:
        return None
    mask = structural_mask(poles)
    if not mask.any():
        return None
    idx = np.flatnonzero(mask)
    k = idx[int(np.argmin(poles["decay_rate"][idx]))]
    return {key: (str(v[k]) if key == "label" else float(v[k])) for key, v in poles.items()}


def _wanted_labels(labels: np.ndarray, mode: str) -> list[str]:
    """The multiblade labels ``<mode>_<coordinate>`` present, else the plain ``mode`` (a single blade)."""
    wanted = sorted({str(s) for s in labels.ravel() if str(s).startswith(f"{mode}_") and "#" not in str(s)})
    return wanted or sorted({str(s) for s in labels.ravel() if str(s) == mode})


def lag_poles(results: xr.Dataset, mode: str = "lag1", system: str = "complete") -> dict[str, Any]:
    """Decay rate, damping ratio and frequency of the poles of one mode along the sweep.

    For each multiblade coordinate of ``mode`` (``lag1_collective``, ``lag1_differential``, ...) the
    pole carrying exactly that label is taken in every case (NaN where it is absent).  The labels
    are the stability plugin's ``track_label`` (modes followed along the sweep by their shapes)
    when present, else ``mode_label``: near a frequency crossing the per-case label can jump to
    another pole, the tracked one keeps following the mode (``<label>#2`` for a second pole).

    Returns
    -------
    dict
        ``sweep`` (values of the sweep coordinate) and, per label, a dict of ``decay_rate`` (1/s),
        ``damping_ratio`` (1), ``frequency`` (Hz) arrays along the sweep.
    """
    p = system_prefix(system)
    dim = sweep_dim(results)
    lab_var = f"{p}track_label" if f"{p}track_label" in results else f"{p}mode_label"
    if dim is None or lab_var not in results:
        return {"sweep": np.array([])}
    res = ok_cases(results)
    labels = np.asarray(res[lab_var].values)
    out: dict[str, Any] = {"sweep": np.asarray(res[dim].values, dtype=float)}
    for name in _wanted_labels(labels, mode):
        rows: dict[str, list[float]] = {"decay_rate": [], "damping_ratio": [], "frequency": []}
        for k in range(res.sizes[dim]):
            hit = np.flatnonzero(labels[k] == name)
            for key, values in rows.items():
                var = f"{p}{key}"
                values.append(float(res[var].values[k, hit[0]]) if hit.size and var in res else np.nan)
        out[name] = {key: np.array(v) for key, v in rows.items()}
    return out


def root_locus_points(results: xr.Dataset, system: str = "collective") -> dict[str, Any]:
    """The structural poles of one system in every successful case, for a root locus.

    ``system`` falls back to the complete system when the subsystem is not in ``results``.

    Returns
    -------
    dict
        ``system`` (the one used), ``dim`` (sweep dimension), ``sweep`` (values), ``real`` (1/s),
        ``frequency`` (Hz), ``value`` (the sweep value of each pole) and ``label`` arrays over all
        structural poles of all cases.

    Raises
    ------
    LookupError
        No sweep, no poles of the system, or no successful case.
    """
    dim = sweep_dim(results)
    if dim is None:
        raise LookupError("no sweep dimension")
    res = ok_cases(results)
    if f"{system_prefix(system)}eigenvalue_real" not in res:
        system = "complete"
    p = system_prefix(system)
    missing = [n for n in (f"{p}eigenvalue_real", f"{p}frequency") if n not in res]
    if missing:
        raise LookupError(f"variables missing: {', '.join(missing)}")
    values = np.asarray(res[dim].values, dtype=float)
    if values.size == 0:
        raise LookupError("no successful case")
    cols: dict[str, list[np.ndarray]] = {"real": [], "frequency": [], "value": [], "label": []}
    for k, v in enumerate(values):
        poles = subsystem_poles(res.isel({dim: k}), system)
        if poles is None:
            continue
        mask = structural_mask(poles)
        for key in ("real", "frequency", "label"):
            cols[key].append(poles[key][mask])
        cols["value"].append(np.full(int(mask.sum()), v))
    out: dict[str, Any] = {key: (np.concatenate(v) if v else np.array([])) for key, v in cols.items()}
    out.update(system=system, dim=dim, sweep=values)
    return out
