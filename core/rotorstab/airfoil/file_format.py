"""The polar file format (``docs/airfoil.md``): tables of ``alpha (degree), cl, cd, cm`` per Reynolds number.

``key: value`` lines are metadata (``airfoil``, ``source``, ...); a
``reynolds:`` line starts a table; every other line is a row of four
numbers.  A file without a ``reynolds:`` line is one table at
``default_reynolds`` (1e6).  Each table covers -180..180 degree with
strictly increasing angles; the tables are resampled onto the union of
their angles, which keeps each piecewise-linear table exactly.
"""

from __future__ import annotations

import numpy as np

from rotorstab.airfoil.table import Polar

__all__ = ["parse_polar"]

#: A table as read: its Reynolds number and its rows ``[alpha_deg, cl, cd, cm]``.
_Table = tuple[float, list[list[float]]]


def _read_tables(text: str) -> tuple[dict[str, str], list[_Table]]:
    """The metadata and the tables of a polar file, as written (rows unchecked beyond their width).

    Raises
    ------
    ValueError
        With the line number, for a malformed line or a row without four columns.
    """
    metadata: dict[str, str] = {}
    tables: list[_Table] = []
    current: list[list[float]] | None = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if ":" in line:
            key, value = (s.strip() for s in line.split(":", 1))
            key = key.lower()
            if key == "reynolds":
                try:
                    re = float(value)
                except ValueError:
                    raise ValueError(f"line {lineno}: bad Reynolds number {value!r}") from None
                current = []
                tables.append((re, current))
            else:
                metadata[key] = value
            continue
        try:
            row = [float(x) for x in line.replace(",", " ").split()]
        except ValueError:
            raise ValueError(f"line {lineno}: expected 'alpha_deg cl cd cm', got {raw!r}") from None
        if len(row) != 4:
            raise ValueError(f"line {lineno}: expected 4 columns (alpha_deg cl cd cm), got {len(row)}")
        if current is None:  # a file with a single table and no 'reynolds:' line
            current = []
            tables.append((float(metadata.get("default_reynolds", 1e6)), current))
        current.append(row)
    return metadata, tables


def _checked_grid(re: float, rows: list[list[float]]) -> np.ndarray:
    """One table as an array ``(n_alpha, 4)``, after checking it covers -180..180 degree in increasing angles."""
    arr = np.array(rows)
    if arr.shape[0] < 2:
        raise ValueError(f"table at Re={re:g} has fewer than 2 rows")
    if np.any(np.diff(arr[:, 0]) <= 0):
        raise ValueError(f"table at Re={re:g}: angles must increase strictly")
    if arr[0, 0] > -180.0 + 1e-9 or arr[-1, 0] < 180.0 - 1e-9:
        raise ValueError(f"table at Re={re:g} must cover -180..180 degree, has {arr[0, 0]}..{arr[-1, 0]}")
    return arr


def parse_polar(text: str, name: str = "airfoil") -> Polar:
    """Parse the text of a polar file (format in ``docs/airfoil.md``).

    Raises
    ------
    ValueError
        With the line number, for malformed lines, missing columns, tables not
        covering -180..180 degree, or non-increasing angles.
    """
    metadata, tables = _read_tables(text)
    if not tables:
        raise ValueError("polar file has no table")
    tables.sort(key=lambda t: t[0])
    grids = [_checked_grid(re, rows) for re, rows in tables]
    alpha_deg = np.unique(np.concatenate([g[:, 0] for g in grids]))
    alpha_deg = alpha_deg[(alpha_deg >= -180.0) & (alpha_deg <= 180.0)]
    # Resampling onto the union grid keeps each piecewise-linear table exactly.
    coef = np.array([[np.interp(alpha_deg, g[:, 0], g[:, k]) for g in grids] for k in (1, 2, 3)])
    reynolds = np.array([t[0] for t in tables])
    if np.any(np.diff(reynolds) <= 0):
        raise ValueError("two tables share one Reynolds number")
    ref = float(metadata.get("reference_reynolds", reynolds[len(reynolds) // 2]))
    return Polar(
        name=metadata.get("airfoil", name),
        alpha=np.radians(alpha_deg),
        reynolds=reynolds,
        cl=coef[0],
        cd=coef[1],
        cm=coef[2],
        reference_reynolds=ref,
        metadata=metadata,
    )
