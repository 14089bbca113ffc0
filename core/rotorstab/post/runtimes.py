"""Run times of a study, from the provenance step records of its result files.

Every step record (``provenance.steps`` of ``results.nc``, or of each case file ``cases/<case>/<step>.nc``)
carries the step's wall time; a reused (cached) step's record in ``results.nc`` carries none, and its time
is read from the case file that holds the step, i.e. the run that computed it.  The wall time of the
sweep and its executor are in the ``run`` record of the assembled files' provenance; a study assembled
before that record existed has them only in its log ``rotorstab.log`` (its ``run ... on EXECUTOR`` and
``finished in S s`` lines), which is read then.
"""

from __future__ import annotations

import os
import re
from datetime import datetime
from pathlib import Path
from typing import Any

import xarray as xr

from rotorstab.engine import provenance
from rotorstab.engine.steps import kind_of

__all__ = ["run_times", "step_records", "log_wall_time"]


def _open_provenance(path: Path) -> dict:
    from rotorstab.engine.results import open_dataset

    try:
        return provenance.read(open_dataset(path), missing_ok=True)
    except Exception:  # unreadable cache file: no record
        return {}


def step_records(directory: str | Path, results: xr.Dataset | None = None) -> list[dict]:
    """The step records of a study: those of the assembled ``results`` if given, else the case files' own."""
    prov = provenance.read(results, missing_ok=True)
    # the assembled results.nc lists every step; anything else (a rebuilt dataset) does not
    steps = list(prov.get("steps") or []) if prov.get("kind") == "results" else []
    if not steps:
        for path in sorted(Path(directory).glob("cases/*/*.nc")):
            steps.extend(_open_provenance(path).get("steps") or [])
    return steps


def _wall(directory: Path, rec: dict) -> float:
    """A step's wall time (s): its own, or for a reused step that of the record in its case file."""
    wall = rec.get("wall_time")
    path = directory / "cases" / str(rec.get("case")) / f"{rec.get('step')}.nc"
    if wall is None and rec.get("cached") and path.exists():
        wall = (_open_provenance(path).get("steps") or [{}])[0].get("wall_time")
    return float(wall or 0.0)


_STAMP = r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}"


def log_wall_time(directory: str | Path) -> tuple[float | None, str | None]:
    """(wall time (s), executor) of the last run in ``rotorstab.log``; (None, None) without a log.

    The wall time is the last ``finished in`` figure; for a run that stopped before its last line, the time
    from its ``run`` line to the last line of the log.
    """
    logfile = Path(directory) / "rotorstab.log"
    if not logfile.exists():
        return None, None
    text = logfile.read_text(errors="replace")
    runs = re.findall(r" INFO run .* on (.+)$", text, re.M)
    executor = runs[-1].strip() if runs else None
    found = re.findall(r"finished in ([0-9.]+) s", text)
    if found:
        return float(found[-1]), executor
    starts = re.findall(rf"^({_STAMP}) INFO run ", text, re.M)
    last = re.findall(rf"^({_STAMP}) ", text, re.M)
    if not (starts and last):
        return None, executor
    fmt = "%Y-%m-%d %H:%M:%S,%f"
    return (datetime.strptime(last[-1], fmt) - datetime.strptime(starts[-1], fmt)).total_seconds(), executor


def run_times(directory: str | Path, results: xr.Dataset | None = None) -> dict[str, Any]:
    """Step wall times of a study.

    Returns
    -------
    dict
        ``by_step`` {step kind (the response runs as one, ``response``): [total s, count]}, ``total``
        (s, sum over steps), ``computed`` and ``reused`` step counts, ``wall`` (s: the sweep's, from the
        provenance ``run`` record, else the run's from the log, :func:`log_wall_time`; or None),
        ``cases`` (number of cases), ``executor``, ``machine`` (host and platform of the provenance,
        cpu count of this machine).
    """
    directory = Path(directory)
    by_step: dict[str, list[float]] = {}
    computed = reused = 0
    cases = set()
    for rec in step_records(directory, results):
        if rec.get("cached"):
            reused += 1
        else:
            computed += 1
        cases.add(rec.get("case"))
        step = str(rec.get("step"))
        kind = kind_of(step)
        entry = by_step.setdefault(kind.name if kind is not None else step, [0.0, 0])
        entry[0] += _wall(directory, rec)
        entry[1] += 1
    prov = provenance.read(results, missing_ok=True)
    run = prov.get("run")
    wall, executor = (run.get("sweep_wall_time"), run.get("executor")) if run else log_wall_time(directory)
    env = prov.get("environment") or {}
    machine = f"{env.get('host', '?')}, {env.get('platform', '?')}, {os.cpu_count()} cpus (the reporting machine)"
    return {"by_step": by_step, "total": sum(v[0] for v in by_step.values()), "computed": computed,
            "reused": reused, "wall": wall, "cases": len(cases), "executor": executor, "machine": machine}
