"""Shared fixtures.

The engine is tested with the toy plugins of ``tests/third_party/rotorstab_toy``,
a real third-party package: the :func:`toy_plugins` fixture pip-installs it
once per test session into a private target directory (the user's environment
is left alone), so that it is found through its ``rotorstab.plugins`` entry
point, in this process and in every subprocess and Dask worker (through
``PYTHONPATH``).  Only the tests that run the toy plugins get it: every test
of the folders in :data:`TOY_FOLDERS`, and elsewhere the tests that request
it, so that a run of, say, ``tests/core/test_coleman.py`` installs nothing.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
TOY = TESTS / "third_party" / "rotorstab_toy"
WORKFLOWS = TESTS / "workflows"
#: test folders whose tests run the toy plugins (engine runs, their figures and reports)
TOY_FOLDERS = frozenset({"engine", "post"})


def _install_toy(target: Path) -> None:
    build = target.parent / "toy-src"
    shutil.copytree(TOY, build, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--disable-pip-version-check", "--target", str(target), str(build)], check=True)


@pytest.fixture(scope="session")
def toy_plugins(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Install the third-party toy plugin package and make it discoverable (the target directory)."""
    target = tmp_path_factory.mktemp("site") / "site-packages"
    _install_toy(target)
    sys.path.insert(0, str(target))
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(target), os.environ.get("PYTHONPATH")]))
    import importlib

    importlib.invalidate_caches()
    from rotorstab.engine.registry import get_registry

    get_registry(refresh=True)
    yield target


@pytest.fixture(scope="module", autouse=True)
def _toy_plugins_in_toy_folders(request: pytest.FixtureRequest) -> None:
    """The toy plugins for every test of a folder in TOY_FOLDERS.

    Module scope: set up before the module-scoped studies of those folders
    that run the toy workflow.  (Not a conftest.py per folder: the tests
    import this module as ``conftest``.)
    """
    if Path(str(request.path)).parent.name in TOY_FOLDERS:
        request.getfixturevalue("toy_plugins")


@pytest.fixture()
def toy_workflow(tmp_path: Path, toy_plugins: Path) -> Path:
    """A copy of the toy workflow and rotor in a fresh directory."""
    for name in ("toy.yaml", "toy_rotor.yaml"):
        shutil.copy(WORKFLOWS / name, tmp_path / name)
    return tmp_path / "toy.yaml"
