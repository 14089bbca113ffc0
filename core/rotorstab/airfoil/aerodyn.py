"""OpenFAST AeroDyn v15 airfoil files (AirfoilInfo): tables of alpha, cl, cd, cm per Reynolds number.

Format from the OpenFAST documentation, *AeroDyn: Input Files, Airfoil Data Input File*
(https://openfast.readthedocs.io/en/main/source/user/aerodyn/input.html).  Lines are keyword-value
lines ``value  Key  - comment`` (the value first, then the keyword; anything after is a comment),
comment lines starting with ``!``, and the rows of the tables::

    "DEFAULT"   InterpOrd     ! ...
        1       NonDimArea
        0       NumCoords     ! coordinate rows x/c y/c follow when > 0
        2       NumTabs       ! number of airfoil tables in this file
      0.75      Re            ! Reynolds number of this table, in millions
        0       UserProp      ! user property (control) setting (older files: Ctrl)
      True      InclUAdata    ! unsteady-aerodynamics constants follow (keyword-value lines) when True
       ...
       63       NumAlf        ! number of rows in the table that follows
    ! alpha(deg)  Cl   Cd   Cm
      -180.0  0.000 0.0185 0.0000
      ...

Mapping onto :class:`rotorstab.airfoil.table.Polar` (``docs/airfoil.md``): each table becomes the
Polar table at its Reynolds number (``Re`` times 1e6); columns 1-4 are alpha (degree), cl, cd, cm
(a table with three columns has ``cm = 0``; columns beyond the fourth, e.g. ``Cpmin``, are ignored);
the unsteady-aerodynamics constants and the coordinates are not used (rotorstab's sections have
their own unsteady model); the interpolation order is rotorstab's (linear).  Tables with equal
``Re`` (differing only in ``UserProp``) cannot be held and are an error, as is a table not covering
-180..180 degree (as for the project's own format).

Every error is a :class:`rotorstab.airfoil.errors.PolarFileError` naming the file and the line.
"""

from __future__ import annotations

import re

import numpy as np

from rotorstab.airfoil.errors import PolarFileError
from rotorstab.airfoil.table import Polar

__all__ = ["parse_aerodyn", "looks_like_aerodyn"]

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _keyword(line: str) -> tuple[str, str] | None:
    """``(key, value)`` of a keyword-value line ``value  Key  ...``, else None."""
    tokens = line.split()
    if len(tokens) >= 2 and _KEY.match(tokens[1]):
        return tokens[1], tokens[0]
    return None


def looks_like_aerodyn(text: str) -> bool:
    """Whether ``text`` has a keyword-value line ``N  NumTabs``: the mark of an AeroDyn airfoil file."""
    for line in text.splitlines():
        kv = _keyword(line)
        if kv is not None and kv[0].lower() == "numtabs":
            return True
    return False


def _number(value: str, key: str, file: str, lineno: int, integer: bool = False) -> float:
    try:
        x = float(value)
    except ValueError:
        raise PolarFileError(file, f"{key}: {value!r} is not a number", lineno) from None
    if integer and (x != int(x) or x < 0):
        raise PolarFileError(file, f"{key}: expected a whole number >= 0, got {value!r}", lineno)
    return x


def _flag(value: str, key: str, file: str, lineno: int) -> bool:
    v = value.strip('"').lower()
    if v in ("true", "t"):
        return True
    if v in ("false", "f"):
        return False
    raise PolarFileError(file, f"{key}: expected True or False, got {value!r}", lineno)


