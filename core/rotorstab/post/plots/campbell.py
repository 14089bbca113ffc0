"""Campbell diagram: the blade's natural frequencies against rotor speed, with the per-rev lines."""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from rotorstab.post.plots.base import axes_of

__all__ = ["campbell_plot"]


_RAD_PER_RPM = 2.0 * np.pi / 60.0


def _per_rev_lines(ax: Any, rpm: np.ndarray, top: float, max_per_rev: int) -> None:
    for n in range(1, max_per_rev + 1):
        f = n * rpm / 60.0
        ax.plot(rpm, f, color="0.6", lw=0.8, ls="--", zorder=1)
        # label the per-rev line where it leaves the plot
        i = np.searchsorted(f, top)
        x_lab, y_lab = (rpm[-1], f[-1]) if i >= rpm.size else (rpm[i], top)
        if y_lab <= top:
            ax.annotate(f"{n}/rev", (x_lab, min(y_lab, top)), fontsize=7, color="0.4",
                        xytext=(-2, -10), textcoords="offset points", ha="right")


def _measured_points(ax: Any, measured: dict, colors: dict[str, str]) -> None:
    points = [(0.0, mode, f) for mode, f in (measured.get("nonrotating") or {}).items()]
    points += [(float(p["rotor_speed"]), mode, f) for p in measured.get("rotating") or []
               for mode, f in p["frequencies"].items()]
    for k, (rpm, mode, f) in enumerate(points):
        ax.plot([rpm], [f], "o", mfc="none", mec=colors.get(mode, "k"), mew=1.5, ms=7, zorder=4,
                label="measured" if k == 0 else None)


def _operating_speed(ax: Any, rpm: float, top: float) -> None:
    """The operating rotor speed as a vertical line with its value, the label inside the axes."""
    ax.axvline(rpm, color="0.2", lw=1.0, ls="-.", zorder=2, gid="operating_speed", label="_nolegend_")
    lo, hi = ax.get_xlim()
    right = rpm > lo + 0.6 * (hi - lo)  # near the right edge the label goes to the left of the line
    ax.text(rpm, 0.97 * top, f" operating {rpm:.0f} rpm ", rotation=90, va="top", fontsize=7, color="0.2",
            ha="right" if right else "left")


def campbell_plot(ds: xr.Dataset, measured: dict | None = None, max_per_rev: int = 6, title: str | None = None,
                  ax: Any = None, operating_rpm: float | None = None) -> Any:
    """Campbell diagram of a :func:`rotorstab.engine.campbell.campbell` dataset.

    Parameters
    ----------
    ds : xarray.Dataset
        ``frequency`` (rotor_speed, mode) in Hz with the coordinate ``rotor_speed_rpm`` (rpm).
    measured : dict, optional
        ``rotor.measured_frequencies``: ``nonrotating`` {mode: Hz} drawn at 0 rpm, ``rotating``
        [{rotor_speed (rpm), frequencies {mode: Hz}}].
    max_per_rev : int
        Draw the 1/rev ... ``max_per_rev``/rev lines.
    title : str, optional
        Default: the rotor name and the collective pitch of ``ds``.
    ax : matplotlib Axes, optional
        Draw into it; default a new figure.
    operating_rpm : float, optional
        The operating rotor speed (rpm), marked by a vertical line; default the dataset's
        ``operating_rotor_speed`` attribute (rad/s, written into ``modes.nc``), none without either.

    Returns
    -------
    matplotlib.figure.Figure
        One line per mode, ``max_per_rev`` dashed per-rev lines, one marker per measured frequency, the
        operating speed.
    """
    fig, (ax,) = axes_of(ax, 1, (7.5, 5.5), dpi=120)
    rpm = ds["rotor_speed_rpm"].values
    top = np.nanmax(ds["frequency"].values) * 1.08 if ds["frequency"].size else 1.0
    _per_rev_lines(ax, rpm, top, max_per_rev)
    colors = {}
    for k, mode in enumerate(ds["mode"].values):
        line, = ax.plot(rpm, ds["frequency"].isel(mode=k).values, lw=1.8, label=str(mode), zorder=3)
        colors[str(mode)] = line.get_color()
    if measured:
        _measured_points(ax, measured, colors)
    ax.set_xlim(rpm.min(), rpm.max() if rpm.max() > rpm.min() else rpm.min() + 1)
    ax.set_ylim(0.0, top)
    operating = ds.attrs.get("operating_rotor_speed") if operating_rpm is None else operating_rpm * _RAD_PER_RPM
    if operating is not None and np.isfinite(operating):
        _operating_speed(ax, float(operating) / _RAD_PER_RPM, top)
    ax.set_xlabel("rotor speed (rpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title(title or f"Campbell diagram - {ds.attrs.get('rotor', 'rotor')}, "
                 f"collective {np.degrees(ds.attrs.get('collective_pitch', 0.0)):.1f} deg")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", ncol=2)
    fig.tight_layout()
    return fig
