"""Conformance kit: checks that a plugin honours its role's contract.

In the spirit of scikit-learn's ``check_estimator``: a plugin package runs
these in its own tests::

    from rotorstab.testing import check_plugin

    def test_my_aero_conforms():
        check_plugin(MyAero)

Each check raises ``AssertionError`` with a message naming the plugin and the
broken rule.  ``check_plugin`` dispatches on the role; the role checks can be
called alone with chosen options, rotor and condition.  Structural solvers
need a rotor whose ``structure`` block matches their ``rotor_schema``.

:func:`check_stateless` (part of ``check_plugin``) holds every plugin to the
rule the step cache and every comparison of two runs rely on: a step's output
is a function of its inputs alone, bit for bit, whatever the instance ran
before; and a step does not change its inputs.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from typing import Any

import jsonschema
import numpy as np
import xarray as xr

from rotorstab.engine.results import check_attrs
from rotorstab.engine.schema import apply_defaults
from rotorstab.kinematics import OperatingCondition, SectionLoads, SectionMotion
from rotorstab.roles import (
    ROLES,
    AerodynamicFidelity,
    AeroSimulation,
    Identifier,
    Plugin,
    StabilityMethod,
    StructuralSolver,
)
from rotorstab.rotor import Rotor

__all__ = [
    "example_rotor",
    "example_condition",
    "check_plugin",
    "check_plugin_declaration",
    "check_aerodynamic_fidelity",
    "check_structural_solver",
    "check_identifier",
    "check_stability_method",
    "check_stateless",
]


def example_rotor(structure: dict | None = None) -> Rotor:
    """A small two-bladed hover rotor with Sharpe's Table 1 geometry (SI)."""
    data = {"name": "conformance rotor", "blades": 2, "hub_radius": 0.091, "blade_length": 0.87,
            "chord": 0.0864, "airfoil": "naca0012", "structure": structure or {}}
    return Rotor.from_dict(data)


def example_condition(collective_deg: float = 6.0) -> OperatingCondition:
    """Hover at 1000 rpm, sea level."""
    return OperatingCondition(rotor_speed=1000 * 2 * np.pi / 60, collective_pitch=np.radians(collective_deg))


def _who(plugin: Plugin | type) -> str:
    cls = plugin if isinstance(plugin, type) else type(plugin)
    return f"{getattr(cls, 'role', '?')} plugin {getattr(cls, 'name', cls.__qualname__)!r}"


def _instance(plugin: Plugin | type, options: dict | None) -> Plugin:
    if isinstance(plugin, Plugin):
        return plugin
    return plugin(**apply_defaults(plugin.options_schema, dict(options or {})))


def _check_dataset(ds: Any, who: str, what: str, variables: dict[str, tuple[str, ...]]) -> None:
    assert isinstance(ds, xr.Dataset), f"{who}: {what} must return an xarray.Dataset, got {type(ds).__name__}"
    for name, dims in variables.items():
        assert name in ds, f"{who}: {what} lacks the variable {name!r}"
        assert set(dims) <= set(ds[name].dims), f"{who}: {what}: {name!r} has dims {ds[name].dims}, needs {dims}"
    missing = check_attrs(ds)
    assert not missing, f"{who}: {what}: variables without 'units' and 'long_name': {missing}"
    for name in variables:
        values = ds[name].values
        if values.dtype.kind in "fc":
            assert np.all(np.isfinite(values)), f"{who}: {what}: {name!r} has non-finite values"


def check_plugin_declaration(cls: type[Plugin]) -> None:
    """Name, role, version and a valid options schema whose defaults construct the plugin."""
    who = _who(cls)
    assert isinstance(cls, type) and issubclass(cls, Plugin), f"{cls!r} is not a rotorstab Plugin subclass"
    assert getattr(cls, "role", None) in ROLES, f"{who}: role must be one of {list(ROLES)}"
    assert isinstance(getattr(cls, "name", None), str) and cls.name, f"{who}: declares no name"
    assert isinstance(cls.version, str) and cls.version, f"{who}: declares no version"
    schema = cls.options_schema
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema.get("type") == "object", f"{who}: options_schema must describe an object"
    defaults = apply_defaults(schema, {})
    jsonschema.validate(defaults, schema)
    cls(**defaults)


