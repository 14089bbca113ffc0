"""Entry-point module of rotorstab_eigen: offers the ``eigen`` stability method."""

from __future__ import annotations

from rotorstab import hookimpl

from .method import EigenStability


@hookimpl
def rotorstab_stability_methods() -> list[type]:
    """The stability methods of this package."""
    return [EigenStability]
