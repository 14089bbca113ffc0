"""The validation report of a study (``docs/sharpe.md``), regenerated from its result files.

``python -m rotorstab.post.report RESULTS_DIR [--llfw DIR] [--out docs/sharpe.md]`` (and the
``rotorstab report`` subcommand, through :func:`main`) reads a study directory written by
``rotorstab run`` (BEM fidelity) and optionally a second one of the lifting-line/free-wake
fidelity, and writes a Markdown report with

* Table 2 of the paper reproduced (measured vs computed non-rotating frequencies, from the
  structural plugin) and the rotating frequencies at the study's rotor speed;
* the critical pole at 6 deg (mode, frequency, decay rate) of the complete system and of the
  collective and differential subsystems;
* the lag decay rate and damping ratio against collective for both fidelities, and, with
  ``--previous FILE``, beside the lag decay rates of an earlier release (a CSV whose ``#`` lines say
  how those were made and why they moved, e.g. ``docs/data/sharpe_lag_previous.csv``);
* the paper's qualitative findings (§5), each computed from the data and stated "holds" or
  "does not hold", with the numbers and the criterion used;
* the run times, from the provenance step records;
* the figures (:mod:`rotorstab.post.figures`), drawn next to the report in ``figures/``.

Every number is computed here from the files; nothing is typed in by hand.
"""

from __future__ import annotations

import argparse
import json
import logging
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from rotorstab.post import figures as fg

__all__ = ["report", "main", "Finding", "block_diagonal_finding", "critical_lag_finding",
           "lag_growth_finding", "coincidence_finding", "run_times", "render"]

log = logging.getLogger("rotorstab")

#: off-block / on-block ratio below which the aerodynamic matrix counts as block-diagonal
BLOCK_RATIO_LIMIT = 0.1
#: frequency band (Hz) of "the lag mode near 25 Hz" (paper Fig. 8: f ~ 25 Hz)
LAG_BAND = (22.5, 27.5)
#: relative eigenvalue distance |λc - λd| / |λc| below which two poles "nearly coincide"
COINCIDENCE_LIMIT = 0.05
#: resolution of the report's PNG copies (small files for the repository)
DOCS_DPI = 85
#: relative tolerance of "grows": a decrease smaller than this times the decay-rate range is ignored
GROWTH_TOLERANCE = 0.02


@dataclass
class Finding:
    """One of the paper's qualitative findings, checked against the data."""

    statement: str
    holds: bool | None  # None: no data to decide
    evidence: str

    @property
    def verdict(self) -> str:
        return "not checked (no data)" if self.holds is None else "holds" if self.holds else "does not hold"

    def markdown(self) -> str:
        return f"**{self.verdict}** - {self.statement}. {self.evidence}"


# --------------------------------------------------------------------------- findings

def _group(name: str) -> str:
    return "collective" if name.endswith("_collective") else "differential" if name.endswith("_differential") \
        else "other"


def _block_masks(ic: xr.DataArray) -> tuple[np.ndarray, np.ndarray] | None:
    """Off-block and on-block masks of an (output, coordinate) matrix, blocks by coordinate name.

    None without a collective/differential pair.
    """
    out_dim, in_dim = ic.dims
    outs = [_group(str(s)) for s in ic[out_dim].values]
    ins = [_group(str(s)) for s in ic[in_dim].values]
    same = np.array([[o == i for i in ins] for o in outs])
    valid = np.array([[o != "other" and i != "other" for i in ins] for o in outs])
    if not (valid & ~same).any():
        return None
    return valid & ~same, valid & same


def block_ratios(case: xr.Dataset) -> tuple[float, float] | None:
    """Off-block over on-block integral coherence (means) and RMS |H| (largest) of one identified case.

    Blocks are the collective and differential coordinates (by name); None when the case has no
    integral coherence or no collective/differential pair.  The |H| ratio is nan without ``H``.
    """
    if "integral_coherence" not in case:
        return None
    ic = case["integral_coherence"]
    masks = _block_masks(ic)
    if masks is None:
        return None
    off, on = masks
    m = np.asarray(ic.values, dtype=float)
    ic_ratio = float(np.nanmean(m[off]) / np.nanmean(m[on]))
    h_ratio = float("nan")
    if "H" in case:
        h = case["H"].transpose(..., *ic.dims)
        rms = np.sqrt(np.nanmean(np.abs(np.asarray(h.values)) ** 2, axis=0))
        h_ratio = float(np.nanmax(rms[off]) / np.nanmax(rms[on]))
    return ic_ratio, h_ratio


