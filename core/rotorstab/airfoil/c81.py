"""The C81 airfoil table format (CAMRAD, RCAS, Dymore, CHARM, MBDyn): cl, cd, cm against alpha and Mach number.

Format, as the Fortran layout comment of MBDyn's C81 reader gives it (MBDyn, Politecnico di
Milano, ``c81data.cc``, https://www.mbdyn.org; read for the layout only, no code taken)::

    title, ML, NL, MD, ND, MM, NM                  A30,6I2
    Mach numbers of the CL table (ML of them)      7X,9F7.0  (continued on further lines, 7X,9F7.0)
    alpha, CL at each Mach number  (NL rows)       10F7.0/(7X,9F7.0)
    Mach numbers of the CD table (MD)              as above
    alpha, CD at each Mach number  (ND rows)
    Mach numbers of the CM table (MM)
    alpha, CM at each Mach number  (NM rows)

i.e. a 30-character title, then six 2-digit counts (number of Mach numbers and of angles of attack
for each of CL, CD and CM); every number is a 7-character field; a row holds the angle (degree) in its
first field and up to 9 coefficients, more than 9 Mach numbers continue on lines that start with 7
blanks.  The three coefficients may use different Mach numbers and different angles.

Mapping onto :class:`rotorstab.airfoil.table.Polar` (``docs/airfoil.md``):

* ``Polar`` has tables per Reynolds number, not per Mach number, and applies Prandtl-Glauert itself.
  The reader takes the column at the *lowest* Mach number of each coefficient as the incompressible
  table (one table, Reynolds-independent, at ``Re = 1e6``); the higher Mach columns are not used (their
  Mach numbers are listed in ``Polar.metadata``), and ``Polar.coefficients(..., mach=M)`` corrects the
  lowest column by Prandtl-Glauert as for every polar.  For a table whose lowest Mach number is above
  about 0.3 that correction is applied on top of data that already hold some compressibility.
* Angles are in degree, ``cm`` about the quarter chord, nose up positive (the C81 convention).
* As for the project's own format, each coefficient's angles must increase strictly and cover -180 ..
  180 degree; a narrower table is an error (no extension is made up).

Every error is a :class:`rotorstab.airfoil.errors.PolarFileError` naming the file and the line.
"""

from __future__ import annotations

import re

import numpy as np

from rotorstab.airfoil.errors import PolarFileError
from rotorstab.airfoil.table import Polar

__all__ = ["parse_c81", "looks_like_c81", "C81_REYNOLDS"]

#: Reynolds number of the single table a C81 file becomes (C81 tables carry no Reynolds number).
C81_REYNOLDS = 1e6
#: Width of every number field (characters).
_W = 7
#: Coefficients per line after the 7-character angle (or blank) field.
_PER_LINE = 9
#: The six 2-digit counts after the 30-character title.
_COUNTS = re.compile(r"^((?: \d|\d\d){6})\s*$")


def looks_like_c81(text: str) -> bool:
    """Whether the first line of ``text`` is a C81 header: 30 characters of title, then six 2-digit counts."""
    first = text.split("\n", 1)[0].rstrip("\r")
    return len(first) >= 42 and _COUNTS.match(first[30:]) is not None