def parse_aerodyn(text: str, name: str = "airfoil", file: str = "<text>") -> Polar:
    """Parse the text of an AeroDyn v15 airfoil file (format in the module docstring and ``docs/airfoil.md``).

    Parameters
    ----------
    text : str
        The file's contents.
    name : str
        Airfoil name (the file has none).
    file : str
        The file name the errors give.

    Returns
    -------
    Polar
        One table per ``Re`` (Reynolds numbers in 1, increasing) on the union of the tables' angle
        grids (linear interpolation keeps each table exactly); ``reference_reynolds`` is the middle table's.

    Raises
    ------
    PolarFileError
        With the file and line, for a missing or non-numeric ``NumTabs``/``Re``/``NumAlf``, a table with
        fewer or more rows than ``NumAlf``, a non-numeric row or one with fewer than three columns,
        fewer or more tables than ``NumTabs``, two tables at one Reynolds number, non-increasing angles
        or a table not covering -180..180 degree.
    """
    lines = text.splitlines()
    num_tabs: int | None = None
    num_tabs_line = 0
    tables: list[dict] = []  # per table: re, line, rows, row_lines
    current: dict | None = None
    expect_rows = 0  # rows still to read after NumAlf
    metadata = {"format": "AeroDyn"}
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("!"):
            continue
        if expect_rows:
            try:
                row = [float(x) for x in line.split()]
            except ValueError:
                raise PolarFileError(file, f"row {len(current['rows']) + 1} of {current['num_alf']} of the table at "
                                     f"Re={current['re_text']}e6 (NumAlf at line {current['num_alf_line']}): expected "
                                     f"'alpha_deg Cl Cd [Cm]' numbers, got {line!r}", lineno) from None
            if len(row) < 3:
                raise PolarFileError(file, f"expected at least 3 columns (alpha_deg Cl Cd [Cm]), got {len(row)}",
                                     lineno)
            if current["rows"] and (len(row) >= 4) != (len(current["rows"][0]) >= 4):
                raise PolarFileError(file, "a row with Cm in a table whose first row has none, or the reverse", lineno)
            current["rows"].append(row[:4])
            current["row_lines"].append(lineno)
            expect_rows -= 1
            continue
        kv = _keyword(line)
        if kv is None:
            if num_tabs is None and all(_is_number(t) for t in line.split()):
                continue  # coordinate rows (x/c, y/c) after NumCoords
            if current is not None and current.get("num_alf") is not None:
                raise PolarFileError(file, f"the table at Re={current['re_text']}e6 has more rows than its NumAlf = "
                                     f"{current['num_alf']} (line {current['num_alf_line']})", lineno)
            raise PolarFileError(file, f"expected a line 'value  Keyword  - comment', got {line!r}", lineno)
        key, value = kv
        low = key.lower()
        if low == "numtabs":
            num_tabs = int(_number(value, key, file, lineno, integer=True))
            num_tabs_line = lineno
            if num_tabs < 1:
                raise PolarFileError(file, "NumTabs: the file must hold at least one table", lineno)
        elif low == "re":
            if num_tabs is None:
                raise PolarFileError(file, "Re before NumTabs: expected 'N  NumTabs' first", lineno)
            re_m = _number(value, key, file, lineno)
            if not re_m > 0:
                raise PolarFileError(file, f"Re: the Reynolds number (in millions) must be > 0, got {value}", lineno)
            current = {"re": re_m * 1e6, "re_text": value, "line": lineno, "rows": [], "row_lines": [],
                       "num_alf": None, "num_alf_line": None}
            tables.append(current)
        elif low == "numalf":
            if current is None:
                raise PolarFileError(file, "NumAlf before the table's Re line", lineno)
            if current["num_alf"] is not None:
                raise PolarFileError(file, f"a second NumAlf in the table at Re={current['re_text']}e6 "
                                     f"(line {current['line']}); a new table starts with its Re line", lineno)
            n = int(_number(value, key, file, lineno, integer=True))
            if n < 2:
                raise PolarFileError(file, f"NumAlf: a table needs at least 2 rows, got {n}", lineno)
            current["num_alf"], current["num_alf_line"] = n, lineno
            expect_rows = n
        elif low == "incluadata":
            _flag(value, key, file, lineno)  # checked; the constants that follow are keyword lines, skipped
        elif num_tabs is None:
            metadata[low] = value.strip('"')
    if expect_rows:
        raise PolarFileError(file, f"the file ends after {len(current['rows'])} of the {current['num_alf']} rows "
                             f"of the table at Re={current['re_text']}e6 (NumAlf at line {current['num_alf_line']})",
                             len(lines))
    if num_tabs is None:
        raise PolarFileError(file, "no 'N  NumTabs' line: not an AeroDyn airfoil file", None)
    if len(tables) != num_tabs:
        raise PolarFileError(file, f"NumTabs = {num_tabs} but the file has {len(tables)} table(s) (Re lines)",
                             num_tabs_line)
    for t in tables:
        if t["num_alf"] is None:
            raise PolarFileError(file, f"the table at Re={t['re_text']}e6 has no NumAlf line", t["line"])
    tables.sort(key=lambda t: t["re"])
    for a, b in zip(tables[:-1], tables[1:], strict=True):
        if a["re"] == b["re"]:
            raise PolarFileError(file, f"two tables at Re={b['re_text']}e6 (lines {a['line']} and {b['line']}): "
                                 "rotorstab holds one table per Reynolds number", b["line"])
    grids = []
    for t in tables:
        arr = np.array([r + [0.0] * (4 - len(r)) for r in t["rows"]])
        bad = np.flatnonzero(np.diff(arr[:, 0]) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise PolarFileError(file, f"table at Re={t['re_text']}e6: angles must increase strictly, "
                                 f"{arr[i, 0]:g} follows {arr[i - 1, 0]:g} degree", t["row_lines"][i])
        if arr[0, 0] > -180.0 + 1e-9 or arr[-1, 0] < 180.0 - 1e-9:
            raise PolarFileError(file, f"table at Re={t['re_text']}e6 must cover -180..180 degree (as every polar "
                                 f"of rotorstab), has {arr[0, 0]:g}..{arr[-1, 0]:g}", t["num_alf_line"])
        grids.append(arr)
    alpha_deg = np.unique(np.concatenate([g[:, 0] for g in grids]))
    alpha_deg = alpha_deg[(alpha_deg >= -180.0) & (alpha_deg <= 180.0)]
    coef = np.array([[np.interp(alpha_deg, g[:, 0], g[:, k]) for g in grids] for k in (1, 2, 3)])
    reynolds = np.array([t["re"] for t in tables])
    return Polar(
        name=name,
        alpha=np.radians(alpha_deg),
        reynolds=reynolds,
        cl=coef[0],
        cd=coef[1],
        cm=coef[2],
        reference_reynolds=float(reynolds[len(reynolds) // 2]),
        metadata=metadata,
    )


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True
