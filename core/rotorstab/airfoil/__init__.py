"""Airfoil polars: where a rotor's ``airfoil:`` comes from, and the one way to load it.

A polar file (format in ``docs/airfoil.md``, :mod:`rotorstab.airfoil.file_format`)
holds one or more tables of ``alpha (degree), cl, cd, cm`` covering
-180..180 degree, each at one Reynolds number.  :func:`load_polar` resolves
a bare name (``"naca0012"``) to a file shipped in :mod:`rotorstab.data` and
anything else to a path, and reads the file in whichever of three formats its contents are
(:func:`polar_format`): the project's own (:mod:`rotorstab.airfoil.file_format`), a C81 table
(:mod:`rotorstab.airfoil.c81`) or an OpenFAST AeroDyn airfoil file (:mod:`rotorstab.airfoil.aerodyn`);
a malformed file is one :class:`~rotorstab.airfoil.errors.PolarFileError` naming the file and line;
:func:`resolve_airfoil` makes the path of a rotor
file's ``airfoil:`` absolute against the folder of that rotor file, so that
a study does not depend on the directory it is run from.  A mapping instead
of a name holds the parameters of an analytic airfoil
(:mod:`rotorstab.airfoil.analytic`).

The table model itself, its interpolation in angle of attack and Reynolds
number and its Prandtl-Glauert correction, is :class:`rotorstab.airfoil.table.Polar`;
this module gives it, and the parser and analytic model, under their
established names (``from rotorstab.airfoil import load_polar, Polar,
MACH_LIMIT``).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from rotorstab.airfoil.aerodyn import looks_like_aerodyn, parse_aerodyn
from rotorstab.airfoil.analytic import (
    ANALYTIC_REYNOLDS,
    ANALYTIC_STALL_BLEND_DEG,
    ANALYTIC_STEP_DEG,
    analytic_key,
    analytic_polar,
)
from rotorstab.airfoil.c81 import looks_like_c81, parse_c81
from rotorstab.airfoil.errors import PolarFileError
from rotorstab.airfoil.file_format import parse_polar
from rotorstab.airfoil.table import MACH_LIMIT, Polar, prandtl_glauert_factor

__all__ = ["Polar", "analytic_polar", "load_polar", "parse_polar", "prandtl_glauert_factor", "resolve_airfoil",
           "parse_c81", "parse_aerodyn", "parse_polar_text", "polar_format", "PolarFileError", "POLAR_FORMATS",
           "MACH_LIMIT", "ANALYTIC_STEP_DEG", "ANALYTIC_STALL_BLEND_DEG", "ANALYTIC_REYNOLDS"]


@lru_cache(maxsize=32)
def _analytic_cached(key: tuple[tuple[str, Any], ...]) -> Polar:
    return analytic_polar(**dict(key))


def _load_cached(path: str) -> Polar:
    """The parsed polar of a file, memoised by the file's *contents* (an edited file is parsed again).

    Keyed by path alone, a process (a notebook, an in-process run) kept the table it read first while
    the cache key of the study, which holds the file's contents, already said the polar had changed.
    """
    p = Path(path)
    try:
        text = p.read_text()
    except UnicodeDecodeError as exc:
        raise PolarFileError(path, f"not a text file ({exc.reason} at byte {exc.start})") from None
    return _parse_cached(text, p.stem, path)


@lru_cache(maxsize=32)
def _parse_cached(text: str, name: str, file: str) -> Polar:
    return parse_polar_text(text, name=name, file=file)


#: The polar file formats :func:`load_polar` reads, by the name :func:`polar_format` gives.
POLAR_FORMATS = ("rotorstab", "c81", "aerodyn")

#: ``line N: what`` of the project's own parser, turned into the file:line of a PolarFileError.
_LINE_PREFIX = re.compile(r"^line (\d+): (.*)$", re.DOTALL)


def polar_format(text: str, file: str = "") -> str:
    """The format of a polar file, from its contents (and a ``.c81`` suffix).

    An ``N  NumTabs`` keyword line marks an AeroDyn airfoil file; a first line of a 30-character title
    followed by six 2-digit counts (columns 31-42) marks a C81 table, as does the suffix ``.c81``;
    anything else is the project's own format (``docs/airfoil.md``).

    Parameters
    ----------
    text : str
        The file's contents.
    file : str
        The file name (only its suffix is looked at).

    Returns
    -------
    str
        One of :data:`POLAR_FORMATS`.
    """
    if Path(file).suffix.lower() == ".c81":
        return "c81"
    if looks_like_aerodyn(text):
        return "aerodyn"
    if looks_like_c81(text):
        return "c81"
    return "rotorstab"


def parse_polar_text(text: str, name: str = "airfoil", file: str = "<text>") -> Polar:
    """Parse a polar file's text in the format :func:`polar_format` detects.

    Parameters
    ----------
    text : str
        The file's contents.
    name : str
        Airfoil name where the file gives none (the file's stem, for :func:`load_polar`).
    file : str
        The file name the errors give.

    Raises
    ------
    PolarFileError
        ``FILE:LINE: what is wrong`` for a malformed file, whatever its format.
    """
    fmt = polar_format(text, file)
    if fmt == "c81":
        return parse_c81(text, name=name, file=file)
    if fmt == "aerodyn":
        return parse_aerodyn(text, name=name, file=file)
    try:
        return parse_polar(text, name=name)
    except PolarFileError:
        raise
    except ValueError as exc:  # the own format's parser says "line N: ..." without the file
        match = _LINE_PREFIX.match(str(exc))
        if match:
            raise PolarFileError(file, match.group(2), int(match.group(1))) from None
        raise PolarFileError(file, str(exc)) from None


def _shipped_names() -> list[str]:
    return sorted(p.name[:-4] for p in resources.files("rotorstab.data").iterdir() if p.name.endswith(".dat"))


def resolve_airfoil(spec: str | Mapping[str, Any], base: str | Path) -> str | Mapping[str, Any]:
    """The ``airfoil:`` of a rotor definition with a relative polar path made absolute against ``base``.

    The precedence is that of :func:`load_polar`: an existing file first,
    then a shipped name; but a relative path is taken relative to ``base``
    (the folder of the rotor file, or of the workflow for an inline rotor),
    never to the working directory.

    Parameters
    ----------
    spec : str or mapping
        The ``airfoil:`` value as read; a mapping (analytic airfoil) is returned as is.
    base : str or Path
        The folder relative paths are resolved against.

    Returns
    -------
    str or mapping
        The absolute path of the polar file, the shipped name, or ``spec`` itself.

    Raises
    ------
    FileNotFoundError
        When the string is neither a file (relative to ``base``) nor a shipped polar.
    """
    if isinstance(spec, Mapping):
        return spec
    text = str(spec)
    candidate = Path(base) / Path(text).expanduser()  # an absolute path stays as it is
    if candidate.is_file():
        return str(candidate.resolve())
    if resources.files("rotorstab.data").joinpath(f"{text.lower()}.dat").is_file():
        return text
    raise FileNotFoundError(f"'{text}' is neither a polar file (looked for {candidate.resolve()}) nor a shipped "
                            f"airfoil ({', '.join(_shipped_names())})")


def load_polar(name_or_path: str | Mapping[str, Any]) -> Polar:
    """Load a polar by shipped name (``"naca0012"``), by file path, or build an analytic one.

    A name without a directory part or suffix is looked up as
    ``<name>.dat`` in :mod:`rotorstab.data`; any other string is a path, read in the format its
    contents are (:func:`polar_format`: the project's own, C81 or AeroDyn).  A
    mapping holds the parameters of :func:`analytic_polar` (the ``airfoil:``
    mapping of a rotor file: ``lift_slope``, ``cd0``, optional ``cm0``,
    ``alpha0``, ``stall_angle``, ``name``).  Results are cached: equal inputs
    give the same :class:`Polar` object.

    Raises
    ------
    FileNotFoundError
        Naming the shipped airfoils when a string resolves to neither.
    PolarFileError
        ``FILE:LINE: what is wrong`` for a malformed file (an :class:`rotorstab.errors.InputError` and a
        ``ValueError``).
    ValueError
        For a mapping with unknown, missing or out-of-range parameters.
    """
    if isinstance(name_or_path, Mapping):
        return _analytic_cached(analytic_key(name_or_path))
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.is_file():
        return _load_cached(str(candidate.resolve()))
    data_dir = resources.files("rotorstab.data")
    shipped = data_dir.joinpath(f"{text.lower()}.dat")
    if shipped.is_file():
        return _load_cached(str(shipped))
    raise FileNotFoundError(f"airfoil {text!r} is neither a file nor a shipped polar (shipped: {_shipped_names()})")
