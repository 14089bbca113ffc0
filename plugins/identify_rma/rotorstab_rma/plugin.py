"""Entry-point module of rotorstab_rma: offers the ``rma`` identifier."""

from __future__ import annotations

from rotorstab import hookimpl

from .identifier import RMAIdentifier


@hookimpl
def rotorstab_identifiers() -> list[type]:
    """The identifiers of this package."""
    return [RMAIdentifier]
