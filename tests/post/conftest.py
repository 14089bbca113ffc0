"""Every test of this folder may run the toy plugins: install them once (see tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session", autouse=True)
def _toy_plugins_installed(toy_plugins: Path) -> Path:
    # session scope: set up before the module-scoped studies that run the toy workflow
    return toy_plugins
