"""Statelessness: a step's output is a function of its inputs alone, bit for bit, whatever ran before.

The rule the step cache and every comparison of two runs rely on; a step
does not change its inputs either.  See :func:`check_stateless`.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import xarray as xr

from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.roles import AerodynamicFidelity, Identifier, Plugin, StabilityMethod, StructuralSolver
from rotorstab.rotor import Rotor

from ._base import Check, example_condition, example_rotor, factory, run_checks, who
from .identifier import static_forces
from .stability import two_dof_system
from .structure import stations_of


def _difference(a: Any, b: Any, path: str = "") -> str | None:
    """Where ``a`` and ``b`` differ in any bit (None if nowhere): datasets, arrays, loads, mappings, numbers."""
    where = path or "the output"
    if isinstance(a, xr.Dataset) or isinstance(b, xr.Dataset):
        return _dataset_difference(a, b, path, where)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return _record_difference(a, b, path, where)
    if isinstance(a, dict) or isinstance(b, dict):
        if not (isinstance(a, dict) and isinstance(b, dict)) or set(a) != set(b):
            return f"{where}: keys {sorted(map(str, a))} against {sorted(map(str, b))}"
        return _first(_difference(a[k], b[k], f"{path}[{k!r}]") for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f"{where}: {len(a)} items against {len(b)}"
        return _first((_difference(x, y, f"{path}[{i}]") for i, (x, y) in enumerate(zip(a, b, strict=True))))
    return _array_difference(np.asarray(a), np.asarray(b), where)


def _first(differences: Iterable[str | None]) -> str | None:
    """The first difference found, evaluated lazily (None if none)."""
    return next((d for d in differences if d), None)


def _dataset_difference(a: Any, b: Any, path: str, where: str) -> str | None:
    """Variables and coordinates (names, dims, values, attributes), then the global attributes."""
    if not (isinstance(a, xr.Dataset) and isinstance(b, xr.Dataset)):
        return f"{where}: a {type(a).__name__} against a {type(b).__name__}"
    for group, va, vb in (("variable", a.data_vars, b.data_vars), ("coordinate", a.coords, b.coords)):
        if set(va) != set(vb):
            return f"{where}: {group}(s) {sorted(map(str, set(va) ^ set(vb)))} in one output only"
        for name in va:
            x, y = a[name].variable, b[name].variable
            if x.dims != y.dims:
                return f"{name!r}: dims {x.dims} against {y.dims}"
            diff = _difference(x.values, y.values, repr(name)) or _difference(x.attrs, y.attrs, f"{name!r}.attrs")
            if diff:
                return diff
    return _difference(a.attrs, b.attrs, f"{path}attrs")


def _record_difference(a: Any, b: Any, path: str, where: str) -> str | None:
    """A dataclass (section loads, motion): same type, then field by field."""
    if type(a) is not type(b):
        return f"{where}: a {type(a).__name__} against a {type(b).__name__}"
    return _first(_difference(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}" if path else f.name)
                   for f in dataclasses.fields(a))


def _array_difference(x: np.ndarray, y: np.ndarray, where: str) -> str | None:
    """Bit for bit for numbers (with the largest difference when not), by value for anything else."""
    if x.dtype != y.dtype or x.shape != y.shape:
        return f"{where}: {x.dtype}{x.shape} against {y.dtype}{y.shape}"
    if x.dtype.kind in "biufc":
        if np.ascontiguousarray(x).tobytes() == np.ascontiguousarray(y).tobytes():
            return None
        err = np.abs(x.astype(complex) - y.astype(complex))
        scale = float(np.nanmax(np.abs(x), initial=0.0)) if x.size else 0.0
        peak = float(np.nanmax(err, initial=0.0)) if x.size else 0.0
        rel = f" (relative {peak / scale:.2e})" if scale > 0 else ""
        return f"{where}: not bit for bit the same, largest difference {peak:.3e}{rel}"
    return None if x.tolist() == y.tolist() else f"{where}: {x.tolist()!r} against {y.tolist()!r}"


def _check_history(name: str, what: str, make: Callable[[], Plugin], inputs: dict[str, tuple],
                   call: Callable[..., Any]) -> None:
    """Inputs A, B, A on one instance and B, A on a fresh one: each output bit for bit the same every time.

    ``inputs`` has two entries ``{label: arguments}``; ``call(plugin, *arguments)``
    runs the step.  The arguments must also come out of every call unchanged.
    """
    (name_a, a), (name_b, b) = inputs.items()

    def run(plugin: Plugin, args: tuple, label: str) -> Any:
        before = copy.deepcopy(args)
        out = call(plugin, *args)
        changed = _difference(before, args, "")
        assert changed is None, f"{name}: {what} changed its input ({label}): {changed}"
        return out

    one = make()
    a1 = run(one, a, name_a)
    b1 = run(one, b, name_b)
    a2 = run(one, a, name_a)
    two = make()
    b2 = run(two, b, name_b)
    a3 = run(two, a, name_a)
    for label, x, y in ((f"{name_a} again after {name_b} differs from {name_a} first", a1, a2),
                        (f"{name_b} after {name_a} differs from {name_b} on a fresh instance", b1, b2),
                        (f"{name_a} after {name_b} on a fresh instance differs from {name_a} first", a1, a3)):
        diff = _difference(x, y)
        assert diff is None, (f"{name}: {what} depends on the call history, the output must be a function of "
                              f"the inputs alone: {label}: {diff}")


def _deformation(rotor: Rotor, r: np.ndarray, twist_deg: float = 0.3, flap: float = 0.005) -> SectionMotion:
    """A small steady deformation of every blade: nose-up twist and flap bending growing to the tip."""
    s = np.clip((r - rotor.hub_radius) / rotor.blade_length, 0.0, 1.0)
    disp = np.zeros((rotor.blades, r.size, 3))
    rot = np.zeros((rotor.blades, r.size, 3))
    disp[..., 2] = flap * rotor.blade_length * s**2
    rot[..., 1] = -2.0 * flap * s  # the flap slope, with the rotorstab sign of the flap rotation
    rot[..., 0] = np.radians(twist_deg) * s
    return SectionMotion(disp, rot)


def _example_loads(rotor: Rotor, condition: OperatingCondition, stations: np.ndarray) -> SectionLoads:
    """Hover-like section loads: lift of a section at cl = 0.3, drag at cd = 0.01 (N/m), no moment."""
    q = 0.5 * condition.air_density * (condition.rotor_speed * stations) ** 2 * np.asarray(rotor.chord(stations))
    force = np.zeros((1, stations.size, 3))
    force[0, :, 2] = 0.3 * q
    force[0, :, 1] = -0.01 * q
    return SectionLoads(force, np.zeros_like(force))


def _check(step: str, run: Callable[[], None]) -> tuple[str, Check]:
    name = f"stateless:{step}"
    return name, Check(name, run, frozenset({"stateless"}))


def _aerodynamics(plugin: AerodynamicFidelity | type, options: dict | None, rotor: Rotor | None,
                  condition: OperatingCondition | None, steps: int) -> list[tuple[str, Check]]:
    make = factory(plugin, options)
    rotor = rotor or example_rotor()
    condition = condition or example_condition()
    dt = np.radians(5.0) / condition.rotor_speed
    w = 0.5 * condition.rotor_speed  # the twist oscillates at half the rotor frequency (rad/s)

    def inputs(probe: Plugin) -> dict[str, tuple]:
        r = np.asarray(probe.stations(rotor), dtype=float)
        rest = SectionMotion.zeros(rotor.blades, r.size)
        bent = _deformation(rotor, r)
        # both at one condition: a plugin that reuses what it computed for one deformation (a wake, an
        # inflow, a start) for the next at the same condition is what this has to catch
        return {"input A (blades at rest)": (rotor, condition, rest),
                "input B (blades deformed)": (rotor, condition, bent)}

    def simulate(p: AerodynamicFidelity, rotor: Rotor, condition: OperatingCondition,
                 motion: SectionMotion) -> list:
        sim = p.simulation(rotor, condition, motion, dt)
        out = []
        for k in range(1, steps + 1):
            t = k * dt
            a = np.radians(0.2)  # an elastic twist oscillation about the steady deformation
            rot = motion.rotation.copy()
            rate = np.zeros_like(rot)
            acc = np.zeros_like(rot)
            rot[..., 0] += a * np.sin(w * t)
            rate[..., 0] = a * w * np.cos(w * t)
            acc[..., 0] = -a * w**2 * np.sin(w * t)
            zero = np.zeros_like(rot)
            out.append(sim.advance(t, SectionMotion(motion.displacement.copy(), rot, zero, rate, zero, acc)))
        return out

    def steady() -> None:
        probe = make()
        _check_history(who(probe), "steady()", make, inputs(probe), lambda p, *args: p.steady(*args))

    def simulation() -> None:
        probe = make()
        _check_history(who(probe), "simulation() and advance()", make, inputs(probe), simulate)

    return [_check("steady", steady), _check("simulation", simulation)]


def _structure(plugin: StructuralSolver | type, options: dict | None, rotor: Rotor,
               condition: OperatingCondition | None, n_station: int) -> list[tuple[str, Check]]:
    make = factory(plugin, options)
    name = who(plugin)
    condition = condition or example_condition()
    stations = stations_of(rotor, n_station)
    inputs = {"input A (no loads)": (rotor, condition, stations, SectionLoads.zeros(1, stations.size)),
              "input B (hover loads)": (rotor, condition, stations, _example_loads(rotor, condition, stations))}
    return [
        _check("equilibrium",
               lambda: _check_history(name, "equilibrium()", make, inputs, lambda p, *args: p.equilibrium(*args))),
        _check("linearize",
               lambda: _check_history(name, "linearize()", make, inputs, lambda p, *args: p.linearize(*args))),
    ]


def _identifier(plugin: Identifier | type, options: dict | None) -> list[tuple[str, Check]]:
    make = factory(plugin, options)
    name = who(plugin)
    coords = ["flap1_collective", "lag1_collective"]
    condition = example_condition()
    dt = np.radians(5.0) / condition.rotor_speed

    def design() -> None:
        _check_history(name, "design()", make,
                       {"input A": (coords, dt, condition), "input B": (coords[:1], dt, example_condition(9.0))},
                       lambda p, *args: p.design(*args))

    def identify() -> None:
        inputs = make().design(coords, dt, condition)
        forces_a = static_forces(inputs, coords, np.array([[-3.0, 0.5], [0.2, -1.5]]))
        forces_b = static_forces(inputs, coords, np.array([[-1.0, 0.0], [0.7, -4.0]]))
        _check_history(name, "identify()", make, {"input A": (inputs, forces_a), "input B": (inputs, forces_b)},
                       lambda p, *args: p.identify(*args))

    return [_check("design", design), _check("identify", identify)]


def _stability(plugin: StabilityMethod | type, options: dict | None) -> list[tuple[str, Check]]:
    def poles() -> None:
        _check_history(who(plugin), "poles()", factory(plugin, options),
                       {"input A": two_dof_system(1.0, 5.0), "input B": two_dof_system(1.3, -8.0)},
                       lambda p, *args: p.poles(*args))

    return [_check("poles", poles)]


def stateless_checks(plugin: Plugin | type, options: dict | None = None, rotor: Rotor | None = None,
                     condition: OperatingCondition | None = None, *, n_station: int = 12,
                     simulation_steps: int = 3) -> list[tuple[str, Check]]:
    """``(name, check)`` of each step of the plugin's role: ``stateless:<step>``; see :func:`check_stateless`."""
    cls = plugin if isinstance(plugin, type) else type(plugin)
    if issubclass(cls, AerodynamicFidelity):
        return _aerodynamics(plugin, options, rotor, condition, simulation_steps)
    if issubclass(cls, StructuralSolver):
        if rotor is None:
            raise TypeError(f"{who(cls)}: check_stateless needs a rotor whose structure block fits its rotor_schema")
        return _structure(plugin, options, rotor, condition, n_station)
    if issubclass(cls, Identifier):
        return _identifier(plugin, options)
    if issubclass(cls, StabilityMethod):
        return _stability(plugin, options)
    raise TypeError(f"{cls!r} fills no rotorstab role")


