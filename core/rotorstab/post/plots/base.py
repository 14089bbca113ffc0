"""Figure creation and PNG output shared by the plots."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["new_figure", "save_figure", "axes_of", "require"]

#: resolution of a new figure (dots per inch)
DPI = 110


def new_figure(figsize: tuple[float, float] = (7.0, 5.0), dpi: float = DPI) -> Any:
    """A new :class:`matplotlib.figure.Figure` (no pyplot: no GUI backend, safe in workers); size in inches."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, dpi=dpi)


def axes_of(ax: Any, n: int, figsize: tuple[float, float], sharex: bool = False,
            dpi: float = DPI) -> tuple[Any, list[Any]]:
    """The figure and ``n`` axes to draw into: those given (one Axes or a sequence of ``n``), else new ones.

    Raises
    ------
    ValueError
        ``ax`` is not ``n`` axes.
    """
    if ax is None:
        fig = new_figure(figsize, dpi)
        return fig, list(fig.subplots(n, 1, sharex=sharex, squeeze=False)[:, 0])
    axes = list(ax) if isinstance(ax, Sequence) or hasattr(ax, "__array__") else [ax]
    if len(axes) != n:
        raise ValueError(f"this plot draws into {n} axes, {len(axes)} given")
    return axes[0].figure, axes


def require(ds: Any, *names: str) -> Any:
    """``ds`` if it holds the variables ``names``.

    Raises
    ------
    LookupError
        No dataset, or a variable missing (the figure is then skipped, see :mod:`rotorstab.post.figures`).
    """
    if ds is None:
        raise LookupError("dataset not available")
    missing = [n for n in names if n not in ds]
    if missing:
        raise LookupError(f"variables missing: {', '.join(missing)}")
    return ds


def save_figure(fig: Any, path: str | Path, dpi: float | None = None) -> Path:
    """Write ``fig`` to the PNG file ``path`` (its folder made if needed); ``dpi`` default: the figure's."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, **({"dpi": dpi} if dpi else {}))
    return path
