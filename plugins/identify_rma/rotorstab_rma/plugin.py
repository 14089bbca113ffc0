"""Entry-point module of rotorstab_rma: offers the ``rma`` identifier."""

from __future__ import annotations

from rotorstab import hookimpl

from .identifier import RMAIdentifier


@hookimpl
def rotorstab_identifiers() -> list[type]:
    """The identifiers of this package."""
    return [RMAIdentifier]


@hookimpl
def rotorstab_figures(study: dict, case: float | None) -> dict:
    """The identification figures (coherence, validation, Bode plot of H against the RMA)."""
    from .figures import study_figures  # matplotlib only when figures are drawn

    return study_figures(study, case)
