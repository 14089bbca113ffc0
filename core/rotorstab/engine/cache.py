"""Step cache: every step result is stored with the key of what determined it.

A step's key is the SHA-256 of :func:`rotorstab.engine.pipeline.key_parts` (its
inputs' keys, its options, its plugin's name, version and source hash, the
engine's source hash, the contents of the files it reads; never timestamps
or host).  The result file ``cases/<case>/<step>.nc`` carries the key in its
attribute ``rotorstab_key`` and its content checksum in
``rotorstab_checksum`` (:mod:`rotorstab.engine.results`); beside it,
``<step>.key.json`` holds the key parts (so that a changed key can be
explained) and ``file_sha256``, the SHA-256 of the result file's bytes.

A stored result is reused only if (:meth:`StepCache.reuse`) its key parts
give the step's key, the file's bytes still hash to ``file_sha256``, and,
opened, the file records that key and its content matches its checksum.
The byte hash comes first because the HDF5 library can crash the process
(a segmentation fault) on some damaged files: a file is parsed only once it
is known to be exactly the file rotorstab wrote.  A damaged, edited or
unreadable file is recomputed, with a warning in the log and the reason in
``--explain``.  A reused step keeps the record of the run that computed it
(start, end, wall time, host) and gains a ``reused`` entry saying when,
where and by whom it was reused.
"""

from __future__ import annotations

import functools
import getpass
import hashlib
import json
import logging
import os
import socket
import tempfile
import time
import uuid
from pathlib import Path
from typing import Any

import netCDF4
import xarray as xr

__all__ = ["key_of", "StepCache", "explain_change", "store_step", "reuse_record", "file_bytes_sha256", "stored_record"]

log = logging.getLogger("rotorstab")


