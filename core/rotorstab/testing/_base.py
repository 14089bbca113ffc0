"""What every check of the kit shares: example inputs, named checks, lazily computed step outputs."""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from rotorstab.engine.results import check_attrs
from rotorstab.kinematics import OperatingCondition
from rotorstab.roles import Plugin
from rotorstab.rotor import Rotor


def example_rotor(structure: dict | None = None) -> Rotor:
    """A small two-bladed model-scale hover rotor: radius 0.961 m, chord 0.0864 m, NACA 0012 (SI)."""
    data = {"name": "conformance rotor", "blades": 2, "hub_radius": 0.091, "blade_length": 0.87,
            "chord": 0.0864, "airfoil": "naca0012", "structure": structure or {}}
    return Rotor.from_dict(data)


def example_condition(collective_deg: float = 6.0) -> OperatingCondition:
    """Hover at 1000 rpm, sea level."""
    return OperatingCondition(rotor_speed=1000 * 2 * np.pi / 60, collective_pitch=np.radians(collective_deg))


def who(plugin: Plugin | type) -> str:
    """The plugin as messages name it: role and name."""
    cls = plugin if isinstance(plugin, type) else type(plugin)
    return f"{getattr(cls, 'role', '?')} plugin {getattr(cls, 'name', cls.__qualname__)!r}"


def instance(plugin: Plugin | type, options: dict | None) -> Plugin:
    """The instance itself, or one of the class made as the engine makes it (schema defaults applied)."""
    if isinstance(plugin, Plugin):
        return plugin
    return plugin(**plugin.complete_options(options))


def factory(plugin: Plugin | type, options: dict | None) -> Callable[[], Plugin]:
    """Fresh instances: of the class with ``options``, or of an instance's class with its options."""
    if isinstance(plugin, Plugin):
        cls, opts = type(plugin), dict(plugin.options)
        return lambda: cls(**copy.deepcopy(opts))
    return lambda: instance(plugin, options)


@dataclass(frozen=True)
class Check:
    """One named rule of a role's contract, ready to run.

    Attributes
    ----------
    name : str
        ``<group>:<rule>``, e.g. ``aerodynamics:stations_increase``; unique
        among the checks of one plugin.
    run : callable
        Runs the check; raises ``AssertionError`` naming the plugin and the rule.
    tags : frozenset of str
        What the check needs or covers: the role, ``stateless``, and for an
        optional output ``optional_output`` (such a check is made only for
        the outputs the plugin writes).
    """

    name: str
    run: Callable[[], None] = field(repr=False)
    tags: frozenset[str] = frozenset()

    def __call__(self) -> None:
        self.run()


def run_checks(checks: Iterable[tuple[str, Check]]) -> None:
    """Run every check; raise if any failed, naming all that failed (not only the first).

    A single failure is raised as it is (its type and message unchanged);
    several are raised as one ``AssertionError`` listing each by name.
    """
    failures: list[tuple[str, BaseException]] = []
    for name, check in checks:
        try:
            check()
        except Exception as exc:  # noqa: BLE001 (every failed rule is reported, whatever the plugin raised)
            failures.append((name, exc))
    if len(failures) == 1:
        raise failures[0][1]
    if failures:
        lines = "\n".join(f"  {name}: {type(exc).__name__}: {exc}" for name, exc in failures)
        raise AssertionError(f"{len(failures)} conformance checks failed:\n{lines}") from failures[0][1]


class Lazy:
    """A step output computed on first use and shared by the checks that read it.

    An exception is kept too, so that a step that fails is run once and
    every check that needs it reports the same error.
    """

    def __init__(self, make: Callable[[], Any]) -> None:
        self._make = make
        self._done = False
        self._value: Any = None
        self._error: BaseException | None = None

    def __call__(self) -> Any:
        if not self._done:
            try:
                self._value = self._make()
            except Exception as exc:  # noqa: BLE001 (re-raised to every reader)
                self._error = exc
            self._done = True
        if self._error is not None:
            raise self._error
        return self._value


def dataset_type(ds: Any, who: str, what: str) -> None:
    """The step returned an ``xarray.Dataset``."""
    assert isinstance(ds, xr.Dataset), f"{who}: {what} must return an xarray.Dataset, got {type(ds).__name__}"


def dataset_variables(ds: xr.Dataset, who: str, what: str, variables: dict[str, tuple[str, ...]]) -> None:
    """Every required variable is there with (at least) its dims; all missing ones are named at once."""
    dataset_type(ds, who, what)
    missing = [name for name in variables if name not in ds]
    assert not missing, f"{who}: {what} lacks the variable(s) {missing}" if len(missing) > 1 else \
        f"{who}: {what} lacks the variable {missing[0]!r}"
    wrong = [f"{name!r} has dims {ds[name].dims}, needs {dims}" for name, dims in variables.items()
             if not set(dims) <= set(ds[name].dims)]
    assert not wrong, f"{who}: {what}: " + "; ".join(wrong)


def dataset_attrs(ds: xr.Dataset, who: str, what: str) -> None:
    """Every variable and coordinate has ``units`` and ``long_name``."""
    dataset_type(ds, who, what)
    missing = check_attrs(ds)
    assert not missing, f"{who}: {what}: variables without 'units' and 'long_name': {missing}"


def dataset_finite(ds: xr.Dataset, who: str, what: str, variables: Iterable[str]) -> None:
    """The required floating-point variables hold finite values only."""
    dataset_type(ds, who, what)
    bad = [name for name in variables if name in ds and ds[name].values.dtype.kind in "fc"
           and not np.all(np.isfinite(ds[name].values))]
    assert not bad, f"{who}: {what}: {bad[0]!r} has non-finite values" if len(bad) == 1 else \
        f"{who}: {what}: {bad} have non-finite values"


def dataset_checks(group: str, step: str, output: Callable[[], xr.Dataset], who: str, what: str,
                   variables: dict[str, tuple[str, ...]]) -> list[tuple[str, Check]]:
    """The three dataset rules of a step's output: variables and dims, attributes, finite values."""
    tags = frozenset({group})
    return [
        (f"{group}:{step}_variables",
         Check(f"{group}:{step}_variables", lambda: dataset_variables(output(), who, what, variables), tags)),
        (f"{group}:{step}_attributes",
         Check(f"{group}:{step}_attributes", lambda: dataset_attrs(output(), who, what), tags)),
        (f"{group}:{step}_finite",
         Check(f"{group}:{step}_finite", lambda: dataset_finite(output(), who, what, variables), tags)),
    ]


def named(group: str, rules: dict[str, Callable[[], None]], *extra_tags: str) -> list[tuple[str, Check]]:
    """``(name, Check)`` pairs of ``group:rule`` for each rule."""
    tags = frozenset({group, *extra_tags})
    return [(f"{group}:{rule}", Check(f"{group}:{rule}", run, tags)) for rule, run in rules.items()]
