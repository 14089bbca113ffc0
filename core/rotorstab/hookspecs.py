"""pluggy hook specifications: how a plugin package offers its plugins.

A plugin package names a module in the entry-point group ``rotorstab.plugins``;
that module implements any of these hooks with :data:`hookimpl`::

    from rotorstab import hookimpl

    @hookimpl
    def rotorstab_aerodynamic_fidelities():
        return [MyAero]

Each hook returns a list of plugin classes of its role (see :mod:`rotorstab.roles`).
"""

from __future__ import annotations

import pluggy

PROJECT = "rotorstab"
ENTRY_POINT_GROUP = "rotorstab.plugins"

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)

#: role name -> hook name
ROLE_HOOKS = {
    "aerodynamics": "rotorstab_aerodynamic_fidelities",
    "structure": "rotorstab_structural_solvers",
    "identifier": "rotorstab_identifiers",
    "stability": "rotorstab_stability_methods",
}


@hookspec
def rotorstab_aerodynamic_fidelities() -> list[type]:
    """Return :class:`~rotorstab.roles.AerodynamicFidelity` subclasses."""


@hookspec
def rotorstab_structural_solvers() -> list[type]:
    """Return :class:`~rotorstab.roles.StructuralSolver` subclasses."""


@hookspec
def rotorstab_identifiers() -> list[type]:
    """Return :class:`~rotorstab.roles.Identifier` subclasses."""


@hookspec
def rotorstab_stability_methods() -> list[type]:
    """Return :class:`~rotorstab.roles.StabilityMethod` subclasses."""