def check_aerodynamic_fidelity(plugin: AerodynamicFidelity | type, options: dict | None = None,
                               rotor: Rotor | None = None, condition: OperatingCondition | None = None,
                               rtol: float = 1e-6) -> None:
    """Stations, steady dataset, and a simulation that holds the steady loads when nothing moves."""
    aero = _instance(plugin, options)
    who = _who(aero)
    rotor = rotor or example_rotor()
    condition = condition or example_condition()
    r = np.asarray(aero.stations(rotor), dtype=float)
    assert r.ndim == 1 and r.size >= 2, f"{who}: stations must be a 1-D array of at least 2 radii"
    assert np.all(np.diff(r) > 0), f"{who}: stations must increase"
    assert r[0] >= 0 and r[-1] <= rotor.radius * (1 + 1e-12), f"{who}: stations must lie within the rotor"
    motion = SectionMotion.zeros(rotor.blades, r.size)
    steady = aero.steady(rotor, condition, motion)
    _check_dataset(steady, who, "steady()", {
        "force": ("station", "component"), "moment": ("station", "component"),
        "induced_velocity": ("station",), "angle_of_attack": ("station",),
        "thrust": (), "torque": (), "power": ()})
    assert steady.sizes["station"] == r.size, f"{who}: steady() has {steady.sizes['station']} stations, not {r.size}"
    assert float(steady["thrust"]) > 0, f"{who}: positive collective in hover must give positive thrust"
    dt = np.radians(5.0) / condition.rotor_speed
    sim = aero.simulation(rotor, condition, motion, dt)
    assert isinstance(sim, AeroSimulation), f"{who}: simulation() must return an object with advance(time, motion)"
    f0 = steady["force"].transpose("station", "component").values
    scale = np.max(np.abs(f0))
    for k in range(1, 4):
        loads = sim.advance(k * dt, motion)
        assert isinstance(loads, SectionLoads), f"{who}: advance() must return SectionLoads"
        assert loads.force.shape == (rotor.blades, r.size, 3), f"{who}: advance() loads have shape {loads.force.shape}"
        err = np.max(np.abs(loads.force - f0[None])) / scale
        assert err < 1e3 * rtol or err < 1e-3, (
            f"{who}: with the blades held at the steady state the loads drift from steady() by {err:.2e} (relative)")


def check_structural_solver(plugin: StructuralSolver | type, rotor: Rotor, options: dict | None = None,
                            condition: OperatingCondition | None = None, n_station: int = 12) -> None:
    """Equilibrium and modal datasets, symmetric positive mass, ordered positive frequencies, normalisation."""
    solver = _instance(plugin, options)
    who = _who(solver)
    jsonschema.validate(rotor.structure, solver.rotor_schema)
    condition = condition or example_condition()
    stations = np.linspace(rotor.root_cutout, rotor.radius, n_station + 1)[1:] - 0.5 * (
        rotor.radius - rotor.root_cutout) / n_station
    zero = SectionLoads.zeros(1, stations.size)
    eq = solver.equilibrium(rotor, condition, stations, zero)
    _check_dataset(eq, who, "equilibrium()", {"displacement": ("station", "component"),
                                              "rotation": ("station", "component")})
    modal = solver.linearize(rotor, condition, stations, zero)
    _check_dataset(modal, who, "linearize()", {
        "mass": ("mode", "mode_"), "damping": ("mode", "mode_"), "stiffness": ("mode", "mode_"),
        "frequency": ("mode",), "shape_displacement": ("mode", "station", "component"),
        "shape_rotation": ("mode", "station", "component"),
        "load_projection_force": ("mode", "station", "component"),
        "load_projection_moment": ("mode", "station", "component"),
        "steady_displacement": ("station", "component"), "steady_rotation": ("station", "component")})
    M = modal["mass"].values
    assert np.allclose(M, M.T, rtol=1e-8, atol=1e-12 * np.abs(M).max()), f"{who}: modal mass is not symmetric"
    assert np.all(np.linalg.eigvalsh(0.5 * (M + M.T)) > 0), f"{who}: modal mass is not positive definite"
    freq = modal["frequency"].values
    assert np.all(freq > 0) and np.all(np.diff(freq) >= -1e-9 * freq.max()), f"{who}: frequencies must be >0, ordered"
    peak = np.maximum(np.abs(modal["shape_displacement"]).max(("station", "component")).values / rotor.radius,
                      np.abs(modal["shape_rotation"]).max(("station", "component")).values)
    assert np.allclose(peak, 1.0, rtol=1e-6), (
        f"{who}: modes must be normalised to max(|u|/R, |phi|) = 1, got {peak}")


