"""The steps of one case of a study (paper §2-3), as plain functions.

A case runs, in order (the method of the paper, sec. 3; docs/identification.md):

``trim``           aeroelastic equilibrium at the case's collective (:mod:`rotorstab.engine.trim`)
``structure``      modal model about the trimmed deformation and its multiblade matrices, Eq. (2)-(5)
``excitation``     the identifier's prescribed-motion inputs (chirps per multiblade coordinate)
``response_NN``    one prescribed-motion run through the aerodynamic solver, Eq. (8) records
``identification`` H(jw), coherence and the rational matrix approximation, Eq. (9)-(12)
``stability``      the coupled eigenproblem, Eq. (11)

Every step is a function of plain data (a :class:`CaseContext` and the
datasets of the steps it depends on) that returns an :class:`xarray.Dataset`;
the sweep runner executes them on Dask workers.  :func:`step_specs` lists a
case's steps with their dependencies and :func:`key_parts` says what
determines each one (its cache key): besides the upstream keys and the
options (defaults applied), the identity of the code (the engine's and each
plugin's version and source hash) and the contents of the files read (the
airfoil polar, any file a plugin option or the rotor's structure block
names).
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from rotorstab import coleman
from rotorstab.engine import marching
from rotorstab.engine import trim as trim_module
from rotorstab.engine.cache import file_bytes_sha256
from rotorstab.engine.provenance import engine_identity, now
from rotorstab.engine.registry import get_registry
from rotorstab.engine.workflow import Case
from rotorstab.roles import Plugin
from rotorstab.rotor import Rotor

__all__ = ["CaseContext", "StepSpec", "step_specs", "key_parts", "execute", "run_step", "multiblade_structure",
           "named_files", "airfoil_identity"]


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
        """What of a role's plugin enters a key: name, code identity (version, source hash), options, files."""
        name, options = self.models[role]
        key: dict[str, Any] = {"plugin": name, "version": self.plugin_versions[role],
                               "source_sha256": get_registry().info(role, name).source_sha256, "options": options}
        files = named_files(options)
        if files:
            key["files"] = files
        return key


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


def named_files(value: Any) -> dict[str, str]:
    """``{string: sha256}`` of every string in ``value`` (nested lists and mappings) that names an existing file.

    Used on plugin options and the rotor's ``structure`` block: whatever a
    plugin reads from a file must enter the key by content, so that editing
    the file recomputes what depends on it.  A string is taken as a path the
    way the plugin would open it (absolute, or relative to the working
    directory, which the workers share); a string that happens to name a
    file only adds that file's hash.
    """
    found: dict[str, str] = {}

    def visit(v: Any) -> None:
        if isinstance(v, str):
            if 0 < len(v) < 4096 and "\0" not in v:
                path = Path(v).expanduser()
                try:
                    if path.is_file():
                        found[v] = file_bytes_sha256(path)
                except OSError:  # a name too long for the file system, a permission problem: not a readable file
                    pass
        elif isinstance(v, Mapping):
            for item in v.values():
                visit(item)
        elif isinstance(v, (list, tuple)):
            for item in v:
                visit(item)

    visit(value)
    return found


def airfoil_identity(airfoil: str | Mapping[str, Any]) -> dict[str, Any]:
    """What of the rotor's airfoil enters the trim key beyond the rotor definition: the polar file's content.

    The precedence is :func:`rotorstab.airfoil.load_polar`'s: an existing
    file, else a polar shipped in :mod:`rotorstab.data` (whose content also
    changes the engine's source hash).  A mapping (analytic airfoil) is all
    in the rotor definition already.  A name that resolves to nothing is
    recorded as such: the step that needs the polar fails with the loader's
    message.
    """
    if isinstance(airfoil, Mapping):
        return {"analytic": True}
    text = str(airfoil)
    candidate = Path(text).expanduser()
    if candidate.is_file():
        return {"file": candidate.name, "sha256": file_bytes_sha256(candidate)}
    shipped = resources.files("rotorstab.data").joinpath(f"{text.lower()}.dat")
    if shipped.is_file():
        return {"shipped": shipped.name, "sha256": hashlib.sha256(shipped.read_bytes()).hexdigest()}
    return {"missing": text}


def key_parts(spec: StepSpec, ctx: CaseContext, upstream_keys: dict[str, str]) -> dict[str, Any]:
    """What determines a step's result: its cache key is the SHA-256 of this (canonical JSON).

    Every step's key holds the engine's code identity (``rotorstab``:
    version and source hash) and, through ``upstream``, the keys of the steps
    it reads; each step adds the plugins it calls (:meth:`CaseContext.model_key`)
    and its own inputs.  The trim, first of every chain, holds the rotor
    definition, the airfoil polar's content and any file the rotor's
    ``structure`` block names.  Timestamps and host are deliberately absent.
    """
    parts: dict[str, Any] = {"step": spec.name.split("_")[0] if spec.run is not None else spec.name,
                             "upstream": {k: upstream_keys[k] for k in spec.needs},
                             "rotorstab": engine_identity()}
    if spec.name == "trim":
        parts.update(rotor=ctx.rotor.hash, airfoil=airfoil_identity(ctx.rotor.airfoil),
                     condition=ctx.case.condition.as_dict(),
                     aerodynamics=ctx.model_key("aerodynamics"), structure=ctx.model_key("structure"),
                     trim=ctx.trim)
        rotor_files = named_files(ctx.rotor.structure)
        if rotor_files:
            parts["rotor_files"] = rotor_files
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
        "id": uuid.uuid4().hex,  # this computation, in the provenance of every file that records it
        "case": ctx.case.label, "step": f"response_{run:02d}" if step == "response" else step,
        "started": started, "finished": now(), "wall_time": time.perf_counter() - t0,
        "host": socket.gethostname(), "pid": os.getpid(), "used": _used(inputs)})
    return ds


def _used(inputs: tuple[xr.Dataset, ...]) -> dict[str, str]:
    """``case/step -> record id`` of the step results a step read (for PROV ``used``)."""
    used = {}
    for ds in inputs:
        record = _record_of(ds)
        if record and record.get("id"):
            used[f"{record.get('case', '')}/{record.get('step', '')}"] = str(record["id"])
    return used


def _record_of(ds: xr.Dataset) -> dict | None:
    """The step record of an input: fresh from a step of this run, or from the provenance of a stored file."""
    try:
        if "rotorstab_step" in ds.attrs:
            return json.loads(ds.attrs["rotorstab_step"])
        if "provenance" in ds.attrs:
            steps = json.loads(ds.attrs["provenance"]).get("steps") or []
            return steps[0] if len(steps) == 1 else None
    except (ValueError, TypeError, AttributeError):  # a plugin's own attribute of that name: no record
        return None
    return None


def run_step(step: str, ctx: CaseContext, *inputs: xr.Dataset, run: int | None = None,
             store: dict | None = None) -> xr.Dataset:
    """:func:`execute`, then, with a ``store`` request, write the result where it was computed."""
    from rotorstab.engine.cache import store_step

    ds = execute(step, ctx, *inputs, run=run)
    return store_step(ds, store) if store is not None else ds
