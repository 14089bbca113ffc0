"""Checks of the identifier contract: a design at the time step, and a static system identified back."""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorstab.roles import Identifier

from ._base import Check, Lazy, dataset_checks, example_condition, instance, named, run_checks, who
from .optional import optional_output_checks

#: the coordinates of the kit's identification
COORDINATES = ["flap1_collective", "lag1_collective"]
#: the static aerodynamics f = K q the identifier is fed (N m per unit modal coordinate)
STATIC_GAIN = np.array([[-3.0, 0.5], [0.2, -1.5]])

DESIGN_VARIABLES: dict[str, tuple[str, ...]] = {"q": ("run", "time", "coordinate"),
                                                "q_dot": ("run", "time", "coordinate"),
                                                "q_ddot": ("run", "time", "coordinate")}
IDENTIFY_VARIABLES: dict[str, tuple[str, ...]] = {"A2": ("output", "coordinate"), "A1": ("output", "coordinate"),
                                                  "A0": ("output", "coordinate"), "A": (), "B": (), "C": ()}


def static_forces(inputs: xr.Dataset, coords: list[str], K: np.ndarray) -> xr.Dataset:
    """The generalised forces f = K q of the design ``inputs`` (N m)."""
    q = inputs["q"].transpose("run", "time", "coordinate").values
    force = np.einsum("oc,rtc->rto", K, q)
    return xr.Dataset({"force": (("run", "time", "output"), force, {"units": "N m", "long_name": "force"})},
                      coords={"run": inputs["run"], "time": inputs["time"], "output": ("output", coords)})


def identifier_checks(plugin: Identifier | type, options: dict | None = None,
                      rtol: float = 0.02) -> list[tuple[str, Check]]:
    """``(name, check)`` of each rule of the identifier contract, and of each optional output it writes."""
    ident = Lazy(lambda: instance(plugin, options))
    name = who(plugin)
    condition = example_condition()
    dt = np.radians(5.0) / condition.rotor_speed
    design = Lazy(lambda: ident().design(COORDINATES, dt, condition))
    identified = Lazy(lambda: ident().identify(design(), static_forces(design(), COORDINATES, STATIC_GAIN)))

    def design_purpose() -> None:
        assert "purpose" in design().coords, f"{name}: design() needs a 'purpose' coordinate on 'run'"

    def design_time_step() -> None:
        t = design()["time"].values
        assert np.allclose(np.diff(t), dt, rtol=1e-6), f"{name}: design() must sample at the given time step"

    def static_gain() -> None:
        # a static system: H(s) = K for all s; the whole RMA must reproduce it at low frequency
        out = identified()
        A0 = out["A0"].sel(output=COORDINATES, coordinate=COORDINATES).values
        A, B, C = out["A"].values, out["B"].values, out["C"].values
        static = A0 - (C @ np.linalg.solve(A, B) if A.size else 0.0)
        K = STATIC_GAIN
        assert np.allclose(static, K, rtol=rtol, atol=rtol * np.abs(K).max()), (
            f"{name}: identified static gain {static.round(4).tolist()} differs from the true K {K.tolist()}")

    return [
        *dataset_checks("identifier", "design", design, name, "design()", DESIGN_VARIABLES),
        *named("identifier", {"design_purpose": design_purpose, "design_time_step": design_time_step}),
        *dataset_checks("identifier", "identify", identified, name, "identify()", IDENTIFY_VARIABLES),
        *named("identifier", {"identify_static_gain": static_gain}),
        *optional_output_checks(plugin, "identifier", name, {"identify()": identified}),
    ]


def check_identifier(plugin: Identifier | type, options: dict | None = None, rtol: float = 0.02) -> None:
    """Design a run set, feed it a static linear system f = K q, and get A0 ~ K back."""
    run_checks(identifier_checks(plugin, options, rtol))