def check_identifier(plugin: Identifier | type, options: dict | None = None, rtol: float = 0.02) -> None:
    """Design a run set, feed it a static linear system f = K q, and get A0 ~ K back."""
    ident = _instance(plugin, options)
    who = _who(ident)
    coords = ["flap1_collective", "lag1_collective"]
    condition = example_condition()
    dt = np.radians(5.0) / condition.rotor_speed
    inputs = ident.design(coords, dt, condition)
    _check_dataset(inputs, who, "design()", {"q": ("run", "time", "coordinate"),
                                             "q_dot": ("run", "time", "coordinate"),
                                             "q_ddot": ("run", "time", "coordinate")})
    assert "purpose" in inputs.coords, f"{who}: design() needs a 'purpose' coordinate on 'run'"
    t = inputs["time"].values
    assert np.allclose(np.diff(t), dt, rtol=1e-6), f"{who}: design() must sample at the given time step"
    K = np.array([[-3.0, 0.5], [0.2, -1.5]])
    q = inputs["q"].transpose("run", "time", "coordinate").values
    force = np.einsum("oc,rtc->rto", K, q)
    forces = xr.Dataset({"force": (("run", "time", "output"), force, {"units": "N m", "long_name": "force"})},
                        coords={"run": inputs["run"], "time": inputs["time"], "output": ("output", coords)})
    out = ident.identify(inputs, forces)
    _check_dataset(out, who, "identify()", {"A2": ("output", "coordinate"), "A1": ("output", "coordinate"),
                                            "A0": ("output", "coordinate"), "A": (), "B": (), "C": ()})
    # A static system: H(s) = K for all s; the whole RMA must reproduce it at low frequency.
    A0 = out["A0"].sel(output=coords, coordinate=coords).values
    A, B, C = out["A"].values, out["B"].values, out["C"].values
    static = A0 - (C @ np.linalg.solve(A, B) if A.size else 0.0)
    assert np.allclose(static, K, rtol=rtol, atol=rtol * np.abs(K).max()), (
        f"{who}: identified static gain {static.round(4).tolist()} differs from the true K {K.tolist()}")


