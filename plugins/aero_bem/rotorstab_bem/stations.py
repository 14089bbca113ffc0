"""Aerodynamic stations: panel edges, panel centres (the stations) and widths.

The lifting span from ``rotor.root_cutout`` to the tip ``R`` is cut into
``n`` panels; each station is the centre of its panel and carries the panel
width as its spanwise integration weight (midpoint rule).  No station sits
at the tip, where the Prandtl loss factor vanishes.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SPACINGS", "panel_edges", "stations_and_widths"]

SPACINGS = ("cosine", "uniform", "tip_cosine")


def panel_edges(root: float, tip: float, n: int, spacing: str = "cosine") -> np.ndarray:
    """Panel edges (m) between ``root`` and ``tip``.

    Parameters
    ----------
    root, tip : float
        Radii of the first and last edge (m), ``root < tip``.
    n : int
        Number of panels (>= 1).
    spacing : {"cosine", "uniform", "tip_cosine"}
        ``cosine`` clusters the edges at both ends, ``r = root + (tip-root)(1-cos(pi k/n))/2``;
        ``tip_cosine`` only at the tip, ``r = root + (tip-root) sin(pi k/(2n))``.
    """
    if not tip > root:
        raise ValueError(f"the tip radius {tip} m must exceed the root cutout {root} m")
    if n < 1:
        raise ValueError("at least one aerodynamic station is needed")
    k = np.arange(n + 1) / n
    if spacing == "cosine":
        s = 0.5 * (1.0 - np.cos(np.pi * k))
    elif spacing == "uniform":
        s = k
    elif spacing == "tip_cosine":
        s = np.sin(0.5 * np.pi * k)
    else:
        raise ValueError(f"unknown station spacing {spacing!r}; choose one of {SPACINGS}")
    return root + (tip - root) * s


def stations_and_widths(root: float, tip: float, n: int, spacing: str = "cosine") -> tuple[np.ndarray, np.ndarray]:
    """Station radii (panel centres, m) and panel widths (m)."""
    edges = panel_edges(root, tip, n, spacing)
    return 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)
