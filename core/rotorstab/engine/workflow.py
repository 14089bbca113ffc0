"""Declarative study files: schema, loading, validation, sweep expansion.

A workflow is a YAML file (``docs/workflow.md`` has a full annotated
example).  Loading it checks everything a run needs before any computation:
the schema, the physical ranges, the rotor file, the plugins named for each
role and their options.  Every problem is reported as one
:class:`~rotorstab.errors.InputError` naming the file, the key path and the
line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotorstab.airfoil import load_polar, resolve_airfoil
from rotorstab.engine import yamlio
from rotorstab.engine.registry import Registry, get_registry
from rotorstab.engine.schema import apply_defaults, check_finite, did_you_mean, line_of, validate
from rotorstab.errors import InputError
from rotorstab.kinematics import OperatingCondition
from rotorstab.roles import ROLES
from rotorstab.rotor import ROTOR_SCHEMA, Rotor

__all__ = ["WORKFLOW_SCHEMA", "CONDITION_UNITS", "Workflow", "Case", "load_workflow", "case_label",
           "MANY_CASES", "MAX_CASES"]

#: Above this many cases a workflow loads with a warning: each case is a whole trim-to-stability chain.
MANY_CASES = 1000
#: More cases than this are refused: the sweep is surely a typo (a step too small), and the cases alone would
#: fill the memory before the first one ran.
MAX_CASES = 1_000_000

#: Operating parameters as typed in a workflow: name -> (unit typed, factor to SI).
CONDITION_UNITS: dict[str, tuple[str, float]] = {
    "rotor_speed": ("rpm", 2 * math.pi / 60),
    "collective_pitch": ("degree", math.pi / 180),
    "air_density": ("kg/m^3", 1.0),
    "speed_of_sound": ("m/s", 1.0),
    "kinematic_viscosity": ("m^2/s", 1.0),
    "climb_speed": ("m/s", 1.0),
}

_CONDITION = {
    "type": "object",
    "additionalProperties": False,
    "required": ["rotor_speed"],
    "properties": {
        "rotor_speed": {"type": "number", "exclusiveMinimum": 0, "maximum": 100000,
                        "description": "rotor speed (rpm)"},
        "collective_pitch": {"type": "number", "minimum": -90, "maximum": 90, "default": 0.0,
                             "description": "collective pitch at the pitch bearing (degree)"},
        "air_density": {"type": "number", "exclusiveMinimum": 0, "default": 1.225,
                        "description": "air density (kg/m^3)"},
        "speed_of_sound": {"type": "number", "exclusiveMinimum": 0, "default": 340.3,
                           "description": "speed of sound (m/s)"},
        "kinematic_viscosity": {"type": "number", "exclusiveMinimum": 0, "default": 1.46e-5,
                                "description": "kinematic viscosity (m^2/s)"},
        "climb_speed": {"type": "number", "default": 0.0, "description": "axial climb speed (m/s)"},
    },
}

_NUMBER_LIST = {"type": "array", "items": {"type": "number"}, "minItems": 1}

_SWEEP = {
    "type": "object",
    "additionalProperties": False,
    "required": ["parameter"],
    "properties": {
        "parameter": {"type": "string", "enum": list(CONDITION_UNITS),
                      "description": "operating parameter swept (units as in 'condition')"},
        "values": {**_NUMBER_LIST, "description": "values of the parameter, in its workflow unit"},
        "start": {"type": "number"},
        "stop": {"type": "number"},
        "step": {"type": "number", "exclusiveMinimum": 0},
    },
}


def _model(role: str) -> dict:
    return {
        "type": "object",
        "required": ["plugin"],
        "properties": {"plugin": {"type": "string", "description": f"name of the {role} plugin"}},
        "description": f"the {role} plugin and its options (every other key is a plugin option)",
    }


WORKFLOW_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["rotor", "condition", "models"],
    "properties": {
        "name": {"type": "string", "description": "study name"},
        "description": {"type": "string"},
        "rotor": {"oneOf": [{"type": "string"}, {"type": "object"}],
                  "description": "path to a rotor file (relative to this file) or an inline rotor"},
        "condition": _CONDITION,
        "sweep": _SWEEP,
        "models": {
            "type": "object",
            "additionalProperties": False,
            "required": list(ROLES),
            "properties": {role: _model(role) for role in ROLES},
        },
        "trim": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "tolerance": {"type": "number", "exclusiveMinimum": 0, "default": 1e-6,
                              "description": "convergence on max |du|/R + max |dphi| between iterations"},
                "max_iterations": {"type": "integer", "minimum": 1, "default": 50},
                "relaxation": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 1.0,
                               "description": "under-relaxation of the deformation update"},
            },
            "default": {},
        },
        "identification": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "azimuth_step": {"type": "number", "exclusiveMinimum": 0, "maximum": 30, "default": 5.0,
                                 "description": "time step of the time marching, as rotor azimuth (degree)"},
                "modes": {"type": "array", "items": {"type": "string"}, "minItems": 1,
                          "description": "structural modes kept and excited (default: all the solver gives)"},
            },
            "default": {},
        },
        "execution": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "workers": {"type": "integer", "minimum": 0,
                            "description": "local worker processes (0: run in this process)"},
                "scheduler": {"type": "string", "description": "address of a dask.distributed scheduler"},
                "seed": {"type": "integer", "minimum": 0, "default": 0,
                         "description": "seed of every random number used"},
            },
            "default": {},
        },
        "output": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "directory": {"type": "string", "description": "output directory (relative to this file)"},
                "plots": {"type": "boolean", "default": True},
            },
            "default": {},
        },
    },
}


@dataclass(frozen=True)
class Case:
    """One case of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep.
    label : str
        File-system safe name, e.g. ``collective_pitch_6``.
    parameter : str
        Swept parameter name ('' without a sweep).
    value : float
        Its value in the workflow unit (degree for pitch, rpm for speed).
    condition : OperatingCondition
        The operating condition of the case (SI).
    """

    index: int
    label: str
    parameter: str
    value: float
    condition: OperatingCondition


@dataclass
class Workflow:
    """A validated workflow."""

    path: Path
    text: str
    data: dict
    rotor: Rotor
    rotor_source: str
    condition: OperatingCondition
    cases: list[Case]
    models: dict[str, tuple[str, dict]]
    plugin_versions: dict[str, str]
    trim: dict
    identification: dict
    execution: dict
    output: dict
    name: str = "study"
    lines: dict = field(default_factory=dict, repr=False)
    #: Problems worth saying that do not stop a run (``FILE:LINE: KEY: what``), e.g. a very large sweep.
    warnings: list[str] = field(default_factory=list)

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    @property
    def sweep_parameter(self) -> str:
        return self.cases[0].parameter or "collective_pitch"

    @property
    def seed(self) -> int:
        return int(self.execution.get("seed", 0))

    def output_directory(self) -> Path:
        directory = self.output.get("directory")
        if directory:
            return (self.path.parent / directory).resolve()
        return Path.cwd() / "results" / self.name


def _condition(data: dict) -> OperatingCondition:
    return OperatingCondition(**{k: float(v) * CONDITION_UNITS[k][1] for k, v in data.items()})


def _sweep_values(sweep: dict, file: str, lines: dict) -> list[float]:
    has_values = "values" in sweep
    has_range = any(k in sweep for k in ("start", "stop", "step"))
    where = line_of(lines, ("sweep",))
    if has_values and has_range:
        raise InputError(file, "sweep", "give either 'values' or 'start'/'stop'/'step', not both", where)
    if has_values:
        return [float(v) for v in sweep["values"]]
    missing = [k for k in ("start", "stop", "step") if k not in sweep]
    if missing:
        raise InputError(file, f"sweep.{missing[0]}",
                         "missing; a sweep needs 'values' or all of 'start', 'stop', 'step'", where)
    start, stop, step = (float(sweep[k]) for k in ("start", "stop", "step"))
    if stop < start:
        raise InputError(file, "sweep.stop", f"must be >= start ({start:g}); the sweep is empty",
                         line_of(lines, ("sweep", "stop")))
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_CASES:  # before the list is built: a step of 1e-12 would fill the memory
        raise InputError(file, "sweep.step", f"start {start:g}, stop {stop:g}, step {step:g} give {n} cases, more "
                         f"than the {MAX_CASES} a study may have; use a larger step",
                         line_of(lines, ("sweep", "step")))
    return [round(start + i * step, 12) for i in range(n)]


def case_label(parameter: str, value: float) -> str:
    """The case (and case folder) name of a swept value: ``collective_pitch_6``, ``collective_pitch_m2.5``.

    Six significant digits (``%g``) name ordinary values as they were always
    named, so earlier results stay resumable; a value they would round (e.g.
    1.0000001) is written out exactly, in the shortest form that reads back
    as the same float, so distinct values never share a folder.  The name
    depends on the value alone, not on the other values of the sweep: adding
    a value never renames, and so never recomputes, an existing case.
    """
    text = f"{value:g}"
    if float(text) != value:
        text = repr(float(value))
    return f"{parameter}_{text.replace('-', 'm')}" if parameter else "case"


def _check_parameter_range(parameter: str, sweep: dict, values: list[float], file: str, lines: dict) -> None:
    spec = _CONDITION["properties"][parameter]
    for i, v in enumerate(values):
        bad = ("minimum" in spec and v < spec["minimum"]) or ("maximum" in spec and v > spec["maximum"]) or (
            "exclusiveMinimum" in spec and v <= spec["exclusiveMinimum"])
        if bad:
            lo = spec.get("minimum", spec.get("exclusiveMinimum"))
            hi = spec.get("maximum")
            rng = f"within [{lo}, {hi}]" if hi is not None else f"> {lo}"
            raise InputError(file, f"sweep.values[{i}]" if "values" in sweep else "sweep",
                             f"{parameter} = {v:g} {CONDITION_UNITS[parameter][0]} is not physical; "
                             f"expected {rng}", line_of(lines, ("sweep", "values", i)))


@dataclass(frozen=True)
class _RotorSource:
    """Where a rotor came from, for messages about its ``structure`` block."""

    description: str
    file: str
    lines: dict
    prefix: tuple


def load_rotor(spec: str | dict, file: str, lines: dict, base: Path) -> tuple[Rotor, _RotorSource]:
    """Load and validate the rotor given in a workflow (path or inline)."""
    if isinstance(spec, str):
        path = (base / spec).resolve()
        if not path.is_file():
            raise InputError(file, "rotor", f"rotor file '{spec}' not found (looked for {path})",
                             line_of(lines, ("rotor",)))
        data, rlines, _ = yamlio.load(path)
        rfile, rprefix, source, rbase, relative_to = str(path), (), str(path), path.parent, "the rotor file"
        check_finite(data, rfile, rlines)  # an inline rotor was checked with its workflow
    else:
        data, rlines, rfile, rprefix, source = spec, lines, file, ("rotor",), "inline"
        rbase, relative_to = base, "the workflow file"
    validate(data, ROTOR_SCHEMA, rfile, rlines, rprefix)
    try:
        rotor = Rotor.from_dict(data)
    except ValueError as exc:
        raise InputError(rfile, ".".join(rprefix), str(exc), line_of(rlines, rprefix)) from None
    if rotor.root_cutout >= rotor.radius:
        raise InputError(rfile, ".".join(rprefix + ("root_cutout",)), "must be below the rotor radius",
                         line_of(rlines, rprefix + ("root_cutout",)))
    # The polar file is found, and read, now: relative to the rotor file, not to wherever the run starts; the
    # rotor's data (and so its hash) keeps the path as written.
    akey, aline = ".".join(rprefix + ("airfoil",)), line_of(rlines, rprefix + ("airfoil",))
    try:
        airfoil = resolve_airfoil(rotor.airfoil, rbase)
        load_polar(airfoil)
    except FileNotFoundError as exc:
        raise InputError(rfile, akey, f"{exc}; a relative path is relative to {relative_to}", aline) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(rfile, akey, f"cannot read the polar {airfoil}: {exc}", aline) from None
    rotor = dataclasses.replace(rotor, airfoil=airfoil)
    return rotor, _RotorSource(source, rfile, rlines, rprefix)


def _models(data: dict, registry: Registry, file: str,
            lines: dict) -> tuple[dict[str, tuple[str, dict]], dict[str, str]]:
    """``role -> (plugin name, options)`` and ``role -> plugin version``: names, then options by the plugin's schema.

    The options are complete (:meth:`~rotorstab.roles.Plugin.complete_options`):
    what the plugin is made with and what enters the cache keys are the same.
    A plugin with a ``seed`` option not given gets the study's seed.
    """
    models: dict[str, tuple[str, dict]] = {}
    versions: dict[str, str] = {}
    for role in ROLES:
        spec = dict(data["models"][role])
        name = spec.pop("plugin")
        known = registry.names(role)
        if name not in known:
            msg = f"unknown {role} plugin '{name}'{did_you_mean(name, known)}; known: {', '.join(known) or 'none'}"
            problems = [str(p) for p in registry.problems]
            if problems:
                msg += "; plugins that failed to load: " + "; ".join(problems)
            raise InputError(file, f"models.{role}.plugin", msg, line_of(lines, ("models", role, "plugin")))
        info = registry.info(role, name)
        validate(spec, info.cls.options_schema, file, lines, ("models", role))
        if "seed" in info.cls.options_schema.get("properties", {}) and "seed" not in spec:
            spec["seed"] = int(data["execution"].get("seed", 0))  # one seed for every random number of a study
        models[role] = (name, info.cls.complete_options(spec))
        versions[role] = info.version
    return models, versions


def _cases(data: dict, condition: OperatingCondition, file: str, lines: dict) -> tuple[list[Case], list[str]]:
    """The cases of the sweep (one case without a sweep) and the warnings about them."""
    warnings: list[str] = []
    if "sweep" not in data:
        value = float(data["condition"].get("collective_pitch", 0.0))
        return [Case(0, case_label("collective_pitch", value), "collective_pitch", value, condition)], warnings
    sweep = data["sweep"]
    parameter = sweep["parameter"]
    values = _sweep_values(sweep, file, lines)
    _check_parameter_range(parameter, sweep, values, file, lines)
    if len(set(values)) != len(values):
        if "values" in sweep:
            raise InputError(file, "sweep.values", "values repeat; each case must be distinct",
                             line_of(lines, ("sweep", "values")))
        raise InputError(file, "sweep.step", "too small: start + k step repeats values once rounded to 12 "
                         "decimals; use a larger step", line_of(lines, ("sweep", "step")))
    if len(values) > MANY_CASES:
        key = "sweep.values" if "values" in sweep else "sweep.step"
        line = line_of(lines, tuple(key.split(".")))
        warnings.append(f"{file}:{line}: {key}: {len(values)} cases, more than {MANY_CASES}: each case is a "
                        "whole trim, identification and stability chain; is that the sweep you meant?")
    factor = CONDITION_UNITS[parameter][1]
    cases = [Case(i, case_label(parameter, v), parameter, v, condition.with_(**{parameter: v * factor}))
             for i, v in enumerate(values)]
    return cases, warnings


def load_workflow(path: str | Path, registry: Registry | None = None, overrides: dict | None = None) -> Workflow:
    """Load, validate and expand a workflow file.

    Parameters
    ----------
    path : str or Path
        The workflow YAML file.
    registry : Registry, optional
        Plugin registry (default: the installed plugins).
    overrides : dict, optional
        Top-level sections to merge over the file's (e.g. ``{"execution": {"workers": 1}}``).

    Raises
    ------
    InputError
        For any problem, naming the file, key and line.
    """
    file = str(path)
    data, lines, text = yamlio.load(path)
    if not isinstance(data, dict):
        raise InputError(file, "", "a workflow file must be a mapping of sections (rotor, condition, models, ...)")
    for section, values in (overrides or {}).items():
        data.setdefault(section, {}).update(values)
    check_finite(data, file, lines)  # before the schema: NaN passes every bound of it
    validate(data, WORKFLOW_SCHEMA, file, lines)
    data = apply_defaults(WORKFLOW_SCHEMA, data)
    base = Path(path).resolve().parent
    registry = registry or get_registry()

    rotor, source = load_rotor(data["rotor"], file, lines, base)

    models, versions = _models(data, registry, file, lines)

    # The structural block of the rotor belongs to the structural solver.
    struct_cls = registry.info("structure", models["structure"][0]).cls
    validate(rotor.structure, struct_cls.rotor_schema, source.file, source.lines, source.prefix + ("structure",))

    condition = _condition(data["condition"])
    cases, warnings = _cases(data, condition, file, lines)

    modes = data["identification"].get("modes")
    if modes is not None and len(set(modes)) != len(modes):
        raise InputError(file, "identification.modes", "modes repeat", line_of(lines, ("identification", "modes")))

    name = data.get("name") or Path(path).stem
    return Workflow(
        path=Path(path).resolve(), text=text, data=data, rotor=rotor, rotor_source=source.description,
        condition=condition, cases=cases, models=models, plugin_versions=versions, trim=data["trim"],
        identification=data["identification"], execution=data["execution"], output=data["output"],
        name=name, lines=lines, warnings=warnings,
    )
