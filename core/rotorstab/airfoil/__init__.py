"""Airfoil polars: where a rotor's ``airfoil:`` comes from, and the one way to load it.

A polar file (format in ``docs/airfoil.md``, :mod:`rotorstab.airfoil.file_format`)
holds one or more tables of ``alpha (degree), cl, cd, cm`` covering
-180..180 degree, each at one Reynolds number.  :func:`load_polar` resolves
a bare name (``"naca0012"``) to a file shipped in :mod:`rotorstab.data` and
anything else to a path; :func:`resolve_airfoil` makes the path of a rotor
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

from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from rotorstab.airfoil.analytic import (
    ANALYTIC_REYNOLDS,
    ANALYTIC_STALL_BLEND_DEG,
    ANALYTIC_STEP_DEG,
    analytic_key,
    analytic_polar,
)
from rotorstab.airfoil.file_format import parse_polar
from rotorstab.airfoil.table import MACH_LIMIT, Polar, prandtl_glauert_factor

__all__ = ["Polar", "analytic_polar", "load_polar", "parse_polar", "prandtl_glauert_factor", "resolve_airfoil",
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
    text = p.read_text()
    return _parse_cached(text, p.stem)


@lru_cache(maxsize=32)
def _parse_cached(text: str, name: str) -> Polar:
    return parse_polar(text, name=name)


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
    ``<name>.dat`` in :mod:`rotorstab.data`; any other string is a path.  A
    mapping holds the parameters of :func:`analytic_polar` (the ``airfoil:``
    mapping of a rotor file: ``lift_slope``, ``cd0``, optional ``cm0``,
    ``alpha0``, ``stall_angle``, ``name``).  Results are cached: equal inputs
    give the same :class:`Polar` object.

    Raises
    ------
    FileNotFoundError
        Naming the shipped airfoils when a string resolves to neither.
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
