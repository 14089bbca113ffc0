"""The source hash of a package: what identifies the code that computed a result.

Dependency-free on purpose: ``setup.py`` loads this file by path at build
time (before numpy and the rest are importable) to record the hash of the
files it installs, and the installed package computes the same hash of the
same files at run time (:func:`rotorstab.engine.provenance.source_revision`,
:meth:`rotorstab.engine.registry.PluginInfo.source_sha256`).

The rule: every regular file under the package directory, by its path
relative to that directory (``/``-separated) and its bytes, in sorted
order; not ``__pycache__`` (byte code, numba caches), ``*.egg-info``,
hidden files and directories, editor leftovers (``*~``, ``#*#``), compiled
byte code (``*.pyc``, ``*.pyo``) or the build record
(:data:`BUILD_RECORD`, which is written after the hash is taken).  Package
data counts: a shipped table is as much part of the result as the code.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

__all__ = ["BUILD_RECORD", "tree_sha256"]

#: File the build writes into the installed ``rotorstab`` package: the git revision it was built from.
BUILD_RECORD = "_build_revision.json"

_SKIP_DIRS = frozenset({"__pycache__"})


def _skipped(name: str) -> bool:
    return (name.startswith(".") or name.endswith(("~", ".pyc", ".pyo")) or name == BUILD_RECORD
            or (name.startswith("#") and name.endswith("#")))


def _files(root: Path) -> list[tuple[str, Path]]:
    if root.is_file():
        return [(root.name, root)]
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames
                       if d not in _SKIP_DIRS and not d.startswith(".") and not d.endswith(".egg-info")]
        for name in filenames:
            if not _skipped(name):
                path = Path(dirpath) / name
                out.append((path.relative_to(root).as_posix(), path))
    return sorted(out)


def tree_sha256(roots: Iterable[str | os.PathLike]) -> str:
    """SHA-256 (hex) of the files of one or more package directories (or single module files).

    Parameters
    ----------
    roots : iterable of path
        Package directories (a namespace package has several) or module files.
    """
    h = hashlib.sha256(b"rotorstab-source-1")
    for root in roots:
        for rel, path in _files(Path(root)):
            data = path.read_bytes()
            for item in (rel.encode(), data):  # framed by length: no two trees hash alike
                h.update(len(item).to_bytes(8, "little"))
                h.update(item)
    return h.hexdigest()