def block_diagonal_finding(identification: xr.Dataset | None,
                           collective: float = fg.REFERENCE_COLLECTIVE) -> Finding:
    """(i) The aerodynamic transfer matrix is block-diagonal between collective and differential.

    Ratio of the mean off-block to the mean on-block integral coherence (Eq. 12) and of the largest
    RMS |H| off the blocks to the largest on them, at the case closest to ``collective``; holds if
    both are below :data:`BLOCK_RATIO_LIMIT`.
    """
    statement = ("the aerodynamic transfer matrix is block-diagonal between collective and differential "
                 "coordinates (paper Fig. 5)")
    if identification is None or "integral_coherence" not in identification:
        return Finding(statement, None, "No integral coherence in the identification results.")
    case = fg.select_case(identification, collective)
    ratios = block_ratios(case)
    if ratios is None:
        return Finding(statement, None, "The study has no collective/differential pair of coordinates.")
    ic = case["integral_coherence"]
    off, on = _block_masks(ic)
    m = np.asarray(ic.values, dtype=float)
    parts = [f"Integral coherence at {fg._case_text(case)}: mean off-block {np.nanmean(m[off]):.3g} "
             f"{fg._unit(ic)}, mean on-block {np.nanmean(m[on]):.3g} {fg._unit(ic)}, ratio "
             f"{ratios[0]:.3g}"]
    if np.isfinite(ratios[1]):
        parts.append(f"largest RMS |H| off-block / on-block {ratios[1]:.3g}")
    holds = bool(np.nanmax(ratios) < BLOCK_RATIO_LIMIT)
    return Finding(statement, holds, "; ".join(parts) + f" (criterion: ratios below {BLOCK_RATIO_LIMIT}).")


def critical_lag_finding(results: xr.Dataset | None, collective: float = fg.REFERENCE_COLLECTIVE) -> Finding:
    """(ii) The critical pole at 6 deg is the lag mode near 25 Hz (frequency in :data:`LAG_BAND`)."""
    statement = "the critical pole at 6 deg is the lag mode near 25 Hz (paper Fig. 8)"
    if results is None or "eigenvalue_real" not in results:
        return Finding(statement, None, "No poles in the results.")
    case = fg.select_case(results, collective)
    crit = fg.critical_pole(case)
    if crit is None:
        return Finding(statement, None, "No structural pole in the results.")
    is_lag = crit["label"].startswith("lag")
    in_band = LAG_BAND[0] <= crit["frequency"] <= LAG_BAND[1]
    return Finding(statement, bool(is_lag and in_band),
                   f"Least damped structural pole at {fg._case_text(case)}: {crit['label']}, "
                   f"{crit['frequency']:.2f} Hz, decay rate {crit['decay_rate']:.3g} 1/s, damping ratio "
                   f"{100 * crit['damping_ratio']:.3g} % (criterion: a lag mode with frequency in "
                   f"{LAG_BAND[0]}-{LAG_BAND[1]} Hz).")


def lag_growth_finding(results: xr.Dataset | None, mode: str = "lag1") -> Finding:
    """(iii) Lag damping grows with collective: the decay rate of every lag pole never decreases from
    one case to the next by more than :data:`GROWTH_TOLERANCE` of its range over the sweep."""
    statement = "the lag damping grows with collective (paper Figs. 9-10)"
    if results is None:
        return Finding(statement, None, "No results.")
    series = fg.lag_poles(results, mode)
    labels = [k for k in series if k != "sweep"]
    if not labels or series["sweep"].size < 2:
        return Finding(statement, None, f"No {mode} poles along a sweep of two or more cases.")
    x = series["sweep"]
    holds = True
    parts = []
    for lab in labels:
        s = series[lab]["decay_rate"]
        ok = np.isfinite(s)
        xs, ss = x[ok], s[ok]
        if ss.size < 2:
            parts.append(f"{lab}: fewer than two cases")
            continue
        drops = np.flatnonzero(np.diff(ss) < -GROWTH_TOLERANCE * max(np.ptp(ss), 1e-12))
        good = drops.size == 0
        holds &= good
        text = (f"{lab}: decay rate {ss[0]:.3g} 1/s at {xs[0]:g} deg to {ss[-1]:.3g} 1/s at {xs[-1]:g} deg, "
                f"maximum {ss.max():.3g} 1/s at {xs[int(np.argmax(ss))]:g} deg")
        if not good:
            text += ", decreasing from " + ", ".join(f"{xs[k]:g} to {xs[k + 1]:g} deg" for k in drops)
        parts.append(text)
    return Finding(statement, bool(holds), "; ".join(parts) + ".")


