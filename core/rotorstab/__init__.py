"""rotorstab: rotor aeroelastic stability by identification of the unsteady aerodynamics.

The public API of the core.  Plugins import only from here (and from the
modules named in ``__all__`` of the submodules listed below).
"""

from __future__ import annotations

__version__ = "0.1.0"

from rotorstab.hookspecs import hookimpl
from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.roles import (
    ROLES,
    AerodynamicFidelity,
    AeroSimulation,
    Identifier,
    OptionalOutput,
    Plugin,
    StabilityMethod,
    StructuralSolver,
)
from rotorstab.rotor import Rotor, SpanwiseTable

__all__ = [
    "__version__",
    "hookimpl",
    "OperatingCondition",
    "SectionLoads",
    "SectionMotion",
    "ROLES",
    "OptionalOutput",
    "Plugin",
    "AerodynamicFidelity",
    "AeroSimulation",
    "StructuralSolver",
    "Identifier",
    "StabilityMethod",
    "Rotor",
    "SpanwiseTable",
    "run",
    "load_workflow",
    "Workflow",
    "Study",
    "open_results",
]

#: The study API, imported from the engine on first use: a plugin importing ``rotorstab`` does not load the engine
#: (and its Dask and xarray imports).
_ENGINE = {
    "run": "rotorstab.engine.study",
    "Study": "rotorstab.engine.study",
    "load_workflow": "rotorstab.engine.workflow",
    "Workflow": "rotorstab.engine.workflow",
}


def __getattr__(name: str):
    """``rotorstab.run``, ``rotorstab.load_workflow``, ``rotorstab.Workflow``, ``rotorstab.Study`` (PEP 562)."""
    if name in _ENGINE:
        import importlib

        value = getattr(importlib.import_module(_ENGINE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rotorstab' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_ENGINE))


def open_results(path):
    """Open a rotorstab netCDF file, complex variables restored; see :func:`rotorstab.engine.results.open_dataset`."""
    from rotorstab.engine.results import open_dataset

    return open_dataset(path)
