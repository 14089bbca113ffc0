"""The one error a malformed polar file gives: the file, the line, what is wrong.

:class:`PolarFileError` is an :class:`rotorstab.errors.InputError` (the command
line prints it as one line, exit 2) and a :class:`ValueError` (callers that
already catch ``ValueError`` around :func:`rotorstab.airfoil.load_polar`, as the
workflow loader does, keep working).
"""

from __future__ import annotations

from rotorstab.errors import InputError

__all__ = ["PolarFileError"]


class PolarFileError(InputError, ValueError):
    """A polar file that cannot be read: ``FILE:LINE: what is wrong``.

    Parameters
    ----------
    file : str
        The polar file as named (``"<text>"`` for text parsed without a file).
    message : str
        What is wrong and what is expected.
    line : int, optional
        1-based line number, where the parser knows it.
    """

    def __init__(self, file: str, message: str, line: int | None = None) -> None:
        super().__init__(file, "", message, line)