def coincidence_finding(results: xr.Dataset | None, collective: float = fg.REFERENCE_COLLECTIVE) -> Finding:
    """(iv) The collective and differential critical poles nearly coincide:
    |λ_c - λ_d| / |λ_c| below :data:`COINCIDENCE_LIMIT`."""
    statement = "the critical poles of the collective and differential subsystems nearly coincide (paper Fig. 8)"
    if results is None:
        return Finding(statement, None, "No results.")
    case = fg.select_case(results, collective)
    pc, pd = fg.critical_pole(case, "collective"), fg.critical_pole(case, "differential")
    if pc is None or pd is None:
        return Finding(statement, None, "The results have no collective and differential subsystems.")
    lc = complex(pc["real"], 2 * np.pi * pc["frequency"])
    ld = complex(pd["real"], 2 * np.pi * pd["frequency"])
    rel = abs(lc - ld) / abs(lc)
    return Finding(statement, bool(rel < COINCIDENCE_LIMIT),
                   f"At {fg._case_text(case)}: collective {pc['label']} {pc['frequency']:.2f} Hz, decay rate "
                   f"{pc['decay_rate']:.3g} 1/s; differential {pd['label']} {pd['frequency']:.2f} Hz, decay "
                   f"rate {pd['decay_rate']:.3g} 1/s; |dlambda|/|lambda| = {rel:.3g}, decay rates differ by "
                   f"{abs(pc['decay_rate'] - pd['decay_rate']):.3g} 1/s (criterion: |dlambda|/|lambda| "
                   f"below {COINCIDENCE_LIMIT}).")


# --------------------------------------------------------------------------- run times

def _provenance(ds: xr.Dataset | None) -> dict:
    if ds is None:
        return {}
    try:
        return json.loads(ds.attrs.get("provenance", "{}"))
    except (TypeError, ValueError):
        return {}


def _step_kind(step: str) -> str:
    return "response" if step.startswith("response") else step


def run_times(directory: Path, results: xr.Dataset | None = None) -> dict[str, Any]:
    """Step wall times of a study, from the provenance step records.

    Records of reused (cached) steps carry no time; their time is read from the provenance of the
    case file that holds the step (``cases/<case>/<step>.nc``), i.e. the run that computed it.

    Returns
    -------
    dict
        ``by_step`` {step kind: [total s, count]}, ``total`` (s, sum over steps), ``computed`` and
        ``reused`` step counts, ``wall`` (s, last "finished in" of ``rotorstab.log``, or None),
        ``cases`` (number of cases), ``executor`` (from the log), ``machine`` (host and platform of
        the provenance, cpu count of this machine).
    """
    from rotorstab.engine.results import open_dataset

    directory = Path(directory)
    prov = _provenance(results)
    # the assembled results.nc lists every step; anything else (a rebuilt dataset) does not
    steps = list(prov.get("steps") or []) if prov.get("kind") == "results" else []
    if not steps:  # no assembled results: the case files' own records
        for path in sorted(directory.glob("cases/*/*.nc")):
            try:
                steps.extend(_provenance(open_dataset(path)).get("steps") or [])
            except Exception:  # unreadable cache file: skip
                continue
    by_step: dict[str, list[float]] = {}
    computed = reused = 0
    cases = set()
    for rec in steps:
        wall = rec.get("wall_time")
        if rec.get("cached"):
            reused += 1
            path = directory / "cases" / str(rec.get("case")) / f"{rec.get('step')}.nc"
            if wall is None and path.exists():
                try:
                    wall = (_provenance(open_dataset(path)).get("steps") or [{}])[0].get("wall_time")
                except Exception:  # the time is then unknown
                    wall = None
        else:
            computed += 1
        cases.add(rec.get("case"))
        entry = by_step.setdefault(_step_kind(str(rec.get("step"))), [0.0, 0])
        entry[0] += float(wall or 0.0)
        entry[1] += 1
    wall_run = None
    executor = None
    logfile = directory / "rotorstab.log"
    if logfile.exists():
        text = logfile.read_text(errors="replace")
        runs = re.findall(r" INFO run .* on (.+)$", text, re.M)
        executor = runs[-1].strip() if runs else None
        found = re.findall(r"finished in ([0-9.]+) s", text)
        if found:
            wall_run = float(found[-1])
        else:  # a run that stopped before its last line: from its first to its last log time
            stamps = re.findall(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) INFO run ", text, re.M)
            last = re.findall(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) ", text, re.M)
            if stamps and last:
                from datetime import datetime

                fmt = "%Y-%m-%d %H:%M:%S,%f"
                wall_run = (datetime.strptime(last[-1], fmt) - datetime.strptime(stamps[-1], fmt)).total_seconds()
    env = _provenance(results).get("environment") or {}
    import os

    machine = f"{env.get('host', '?')}, {env.get('platform', '?')}, {os.cpu_count()} cpus (the reporting machine)"
    return {"by_step": by_step, "total": sum(v[0] for v in by_step.values()), "computed": computed,
            "reused": reused, "wall": wall_run, "cases": len(cases), "executor": executor, "machine": machine}


