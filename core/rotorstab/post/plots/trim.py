"""Plots of the trimmed equilibria (``trim.nc``): root moments against the sweep, induced velocity along the blade."""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorstab.post.plots.base import axes_of, require
from rotorstab.post.poles import case_text, ok_cases, select_case, sweep_dim, sweep_label, unit

__all__ = ["root_moments_plot", "induced_velocity_plot", "root_moment_variables"]

_MOMENTS = [("root_flap_moment", "flap"), ("root_lag_moment", "lag"), ("root_torsion_moment", "torsion")]


def root_moment_variables(trim: xr.Dataset) -> list[tuple[str, str]]:
    """(variable, name) of the root moments in ``trim``: the blade's, else the aerodynamic ones (``aero_``)."""
    present = [(n, lab) for n, lab in _MOMENTS if n in trim]
    return present or [(f"aero_{n}", lab) for n, lab in _MOMENTS if f"aero_{n}" in trim]


def root_moments_plot(trim: xr.Dataset, ax: Any = None) -> Any:
    """Root flap, lag and torsion moments of the trimmed blade against the sweep, one panel each.

    Parameters
    ----------
    trim : xarray.Dataset
        ``trim.nc``: ``root_<flap|lag|torsion>_moment`` (N m) along the sweep.
    ax : sequence of matplotlib Axes, optional
        One per moment present; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    LookupError
        No sweep or no root moment.
    """
    dim = sweep_dim(trim)
    present = root_moment_variables(trim)
    if dim is None or not present:
        raise LookupError("no root moments in the trim results")
    trim = ok_cases(trim)
    fig, axes = axes_of(ax, len(present), (7.0, 7.5), sharex=True)
    for a, (var, lab) in zip(axes, present, strict=True):
        a.plot(trim[dim].values, trim[var].values, "o-", color="tab:red", ms=4)
        a.set_ylabel(f"{lab} moment ({unit(trim[var])})")
        a.grid(alpha=0.3)
        a.axhline(0.0, color="0.5", lw=0.6)
    axes[-1].set_xlabel(sweep_label(trim, dim))
    src = "aerodynamic " if present[0][0].startswith("aero_") else ""
    axes[0].set_title(f"Fig. 3 - {src}blade root moments at the hub radius, one blade")
    fig.tight_layout()
    return fig


def induced_velocity_plot(trim: xr.Dataset, case: float | None = None, radius: float | None = None,
                          ax: Any = None) -> Any:
    """Induced velocity along the blade at one case.

    Parameters
    ----------
    trim : xarray.Dataset
        ``trim.nc`` with ``induced_velocity`` (station) in m/s.
    case : float, optional
        Sweep value of the case shown (see :func:`rotorstab.post.poles.select_case`).
    radius : float, optional
        Rotor radius (m): puts r/R on the abscissa instead of r (m).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    one = select_case(require(trim, "induced_velocity"), case)
    v = one["induced_velocity"]
    if v.ndim != 1:
        raise LookupError(f"induced_velocity has dims {v.dims}, expected (station,)")
    r = np.asarray(v[v.dims[0]].values, dtype=float)
    fig, (ax,) = axes_of(ax, 1, (7.0, 5.0))
    if radius:
        ax.plot(r / radius, v.values, "s-", color="tab:green", ms=4)
        ax.set_xlabel("r/R (1)")
        ax.set_xlim(0.0, 1.0)
    else:
        ax.plot(r, v.values, "s-", color="tab:green", ms=4)
        ax.set_xlabel(f"station radius ({unit(v[v.dims[0]])})")
    ax.set_ylabel(f"induced velocity, positive down ({unit(v)})")
    ax.set_title(f"Fig. 4 - induced velocity along the blade, {case_text(one)}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
