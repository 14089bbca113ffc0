"""The steps of one case of a study (paper §2-3), as plain functions.

A case runs, in order (DESIGN §2):

``trim``           aeroelastic equilibrium at the case's collective (:mod:`rotorstab.trim`)
``structure``      modal model about the trimmed deformation and its multiblade matrices, Eq. (2)-(5)
``excitation``     the identifier's prescribed-motion inputs (chirps per multiblade coordinate)
``response_NN``    one prescribed-motion run through the aerodynamic solver, Eq. (8) records
``identification`` H(jw), coherence and the rational matrix approximation, Eq. (9)-(12)
``stability``      the coupled eigenproblem, Eq. (11)

Every step is a function of plain data (a :class:`CaseContext` and the
datasets of the steps it depends on) that returns an :class:`xarray.Dataset`;
the sweep runner executes them on Dask workers.  :func:`step_specs` lists a
case's steps with their dependencies and :func:`key_parts` says what
determines each one (its cache key).
"""

from __future__ import annotations

import json
import os
import socket
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from . import coleman, marching
from . import trim as trim_module
from .provenance import now
from .registry import get_registry
from .roles import Plugin
from .rotor import Rotor
from .workflow import Case

__all__ = ["CaseContext", "StepSpec", "step_specs", "key_parts", "execute", "run_step", "multiblade_structure"]


@dataclass(frozen=True)
class CaseContext:
    """Everything a step needs besides upstream datasets (picklable, sent to workers)."""

    rotor: Rotor
    case: Case
    models: dict[str, tuple[str, dict]]
    plugin_versions: dict[str, str]
    trim: dict
    identification: dict
    seed: int

    def time_step(self) -> float:
        """Time step (s) from the azimuth step (degree) at the case's rotor speed."""
        return float(np.radians(self.identification.get("azimuth_step", 5.0)) / self.case.condition.rotor_speed)

    def model_key(self, role: str) -> dict[str, Any]:
        name, options = self.models[role]
        return {"plugin": name, "version": self.plugin_versions[role], "options": options}


@dataclass(frozen=True)
class StepSpec:
    """A step of a case: its name, the steps it needs, and extra arguments."""

    name: str
    needs: tuple[str, ...]
    run: int | None = None
    extra: dict = field(default_factory=dict)


def step_specs(done: dict[str, xr.Dataset | Any], n_runs: int | None = None) -> list[StepSpec]:
    """The steps of a case; the response runs appear once the excitation is known (``n_runs``)."""
    specs = [StepSpec("trim", ()), StepSpec("structure", ("trim",)), StepSpec("excitation", ("structure",))]
    if n_runs is not None:
        responses = tuple(f"response_{r:02d}" for r in range(n_runs))
        specs += [StepSpec(name, ("trim", "structure", "excitation"), run=r) for r, name in enumerate(responses)]
        specs += [StepSpec("identification", ("excitation",) + responses),
                  StepSpec("stability", ("structure", "identification"))]
    return specs


def key_parts(spec: StepSpec, ctx: CaseContext, upstream_keys: dict[str, str]) -> dict[str, Any]:
    """What determines a step's result: its cache key is the SHA-256 of this (canonical JSON).

    Timestamps and host are deliberately absent.
    """
    parts: dict[str, Any] = {"step": spec.name.split("_")[0] if spec.run is not None else spec.name,
                             "upstream": {k: upstream_keys[k] for k in spec.needs}}
    if spec.name == "trim":
        parts.update(rotor=ctx.rotor.hash, condition=ctx.case.condition.as_dict(),
                     aerodynamics=ctx.model_key("aerodynamics"), structure=ctx.model_key("structure"),
                     trim=ctx.trim)
    elif spec.name == "structure":
        parts.update(structure=ctx.model_key("structure"), modes=ctx.identification.get("modes"))
    elif spec.name == "excitation":
        parts.update(identifier=ctx.model_key("identifier"), time_step=ctx.time_step(), seed=ctx.seed)
    elif spec.run is not None:
        parts.update(run=spec.run, aerodynamics=ctx.model_key("aerodynamics"), time_step=ctx.time_step())
    elif spec.name == "identification":
        parts.update(identifier=ctx.model_key("identifier"))
    elif spec.name == "stability":
        parts.update(stability=ctx.model_key("stability"))
    return json.loads(json.dumps(parts, sort_keys=True, default=float))


# -- execution on a worker ------------------------------------------------------------------------

_PLUGINS: dict[str, Plugin] = {}
_THREADS_LIMITED = False


def limit_threads() -> None:
    """One BLAS / numba thread per worker process: the sweep's parallelism is across processes."""
    global _THREADS_LIMITED
    if _THREADS_LIMITED:
        return
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except Exception:  # threadpoolctl unavailable: the environment variables still apply
        pass
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:
        pass
    _THREADS_LIMITED = True