# --------------------------------------------------------------------------- structure tables

def _workflow_of(results: xr.Dataset | None, directory: Path) -> Any:
    """The workflow of a study: its file if it still exists, else rebuilt from the embedded text."""
    import yaml
    from rotorstab.engine.workflow import load_workflow

    prov = _provenance(results)
    path = (prov.get("workflow") or {}).get("path")
    if path and Path(path).exists():
        return load_workflow(path)
    text = results.attrs.get("workflow_text") if results is not None else None
    rotor_src = (prov.get("rotor") or {}).get("source")
    if not text:
        raise LookupError("the results carry no workflow")
    data = yaml.safe_load(text)
    if rotor_src and Path(rotor_src).exists():
        data["rotor"] = str(rotor_src)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False, dir=directory) as fh:
        yaml.safe_dump(data, fh)
    return load_workflow(fh.name)


def frequency_tables(workflow: Any) -> tuple[list[tuple], list[tuple], float]:
    """Table 2 (non-rotating, collective 0) and the rotating frequencies at the workflow's rotor speed.

    Returns
    -------
    table2 : list of (mode, measured Hz or None, computed Hz)
    rotating : list of (mode, Hz at the rotor speed, per-rev ratio)
    rpm : float
        The rotor speed (rpm).
    """
    from rotorstab.engine.registry import get_registry
    from rotorstab.post.campbell import campbell

    name, options = workflow.models["structure"]
    structure = get_registry().create("structure", name, options)
    omega = float(workflow.condition.rotor_speed)
    ds = campbell(workflow.rotor, structure, np.array([0.0, omega]))
    measured = (workflow.rotor.measured_frequencies or {}).get("nonrotating") or {}
    modes = [str(m) for m in ds["mode"].values]
    f0 = {m: float(ds["frequency"].isel(rotor_speed=0).sel(mode=m)) for m in modes}
    f1 = {m: float(ds["frequency"].isel(rotor_speed=1).sel(mode=m)) for m in modes}
    # measured modes first (Table 2), then the other computed ones; a mode the solver did not
    # label at that speed (NaN) is left out
    table2 = [(m, measured[m], f0.get(m, np.nan)) for m in measured] + \
        [(m, None, f0[m]) for m in modes if m not in measured and np.isfinite(f0[m])]
    rev = omega / (2 * np.pi)
    rotating = [(m, f1[m], f1[m] / rev if rev > 0 else np.nan) for m in modes if np.isfinite(f1[m])]
    return table2, rotating, omega * 60 / (2 * np.pi)


# --------------------------------------------------------------------------- rendering

def _num(x: float | None, fmt: str = ".3g") -> str:
    return "-" if x is None or not np.isfinite(x) else format(x, fmt)


def _validation_error(identification: xr.Dataset | None, dim: str | None) -> dict[float, float]:
    """Sweep value -> overall relative validation error of the identified model (the RMA's time-domain check)."""
    if identification is None or dim is None or "validation_error_overall" not in identification:
        return {}
    err = identification["validation_error_overall"]
    if dim not in err.dims:
        return {}
    return {float(v): float(e) for v, e in zip(err[dim].values, np.ravel(err.values), strict=True)}


