"""One run at a time per output directory: a lock file naming its holder.

Two runs on one output directory would compute every step twice and race to
write the same files.  :class:`OutputLock` creates ``<directory>/.rotorstab.lock``
exclusively (``O_CREAT | O_EXCL``, atomic on local file systems and NFS) and
writes into it who holds it: pid, host, process start time, when, what
command.  A second run refuses to start and names the holder.

A lock whose holder is gone (a run killed with ``kill -9``, a crashed
machine that rebooted) would block the directory for good, so a lock left by
a process that no longer runs *on this host* is stale and taken over.  The
process start time guards against a reused pid.  A lock held from another
host cannot be checked from here; the message says how to remove it.
Taking over is serialised with ``flock`` on the directory, so two runs that
both find the same stale lock cannot both take it.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rotorstab.errors import EnvironmentFault

__all__ = ["LOCK_NAME", "OutputLock", "process_start", "UNREADABLE_STALE_AFTER"]

LOCK_NAME = ".rotorstab.lock"
#: Seconds after which a lock file that holds no readable record is taken to be left by a killed run.
UNREADABLE_STALE_AFTER = 60.0


def process_start(pid: int) -> str | None:
    """Start time of process ``pid`` in clock ticks since boot (Linux ``/proc``), or None where unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # The command name (field 2) may hold spaces and parentheses: the fields after it follow the last ')'.
    fields = stat[stat.rindex(")") + 2:].split()
    return fields[19] if len(fields) > 19 else None


def _alive(pid: int, started: str | None) -> bool:
    """Whether ``pid`` is a running process of this host, and the same one that wrote the lock."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # it exists, under another user
    except OSError:
        return True  # cannot tell: keep the lock
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        if state in ("Z", "X"):  # a zombie has finished; only its parent has not reaped it yet
            return False
    except (OSError, IndexError):
        pass
    now = process_start(pid)
    return started is None or now is None or now == started


class OutputLock:
    """The lock of one output directory, held from :meth:`acquire` to :meth:`release`.

    Parameters
    ----------
    directory : Path
        The output directory (it must exist).
    """

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / LOCK_NAME
        self._held = False

    def __enter__(self) -> OutputLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def _record(self) -> dict[str, Any]:
        return {"pid": os.getpid(), "host": socket.gethostname(), "process_start": process_start(os.getpid()),
                "since": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
                "command": " ".join(sys.argv)}

    def _holder(self) -> dict[str, Any] | None:
        """The record of the current lock; {} when unreadable (being written, or foreign); None when absent."""
        try:
            text = self.path.read_text()
        except FileNotFoundError:
            return None
        except OSError:
            return {}
        try:
            record = json.loads(text)
        except ValueError:
            return {}
        return record if isinstance(record, dict) else {}

    def _stale(self, holder: dict[str, Any]) -> bool:
        if not holder:  # unreadable: being written on another host (a moment), or cut short by a kill (for good)
            try:
                return time.time() - self.path.stat().st_mtime > UNREADABLE_STALE_AFTER
            except OSError:
                return False
        if holder.get("host") != socket.gethostname() or not isinstance(holder.get("pid"), int):
            return False  # another host's process cannot be checked from here
        return not _alive(holder["pid"], holder.get("process_start"))

    def _create(self) -> bool:
        """Create the lock file exclusively with this process's record; False if it exists."""
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            return False
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(self._record(), f)
        except BaseException:
            self.path.unlink(missing_ok=True)
            raise
        return True

    @contextlib.contextmanager
    def _guard(self) -> Iterator[None]:
        """Serialise take-overs of a stale lock on this host: ``flock`` on the directory itself (no extra file;
        best effort where the file system has no flock)."""
        try:
            import fcntl
        except ImportError:  # not POSIX
            yield
            return
        fd = os.open(self.directory, os.O_RDONLY)
        try:
            with contextlib.suppress(OSError):
                fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)  # closing releases the flock

    def acquire(self) -> None:
        """Take the lock, or take over a stale one.

        Raises
        ------
        EnvironmentFault
            When another live run holds the lock (naming it), or the directory cannot be written (exit 2).
        """
        try:
            with self._guard():
                if not self._create():
                    holder = self._holder()
                    if holder is None or self._stale(holder):
                        self.path.unlink(missing_ok=True)  # absent by now, or its holder is gone
                        if self._create():
                            self._held = True
                            return
                        holder = self._holder() or {}
                    raise EnvironmentFault(self._busy(holder))
                self._held = True
        except OSError as exc:
            raise EnvironmentFault(f"cannot write in the output directory {self.directory}: "
                                   f"{exc.strerror or exc}; choose another one with --out") from None

    def _busy(self, holder: dict[str, Any]) -> str:
        who = (f"rotorstab run (pid {holder.get('pid', '?')} on host {holder.get('host', '?')}, since "
               f"{holder.get('since', '?')})") if holder else "rotorstab run"
        return (f"the output directory {self.directory} is in use by another {who}; wait for it to finish or "
                f"choose another --out (if that run is gone, delete {self.path})")

    def release(self) -> None:
        """Give the lock up (only if this process holds it and the file is still its own)."""
        if not self._held:
            return
        self._held = False
        holder = self._holder()
        if holder and holder.get("pid") == os.getpid() and holder.get("host") == socket.gethostname():
            with contextlib.suppress(OSError):
                self.path.unlink()