def check_stability_method(plugin: StabilityMethod | type, options: dict | None = None) -> None:
    """Poles of a known 2-dof system with a known one-state aerodynamic model, against the direct eigenvalues."""
    method = _instance(plugin, options)
    who = _who(method)
    coords = ["flap1_collective", "lag1_collective"]
    M = np.diag([1.0, 2.0])
    C = np.diag([0.2, 0.1])
    K = np.diag([(2 * np.pi * 5) ** 2, 2 * (2 * np.pi * 23) ** 2])
    A2 = np.zeros((2, 2))
    A1 = np.array([[-1.0, 0.0], [0.0, -0.5]])
    A0 = np.array([[-20.0, 5.0], [0.0, -10.0]])
    A = np.array([[-40.0]])
    B = np.array([[1.0, 0.0]])
    Cr = np.array([[30.0], [0.0]])
    cdims = {"coordinate": coords, "coordinate_": coords}
    structure = xr.Dataset({v: (("coordinate", "coordinate_"), X, {"units": "1", "long_name": v})
                            for v, X in (("mass", M), ("damping", C), ("stiffness", K))}, coords=cdims)
    aero = xr.Dataset(
        {"A2": (("output", "coordinate"), A2), "A1": (("output", "coordinate"), A1),
         "A0": (("output", "coordinate"), A0), "A": (("lag", "lag_"), A), "B": (("lag", "coordinate"), B),
         "C": (("output", "lag"), Cr)},
        coords={"output": coords, "coordinate": coords, "lag": [0], "lag_": [0]})
    out = method.poles(structure, aero)
    _check_dataset(out, who, "poles()", {v: ("pole",) for v in
                                         ("eigenvalue_real", "eigenvalue_imag", "decay_rate", "damping_ratio",
                                          "frequency")})
    assert "mode_label" in out, f"{who}: poles() lacks 'mode_label'"
    # Independent assembly of Eq. (11): state [q, q', zeta].
    Mi = np.linalg.inv(M - A2)
    S = np.block([[np.zeros((2, 2)), np.eye(2), np.zeros((2, 1))],
                  [-Mi @ (K - A0), -Mi @ (C - A1), Mi @ Cr],
                  [B, np.zeros((1, 2)), A]])
    ref = np.linalg.eigvals(S)
    ref = ref[ref.imag >= -1e-9]
    got = out["eigenvalue_real"].values + 1j * out["eigenvalue_imag"].values
    got = got[np.isfinite(got)]
    for lam in ref:
        err = np.min(np.abs(got - lam)) / abs(lam)
        assert err < 1e-6, f"{who}: pole {lam:.6g} of Eq. (11) not found (closest relative error {err:.2e})"
    assert np.allclose(out["decay_rate"].values, -out["eigenvalue_real"].values, equal_nan=True), (
        f"{who}: decay_rate must be -Re(lambda)")


# -- statelessness ----------------------------------------------------------------------------------

def _difference(a: Any, b: Any, path: str = "") -> str | None:
    """Where ``a`` and ``b`` differ in any bit (None if nowhere): datasets, arrays, loads, mappings, numbers."""
    where = path or "the output"
    if isinstance(a, xr.Dataset) or isinstance(b, xr.Dataset):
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
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return f"{where}: a {type(a).__name__} against a {type(b).__name__}"
        for f in dataclasses.fields(a):
            diff = _difference(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}" if path else f.name)
            if diff:
                return diff
        return None
    if isinstance(a, dict) or isinstance(b, dict):
        if not (isinstance(a, dict) and isinstance(b, dict)) or set(a) != set(b):
            return f"{where}: keys {sorted(map(str, a))} against {sorted(map(str, b))}"
        for k in a:
            diff = _difference(a[k], b[k], f"{path}[{k!r}]")
            if diff:
                return diff
        return None
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f"{where}: {len(a)} items against {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            diff = _difference(x, y, f"{path}[{i}]")
            if diff:
                return diff
        return None
    x, y = np.asarray(a), np.asarray(b)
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


def _check_history(who: str, what: str, make: Callable[[], Plugin], inputs: dict[str, tuple],
                   call: Callable[..., Any]) -> None:
    """Inputs A, B, A on one instance and B, A on a fresh one: each output bit for bit the same every time.

    ``inputs`` has two entries ``{name: arguments}``; ``call(plugin, *arguments)``
    runs the step.  The arguments must also come out of every call unchanged.
    """
    (name_a, a), (name_b, b) = inputs.items()

    def run(plugin: Plugin, args: tuple, label: str) -> Any:
        before = copy.deepcopy(args)
        out = call(plugin, *args)
        changed = _difference(before, args, "")
        assert changed is None, f"{who}: {what} changed its input ({label}): {changed}"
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
        assert diff is None, (f"{who}: {what} depends on the call history, the output must be a function of "
                              f"the inputs alone: {label}: {diff}")


def _factory(plugin: Plugin | type, options: dict | None) -> Callable[[], Plugin]:
    """Fresh instances: of the class with ``options``, or of an instance's class with its options."""
    if isinstance(plugin, Plugin):
        cls, opts = type(plugin), dict(plugin.options)
        return lambda: cls(**copy.deepcopy(opts))
    return lambda: _instance(plugin, options)