def key_of(parts: dict[str, Any]) -> str:
    """SHA-256 of the canonical JSON of the key parts."""
    return hashlib.sha256(json.dumps(parts, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _write_text_atomic(path: Path, text: str) -> None:
    from rotorstab.engine.results import output_mode

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            os.fchmod(f.fileno(), output_mode())  # mkstemp makes it 0600; outputs follow the umask
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def explain_change(old: Any, new: Any, path: str = "") -> list[str]:
    """Human-readable differences between two key-part documents."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for k in sorted(set(old) | set(new)):
            sub = f"{path}.{k}" if path else str(k)
            if k not in old:
                out.append(f"{sub}: added ({json.dumps(new[k])[:80]})")
            elif k not in new:
                out.append(f"{sub}: removed")
            else:
                out.extend(explain_change(old[k], new[k], sub))
        return out
    if old != new:
        if path.startswith("upstream."):
            return [f"{path}: upstream step changed"]
        return [f"{path}: {json.dumps(old)[:60]} -> {json.dumps(new)[:60]}"]
    return []


@functools.cache
def _user() -> str | None:
    try:
        return getpass.getuser()
    except Exception:  # no login name (a container without a passwd entry): say nothing rather than fail
        return None


def reuse_record(original: dict | None, case: str, step: str, key: str) -> dict:
    """The record of a reused step: the record of the run that computed it, plus this reuse.

    Parameters
    ----------
    original : dict or None
        The step record stored in the result file (None when it has none).
    case, step, key : str
        The step being reused.
    """
    record = dict(original or {})
    if not original:
        record["note"] = "the stored result carries no record of the run that computed it"
    record.update(case=case, step=step, key=key, cached=True)
    record["reused"] = {"id": uuid.uuid4().hex, "time": _now(), "host": socket.gethostname(), "pid": os.getpid(),
                        "user": _user()}
    return record


def _now() -> str:
    from rotorstab.engine.provenance import now

    return now()


class StepCache:
    """The step results of a study directory."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        #: (case, step) -> why a stored result with the step's key was not reused (for ``--explain``)
        self.rejected: dict[tuple[str, str], str] = {}

    def path(self, case: str, step: str) -> Path:
        return self.directory / "cases" / case / f"{step}.nc"

    def _sidecar(self, case: str, step: str) -> dict | None:
        """The ``<step>.key.json`` beside a result: ``{"parts": ..., "file_sha256": ...}``.

        A file of an older rotorstab holds the bare key parts; it is returned
        as ``{"parts": <them>}`` (no byte hash: never reused).
        """
        try:
            data = json.loads(self.path(case, step).with_suffix(".key.json").read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(data, dict):
            return None
        return data if isinstance(data.get("parts"), dict) else {"parts": data}

    def stored_key(self, case: str, step: str) -> str | None:
        """Key of the stored result (from its key parts, without opening the result file), or None if absent."""
        side = self._sidecar(case, step)
        return key_of(side["parts"]) if side is not None and self.path(case, step).is_file() else None

    def stored_parts(self, case: str, step: str) -> dict | None:
        side = self._sidecar(case, step)
        return side["parts"] if side is not None else None

    def reuse(self, case: str, step: str, key: str) -> dict | None:
        """The step record to reuse the stored result under, or None to compute the step.

        None without a word when there is no stored result or it is another
        computation's (its key parts give another key: ``--explain`` says what
        changed).  A stored result with the step's key that fails a check
        (its bytes changed since they were written, it cannot be read, it
        records another key, its content does not match its checksum) is
        logged as a warning and remembered for :meth:`explain`.
        """
        path = self.path(case, step)
        if not path.is_file():
            return None
        side = self._sidecar(case, step)
        if side is None:
            problem: str | None = "its key file is missing or unreadable"
        elif key_of(side["parts"]) != key:
            return None
        else:
            problem, original = _check(path, key, side.get("file_sha256"))
        if problem is not None:
            self.rejected[(case, step)] = problem
            log.warning("%s: %s: stored result %s is not reused, %s; computing it again", case, step, path, problem)
            return None
        return reuse_record(original, case, step, key)

    def save_parts(self, case: str, step: str, parts: dict, file_sha256: str | None = None) -> None:
        """Write the key file of a result (after the result file: its byte hash is known only then)."""
        path = self.path(case, step).with_suffix(".key.json")
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_text_atomic(path, json.dumps({"parts": parts, "file_sha256": file_sha256}, sort_keys=True, indent=1))

    def explain(self, case: str, step: str, parts: dict) -> list[str]:
        """Why the step must be computed: a stored result that failed its check, or what differs in the key."""
        if (case, step) in self.rejected:
            return [f"stored result not trusted: {self.rejected[(case, step)]}"]
        old = self.stored_parts(case, step)
        if old is None or not self.path(case, step).is_file():
            return ["no stored result"]
        return explain_change(old, parts) or ["stored result has a different key"]


def _check(path: Path, key: str, file_sha256: str | None) -> tuple[str | None, dict | None]:
    """Why a result file cannot be trusted (None if it can) and the step record stored in it."""
    from rotorstab.engine.results import file_checksum, stored_checksum

    if not file_sha256:
        return "no checksum of the file was recorded beside it (written by an older rotorstab)", None
    try:
        actual = file_bytes_sha256(path)
    except OSError as exc:
        return f"it cannot be read ({exc.strerror or exc})", None
    if actual != file_sha256:
        # Not opened: HDF5 may crash on a damaged file.
        return f"its bytes changed since it was written (sha256 {file_sha256[:12]} recorded, {actual[:12]} found)", None
    try:
        with netCDF4.Dataset(path) as nc:
            attrs = nc.ncattrs()
            if "rotorstab_key" not in attrs or str(nc.getncattr("rotorstab_key")) != key:
                return "it records another cache key than its key file", None
            recorded = stored_checksum(nc)
            if recorded is None:
                return "it records no content checksum", None
            content = file_checksum(nc)
            if content != recorded:
                return (f"its content does not match the checksum recorded when it was written "
                        f"(recorded {recorded[7:19]}, found {content[7:19]})"), None
            original = stored_record(str(nc.getncattr("provenance"))) if "provenance" in attrs else None
    except Exception as exc:  # HDF5 reports damage as many kinds of error; all mean "do not trust it"
        return f"it cannot be read ({type(exc).__name__}: {exc})", None
    return None, original


def file_bytes_sha256(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def stored_record(provenance_text: str) -> dict | None:
    """The record of the computing run in a step file's provenance document (one step per step file)."""
    try:
        steps = json.loads(provenance_text).get("steps") or []
    except (ValueError, TypeError, AttributeError):
        return None
    return steps[0] if len(steps) == 1 and isinstance(steps[0], dict) else None


def store_step(ds: xr.Dataset, request: dict[str, Any]) -> xr.Dataset:
    """Write a finished step with its provenance and key; return it with its record and content hash.

    Runs where the step ran when the output directory is shared (in-process,
    local cluster), so that writing is parallel too; otherwise on the client.

    Parameters
    ----------
    ds : xarray.Dataset
        The step result, its timing record in ``attrs['rotorstab_step']`` (JSON).
    request : dict
        ``path``, ``key``, ``parts`` (key parts), ``record`` (case, step, key),
        ``doc`` (provenance document without steps), ``text`` (workflow text), ``title``.

    Returns
    -------
    xarray.Dataset
        ``ds`` with ``attrs['rotorstab_step']`` completed and ``attrs['rotorstab_hash']`` (content hash).
    """
    from rotorstab.engine import provenance
    from rotorstab.engine.interrupt import critical
    from rotorstab.engine.results import dataset_hash, write_dataset

    record = {**json.loads(ds.attrs.get("rotorstab_step", "{}")), **request["record"], "cached": False}
    clean = ds.copy()
    clean.attrs = {k: v for k, v in ds.attrs.items() if not k.startswith("rotorstab_")}
    doc = {**request["doc"], "created": provenance.now(), "steps": [record]}
    out = provenance.attach(clean, doc, request["text"], request["title"])
    out.attrs["rotorstab_key"] = request["key"]
    path = Path(request["path"])
    t0 = time.perf_counter()
    with critical():
        path.parent.mkdir(parents=True, exist_ok=True)
        write_dataset(out, path)
        # The key file last: it vouches for the bytes just written.  Killed between the two, the result file has
        # no (or another) byte hash beside it and is computed again, never trusted.
        sidecar = {"parts": request["parts"], "file_sha256": file_bytes_sha256(path)}
        _write_text_atomic(path.with_suffix(".key.json"), json.dumps(sidecar, sort_keys=True, indent=1))
    record["write_time"] = time.perf_counter() - t0  # known only after the file is written: in the log
    clean.attrs.update(rotorstab_step=json.dumps(record), rotorstab_hash=dataset_hash(clean))
    return clean
