"""Errors a person can act on: each names the file, the key path and what is wrong.

Three kinds reach the command line as one line without a traceback:

* :class:`InputError` (exit 2): a workflow or rotor file, or a command-line
  option (:class:`UsageError`), is wrong;
* :class:`EnvironmentFault` (exit 2 when the run could not start, 1 when it
  stopped midway): the machine is at fault, not the input and not rotorstab
  (disk full, no permission, an unreachable scheduler, an output directory in
  use by another run);
* anything else is a bug and says so.
"""

from __future__ import annotations

import errno
import re
import shutil
from pathlib import Path

__all__ = ["InputError", "UsageError", "EnvironmentFault", "TrimError", "StepError", "environment_fault",
           "no_space_error"]


class InputError(Exception):
    """Bad input in a workflow or rotor file.

    Parameters
    ----------
    file : str
        The file (as the user named it).
    key : str
        Dotted key path, e.g. ``models.aerodynamics.stations`` ('' for the file itself).
    message : str
        What is wrong and what is expected.
    line : int, optional
        1-based line number where the parser knows it.
    """

    def __init__(self, file: str, key: str, message: str, line: int | None = None) -> None:
        self.file, self.key, self.message, self.line = str(file), key, message, line
        where = self.file if line is None else f"{self.file}:{line}"
        super().__init__(f"{where}: {key}: {message}" if key else f"{where}: {message}")


class UsageError(InputError):
    """A bad command-line option or argument of :func:`rotorstab.run`: ``OPTION: what is wrong``.

    Parameters
    ----------
    option : str
        The option as typed on the command line, e.g. ``--workers``.
    message : str
        What is wrong and what is expected.
    """

    def __init__(self, option: str, message: str) -> None:
        super().__init__(option, "", message)


class EnvironmentFault(Exception):
    """The machine, not the input, stopped the run: one line saying what to do.

    Parameters
    ----------
    message : str
        What happened and what to do.
    status : int
        Exit status of the command line: 2 when the run could not start, 1 when it stopped midway.
    """

    def __init__(self, message: str, status: int = 2) -> None:
        self.status = status
        super().__init__(message)


class TrimError(RuntimeError):
    """The aeroelastic trim did not converge."""


class StepError(RuntimeError):
    """A step of a case failed; carries the original error text and traceback."""


#: errno -> what it means for a run; ENOSPC and EDQUOT stop every write, whatever the file.
_NO_SPACE = {errno.ENOSPC: "no space left on device", errno.EDQUOT: "disk quota exceeded"}
_NO_ACCESS = {errno.EACCES: "permission denied", errno.EPERM: "operation not permitted",
              errno.EROFS: "read-only file system"}

#: Free bytes below which a netCDF/HDF5 write failure is taken to be a full disk (HDF5 reports no errno).
NO_SPACE_MARGIN = 1 << 20


#: The temporary name a result has while it is written (``.<name>.<random>.tmp``, :mod:`rotorstab.engine.results`).
_TEMPORARY = re.compile(r"^\.(.+)\.[^.]+\.tmp$")


def _shown(filename: object) -> str:
    """The file a person knows: a result's own name rather than that of its temporary file."""
    path = Path(str(filename))
    match = _TEMPORARY.match(path.name)
    return str(path.with_name(match.group(1))) if match else str(path)


def _within(filename: object, directory: Path) -> bool:
    try:
        Path(str(filename)).resolve().relative_to(Path(directory).resolve())
    except (ValueError, OSError):
        return False
    return True


def environment_fault(exc: BaseException, directory: Path) -> str | None:
    """If ``exc`` means the output directory cannot be written, a short description of why; else None.

    A full disk (or quota) is a fault whatever file was written; a permission
    or read-only error only when it concerns a file in ``directory`` (a plugin
    that cannot read one of its own files fails its case, not the run).  The
    chain of causes is searched, so a wrapped ``OSError`` counts.

    Parameters
    ----------
    exc : BaseException
        The error a step or a write raised.
    directory : Path
        The output directory of the run.

    Returns
    -------
    str or None
        E.g. ``"no space left on device: /out/cases/c/trim.nc"`` (a result's
        temporary file named as the result), or None for any other error.
    """
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, OSError):
            where = f": {_shown(exc.filename)}" if exc.filename else ""
            if exc.errno in _NO_SPACE:
                return _NO_SPACE[exc.errno] + where
            if exc.errno in _NO_ACCESS and exc.filename and _within(exc.filename, directory):
                return _NO_ACCESS[exc.errno] + where
        exc = exc.__cause__ or exc.__context__
    return None


def no_space_error(exc: BaseException, path: Path) -> OSError | None:
    """The ``OSError(ENOSPC)`` that a failed netCDF write was, when the disk of ``path`` is full; else None.

    netCDF4 turns HDF5's failed ``write`` into ``RuntimeError("NetCDF: HDF
    error")`` without the errno, so a full disk would read as a bug in every
    case.  Call this before removing the partial file: it holds the space
    that ran out.

    Parameters
    ----------
    exc : BaseException
        What the writer raised.
    path : Path
        The file being written.

    Returns
    -------
    OSError or None
        ``OSError(ENOSPC, ..., path)`` when ``exc`` is not an ``OSError`` and
        less than :data:`NO_SPACE_MARGIN` bytes are free; otherwise None.
    """
    if isinstance(exc, OSError) or not isinstance(exc, Exception):
        return None  # an OSError carries its own errno; an interrupt is not a write failure
    try:
        free = shutil.disk_usage(Path(path).parent).free
    except OSError:
        return None
    if free >= NO_SPACE_MARGIN:
        return None
    return OSError(errno.ENOSPC, f"No space left on device ({type(exc).__name__}: {exc})", str(path))