def _deformation(rotor: Rotor, r: np.ndarray, twist_deg: float = 0.3, flap: float = 0.005) -> SectionMotion:
    """A small steady deformation of every blade: nose-up twist and flap bending growing to the tip."""
    s = np.clip((r - rotor.hub_radius) / rotor.blade_length, 0.0, 1.0)
    disp = np.zeros((rotor.blades, r.size, 3))
    rot = np.zeros((rotor.blades, r.size, 3))
    disp[..., 2] = flap * rotor.blade_length * s**2
    rot[..., 1] = -2.0 * flap * s  # the flap slope, with the rotorstab sign of the flap rotation
    rot[..., 0] = np.radians(twist_deg) * s
    return SectionMotion(disp, rot)


def _stateless_aerodynamics(plugin: AerodynamicFidelity | type, options: dict | None, rotor: Rotor | None,
                            condition: OperatingCondition | None, steps: int) -> None:
    make = _factory(plugin, options)
    probe = make()
    who = _who(probe)
    rotor = rotor or example_rotor()
    condition = condition or example_condition()
    r = np.asarray(probe.stations(rotor), dtype=float)
    rest = SectionMotion.zeros(rotor.blades, r.size)
    bent = _deformation(rotor, r)
    # both at one condition: a plugin that reuses what it computed for one deformation (a wake, an
    # inflow, a start) for the next at the same condition is what this has to catch
    inputs = {"input A (blades at rest)": (rotor, condition, rest),
              "input B (blades deformed)": (rotor, condition, bent)}
    _check_history(who, "steady()", make, inputs, lambda p, *args: p.steady(*args))
    dt = np.radians(5.0) / condition.rotor_speed
    w = 0.5 * condition.rotor_speed  # the twist oscillates at half the rotor frequency (rad/s)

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

    _check_history(who, "simulation() and advance()", make, inputs, simulate)


def _example_loads(rotor: Rotor, condition: OperatingCondition, stations: np.ndarray) -> SectionLoads:
    """Hover-like section loads: lift of a section at cl = 0.3, drag at cd = 0.01 (N/m), no moment."""
    q = 0.5 * condition.air_density * (condition.rotor_speed * stations) ** 2 * np.asarray(rotor.chord(stations))
    force = np.zeros((1, stations.size, 3))
    force[0, :, 2] = 0.3 * q
    force[0, :, 1] = -0.01 * q
    return SectionLoads(force, np.zeros_like(force))


def _stateless_structure(plugin: StructuralSolver | type, options: dict | None, rotor: Rotor,
                         condition: OperatingCondition | None, n_station: int) -> None:
    make = _factory(plugin, options)
    who = _who(plugin)
    condition = condition or example_condition()
    stations = np.linspace(rotor.root_cutout, rotor.radius, n_station + 1)[1:] - 0.5 * (
        rotor.radius - rotor.root_cutout) / n_station
    inputs = {"input A (no loads)": (rotor, condition, stations, SectionLoads.zeros(1, stations.size)),
              "input B (hover loads)": (rotor, condition, stations, _example_loads(rotor, condition, stations))}
    _check_history(who, "equilibrium()", make, inputs, lambda p, *args: p.equilibrium(*args))
    _check_history(who, "linearize()", make, inputs, lambda p, *args: p.linearize(*args))


def _static_forces(inputs: xr.Dataset, coords: list[str], K: np.ndarray) -> xr.Dataset:
    q = inputs["q"].transpose("run", "time", "coordinate").values
    force = np.einsum("oc,rtc->rto", K, q)
    return xr.Dataset({"force": (("run", "time", "output"), force, {"units": "N m", "long_name": "force"})},
                      coords={"run": inputs["run"], "time": inputs["time"], "output": ("output", coords)})