def check_stateless(plugin: Plugin | type, options: dict | None = None, rotor: Rotor | None = None,
                    condition: OperatingCondition | None = None, *, n_station: int = 12,
                    simulation_steps: int = 3) -> None:
    """Every step's output is a function of its inputs alone, bit for bit, whatever ran before.

    Each step of the role (aerodynamics: ``steady`` and ``simulation`` with a
    few ``advance`` calls; structure: ``equilibrium`` and ``linearize``;
    identifier: ``design`` and ``identify``; stability: ``poles``) runs with
    inputs A, B, A on one instance and B, A on a fresh one; every output
    (variables, coordinates and attributes) must equal the first output of
    its inputs in every bit, and no step may change its inputs.  A cache is
    allowed only if keyed by everything the result depends on and if a hit
    gives bit for bit what a fresh computation gives; a warm start from an
    earlier call's result is not (Newton from two starts agrees only to the
    tolerance).  The aerodynamic inputs A and B are the blades at rest and
    deformed at one condition, the structural ones no loads and hover loads.

    Parameters
    ----------
    plugin : Plugin subclass or instance
        An instance is used as the first instance (with whatever it ran
        before); the fresh one is made from its class and options.
    options : dict, optional
        Options of the instances made from a class (defaults applied).
    rotor : Rotor, optional
        The rotor (required for structural solvers: its ``structure`` block
        must fit the solver's ``rotor_schema``); default :func:`example_rotor`.
    condition : OperatingCondition, optional
        Default :func:`example_condition` (6 deg collective, 1000 rpm).
    n_station : int
        Stations of the structural checks.
    simulation_steps : int
        ``advance`` calls of each aerodynamic simulation (time step: 5 deg of azimuth).
    """
    run_checks(stateless_checks(plugin, options, rotor, condition, n_station=n_station,
                                simulation_steps=simulation_steps))
