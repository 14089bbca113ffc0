"""Build hook: record the git revision the package is built from (all other metadata is in pyproject.toml).

``pip install .`` copies the package into site-packages, away from the
checkout, where ``git`` can no longer say which commit the code is.  The
``build_py`` command below writes ``rotorstab/_build_revision.json`` into the
built package: the commit and dirty flag of the tree, the build time, and the
hash of the package files as built (the rule of ``core/rotorstab/_sourcehash.py``,
loaded from the tree by path: nothing of rotorstab's dependencies is needed
here).  :func:`rotorstab.engine.provenance.source_revision` reads it when the code
does not run from a checkout.  An sdist carries the record of the tree it was
made from, so that a wheel built from the sdist still knows the commit.
Editable installs write nothing: they run from the checkout, where git
answers at run time.
"""

from __future__ import annotations

import datetime
import importlib.util
import json
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

HERE = Path(__file__).resolve().parent


def _sourcehash():
    path = HERE / "core" / "rotorstab" / "_sourcehash.py"
    spec = importlib.util.spec_from_file_location("_rotorstab_sourcehash", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(HERE), *args], capture_output=True, text=True, timeout=10,
                          check=True).stdout.strip()


def revision() -> dict:
    """Commit and dirty flag of the tree being built; from the sdist's record when it is not a checkout."""
    try:
        if Path(_git("rev-parse", "--show-toplevel")).resolve() != HERE:
            raise RuntimeError("inside another repository, not a rotorstab checkout")
        return {"git_commit": _git("rev-parse", "HEAD"),
                "git_dirty": bool(_git("status", "--porcelain", "--untracked-files=no"))}
    except Exception:  # no git, or an unpacked sdist: the record the sdist was made with, if any
        try:
            data = json.loads((HERE / "core" / "rotorstab" / _sourcehash().BUILD_RECORD).read_text())
            return {"git_commit": data.get("git_commit"), "git_dirty": data.get("git_dirty")}
        except (OSError, ValueError):
            return {"git_commit": None, "git_dirty": None}


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


class BuildPyWithRevision(build_py):
    """``build_py``, then the revision record in the built ``rotorstab`` package."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        sourcehash = _sourcehash()
        target = Path(self.build_lib) / "rotorstab"
        # The hash of the files as built is the hash of the files as installed: at run time a difference means
        # the installed package was modified after the build.
        record = {**revision(), "built": _now(), "source_sha256": sourcehash.tree_sha256([target])}
        (target / sourcehash.BUILD_RECORD).write_text(json.dumps(record, indent=1) + "\n")


class SdistWithRevision(sdist):
    """``sdist``, with the revision record of the tree in the archive's ``core/rotorstab/``."""

    def make_release_tree(self, base_dir: str, files: list[str]) -> None:
        super().make_release_tree(base_dir, files)
        path = Path(base_dir) / "core" / "rotorstab" / _sourcehash().BUILD_RECORD
        path.unlink(missing_ok=True)  # make_release_tree hard-links tree files: never write through a link
        path.write_text(json.dumps({**revision(), "built": _now()}, indent=1) + "\n")


setup(cmdclass={"build_py": BuildPyWithRevision, "sdist": SdistWithRevision})