def _stateless_identifier(plugin: Identifier | type, options: dict | None) -> None:
    make = _factory(plugin, options)
    who = _who(plugin)
    coords = ["flap1_collective", "lag1_collective"]
    condition = example_condition()
    dt = np.radians(5.0) / condition.rotor_speed
    _check_history(who, "design()", make,
                   {"input A": (coords, dt, condition), "input B": (coords[:1], dt, example_condition(9.0))},
                   lambda p, *args: p.design(*args))
    design = make().design(coords, dt, condition)
    forces_a = _static_forces(design, coords, np.array([[-3.0, 0.5], [0.2, -1.5]]))
    forces_b = _static_forces(design, coords, np.array([[-1.0, 0.0], [0.7, -4.0]]))
    _check_history(who, "identify()", make, {"input A": (design, forces_a), "input B": (design, forces_b)},
                   lambda p, *args: p.identify(*args))


def _two_dof_system(stiffness_scale: float, coupling: float) -> tuple[xr.Dataset, xr.Dataset]:
    """The 2-dof system of :func:`check_stability_method`, stiffness and aerodynamic coupling varied."""
    coords = ["flap1_collective", "lag1_collective"]
    K = stiffness_scale * np.diag([(2 * np.pi * 5) ** 2, 2 * (2 * np.pi * 23) ** 2])
    cdims = {"coordinate": coords, "coordinate_": coords}
    structure = xr.Dataset({v: (("coordinate", "coordinate_"), X, {"units": "1", "long_name": v})
                            for v, X in (("mass", np.diag([1.0, 2.0])), ("damping", np.diag([0.2, 0.1])),
                                         ("stiffness", K))}, coords=cdims)
    aero = xr.Dataset(
        {"A2": (("output", "coordinate"), np.zeros((2, 2))),
         "A1": (("output", "coordinate"), np.array([[-1.0, 0.0], [0.0, -0.5]])),
         "A0": (("output", "coordinate"), np.array([[-20.0, coupling], [0.0, -10.0]])),
         "A": (("lag", "lag_"), np.array([[-40.0]])), "B": (("lag", "coordinate"), np.array([[1.0, 0.0]])),
         "C": (("output", "lag"), np.array([[30.0], [0.0]]))},
        coords={"output": coords, "coordinate": coords, "lag": [0], "lag_": [0]})
    return structure, aero


def _stateless_stability(plugin: StabilityMethod | type, options: dict | None) -> None:
    _check_history(_who(plugin), "poles()", _factory(plugin, options),
                   {"input A": _two_dof_system(1.0, 5.0), "input B": _two_dof_system(1.3, -8.0)},
                   lambda p, *args: p.poles(*args))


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
    cls = plugin if isinstance(plugin, type) else type(plugin)
    if issubclass(cls, AerodynamicFidelity):
        _stateless_aerodynamics(plugin, options, rotor, condition, simulation_steps)
    elif issubclass(cls, StructuralSolver):
        if rotor is None:
            raise TypeError(f"{_who(cls)}: check_stateless needs a rotor whose structure block fits its rotor_schema")
        _stateless_structure(plugin, options, rotor, condition, n_station)
    elif issubclass(cls, Identifier):
        _stateless_identifier(plugin, options)
    elif issubclass(cls, StabilityMethod):
        _stateless_stability(plugin, options)
    else:
        raise TypeError(f"{cls!r} fills no rotorstab role")


def check_plugin(cls: type[Plugin], *, options: dict | None = None, rotor: Rotor | None = None) -> None:
    """Run every check of the plugin's role (structural solvers need ``rotor``), then :func:`check_stateless`."""
    check_plugin_declaration(cls)
    if issubclass(cls, AerodynamicFidelity):
        check_aerodynamic_fidelity(cls, options, rotor)
    elif issubclass(cls, StructuralSolver):
        if rotor is None:
            raise TypeError(f"{_who(cls)}: check_plugin needs a rotor whose structure block fits its rotor_schema")
        check_structural_solver(cls, rotor, options)
    elif issubclass(cls, Identifier):
        check_identifier(cls, options)
    elif issubclass(cls, StabilityMethod):
        check_stability_method(cls, options)
    check_stateless(cls, options, rotor)
