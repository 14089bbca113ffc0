"""Campbell diagram: blade natural frequencies against rotor speed (compute only; drawn by
:func:`rotorstab.post.plots.campbell_plot`, made a study product by :mod:`rotorstab.engine.modes`).

:func:`campbell` works with any :class:`~rotorstab.roles.StructuralSolver`:
it calls ``linearize`` with zero section loads at each rotor speed (the
blade's rotating modes about its centrifugal equilibrium, paper Fig. 2).  A
solver may offer the optional fast path ``frequencies(rotor, rotor_speeds,
collective) -> (frequency (n_speed, n_mode) Hz, labels per speed)``, which is
used when present (one model, one eigen-solution per speed).

Modes are matched across speeds by their labels (``flap1``, ``lag1``, ...);
a label missing at some speed gives NaN there.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorstab.kinematics import OperatingCondition, SectionLoads
from rotorstab.roles import StructuralSolver
from rotorstab.rotor import Rotor

__all__ = ["campbell", "default_rotor_speeds"]

_RPM = 60.0 / (2.0 * np.pi)


def default_rotor_speeds(n: int = 51, max_rpm: float = 1000.0) -> np.ndarray:
    """``n`` rotor speeds from 0 to ``max_rpm`` (rad/s)."""
    return np.linspace(0.0, max_rpm, n) / _RPM


def campbell(
    rotor: Rotor,
    structure: StructuralSolver,
    rotor_speeds: np.ndarray | None = None,
    collective: float = 0.0,
    stations: np.ndarray | None = None,
) -> xr.Dataset:
    """Natural frequencies of the blade against rotor speed.

    Parameters
    ----------
    rotor : Rotor
    structure : StructuralSolver
    rotor_speeds : ndarray, optional
        Rotor speeds (rad/s); default 0-1000 rpm in 51 steps.
    collective : float
        Collective pitch (rad).
    stations : ndarray, optional
        Radii (m) passed to ``linearize`` on the generic path; default 16
        stations from the root cut-out to the tip.

    Returns
    -------
    xarray.Dataset
        ``frequency`` (rotor_speed, mode) in Hz, ``rotor_speed`` (rad/s) with
        the auxiliary coordinate ``rotor_speed_rpm`` (rpm), ``mode`` labels.
    """
    speeds = default_rotor_speeds() if rotor_speeds is None else np.atleast_1d(np.asarray(rotor_speeds, float))
    fast = getattr(structure, "frequencies", None)
    if callable(fast):
        freq, labels = fast(rotor, speeds, collective)
        freq = np.asarray(freq, dtype=float)
    else:
        if stations is None:
            stations = np.linspace(max(rotor.root_cutout, rotor.hub_radius), rotor.radius, 16)
        zero = SectionLoads.zeros(1, len(stations))
        freq_list, labels = [], []
        for om in speeds:
            ds = structure.linearize(rotor, OperatingCondition(float(om), float(collective)), stations, zero)
            freq_list.append(ds["frequency"].values)
            labels.append([str(m) for m in ds["mode"].values])
        freq = np.array(freq_list, dtype=float)
    names: list[str] = []
    for row in labels:
        for name in row:
            if name not in names:
                names.append(name)
    table = np.full((speeds.size, len(names)), np.nan)
    for i, row in enumerate(labels):
        for j, name in enumerate(row):
            table[i, names.index(name)] = freq[i, j]
    # order the modes by their frequency at the lowest speed where they appear
    first = np.array([table[np.isfinite(table[:, k]), k][0] if np.any(np.isfinite(table[:, k])) else np.inf
                      for k in range(len(names))])
    order = np.argsort(first, kind="stable")
    table = table[:, order]
    names = [names[k] for k in order]
    return xr.Dataset(
        {"frequency": (("rotor_speed", "mode"), table,
                       {"units": "Hz", "long_name": "rotating natural frequency of the blade"})},
        coords={
            "rotor_speed": ("rotor_speed", speeds, {"units": "rad/s", "long_name": "rotor speed"}),
            "rotor_speed_rpm": ("rotor_speed", speeds * _RPM, {"units": "rpm", "long_name": "rotor speed"}),
            "mode": ("mode", names, {"units": "1", "long_name": "mode label"}),
        },
        attrs={"collective_pitch": float(collective), "collective_pitch_units": "rad",
               "structure_plugin": getattr(structure, "name", "?"),
               "structure_plugin_version": str(getattr(structure, "version", "?")),
               "rotor": rotor.name},
    )