def plugin(ctx: CaseContext, role: str) -> Plugin:
    """The plugin instance of a role, reused within a process."""
    name, options = ctx.models[role]
    tag = json.dumps([role, name, options], sort_keys=True, default=str)
    if tag not in _PLUGINS:
        _PLUGINS[tag] = get_registry().create(role, name, options)
    return _PLUGINS[tag]


def multiblade_structure(modal: xr.Dataset, n_blades: int, rotor_speed: float,
                         modes: list[str] | None = None) -> xr.Dataset:
    """Per-blade modal dataset plus its time-invariant multiblade matrices, Eq. (5)."""
    if modes is not None:
        missing = [m for m in modes if m not in modal["mode"].values]
        if missing:
            raise ValueError(f"identification.modes asks for {missing}, but the structural model has "
                             f"{list(map(str, modal['mode'].values))}")
        modal = modal.sel(mode=modes, mode_=modes)
    mode_names = [str(m) for m in modal["mode"].values]
    m0, c0, k0 = coleman.multiblade_matrices(
        modal["mass"].values, modal["damping"].values, modal["stiffness"].values, n_blades, rotor_speed)
    names = coleman.multiblade_names(n_blades, mode_names)
    out = modal.copy()
    attrs = {"mass": ("kg m^2", "multiblade modal mass, Eq. (5)"),
             "damping": ("kg m^2/s", "multiblade modal damping, Eq. (5)"),
             "stiffness": ("kg m^2/s^2", "multiblade modal stiffness, Eq. (5)")}
    for var, matrix in (("mass", m0), ("damping", c0), ("stiffness", k0)):
        units = modal[var].attrs.get("units", attrs[var][0])
        out[f"multiblade_{var}"] = (("coordinate", "coordinate_"), matrix,
                                    {"units": units, "long_name": attrs[var][1]})
    out = out.assign_coords(
        coordinate=("coordinate", names, {"units": "1", "long_name": "multiblade modal coordinate"}),
        coordinate_=("coordinate_", names, {"units": "1", "long_name": "multiblade modal coordinate"}))
    out.attrs["n_blades"] = n_blades
    return out


def _multiblade_view(structure: xr.Dataset) -> xr.Dataset:
    """The multiblade matrices under the names the stability role expects."""
    return xr.Dataset({v: structure[f"multiblade_{v}"] for v in ("mass", "damping", "stiffness")})


def execute(step: str, ctx: CaseContext, *inputs: xr.Dataset, run: int | None = None) -> xr.Dataset:
    """Run one step on this process; the record (times, host) goes in ``attrs['rotorstab_step']``."""
    limit_threads()
    started, t0 = now(), time.perf_counter()
    cond = ctx.case.condition
    if step == "trim":
        ds = trim_module.trim(ctx.rotor, cond, plugin(ctx, "aerodynamics"), plugin(ctx, "structure"),
                              tolerance=ctx.trim["tolerance"], max_iterations=ctx.trim["max_iterations"],
                              relaxation=ctx.trim["relaxation"])
    elif step == "structure":
        (trimmed,) = inputs
        stations = trimmed["station"].values
        modal = plugin(ctx, "structure").linearize(ctx.rotor, cond, stations, trim_module.steady_loads(trimmed))
        ds = multiblade_structure(modal, ctx.rotor.blades, cond.rotor_speed, ctx.identification.get("modes"))
    elif step == "excitation":
        (structure,) = inputs
        coords = [str(c) for c in structure["coordinate"].values]
        ds = plugin(ctx, "identifier").design(coords, ctx.time_step(), cond)
    elif step == "response":
        trimmed, structure, excitation = inputs
        ds = marching.prescribed_response(ctx.rotor, cond, plugin(ctx, "aerodynamics"), structure, trimmed,
                                          excitation.isel(run=run), ctx.time_step())
    elif step == "identification":
        excitation, *responses = inputs
        forces = xr.concat([r["force"] for r in responses], dim="run")
        forces = forces.assign_coords(run=excitation["run"])
        ds = plugin(ctx, "identifier").identify(excitation, xr.Dataset({"force": forces}))
    elif step == "stability":
        structure, identification = inputs
        ds = plugin(ctx, "stability").poles(_multiblade_view(structure), identification)
    else:
        raise ValueError(f"unknown step {step!r}")
    ds = ds.copy()
    ds.attrs["rotorstab_step"] = json.dumps({
        "started": started, "finished": now(), "wall_time": time.perf_counter() - t0,
        "host": socket.gethostname(), "pid": os.getpid()})
    return ds


def run_step(step: str, ctx: CaseContext, *inputs: xr.Dataset, run: int | None = None,
             store: dict | None = None) -> xr.Dataset:
    """:func:`execute`, then, with a ``store`` request, write the result where it was computed."""
    from .cache import store_step

    ds = execute(step, ctx, *inputs, run=run)
    return store_step(ds, store) if store is not None else ds
