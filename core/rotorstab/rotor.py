"""The rotor model: geometry every role shares, plus role-specific tables.

A rotor is described by a YAML rotor file (``docs/rotor.md``) or inline in a
workflow.  The core owns the geometry and the aerodynamic description of the
blade (what every aerodynamic fidelity needs); the ``structure`` block is
validated by the chosen structural solver against its own ``rotor_schema``.
Angles are typed in degrees and converted to radians here; all attributes of
:class:`Rotor` are SI.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["ANALYTIC_AIRFOIL_SCHEMA", "Rotor", "SpanwiseTable", "ROTOR_SCHEMA", "rotor_hash",
           "spanwise_table_schema"]


def spanwise_table_schema(unit: str, description: str = "", positive: bool = False) -> dict[str, Any]:
    """JSON Schema of a spanwise quantity: a constant, or ``{r | r_over_R: [...], values: [...]}``.

    Parameters
    ----------
    unit : str
        Unit of the values (for the description).
    description : str
        What the quantity is.
    positive : bool
        Whether the values must be > 0.
    """
    scalar: dict[str, Any] = {"type": "number"}
    values: dict[str, Any] = {"type": "number"}
    if positive:
        scalar["exclusiveMinimum"] = 0
        values["exclusiveMinimum"] = 0
    what = f"{description} ({unit})" if description else unit
    return {
        "description": f"{what}; a constant or a spanwise table",
        "oneOf": [
            scalar,
            {
                "type": "object",
                "additionalProperties": False,
                "required": ["values"],
                "properties": {
                    "r": {"type": "array", "items": {"type": "number"}, "minItems": 2,
                          "description": "radial positions (m, from the shaft axis)"},
                    "r_over_R": {"type": "array", "items": {"type": "number"}, "minItems": 2,
                                 "description": "radial positions as r/R"},
                    "values": {"type": "array", "items": values, "minItems": 2},
                },
            },
        ],
    }


#: The ``airfoil:`` mapping of an analytic airfoil (:func:`rotorstab.airfoil.analytic_polar`, docs/airfoil.md).
ANALYTIC_AIRFOIL_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["lift_slope", "cd0"],
    "properties": {
        "lift_slope": {"type": "number", "exclusiveMinimum": 0,
                       "description": "lift-curve slope (1/rad)"},
        "cd0": {"type": "number", "minimum": 0, "description": "drag coefficient"},
        "cm0": {"type": "number", "description": "quarter-chord pitching-moment coefficient, nose up positive"},
        # |alpha0| < 90 keeps Polar.alpha0 (the rising zero of cl nearest 0) on alpha0, not on the flat plate's zero.
        "alpha0": {"type": "number", "exclusiveMinimum": -90, "exclusiveMaximum": 90,
                   "description": "zero-lift angle of attack (degree)"},
        "stall_angle": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 90,
                        "description": "stall angle from alpha0 (degree); absent: linear lift at every angle"},
        "name": {"type": "string", "description": "label of the airfoil"},
    },
}

ROTOR_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["blades", "hub_radius", "blade_length", "chord", "airfoil"],
    "properties": {
        "name": {"type": "string"},
        "description": {"type": "string"},
        "blades": {"type": "integer", "minimum": 1, "maximum": 12,
                   "description": "number of blades"},
        "hub_radius": {"type": "number", "minimum": 0,
                       "description": "radius of the blade root / pitch bearing (m)"},
        "blade_length": {"type": "number", "exclusiveMinimum": 0,
                         "description": "blade length from the root to the tip (m)"},
        "precone": {"type": "number", "minimum": -20, "maximum": 20,
                    "description": "precone angle (degree), tip up positive"},
        "droop": {"type": "number", "minimum": -20, "maximum": 20,
                  "description": "droop outboard of the pitch bearing (degree), tip down positive"},
        "chord": spanwise_table_schema("m", "chord", positive=True),
        "twist": spanwise_table_schema("degree", "built-in twist, nose up positive"),
        "pitch_axis": {"type": "number", "minimum": 0, "maximum": 1,
                       "description": "chordwise position of the pitch axis, fraction of chord from the leading edge"},
        "airfoil": {
            "description": "airfoil name shipped with rotorstab (e.g. naca0012), a path to a polar file, "
                           "or the parameters of an analytic airfoil",
            "oneOf": [
                {"type": "string"},
                ANALYTIC_AIRFOIL_SCHEMA,
            ],
        },
        "root_cutout": {"type": "number", "minimum": 0,
                        "description": "radius where the lifting blade begins (m); default hub_radius"},
        "structure": {"type": "object",
                      "description": "structural data, validated by the structural solver's rotor_schema"},
        "measured_frequencies": {
            "type": "object",
            "description": "measured natural frequencies (Hz) for plots and reports",
            "additionalProperties": False,
            "properties": {
                "nonrotating": {"type": "object", "additionalProperties": {"type": "number"}},
                "rotating": {
                    "type": "array",
                    "items": {
                        "type": "object",
                        "additionalProperties": False,
                        "required": ["rotor_speed", "frequencies"],
                        "properties": {
                            "rotor_speed": {"type": "number", "minimum": 0,
                                            "description": "rotor speed (rpm)"},
                            "frequencies": {"type": "object", "additionalProperties": {"type": "number"}},
                        },
                    },
                },
                "source": {"type": "string"},
            },
        },
        "sources": {"type": "object", "additionalProperties": {"type": "string"},
                    "description": "where each value comes from, key -> source"},
    },
}


@dataclass(frozen=True)
class SpanwiseTable:
    """A quantity tabulated along the span, linearly interpolated.

    Parameters
    ----------
    r : ndarray
        Radial positions (m, from the shaft axis), increasing.
    values : ndarray
        Values at ``r`` (SI units of the quantity).
    """

    r: np.ndarray
    values: np.ndarray

    def __call__(self, r: np.ndarray | float) -> np.ndarray:
        """Values at radius ``r`` (m); constant extrapolation beyond the table."""
        return np.interp(r, self.r, self.values)

    @classmethod
    def parse(cls, spec: float | dict, radius: float, scale: float = 1.0) -> SpanwiseTable:
        if isinstance(spec, (int, float)):
            return cls(np.array([0.0, radius]), np.full(2, float(spec) * scale))
        if "r" in spec:
            r = np.asarray(spec["r"], dtype=float)
        elif "r_over_R" in spec:
            r = np.asarray(spec["r_over_R"], dtype=float) * radius
        else:
            raise ValueError("a spanwise table needs 'r' or 'r_over_R'")
        values = np.asarray(spec["values"], dtype=float) * scale
        if r.shape != values.shape:
            raise ValueError(f"table has {r.size} positions but {values.size} values")
        if np.any(np.diff(r) <= 0):
            raise ValueError("table positions must increase strictly")
        return cls(r, values)


@dataclass(frozen=True)
class Rotor:
    """A rotor, in SI units.

    Attributes
    ----------
    blades : int
        Number of blades N.
    hub_radius : float
        Radius of the blade root and pitch bearing e (m).
    blade_length : float
        Blade length L from the root to the tip (m); the rotor radius is
        ``R = hub_radius + blade_length``.
    chord, twist : SpanwiseTable
        Chord (m) and built-in twist (rad) against radius (m).
    airfoil : str or dict
        Airfoil name or polar-file path, or the parameters of an analytic
        airfoil (a copy of the rotor file's mapping); either way resolved by
        :func:`rotorstab.airfoil.load_polar`.
    pitch_axis : float
        Chordwise position of the pitch axis, fraction of chord from the leading edge.
    precone, droop : float
        Precone and droop angles (rad).
    root_cutout : float
        Radius where the lifting blade begins (m).
    structure : dict
        Structural data for the structural solver (its own schema).
    measured_frequencies : dict
        Measured natural frequencies (Hz) as given in the rotor file.
    data : dict
        The rotor definition as read (for hashing and provenance).
    """

    blades: int
    hub_radius: float
    blade_length: float
    chord: SpanwiseTable
    twist: SpanwiseTable
    airfoil: str | dict[str, Any]
    pitch_axis: float = 0.25
    precone: float = 0.0
    droop: float = 0.0
    root_cutout: float = 0.0
    structure: dict = field(default_factory=dict)
    measured_frequencies: dict = field(default_factory=dict)
    name: str = "rotor"
    data: dict = field(default_factory=dict, repr=False)

    @property
    def radius(self) -> float:
        """Rotor radius R (m)."""
        return self.hub_radius + self.blade_length

    @property
    def hash(self) -> str:
        """SHA-256 of the rotor definition (canonical JSON)."""
        return rotor_hash(self.data)

    @classmethod
    def from_dict(cls, data: dict) -> Rotor:
        """Build a rotor from a definition that already passed :data:`ROTOR_SCHEMA`."""
        radius = data["hub_radius"] + data["blade_length"]
        return cls(
            blades=int(data["blades"]),
            hub_radius=float(data["hub_radius"]),
            blade_length=float(data["blade_length"]),
            chord=SpanwiseTable.parse(data["chord"], radius),
            twist=SpanwiseTable.parse(data.get("twist", 0.0), radius, scale=np.pi / 180),
            airfoil=_airfoil(data["airfoil"]),
            pitch_axis=float(data.get("pitch_axis", 0.25)),
            precone=np.radians(float(data.get("precone", 0.0))),
            droop=np.radians(float(data.get("droop", 0.0))),
            root_cutout=float(data.get("root_cutout", data["hub_radius"])),
            structure=dict(data.get("structure", {})),
            measured_frequencies=dict(data.get("measured_frequencies", {})),
            name=str(data.get("name", "rotor")),
            data=data,
        )


def _airfoil(spec: Any) -> str | dict[str, Any]:
    """The ``airfoil`` of a rotor definition: a name or path (str), or an analytic airfoil's parameters (dict)."""
    # A copy: the rotor is frozen and hashed from ``data``, which must not change through ``Rotor.airfoil``.
    return dict(spec) if isinstance(spec, dict) else str(spec)


def rotor_hash(data: dict) -> str:
    """SHA-256 hex digest of a rotor definition, independent of key order."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()
