"""Ctrl-C that never corrupts a file: SIGINT is deferred while a result is being written.

A KeyboardInterrupt raised inside a netCDF write can leave the library's
file lock held and hang the cleanup; so during :func:`critical` sections the
signal only sets a flag, and the interrupt is raised when the section ends.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["deferred_sigint", "critical"]

_state = {"depth": 0, "pending": False}


def _handler(signum, frame) -> None:  # noqa: ARG001 - signal handler signature
    if _state["depth"]:
        _state["pending"] = True
    else:
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred_sigint() -> Iterator[None]:
    """Install the deferring SIGINT handler for the duration (main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, _handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def critical() -> Iterator[None]:
    """A section that a SIGINT must not interrupt; the interrupt is raised at its end."""
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        if not _state["depth"] and _state["pending"]:
            _state["pending"] = False
            raise KeyboardInterrupt
