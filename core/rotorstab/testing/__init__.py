"""Conformance kit: checks that a plugin honours its role's contract.

In the spirit of scikit-learn's ``check_estimator`` and
``parametrize_with_checks``: a plugin package runs these in its own tests,
one test per rule::

    from rotorstab.testing import parametrize_with_checks

    @parametrize_with_checks([MyAero])
    def test_my_aero_conforms(plugin, check):
        check()

or all rules in one test, with every failing rule named::

    from rotorstab.testing import check_plugin

    def test_my_aero_conforms():
        check_plugin(MyAero)

:func:`plugin_checks` lists the ``(name, check)`` pairs: the declaration,
the role's rules, one check per optional output the plugin writes (each as
:attr:`rotorstab.roles.Identifier.optional_outputs` or
:attr:`rotorstab.roles.StabilityMethod.optional_outputs` declares it) and
statelessness.  Each check raises ``AssertionError`` with a message naming
the plugin and the broken rule.  The role checks (``check_aerodynamic_fidelity``
...) can be called alone with chosen options, rotor and condition.
Structural solvers need a rotor whose ``structure`` block matches their
``rotor_schema``.

:func:`check_stateless` (part of ``check_plugin``) holds every plugin to the
rule the step cache and every comparison of two runs rely on: a step's output
is a function of its inputs alone, bit for bit, whatever the instance ran
before; and a step does not change its inputs.

Modules: ``_base`` (example inputs, :class:`Check`, shared step outputs),
``declaration``, ``aerodynamics``, ``structure``, ``identifier``,
``stability`` (the role rules), ``optional`` (optional outputs),
``stateless``, ``suite`` (``plugin_checks``, ``parametrize_with_checks``,
``check_plugin``).
"""

from __future__ import annotations

from ._base import Check, example_condition, example_rotor
from .aerodynamics import check_aerodynamic_fidelity
from .declaration import check_plugin_declaration
from .identifier import check_identifier
from .stability import check_stability_method
from .stateless import _deformation, _difference, check_stateless
from .structure import check_structural_solver
from .suite import check_plugin, parametrize_with_checks, plugin_checks

__all__ = [
    "example_rotor",
    "example_condition",
    "Check",
    "plugin_checks",
    "parametrize_with_checks",
    "check_plugin",
    "check_plugin_declaration",
    "check_aerodynamic_fidelity",
    "check_structural_solver",
    "check_identifier",
    "check_stability_method",
    "check_stateless",
]

# used by the kit's own tests (tests/core/test_stateless.py)
_ = (_deformation, _difference)