def _lag_table(fidelities: dict[str, xr.Dataset | None], mode: str = "lag1",
               identifications: dict[str, xr.Dataset | None] | None = None) -> list[str]:
    series = {name: (fg.lag_poles(ds, mode) if ds is not None else None) for name, ds in fidelities.items()}
    columns: list[tuple[str, str]] = []
    for name, s in series.items():
        labels = [k for k in s if k != "sweep"] if s else []
        columns += [(name, lab) for lab in labels] or [(name, "")]
    sweeps = sorted({float(v) for s in series.values() if s for v in s["sweep"]})
    first = next((ds for ds in fidelities.values() if ds is not None), None)
    dim = fg.sweep_dim(first) if first is not None else None
    sweep_head = fg._sweep_label(first, dim) if dim else "collective pitch (deg)"
    errors = {name: _validation_error((identifications or {}).get(name), dim) for name in fidelities}
    errors = {name: e for name, e in errors.items() if e}
    head = f"| {sweep_head} | " + " | ".join(
        f"{name} {lab or mode} decay rate (1/s) | {name} {lab or mode} damping ratio (%)"
        for name, lab in columns) + "".join(f" | {name} validation error (1)" for name in errors) + " |"
    lines = [head, "|" + "---|" * (1 + 2 * len(columns) + len(errors))]
    for v in sweeps:
        cells = [f"{v:g}"]
        for name, lab in columns:
            s = series[name]
            if not s or not lab:
                cells += ["not run", "not run"]
                continue
            k = np.flatnonzero(np.isclose(s["sweep"], v))
            if k.size == 0:
                cells += ["-", "-"]
            else:
                cells += [_num(s[lab]["decay_rate"][k[0]], ".3f"), _num(100 * s[lab]["damping_ratio"][k[0]], ".3f")]
        cells += [_num(e.get(v, np.nan), ".3f") for e in errors.values()]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def read_previous(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    """An earlier release's lag decay rates: the ``#`` note lines and the columns of the CSV.

    The first column is the sweep value; the others are named ``<fidelity>_<label>``
    (``bem_lag1_collective``), in 1/s, empty where the earlier run had no such pole.
    """
    text = Path(path).read_text().splitlines()
    note = [line.lstrip("#").strip() for line in text if line.startswith("#")]
    rows = [line.split(",") for line in text if line.strip() and not line.startswith("#")]
    header, body = rows[0], rows[1:]
    columns = {name: np.array([float(r[k]) if r[k].strip() else np.nan for r in body])
               for k, name in enumerate(header)}
    return note, columns


def _previous_table(fidelities: dict[str, xr.Dataset | None], previous: tuple[list[str], dict[str, np.ndarray]],
                    mode: str = "lag1") -> list[str]:
    note, columns = previous
    sweep_name = next(iter(columns))
    old_sweep = columns[sweep_name]
    pairs = []
    for name, ds in fidelities.items():
        series = fg.lag_poles(ds, mode) if ds is not None else None
        for label in sorted(k for k in (series or {}) if k != "sweep"):
            if f"{name}_{label}" in columns:
                pairs.append((name, label, series))
    if not pairs:
        return []
    lines = [" ".join(note), "",
             "| collective pitch (deg) | " + " | ".join(
                 f"{n} {lab} previous (1/s) | {n} {lab} now (1/s) | change (%)" for n, lab, _ in pairs) + " |",
             "|---|" + "---|---|---|" * len(pairs)]
    for v in sorted({float(x) for x in old_sweep}):
        cells = [f"{v:g}"]
        for name, label, series in pairs:
            old = columns[f"{name}_{label}"][np.flatnonzero(np.isclose(old_sweep, v))[0]]
            k = np.flatnonzero(np.isclose(series["sweep"], v))
            new = series[label]["decay_rate"][k[0]] if k.size else np.nan
            change = 100 * (new - old) / abs(old) if np.isfinite(old) and np.isfinite(new) and old else np.nan
            cells += [_num(old, ".3f"), _num(new, ".3f"), _num(change, "+.1f")]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _critical_table(results: xr.Dataset | None) -> list[str]:
    if results is None or "eigenvalue_real" not in results:
        return ["No poles in the results."]
    case = fg.select_case(results)
    lines = [f"At {fg._case_text(case)}: the least damped structural pole of the complete system and of "
             "each subsystem, and the pole of the same mode without aerodynamics.", "",
             "| system | mode | frequency (Hz) | decay rate (1/s) | damping ratio (%) |", "|---|---|---|---|---|"]
    crit = fg.critical_pole(case)
    for system in ("complete", "collective", "differential"):
        c = fg.critical_pole(case, system)
        if c is not None:
            lines.append(f"| {system} | {c['label']} | {c['frequency']:.2f} | {c['decay_rate']:.3g} | "
                         f"{100 * c['damping_ratio']:.3g} |")
    structural = fg.subsystem_poles(case, "structural")
    if crit is not None and structural is not None:
        hit = np.flatnonzero(structural["label"] == crit["label"])
        if hit.size:
            k = hit[0]
            # round-off of an undamped structure (1e-13 1/s) printed as 0
            sigma = float(np.where(abs(structural["decay_rate"][k]) < 1e-9, 0.0, structural["decay_rate"][k]))
            zeta = float(np.where(abs(structural["damping_ratio"][k]) < 1e-9, 0.0, structural["damping_ratio"][k]))
            lines.append(f"| structure without aerodynamics | {structural['label'][k]} | "
                         f"{structural['frequency'][k]:.2f} | {sigma:.3g} | {100 * zeta:.3g} |")
    return lines


def _calibration_note(workflow: Any) -> str:
    """What the rotor file says it calibrated (its ``sources.calibrated``), so an exact match of
    Table 2 reads as a calibration check, not as a prediction."""
    try:
        text = (workflow.rotor.data.get("sources") or {}).get("calibrated")
    except AttributeError:
        return ""
    return f"The rotor file states: *calibrated: {text}*; the match is then a check of the calibration, " \
           "not a prediction." if text else ""


def identification_table(identifications: dict[str, xr.Dataset | None]) -> list[str]:
    """Per case and fidelity: validation error, its model-free floor, off-block coherence ratio, pole count.

    The floor (``validation_error_nonparametric``) is the validation error of the measured frequency
    response itself: what any linear model of the records can reach.
    """
    first = next((ds for ds in identifications.values() if ds is not None), None)
    if first is None:
        return []
    dim = fg.sweep_dim(first)
    if dim is None:
        return []
    cols = [("validation_error_overall", "validation error (1)", ".3f"),
            ("validation_error_nonparametric", "model-free floor (1)", ".3f"),
            ("block_ratio", "off-block coherence ratio (1)", ".3f"),
            ("n_lag", "aerodynamic states", "")]
    head = f"| {fg._sweep_label(first, dim)} | " + " | ".join(
        f"{name} {label}" for name in identifications for _, label, _ in cols) + " |"
    lines = [head, "|" + "---|" * (1 + len(cols) * len(identifications))]
    values = sorted({float(v) for ds in identifications.values() if ds is not None and dim in ds.coords
                     for v in ds[dim].values})
    for v in values:
        cells = [f"{v:g}"]
        for ds in identifications.values():
            if ds is None or dim not in ds.coords or not np.isclose(ds[dim].values, v).any():
                cells += ["-"] * len(cols)
                continue
            case = ds.sel({dim: v}, method="nearest")
            ratios = block_ratios(case)
            for key, _, fmt in cols:
                if key == "block_ratio":
                    x = ratios[0] if ratios else None
                elif key == "n_lag":
                    # cases are padded to the largest count in the assembled file
                    n = int(np.isfinite(case["lag_pole_real"].values).sum()) if "lag_pole_real" in case else None
                    cells.append("-" if n is None else str(n))
                    continue
                else:
                    x = float(case[key]) if key in case else None
                cells.append(_num(x, fmt))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def render(bem: dict[str, xr.Dataset | None], llfw: dict[str, xr.Dataset | None] | None, *,
           tables: tuple | None, workflow: Any = None, times: dict[str, dict], figures: dict[str, Path], out: Path,
           sources: dict[str, Path], previous: tuple[list[str], dict[str, np.ndarray]] | None = None,
           notes: str | None = None) -> str:
    """The Markdown text of the report (see the module docstring)."""
    res = bem.get("results")
    prov = _provenance(res)
    wf_path = (prov.get("workflow") or {}).get("path")
    if wf_path:
        try:
            wf_path = Path(wf_path).resolve().relative_to(Path.cwd().resolve()).as_posix()
        except ValueError:
            pass
    lines = ["# The Sharpe hover rotor: validation report", "",
             (f"Reproduce: `rotorstab run {wf_path}`, then " if wf_path else "") +
             "`python -m rotorstab.post.report " + " ".join(
                 [str(sources["bem"])] + ([f"--llfw {sources['llfw']}"] if sources.get("llfw") else [])
                 + ([f"--previous {sources['previous']}"] if sources.get("previous") else [])
                 + ([f"--notes {sources['notes']}"] if sources.get("notes") else [])
             ) + "` (this file is generated from the result files; do not edit it by hand).", "",
             f"Workflow `{(prov.get('workflow') or {}).get('name', '?')}` (sha256 "
             f"`{str((prov.get('workflow') or {}).get('sha256', '?'))[:12]}`), rotorstab "
             f"{(prov.get('rotorstab') or {}).get('version', '?') if isinstance(prov.get('rotorstab'), dict) else '?'}"
             f", source revision `{res.attrs.get('source_revision', '?') if res is not None else '?'}`.", ""]
    plugins = prov.get("plugins") or {}
    if plugins:
        lines.append("Plugins: " + ", ".join(f"{role} `{p.get('name')}` {p.get('version')}"
                                              for role, p in plugins.items()) + ".")
        lines.append("")

    lines += ["## Table 2: non-rotating natural frequencies", ""]
    if tables is None:
        lines += ["Not computed (the workflow or its structural plugin is not available).", ""]
    else:
        table2, rotating, rpm = tables
        lines += ["Blade without pitch, precone and droop, from the structural plugin (collective 0, "
                  "rotor at rest), against the measured values of the paper's Table 2."]
        note = _calibration_note(workflow)
        lines += ([note] if note else []) + ["",
                  "| mode | measured (Hz) | computed (Hz) | difference (%) |", "|---|---|---|---|"]
        for mode, meas, comp in table2:
            diff = 100 * (comp - meas) / meas if meas else None
            lines.append(f"| {mode} | {_num(meas, '.2f')} | {_num(comp, '.2f')} | {_num(diff, '+.2f')} |")
        lines += ["", f"## Rotating natural frequencies at {rpm:.0f} rpm", "",
                  "| mode | frequency (Hz) | per rev (1) |", "|---|---|---|"]
        lines += [f"| {m} | {f:.2f} | {r:.3f} |" for m, f, r in rotating]
        lines.append("")

    lines += ["## The critical pole at 6 deg", ""] + _critical_table(res) + [""]

    lines += ["## Lag decay rate and damping ratio against collective", "",
              "Decay rate sigma = -Re(lambda), damping ratio -Re(lambda)/|lambda| of the poles labelled "
              "`lag1_collective` and `lag1_differential` (complete system, modes tracked along the sweep). "
              "The validation error is the identified model's relative RMS error on the multisine "
              "validation run: where it is large the identified aerodynamics, and the poles, are not "
              "trustworthy.", ""]
    llfw_res = (llfw or {}).get("results")
    names = (fg._fidelity(res) if res is not None else "bem", fg._fidelity(llfw_res) if llfw_res is not None
             else "llfw")
    if names[0] == names[1]:
        names = (f"{names[0]} (1)", f"{names[1]} (2)")
    lines += _lag_table({names[0]: res, names[1]: llfw_res}, identifications={
        names[0]: bem.get("identification"), names[1]: (llfw or {}).get("identification")}) + [""]
    ident_table = identification_table({names[0]: bem.get("identification"),
                                        names[1]: (llfw or {}).get("identification")})
    if ident_table:
        lines += ["### Identification quality per case", "",
                  "Validation error of the identified model on the validation run; the model-free floor is "
                  "the error of the measured frequency response itself (what any linear model of these "
                  "records can reach); off-block coherence ratio: mean integral coherence between "
                  f"collective and differential coordinates over the mean within them (paper Fig. 5; below "
                  f"{BLOCK_RATIO_LIMIT} the matrix is block-diagonal); aerodynamic states: the poles of the "
                  "rational approximation.", ""] + ident_table + [""]
    if previous is not None:
        table = _previous_table({names[0]: res, names[1]: llfw_res}, previous)
        if table:
            lines += ["### Against the previous release", ""] + table + [""]

    if notes:
        lines += [notes.strip(), ""]

    lines += ["## The paper's findings", ""]
    sets = [(names[0], bem)] + ([(names[1], llfw)] if llfw and llfw.get("results") is not None else [])
    for name, data in sets:
        findings = [block_diagonal_finding(data.get("identification")), critical_lag_finding(data.get("results")),
                    lag_growth_finding(data.get("results")), coincidence_finding(data.get("results"))]
        if len(sets) > 1:
            lines += [f"**{name}**:", ""]
        for k, f in enumerate(findings, 1):
            lines.append(f"{k}. {f.markdown()}")
        lines.append("")

    lines += ["## Run times", "",
              "Wall times of the steps from the provenance records (reused steps: the time of the run "
              "that computed them). The steps of different cases run in parallel on the workers, so the "
              "sum exceeds the run's wall time.", ""]
    for name, t in times.items():
        lines += [f"**{name}** ({t['cases']} cases, {t['computed']} steps computed, {t['reused']} reused"
                  + (f"; last run: {t['wall']:.1f} s from start to the last log line" if t.get("wall") is not None
                     else "") + "):",
                  ""]
        if t.get("executor") or t.get("machine"):
            lines += [f"Executor: {t.get('executor') or '?'}; machine: {t.get('machine') or '?'}.", ""]
        lines += ["| step | steps | total wall time (s) | mean (s) |", "|---|---|---|---|"]
        for step, (total, count) in t["by_step"].items():
            lines.append(f"| {step} | {count} | {total:.1f} | {total / max(count, 1):.2f} |")
        lines += [f"| all | {sum(c for _, c in t['by_step'].values())} | {t['total']:.1f} | |", ""]

    if figures:
        lines += ["## Figures", ""]
        for name, path in figures.items():
            rel = Path(path).resolve().relative_to(out.parent.resolve()) if Path(path).resolve().is_relative_to(
                out.parent.resolve()) else Path(path)
            lines += [f"![{name}]({rel.as_posix()})", ""]
    return "\n".join(lines).rstrip() + "\n"


def report(bem_dir: Path, llfw_dir: Path | None, out: Path, *, draw: bool = True,
           previous: Path | None = None, notes: Path | None = None) -> Path:
    """Write the Markdown report of a Sharpe study.

    Parameters
    ----------
    bem_dir : Path
        Output directory of the BEM study (``rotorstab run workflows/sharpe_hover.yaml``).
    llfw_dir : Path, optional
        Output directory of the lifting-line/free-wake study (its column reads "not run" if None).
    out : Path
        The Markdown file (e.g. ``docs/sharpe.md``); the figures go to ``out.parent/"figures"``.
    draw : bool
        Draw the figures.
    previous : Path, optional
        CSV of an earlier release's lag decay rates (:func:`read_previous`), shown beside the new ones.
    notes : Path, optional
        Markdown of the study's own discussion (e.g. why two fidelities differ), after the lag tables.

    Returns
    -------
    Path
        ``out``.
    """
    bem_dir, out = Path(bem_dir), Path(out)
    bem = fg.load_study(bem_dir)
    llfw = fg.load_study(Path(llfw_dir)) if llfw_dir is not None else None
    try:
        workflow = _workflow_of(bem.get("results"), bem_dir)
    except Exception as exc:  # the tables that need it say so
        log.warning("report: workflow not available: %s", exc)
        workflow = None
    tables = None
    if workflow is not None:
        try:
            tables = frequency_tables(workflow)
        except Exception as exc:  # the report says "not computed"
            log.warning("report: frequencies not computed: %s", exc)
    times = {"bem": run_times(bem_dir, bem.get("results"))}
    if llfw is not None:
        times["llfw"] = run_times(Path(llfw_dir), llfw.get("results"))
    drawn: dict[str, Path] = {}
    if draw:
        extra = {"llfw": llfw["results"]} if llfw and llfw.get("results") is not None else None
        jobs = fg.figure_jobs(workflow, bem, extra_results=extra)
        drawn = fg.draw_figures(jobs, out.parent / "figures", dpi=DOCS_DPI)
    else:  # link the figures already there
        drawn = {p.stem: p for p in sorted((out.parent / "figures").glob("fig*.png"))}
    sources = {"bem": bem_dir, "llfw": llfw_dir, "previous": previous, "notes": notes}
    text = render(bem, llfw, tables=tables, workflow=workflow, times=times, figures=drawn, out=out,
                  sources=sources, previous=read_previous(previous) if previous is not None else None,
                  notes=Path(notes).read_text() if notes is not None else None)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command-line arguments of the report (``rotorstab report`` and ``python -m rotorstab.post.report``)."""
    p.add_argument("results_dir", type=Path, help="output directory of the BEM study")
    p.add_argument("--llfw", type=Path, default=None, help="output directory of the lifting-line/free-wake study")
    p.add_argument("--out", type=Path, default=Path("docs/sharpe.md"), help="Markdown file to write")
    p.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    p.add_argument("--previous", type=Path, default=None,
                   help="CSV of an earlier release's lag decay rates to show beside the new ones")
    p.add_argument("--notes", type=Path, default=None,
                   help="Markdown file of the study's own discussion, placed after the lag tables")


def run_from_args(args: argparse.Namespace) -> int:
    """Write the report for parsed :func:`add_arguments` arguments; exit status."""
    if not args.results_dir.is_dir():
        print(f"rotorstab report: {args.results_dir} is not a directory", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(message)s")
    for flag, value in (("--previous", args.previous), ("--notes", args.notes)):
        if value is not None and not value.is_file():
            print(f"rotorstab report: {flag} {value} is not a file", file=sys.stderr)
            return 2
    path = report(args.results_dir, args.llfw, args.out, draw=not args.no_figures, previous=args.previous,
                  notes=args.notes)
    print(path)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m rotorstab.post.report RESULTS_DIR [--llfw DIR] [--out FILE] [--no-figures] [--previous CSV]
    [--notes MD]``."""
    p = argparse.ArgumentParser(prog="rotorstab report", description=__doc__.splitlines()[0])
    add_arguments(p)
    return run_from_args(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
