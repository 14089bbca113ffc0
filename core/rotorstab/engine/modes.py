"""The study's Campbell product ``modes.nc``: the blade's natural frequencies against rotor speed.

Computed once per study when the result files are assembled (:func:`study_modes`, called by
:func:`rotorstab.engine.study.assemble`), through the workflow's structural plugin taken from the
public registry, and written to ``<study>/modes.nc`` with provenance like the other result files.
Beside it ``modes.key.json`` holds the key parts (rotor definition, structural plugin identity and
options, the rotor's structure files, rotor speeds, engine identity) and the SHA-256 of the file's
bytes: the sweep is reused while both still match, as the step cache does for the case steps
(:mod:`rotorstab.engine.cache`).  ``rotorstab modes FILE`` uses the same computation
(:func:`compute_modes`) on its own speed grid.

The figures and reports only read ``modes.nc``; for a study directory made before it existed they
say how to make it (:data:`HOW_TO_MAKE`).
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from rotorstab.engine import provenance
from rotorstab.engine.cache import _write_text_atomic, file_bytes_sha256, key_of
from rotorstab.engine.campbell import campbell
from rotorstab.engine.pipeline import named_files
from rotorstab.engine.registry import get_registry
from rotorstab.engine.results import open_dataset, write_dataset
from rotorstab.engine.sweep import plugin_records
from rotorstab.engine.workflow import Workflow

__all__ = ["study_speeds", "modes_key_parts", "compute_modes", "study_modes", "MODES_FILE", "HOW_TO_MAKE"]

log = logging.getLogger("rotorstab")

MODES_FILE = "modes.nc"
#: what to tell the reader of a study directory without ``modes.nc``
HOW_TO_MAKE = ("run `rotorstab modes WORKFLOW --study DIR` (the structural plugin's sweep only; the same as "
               "`rotorstab.engine.modes.study_modes(load_workflow(WORKFLOW), DIR)`), or run the study again")
#: rotor speeds of the study's Campbell diagram, from rest to the highest rotor speed of the study
N_SPEEDS = 41


def study_speeds(workflow: Workflow, n_speeds: int = N_SPEEDS) -> np.ndarray:
    """Rotor speeds (rad/s) of a study's Campbell diagram: ``n_speeds`` from 0 to the highest speed of
    the study, and the operating speed of the workflow.

    Raises
    ------
    LookupError
        The workflow has no positive rotor speed.
    """
    top = float(workflow.condition.rotor_speed)
    if workflow.sweep_parameter == "rotor_speed":
        top = max(top, max(float(c.condition.rotor_speed) for c in workflow.cases))
    if not top > 0.0:
        raise LookupError("the workflow has no positive rotor speed")
    speeds = np.linspace(0.0, top, n_speeds)
    return np.unique(np.append(speeds, float(workflow.condition.rotor_speed)))


def modes_key_parts(workflow: Workflow, speeds: np.ndarray) -> dict[str, Any]:
    """What determines ``modes.nc``: its key is the SHA-256 of this (canonical JSON), never times or host."""
    name, options = workflow.models["structure"]
    info = get_registry().info("structure", name)
    structure: dict[str, Any] = {"plugin": name, "version": info.version, "source_sha256": info.source_sha256,
                                 "options": options}
    files = named_files(options)
    if files:
        structure["files"] = files
    parts: dict[str, Any] = {"step": "modes", "rotorstab": provenance.engine_identity(), "rotor": workflow.rotor.hash,
                             "structure": structure, "rotor_speeds": [float(s) for s in speeds],
                             "collective_pitch": 0.0, "modes": (workflow.identification or {}).get("modes")}
    rotor_files = named_files(workflow.rotor.structure)
    if rotor_files:
        parts["rotor_files"] = rotor_files
    return json.loads(json.dumps(parts, sort_keys=True, default=float))


def compute_modes(workflow: Workflow, speeds: np.ndarray, kind: str = "modes") -> xr.Dataset:
    """The Campbell sweep of the workflow's rotor with its structural plugin, with provenance.

    Parameters
    ----------
    workflow : Workflow
    speeds : ndarray
        Rotor speeds (rad/s).
    kind : str
        Provenance kind of the dataset (``modes`` for the study product, ``campbell`` for ``rotorstab modes``).

    Returns
    -------
    xarray.Dataset
        :func:`rotorstab.engine.campbell.campbell`'s dataset (``frequency`` (rotor_speed, mode) in Hz) and the
        attributes ``study_modes`` (JSON list of the workflow's ``identification.modes``),
        ``measured_frequencies`` (JSON, the rotor file's), ``operating_rotor_speed`` (rad/s).
    """
    name, options = workflow.models["structure"]
    solver = get_registry().create("structure", name, options)
    started, t0 = provenance.now(), time.perf_counter()
    ds = campbell(workflow.rotor, solver, np.asarray(speeds, dtype=float))
    record = {"case": "", "step": kind, "started": started, "finished": provenance.now(),
              "wall_time": time.perf_counter() - t0, "host": provenance.environment()["host"], "cached": False}
    ds.attrs.update(study_modes=json.dumps(list((workflow.identification or {}).get("modes") or [])),
                    measured_frequencies=json.dumps(workflow.rotor.measured_frequencies or {}),
                    operating_rotor_speed=float(workflow.condition.rotor_speed))
    doc = provenance.document(workflow, kind=kind, steps=[record],
                              plugins={"structure": plugin_records(workflow)["structure"]})
    return provenance.attach(ds, doc, workflow.text, f"rotorstab Campbell diagram: {workflow.rotor.name}")


def _reusable(path: Path, key: str) -> bool:
    """The stored ``modes.nc`` is this computation's and its bytes are those written."""
    try:
        side = json.loads(path.with_suffix(".key.json").read_text())
        return key_of(side["parts"]) == key and file_bytes_sha256(path) == side.get("file_sha256")
    except (OSError, ValueError, KeyError, TypeError):
        return False


def study_modes(workflow: Workflow, directory: str | Path, n_speeds: int = N_SPEEDS) -> Path:
    """Write (or reuse) ``<directory>/modes.nc``, the study's Campbell diagram.

    Returns
    -------
    Path
        ``modes.nc``; reused untouched when its key parts and bytes match (logged).
    """
    path = Path(directory) / MODES_FILE
    speeds = study_speeds(workflow, n_speeds)
    parts = modes_key_parts(workflow, speeds)
    key = key_of(parts)
    if path.is_file() and _reusable(path, key):
        log.info("modes: %s reused (same rotor, structural plugin and speeds)", path)
        return path
    ds = compute_modes(workflow, speeds)
    ds.attrs["rotorstab_key"] = key
    write_dataset(ds, path)
    # the key file last: it vouches for the bytes just written
    _write_text_atomic(path.with_suffix(".key.json"),
                       json.dumps({"parts": parts, "file_sha256": file_bytes_sha256(path)}, sort_keys=True, indent=1))
    return path


def open_modes(directory: str | Path) -> xr.Dataset | None:
    """``<directory>/modes.nc``, or None when the study has none (see :data:`HOW_TO_MAKE`)."""
    path = Path(directory) / MODES_FILE
    return open_dataset(path) if path.is_file() else None
