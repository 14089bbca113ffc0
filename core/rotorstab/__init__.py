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
    "open_results",
]


def run(workflow, **kwargs):
    """Run a workflow file; see :func:`rotorstab.engine.study.run`."""
    from rotorstab.engine.study import run as _run

    return _run(workflow, **kwargs)


def open_results(path):
    """Open a rotorstab netCDF file, complex variables restored; see :func:`rotorstab.engine.results.open_dataset`."""
    from rotorstab.engine.results import open_dataset

    return open_dataset(path)