class _Reader:
    """The lines of a C81 file, read one at a time, with the file name for errors."""

    def __init__(self, text: str, file: str) -> None:
        self.lines = [line.rstrip("\r\n") for line in text.splitlines()]
        self.file = file
        self.index = 0

    def error(self, message: str, line: int | None = None) -> PolarFileError:
        return PolarFileError(self.file, message, self.index if line is None else line)

    def next(self, what: str) -> tuple[int, str]:
        if self.index >= len(self.lines):
            raise PolarFileError(self.file, f"the file ends where {what} should be (check the counts in the header)",
                                 len(self.lines))
        self.index += 1
        return self.index, self.lines[self.index - 1]

    def fields(self, line: str, lineno: int, first: int, count: int, what: str) -> list[float]:
        """``count`` 7-character numbers from field ``first`` (0-based) of ``line``; nothing may follow them."""
        values = []
        for k in range(first, first + count):
            cell = line[_W * k:_W * (k + 1)]
            cols = f"columns {_W * k + 1}-{_W * (k + 1)}"
            if not cell.strip():
                raise self.error(f"{what}: {cols} are empty, expected a number in each 7-character field", lineno)
            try:
                values.append(float(cell))
            except ValueError:
                raise self.error(f"{what}: {cell.strip()!r} in {cols} is not a number", lineno) from None
        rest = line[_W * (first + count):]
        if rest.strip():
            raise self.error(f"{what}: unexpected {rest.strip()!r} after column {_W * (first + count)} "
                             "(more values than the header's counts say?)", lineno)
        return values

    def mach_row(self, count: int, name: str) -> tuple[int, np.ndarray]:
        """The Mach numbers of one coefficient: 7 blanks, then 9 per line."""
        values: list[float] = []
        start = None
        while len(values) < count:
            lineno, line = self.next(f"the Mach numbers of the {name} table")
            start = start or lineno
            if line[:_W].strip():
                raise self.error(f"Mach numbers of the {name} table: columns 1-7 must be blank, got "
                                 f"{line[:_W].strip()!r} (check the counts in the header)", lineno)
            n = min(_PER_LINE, count - len(values))
            values += self.fields(line, lineno, 1, n, f"Mach numbers of the {name} table")
        mach = np.array(values)
        bad = np.flatnonzero(np.diff(mach) <= 0)
        if bad.size:
            raise self.error(f"Mach numbers of the {name} table must increase strictly, got {values}", start)
        return start, mach

    def table(self, n_mach: int, n_alpha: int, name: str) -> tuple[list[int], np.ndarray]:
        """``n_alpha`` rows ``alpha, value per Mach``: each row's first line, the array ``(n_alpha, 1 + n_mach)``."""
        rows, starts = [], []
        for r in range(n_alpha):
            what = f"{name} row {r + 1} of {n_alpha}"
            lineno, line = self.next(what)
            starts.append(lineno)
            n = min(_PER_LINE, n_mach)
            row = self.fields(line, lineno, 0, 1 + n, what)
            while len(row) < 1 + n_mach:
                lineno, line = self.next(f"the continuation of {what}")
                if line[:_W].strip():
                    raise self.error(f"{what}: a continuation line must start with 7 blanks, got "
                                     f"{line[:_W].strip()!r}", lineno)
                n = min(_PER_LINE, 1 + n_mach - len(row))
                row += self.fields(line, lineno, 1, n, what)
            rows.append(row)
        arr = np.array(rows)
        bad = np.flatnonzero(np.diff(arr[:, 0]) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise self.error(f"{name} table: angles must increase strictly, {arr[i, 0]:g} follows "
                             f"{arr[i - 1, 0]:g} degree", starts[i])
        if arr[0, 0] > -180.0 + 1e-9 or arr[-1, 0] < 180.0 - 1e-9:
            raise self.error(f"{name} table must cover -180..180 degree (as every polar of rotorstab), has "
                             f"{arr[0, 0]:g}..{arr[-1, 0]:g}", starts[0])
        return starts, arr


def parse_c81(text: str, name: str = "airfoil", file: str = "<text>") -> Polar:
    """Parse the text of a C81 airfoil table (format in the module docstring and ``docs/airfoil.md``).

    Parameters
    ----------
    text : str
        The file's contents.
    name : str
        Airfoil name when the title is blank.
    file : str
        The file name the errors give.

    Returns
    -------
    Polar
        One Reynolds-independent table (``Re = C81_REYNOLDS``) of each coefficient's lowest-Mach
        column on the union of the three angle grids (linear interpolation keeps each table exactly).

    Raises
    ------
    PolarFileError
        With the file and line, for a malformed header, a non-numeric or missing field, counts that do
        not match the data, non-increasing Mach numbers or angles, or a table not covering -180..180 degree.
    """
    reader = _Reader(text, file)
    lineno, header = reader.next("the header line")
    match = _COUNTS.match(header[30:]) if len(header) >= 42 else None
    if match is None:
        raise reader.error("expected the C81 header: a 30-character title, then six 2-digit counts "
                           f"ML NL MD ND MM NM in columns 31-42, got {header[30:].strip()!r}", lineno)
    counts = [int(match.group(1)[2 * k:2 * k + 2]) for k in range(6)]
    if min(counts) < 1 or min(counts[1::2]) < 2:
        raise reader.error(f"counts ML NL MD ND MM NM = {counts}: each table needs at least 1 Mach number "
                           "and 2 angles", lineno)
    title = header[:30].strip()
    tables, machs = {}, {}
    for k, coef in enumerate(("CL", "CD", "CM")):
        n_mach, n_alpha = counts[2 * k], counts[2 * k + 1]
        _, machs[coef] = reader.mach_row(n_mach, coef)
        _, tables[coef] = reader.table(n_mach, n_alpha, coef)
    for lineno in range(reader.index + 1, len(reader.lines) + 1):
        if reader.lines[lineno - 1].strip():
            raise reader.error("unexpected content after the CM table (check the counts in the header)", lineno)
    alpha_deg = np.unique(np.concatenate([t[:, 0] for t in tables.values()]))
    alpha_deg = alpha_deg[(alpha_deg >= -180.0) & (alpha_deg <= 180.0)]
    # column 1 is the lowest Mach number (the Mach numbers increase); resampling keeps each table exactly
    coef = {c: np.interp(alpha_deg, t[:, 0], t[:, 1]) for c, t in tables.items()}
    metadata = {"format": "C81", "title": title,
                "mach_used": " ".join(f"{c}={machs[c][0]:g}" for c in machs),
                "mach_ignored": "; ".join(f"{c}: {' '.join(f'{m:g}' for m in machs[c][1:]) or 'none'}" for c in machs),
                "note": "lowest-Mach column as the incompressible table; Prandtl-Glauert applies for M > 0"}
    return Polar(
        name=title or name,
        alpha=np.radians(alpha_deg),
        reynolds=np.array([C81_REYNOLDS]),
        cl=coef["CL"][None, :],
        cd=coef["CD"][None, :],
        cm=coef["CM"][None, :],
        reference_reynolds=C81_REYNOLDS,
        metadata=metadata,
    )
