"""Every check of a plugin, by name: ``plugin_checks``, the pytest decorator, and ``check_plugin``."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any

from rotorstab.kinematics import OperatingCondition
from rotorstab.roles import AerodynamicFidelity, Identifier, Plugin, StabilityMethod, StructuralSolver
from rotorstab.rotor import Rotor

from ._base import Check, run_checks, who
from .aerodynamics import aerodynamics_checks
from .declaration import declaration_checks
from .identifier import identifier_checks
from .stability import stability_checks
from .stateless import stateless_checks
from .structure import structure_checks


def plugin_checks(cls: type[Plugin], *, options: dict | None = None, rotor: Rotor | None = None,
                  condition: OperatingCondition | None = None) -> Iterator[tuple[str, Check]]:
    """Every check of ``cls``'s contract, one rule each, as ``(name, check)`` pairs.

    In the order: the declaration (``declaration:*``), the role's rules
    (``aerodynamics:*``, ``structure:*``, ``identifier:*``, ``stability:*``),
    one check per optional output the plugin writes
    (``<role>:optional_output[<variable>]``, tag ``optional_output``), and
    statelessness (``stateless:<step>``).  A check that fails raises
    ``AssertionError`` naming the plugin and the rule; the others still run.
    Step outputs are computed once and shared by the checks that read them;
    finding which optional outputs the plugin writes runs the identifier's or
    stability method's step while the checks are listed.

    Parameters
    ----------
    cls : Plugin subclass
    options : dict, optional
        Options of the instances (the schema's defaults applied).
    rotor : Rotor, optional
        Required for structural solvers (its ``structure`` block must fit the
        solver's ``rotor_schema``); default :func:`~rotorstab.testing.example_rotor`.
    condition : OperatingCondition, optional
        Default :func:`~rotorstab.testing.example_condition`: 6 deg, 1000 rpm.

    Yields
    ------
    (str, Check)
        The check's name and the check (call it to run it; ``check.tags``).
    """
    yield from declaration_checks(cls)
    if issubclass(cls, AerodynamicFidelity):
        yield from aerodynamics_checks(cls, options, rotor, condition)
    elif issubclass(cls, StructuralSolver):
        if rotor is None:
            raise TypeError(f"{who(cls)}: check_plugin needs a rotor whose structure block fits its rotor_schema")
        yield from structure_checks(cls, rotor, options, condition)
    elif issubclass(cls, Identifier):
        yield from identifier_checks(cls, options)
    elif issubclass(cls, StabilityMethod):
        yield from stability_checks(cls, options)
    yield from stateless_checks(cls, options, rotor, condition)


def check_plugin(cls: type[Plugin], *, options: dict | None = None, rotor: Rotor | None = None) -> None:
    """Run every check of :func:`plugin_checks` (structural solvers need ``rotor``); raise naming all failures."""
    if not (isinstance(cls, type) and issubclass(cls, Plugin)):
        raise AssertionError(f"{cls!r} is not a rotorstab Plugin subclass")
    run_checks(plugin_checks(cls, options=options, rotor=rotor))


PluginCase = type[Plugin] | tuple[type[Plugin], dict[str, Any]]


def parametrize_with_checks(plugins: Iterable[PluginCase], *, exclude_tags: Iterable[str] = ()
                            ) -> Callable[[Callable], Callable]:
    """A pytest decorator: one test per check of each plugin (in the style of scikit-learn's).

    Each item of ``plugins`` is a plugin class, or ``(class, keywords)`` with
    the keywords of :func:`plugin_checks` (``options``, ``rotor``,
    ``condition``).  The test gets the arguments ``plugin`` (the class) and
    ``check`` (call it); its id is ``<plugin name>-<check name>``.  Checks
    with a tag in ``exclude_tags`` are left out (e.g. ``stateless`` where
    another test runs :func:`~rotorstab.testing.check_stateless`)::

        from rotorstab.testing import parametrize_with_checks

        @parametrize_with_checks([MyAero, (MySolver, {"rotor": my_rotor})])
        def test_conformance(plugin, check):
            check()
    """
    import pytest

    params = []
    excluded = frozenset(exclude_tags)
    for item in plugins:
        cls, keywords = (item if isinstance(item, tuple) else (item, {}))
        for name, check in plugin_checks(cls, **keywords):
            if check.tags & excluded:
                continue
            params.append(pytest.param(cls, check, id=f"{getattr(cls, 'name', cls.__qualname__)}-{name}"))
    return pytest.mark.parametrize(("plugin", "check"), params)
