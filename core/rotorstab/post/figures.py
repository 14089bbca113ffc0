"""The study figures: one PNG per figure of the paper (Figs. 2-10), from the result files.

Each figure is a plain function taking datasets (``trim.nc``, ``identification.nc``,
``results.nc`` as opened by :func:`rotorstab.open_results`) and an output path,
in the style of ``scipy.signal``, so the report (:mod:`rotorstab.post.report`) and a
user's notebook can call them one by one.  :func:`study_figures` is what the
engine calls after a run (``output.plots: true``): it draws every figure whose
data exist and logs a warning for the others, it never raises.

Conventions of the plots (paper §5):

* the pole maps and root loci put the real part of the eigenvalue
  ``Re λ`` (1/s) on the abscissa and the frequency ``Im λ / 2π`` (Hz) on the
  ordinate, so a pole is stable left of the imaginary axis and the lag mode
  reads directly as "about 25 Hz";
* the case "at 6 deg" is the sweep case closest to 6 deg of collective (the
  paper's Figs. 4-8), or the first successful case of a sweep of another
  parameter;
* the critical pole of a (sub)system is its least damped structural pole
  (smallest decay rate ``σ = -Re λ`` among the poles not labelled ``aero<k>``).

Matplotlib is used through :class:`matplotlib.figure.Figure` (no pyplot, no GUI
backend), so figures can be drawn in worker processes.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

__all__ = [
    "study_figures", "campbell_figure", "root_moments_figure", "induced_velocity_figure",
    "integral_coherence_figure", "coherence_figure", "rma_validation_figure", "pole_map_figure",
    "root_locus_figure", "lag_decay_figure", "sweep_dim", "ok_cases", "select_case", "critical_pole",
    "subsystem_poles", "lag_poles", "load_study", "cases_dataset", "figure_jobs", "draw_figures",
    "REFERENCE_COLLECTIVE",
]

log = logging.getLogger("rotorstab")

#: collective pitch (degree) of the paper's single-case figures (Figs. 4-8)
REFERENCE_COLLECTIVE = 6.0
_DPI = 110


# --------------------------------------------------------------------------- dataset helpers

def sweep_dim(ds: xr.Dataset) -> str | None:
    """The sweep dimension of an assembled result file (the dimension of ``case_status``)."""
    if "case_status" in ds and ds["case_status"].ndim == 1:
        return str(ds["case_status"].dims[0])
    for name in ("collective_pitch", "rotor_speed"):
        if name in ds.dims:
            return name
    return None


def ok_cases(ds: xr.Dataset) -> xr.Dataset:
    """The cases of the sweep whose status is ``ok`` (all of them without ``case_status``)."""
    dim = sweep_dim(ds)
    if dim is None or "case_status" not in ds:
        return ds
    ok = np.array([str(s) == "ok" for s in ds["case_status"].values])
    return ds.isel({dim: np.flatnonzero(ok)})


def select_case(ds: xr.Dataset, collective: float = REFERENCE_COLLECTIVE) -> xr.Dataset:
    """The successful case closest to ``collective`` (degree); the sweep dimension is dropped.

    Raises
    ------
    LookupError
        No successful case.
    """
    ds = ok_cases(ds)
    dim = sweep_dim(ds)
    if dim is None:
        return ds
    if ds.sizes.get(dim, 0) == 0:
        raise LookupError("no successful case in the sweep")
    if dim == "collective_pitch":
        k = int(np.argmin(np.abs(ds[dim].values - collective)))
    else:
        k = 0
    return ds.isel({dim: k})


def _case_text(ds: xr.Dataset) -> str:
    for name in ("collective_pitch", "rotor_speed"):
        if name in ds.coords and ds[name].ndim == 0:
            unit = ds[name].attrs.get("units", "")
            unit = "deg" if unit == "degree" else unit
            return f"{name.replace('_', ' ')} {float(ds[name]):.3g} {unit}"
    return ""


def _prefix(system: str) -> str:
    return "" if system == "complete" else f"{system}_"


def subsystem_poles(case: xr.Dataset, system: str = "complete") -> dict[str, np.ndarray] | None:
    """Poles of one system of a single-case ``results`` dataset.

    Parameters
    ----------
    case : xarray.Dataset
        One case of ``results.nc`` (see :func:`select_case`).
    system : str
        ``complete``, ``collective``, ``differential`` or ``structural``.

    Returns
    -------
    dict or None
        ``real`` (1/s), ``frequency`` (Hz), ``decay_rate`` (1/s), ``damping_ratio`` (1), ``label``
        (str), finite poles only; None if the system is not in the dataset.
    """
    p = _prefix(system)
    names = {"real": f"{p}eigenvalue_real", "frequency": f"{p}frequency", "decay_rate": f"{p}decay_rate",
             "damping_ratio": f"{p}damping_ratio", "label": f"{p}mode_label"}
    if names["real"] not in case or names["frequency"] not in case:
        return None
    out: dict[str, np.ndarray] = {}
    for key, var in names.items():
        if var in case:
            out[key] = np.asarray(case[var].values).ravel()
    n = out["real"].size
    out.setdefault("decay_rate", -out["real"])
    out.setdefault("label", np.array([f"pole{k}" for k in range(n)]))
    if "damping_ratio" not in out:
        lam = np.abs(out["real"] + 2j * np.pi * out["frequency"])
        out["damping_ratio"] = np.where(lam > 0, -out["real"] / np.where(lam > 0, lam, 1.0), np.nan)
    keep = np.isfinite(out["real"]) & np.isfinite(out["frequency"])
    out = {k: v[keep] for k, v in out.items()}
    out["label"] = np.array([str(s) for s in out["label"]])
    return out


def _structural_mask(poles: dict[str, np.ndarray]) -> np.ndarray:
    """Poles of structural modes: not labelled ``aero<k>`` (the RMA's hidden states)."""
    return np.array([not lab.startswith("aero") for lab in poles["label"]], dtype=bool)


def critical_pole(case: xr.Dataset, system: str = "complete") -> dict[str, Any] | None:
    """The least damped structural pole of one system of a single case.

    Returns
    -------
    dict or None
        ``label``, ``real`` (1/s), ``frequency`` (Hz), ``decay_rate`` (1/s), ``damping_ratio`` (1);
        None if the system has no structural pole.
    """
    poles = subsystem_poles(case, system)
    if poles is None:
        return None
    mask = _structural_mask(poles)
    if not mask.any():
        return None
    idx = np.flatnonzero(mask)
    k = idx[int(np.argmin(poles["decay_rate"][idx]))]
    return {key: (str(v[k]) if key == "label" else float(v[k])) for key, v in poles.items()}


def lag_poles(results: xr.Dataset, mode: str = "lag1", system: str = "complete") -> dict[str, np.ndarray]:
    """Decay rate, damping ratio and frequency of the lag poles along the sweep.

    For each multiblade coordinate of ``mode`` (``lag1_collective``, ``lag1_differential``, ...) the
    pole carrying exactly that label is taken in every case (NaN where it is absent).  The labels
    are the stability plugin's ``track_label`` (modes followed along the sweep by their shapes)
    when present, else ``mode_label``: near a frequency crossing the per-case label can jump to
    another pole (Sharpe at 12 deg: ``lag1_differential`` on a 19.7 Hz flap-like pole, the tracked
    lag pole at 30.5 Hz labelled ``lag1_differential#2``).

    Returns
    -------
    dict
        ``sweep`` (values of the sweep coordinate) and, per label, a dict of ``decay_rate`` (1/s),
        ``damping_ratio`` (1), ``frequency`` (Hz) arrays along the sweep.
    """
    p = _prefix(system)
    dim = sweep_dim(results)
    lab_var = f"{p}track_label" if f"{p}track_label" in results else f"{p}mode_label"
    if dim is None or lab_var not in results:
        return {"sweep": np.array([])}
    res = ok_cases(results)
    labels = np.asarray(res[lab_var].values)
    wanted = sorted({str(s) for s in labels.ravel() if str(s).startswith(f"{mode}_") and "#" not in str(s)})
    if not wanted:
        # structural models without multiblade names (a single blade): plain mode label
        wanted = sorted({str(s) for s in labels.ravel() if str(s) == mode})
    out: dict[str, Any] = {"sweep": np.asarray(res[dim].values, dtype=float)}
    for name in wanted:
        rows = {"decay_rate": [], "damping_ratio": [], "frequency": []}
        for k in range(res.sizes[dim]):
            hit = np.flatnonzero(labels[k] == name)
            for key in rows:
                var = f"{p}{key}"
                rows[key].append(float(res[var].values[k, hit[0]]) if hit.size and var in res else np.nan)
        out[name] = {key: np.array(v) for key, v in rows.items()}
    return out


def _figure(figsize: tuple[float, float] = (7.0, 5.0)) -> Any:
    from matplotlib.figure import Figure  # no pyplot: no GUI backend, safe in workers

    return Figure(figsize=figsize, dpi=_DPI)


def _save(fig: Any, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def _require(ds: xr.Dataset | None, *names: str) -> xr.Dataset:
    if ds is None:
        raise LookupError("dataset not available")
    missing = [n for n in names if n not in ds]
    if missing:
        raise LookupError(f"variables missing: {', '.join(missing)}")
    return ds


def _unit(da: xr.DataArray) -> str:
    u = str(da.attrs.get("units", ""))
    return "deg" if u == "degree" else u


def _sweep_label(ds: xr.Dataset, dim: str) -> str:
    return f"{dim.replace('_', ' ')} ({_unit(ds[dim])})" if dim in ds.coords else dim


# --------------------------------------------------------------------------- Fig. 2

def campbell_figure(workflow: Any, path: str | Path, n_speeds: int = 41, max_per_rev: int = 6) -> Path:
    """Campbell diagram from 0 to the workflow's rotor speed (paper Fig. 2).

    Parameters
    ----------
    workflow : rotorstab.engine.workflow.Workflow
        Gives the rotor, the structural plugin and the rotor speed (rad/s).
    path : str or Path
        Output PNG.
    n_speeds : int
        Rotor speeds computed between 0 and the workflow's rotor speed.
    max_per_rev : int
        Per-rev lines 1/rev ... ``max_per_rev``/rev.
    """
    from rotorstab.engine.registry import get_registry
    from rotorstab.post.campbell import campbell, plot_campbell

    name, options = workflow.models["structure"]
    structure = get_registry().create("structure", name, options)
    top = float(workflow.condition.rotor_speed)
    if workflow.sweep_parameter == "rotor_speed":
        top = max(top, max(float(c.condition.rotor_speed) for c in workflow.cases))
    if not top > 0.0:
        raise LookupError("the workflow has no positive rotor speed")
    ds = campbell(workflow.rotor, structure, np.linspace(0.0, top, n_speeds))
    # the modes of the study (identification.modes), as in the paper's Fig. 2; all without that list
    wanted = set((getattr(workflow, "identification", None) or {}).get("modes") or [])
    modes = [m for m in ds["mode"].values if m in wanted]  # in the frequency order of campbell()
    if modes:
        ds = ds.sel(mode=modes)
    return plot_campbell(ds, path, measured=workflow.rotor.measured_frequencies or None,
                         max_per_rev=max_per_rev,
                         title=f"Fig. 2 - Campbell diagram, {workflow.rotor.name} rotor "
                               f"(structure: {name}), collective 0 deg")


# --------------------------------------------------------------------------- Fig. 3

def root_moments_figure(trim: xr.Dataset, path: str | Path) -> Path:
    """Root flap, lag and torsion moments of the trimmed blade against the sweep (paper Fig. 3)."""
    dim = sweep_dim(trim)
    names = [("root_flap_moment", "flap"), ("root_lag_moment", "lag"), ("root_torsion_moment", "torsion")]
    present = [(n, lab) for n, lab in names if n in trim]
    if not present:
        present = [(f"aero_{n}", lab) for n, lab in names if f"aero_{n}" in trim]
    if dim is None or not present:
        raise LookupError("no root moments in the trim results")
    trim = ok_cases(trim)
    fig = _figure((7.0, 7.5))
    axes = fig.subplots(len(present), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (var, lab) in zip(axes, present, strict=True):
        ax.plot(trim[dim].values, trim[var].values, "o-", color="tab:red", ms=4)
        ax.set_ylabel(f"{lab} moment ({_unit(trim[var])})")
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
    axes[-1].set_xlabel(_sweep_label(trim, dim))
    src = "aerodynamic " if present[0][0].startswith("aero_") else ""
    axes[0].set_title(f"Fig. 3 - {src}blade root moments at the hub radius, one blade")
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 4

def induced_velocity_figure(trim: xr.Dataset, path: str | Path, collective: float = REFERENCE_COLLECTIVE,
                            radius: float | None = None) -> Path:
    """Induced velocity along the blade at the case closest to ``collective`` (degree) (paper Fig. 4).

    ``radius`` (m), if given, puts r/R on the abscissa instead of r (m).
    """
    case = select_case(_require(trim, "induced_velocity"), collective)
    v = case["induced_velocity"]
    if v.ndim != 1:
        raise LookupError(f"induced_velocity has dims {v.dims}, expected (station,)")
    r = np.asarray(v[v.dims[0]].values, dtype=float)
    fig = _figure()
    ax = fig.add_subplot()
    if radius:
        ax.plot(r / radius, v.values, "s-", color="tab:green", ms=4)
        ax.set_xlabel("r/R (1)")
        ax.set_xlim(0.0, 1.0)
    else:
        ax.plot(r, v.values, "s-", color="tab:green", ms=4)
        ax.set_xlabel(f"station radius ({_unit(v[v.dims[0]])})")
    ax.set_ylabel(f"induced velocity, positive down ({_unit(v)})")
    ax.set_title(f"Fig. 4 - induced velocity along the blade, {_case_text(case)}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 5

def integral_coherence_figure(identification: xr.Dataset, path: str | Path,
                              collective: float = REFERENCE_COLLECTIVE) -> Path:
    """Integral coherence matrix, Eq. (12): inputs in rows, outputs in columns (paper Fig. 5)."""
    case = select_case(_require(identification, "integral_coherence"), collective)
    ic = case["integral_coherence"]
    out_dim, in_dim = ic.dims  # (output, coordinate)
    mat = np.asarray(ic.transpose(in_dim, out_dim).values, dtype=float)
    rows = [str(s) for s in ic[in_dim].values]
    cols = [str(s) for s in ic[out_dim].values]
    n_in, n_out = mat.shape
    fig = _figure((1.0 + 0.75 * n_out + 1.8, 1.2 + 0.6 * n_in + 1.5))
    ax = fig.add_subplot()
    im = ax.imshow(mat, cmap="viridis", vmin=0.0, aspect="auto")
    top = np.nanmax(mat) if np.isfinite(mat).any() else 1.0
    for i in range(n_in):
        for j in range(n_out):
            if np.isfinite(mat[i, j]):
                ax.text(j, i, f"{mat[i, j]:.3g}", ha="center", va="center", fontsize=8,
                        color="white" if mat[i, j] < 0.5 * top else "black")
    ax.set_xticks(range(n_out), cols, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(n_in), rows, fontsize=8)
    ax.set_xlabel("output: generalised force of")
    ax.set_ylabel("input: multiblade modal coordinate")
    fig.colorbar(im, ax=ax, label=f"integral coherence ({_unit(ic)})")
    ax.set_title(f"Fig. 5 - integral coherence, Eq. (12), {_case_text(case)}", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 6

def _default_pairs(outputs: list[str], inputs: list[str]) -> list[tuple[str, str]]:
    """(input, output): the first coordinate on its own force, and the first differential (or second)
    coordinate on the first force (the paper's cells 1-1 and 2-1 of Fig. 5)."""
    first = inputs[0]
    own = first if first in outputs else outputs[0]
    other = next((c for c in inputs if c.endswith("_differential")), inputs[1] if len(inputs) > 1 else first)
    pairs = [(first, own)]
    if other != first or own != outputs[0]:
        pairs.append((other, own))
    return pairs


def coherence_figure(identification: xr.Dataset, path: str | Path, collective: float = REFERENCE_COLLECTIVE,
                     pairs: list[tuple[str, str]] | None = None) -> Path:
    """Coherence against frequency of transfer functions (input, output) (paper Fig. 6).

    ``pairs`` default: the first coordinate to its own generalised force and the first differential
    coordinate to the same force.
    """
    case = select_case(_require(identification, "coherence"), collective)
    coh = case["coherence"]
    f_dim = coh.dims[0]
    out_dim, in_dim = coh.dims[1], coh.dims[2]
    outputs = [str(s) for s in coh[out_dim].values]
    inputs = [str(s) for s in coh[in_dim].values]
    pairs = pairs or _default_pairs(outputs, inputs)
    fig = _figure((7.0, 2.2 + 2.4 * len(pairs)))
    axes = fig.subplots(len(pairs), 1, sharex=True, squeeze=False)[:, 0]
    freq = np.asarray(coh[f_dim].values, dtype=float)
    ic = case["integral_coherence"] if "integral_coherence" in case else None
    for ax, (inp, outp) in zip(axes, pairs, strict=True):
        ax.plot(freq, coh.sel({out_dim: outp, in_dim: inp}).values, color="tab:blue")
        note = ""
        if ic is not None:
            note = f", integral {float(ic.sel({ic.dims[0]: outp, ic.dims[1]: inp})):.3g} {_unit(ic)}"
        ax.set_title(f"{inp} -> force of {outp}{note}", fontsize=9)
        ax.set_ylabel(f"coherence ({_unit(coh)})")
        ax.set_ylim(-0.02, 1.05)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel(f"frequency ({_unit(coh[f_dim])})")
    fig.suptitle(f"Fig. 6 - transfer function coherence, {_case_text(case)}", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 7

def rma_validation_figure(identification: xr.Dataset, path: str | Path, collective: float = REFERENCE_COLLECTIVE,
                          output: str | None = None, run: int = 0) -> Path:
    """RMA time-domain validation: input and generalised force, solver vs RMA (paper Fig. 7).

    ``output`` default: the first generalised force (``flap1_collective`` for the Sharpe study).
    """
    case = select_case(_require(identification, "validation_input", "validation_force", "validation_force_rma"),
                       collective)
    q, f, f_rma = case["validation_input"], case["validation_force"], case["validation_force_rma"]
    run_dim, t_dim, in_dim = q.dims
    out_dim = f.dims[2]
    if q.sizes[run_dim] == 0:
        raise LookupError("no validation run")
    q, f, f_rma = (x.isel({run_dim: run}) for x in (q, f, f_rma))
    output = output or str(f[out_dim].values[0])
    t = np.asarray(q[t_dim].values, dtype=float)
    fig = _figure((8.0, 6.0))
    ax_in, ax_out = fig.subplots(2, 1, sharex=True)
    # the input of the output's own coordinate (the paper's Fig. 7 shows one input); the other
    # coordinates, excited at the same time by the validation design, are only counted
    shown = output if output in [str(c) for c in q[in_dim].values] else str(q[in_dim].values[0])
    active = int(sum(np.any(np.abs(q.sel({in_dim: c}).values) > 0) for c in q[in_dim].values))
    ax_in.plot(t, q.sel({in_dim: shown}).values, color="tab:blue", lw=0.9)
    ax_in.set_ylabel(f"input q_M {shown} ({_unit(q)})")
    ax_in.set_title(f"validation input ({active} of {q.sizes[in_dim]} coordinates excited at once)",
                    fontsize=9)
    ax_in.grid(alpha=0.3)
    ax_out.plot(t, f.sel({out_dim: output}).values, color="tab:blue", lw=1.2, label="aerodynamic solver")
    ax_out.plot(t, f_rma.sel({out_dim: output}).values, color="tab:red", lw=1.0, ls="--", label="RMA, Eq. (9)")
    ax_out.set_ylabel(f"generalised force {output} ({_unit(f)})")
    ax_out.set_xlabel(f"time ({_unit(q[t_dim])})")
    ax_out.grid(alpha=0.3)
    ax_out.legend(fontsize=8)
    err = ""
    if "validation_error" in case:
        ve = case["validation_error"]
        try:
            err = f", normalised RMS error {float(ve.isel({ve.dims[0]: run}).sel({ve.dims[1]: output})):.3g}"
        except (KeyError, IndexError, ValueError):
            err = ""
    fig.suptitle(f"Fig. 7 - RMA time-domain validation, {_case_text(case)}{err}", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 8

_SYSTEMS = (  # system, marker, colour, legend
    ("complete", "o", "black", "complete system"),
    ("collective", "*", "tab:red", "collective subsystem"),
    ("differential", "*", "tab:blue", "differential subsystem"),
    ("structural", "s", "tab:blue", "structure without aerodynamics"),
)


def pole_map_figure(results: xr.Dataset, path: str | Path, collective: float = REFERENCE_COLLECTIVE) -> Path:
    """Poles at the case closest to ``collective`` (degree): complete system, collective and
    differential subsystems, structural poles; zoom on the critical pole (paper Fig. 8).

    Left panel: all poles; the abscissa spans the structural poles, the faster aerodynamic
    (hidden-state) poles off scale are counted in the title.  Right panel: the critical pole of the
    complete system with the nearest structural pole of each subsystem.
    """
    case = select_case(_require(results, "eigenvalue_real", "frequency"), collective)
    systems = [(s, m, c, lab, subsystem_poles(case, s)) for s, m, c, lab in _SYSTEMS]
    systems = [x for x in systems if x[4] is not None and x[4]["real"].size]
    structural_re = np.concatenate([p["real"][_structural_mask(p)] for *_, p in systems])
    if structural_re.size == 0:
        structural_re = np.concatenate([p["real"] for *_, p in systems])
    left = min(float(structural_re.min()), 0.0)
    right = max(float(structural_re.max()), 0.0)
    span = max(right - left, 1e-3)
    xlim = (left - 0.1 * span, right + 0.1 * span)
    crit = critical_pole(case)
    fig = _figure((11.0, 5.5))
    if crit is not None:
        ax, zoom = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2.2, 1.0]})
    else:
        ax, zoom = fig.add_subplot(), None
    hidden = 0
    for system, marker, colour, label, p in systems:
        inside = (p["real"] >= xlim[0]) & (p["real"] <= xlim[1])
        hidden = max(hidden, int((~inside).sum()))
        ax.scatter(p["real"][inside], p["frequency"][inside], **_marker_style(system, marker, colour),
                   label=label)
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.set_xlim(*xlim)
    f_top = max(float(np.nanmax(p["frequency"])) for *_, p in systems)
    ax.set_ylim(-1.0, 1.12 * f_top + 1.0)  # room above the highest pole for the legend and notes
    ax.set_xlabel("real part of the eigenvalue, Re(lambda) (1/s)")
    ax.set_ylabel("frequency, Im(lambda)/2pi (Hz)")
    title = f"Fig. 8 - poles of the aeroelastic system, {_case_text(case)}"
    if hidden:
        title += f"\n({hidden} faster aerodynamic poles off scale, not shown)"
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    if zoom is not None and crit is not None:
        _critical_zoom(ax, zoom, systems, crit)
    fig.tight_layout()
    return _save(fig, path)


def _marker_style(system: str, marker: str, colour: str, scale: float = 1.0) -> dict:
    # the complete system on top, small and filled, so the subsystem stars under it stay visible
    if system == "complete":
        return {"marker": "o", "s": 14 * scale, "facecolors": "black", "edgecolors": "black", "zorder": 5}
    if system == "structural":
        return {"marker": "s", "s": 36 * scale, "facecolors": "none", "edgecolors": colour, "zorder": 3}
    return {"marker": marker, "s": 90 * scale, "facecolors": colour, "edgecolors": colour, "alpha": 0.8,
            "zorder": 4}


def _critical_zoom(ax: Any, zoom: Any, systems: list, crit: dict) -> None:
    """Zoom on the critical pole, with the nearest structural pole of each other system."""
    near_re, near_f = [crit["real"]], [crit["frequency"]]
    for system, marker, colour, label, p in systems:
        mask = _structural_mask(p)
        if not mask.any():
            continue
        idx = np.flatnonzero(mask)
        k = idx[int(np.argmin(np.abs(p["frequency"][idx] - crit["frequency"])
                              + np.abs(p["real"][idx] - crit["real"])))]
        if system == "structural" and abs(p["real"][k] - crit["real"]) > 0.5 * abs(crit["real"]) + 1.0:
            continue  # the undamped structural pole would stretch the zoom to the axis
        zoom.scatter([p["real"][k]], [p["frequency"][k]], **_marker_style(system, marker, colour, 2.0),
                     label=f"{label}: {p['label'][k]}\n{p['frequency'][k]:.2f} Hz, "
                           f"sigma {-p['real'][k]:.3g} 1/s")
        near_re.append(p["real"][k])
        near_f.append(p["frequency"][k])
    dr = max(float(np.ptp(near_re)), 0.05 * abs(crit["real"]), 1e-3)
    df = max(float(np.ptp(near_f)), 0.01 * abs(crit["frequency"]), 1e-2)
    zoom.set_xlim(min(near_re) - 0.5 * dr, max(near_re) + 0.5 * dr)
    zoom.set_ylim(min(near_f) - 0.5 * df, max(near_f) + 1.6 * df)
    from matplotlib.ticker import MaxNLocator

    zoom.xaxis.set_major_locator(MaxNLocator(4))
    zoom.set_xlabel("Re(lambda) (1/s)")
    zoom.set_ylabel("frequency (Hz)")
    zoom.set_title(f"critical pole: {crit['label']}", fontsize=10)
    zoom.grid(alpha=0.3)
    zoom.legend(fontsize=7, loc="upper left")
    ax.indicate_inset_zoom(zoom, edgecolor="0.5") if hasattr(ax, "indicate_inset_zoom") else None
    ax.annotate("critical", (crit["real"], crit["frequency"]), xytext=(-50, -30), textcoords="offset points",
                fontsize=8, arrowprops={"arrowstyle": "->", "color": "0.3"})


# --------------------------------------------------------------------------- Fig. 9

def root_locus_figure(results: xr.Dataset, path: str | Path, system: str = "collective") -> Path:
    """Structural poles along the sweep, coloured by the sweep value (paper Fig. 9).

    ``system``: ``collective`` (the paper's choice: the collective subsystem), or ``complete``,
    ``differential``; falls back to the complete system when the subsystem is absent.
    """
    dim = sweep_dim(results)
    if dim is None:
        raise LookupError("no sweep dimension")
    res = ok_cases(results)
    if f"{_prefix(system)}eigenvalue_real" not in res:
        system = "complete"
    _require(res, f"{_prefix(system)}eigenvalue_real", f"{_prefix(system)}frequency")
    values = np.asarray(res[dim].values, dtype=float)
    if values.size == 0:
        raise LookupError("no successful case")
    fig = _figure((8.0, 6.0))
    ax = fig.add_subplot()
    from matplotlib.colors import Normalize

    norm = Normalize(vmin=values.min(), vmax=values.max() if values.max() > values.min() else values.min() + 1)
    cmap = "viridis"
    tracks: dict[str, list[tuple[float, float, float]]] = {}
    sc = None
    for k, v in enumerate(values):
        p = subsystem_poles(res.isel({dim: k}), system)
        if p is None:
            continue
        mask = _structural_mask(p)
        sc = ax.scatter(p["real"][mask], p["frequency"][mask], c=np.full(mask.sum(), v), cmap=cmap, norm=norm,
                        s=25, edgecolors="k", linewidths=0.3, zorder=3)
        for lab, re, fr in zip(p["label"][mask], p["real"][mask], p["frequency"][mask], strict=True):
            tracks.setdefault(lab, []).append((v, re, fr))
    for lab, pts in tracks.items():  # connect the poles of one mode label through the sweep
        pts.sort()
        ax.plot([x[1] for x in pts], [x[2] for x in pts], color="0.6", lw=0.7, zorder=2)
        ax.annotate(lab, (pts[-1][1], pts[-1][2]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axvline(0.0, color="0.4", lw=0.8)
    lo, hi = ax.get_xlim()
    ax.set_xlim(lo, hi + 0.15 * (hi - lo))  # room for the labels at the right end of the tracks
    if sc is not None:
        fig.colorbar(sc, ax=ax, label=_sweep_label(res, dim))
    ax.set_xlabel("real part of the eigenvalue, Re(lambda) (1/s)")
    ax.set_ylabel("frequency, Im(lambda)/2pi (Hz)")
    which = "collective subsystem" if system == "collective" else f"{system} system"
    ax.set_title(f"Fig. 9 - root locus against {dim.replace('_', ' ')}, {which} (structural poles)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- Fig. 10

def lag_decay_figure(results: dict[str, xr.Dataset] | xr.Dataset, path: str | Path, mode: str = "lag1") -> Path:
    """Lag decay rate (and damping ratio) against the sweep, for one or several fidelities (paper Fig. 10).

    Parameters
    ----------
    results : dict or Dataset
        ``{fidelity name: results dataset}`` (or a single dataset).
    mode : str
        Mode name whose multiblade poles are plotted.
    """
    if isinstance(results, xr.Dataset):
        results = {"computed": results}
    series = {name: lag_poles(ds, mode) for name, ds in results.items() if ds is not None}
    series = {name: s for name, s in series.items() if len(s) > 1}
    if not series:
        raise LookupError(f"no {mode} poles in the results")
    any_ds = next(ds for name, ds in results.items() if name in series)
    dim = sweep_dim(any_ds)
    fig = _figure((7.5, 7.0))
    ax_s, ax_z = fig.subplots(2, 1, sharex=True)
    markers = iter("osD^v<>")
    styles = iter(["-", "--", "-.", ":"] * 4)
    for fidelity, s in series.items():
        ls = next(styles)
        for label in (k for k in s if k != "sweep"):
            m = next(markers, "o")
            name = f"{fidelity}: {label}" if len(series) > 1 or fidelity != "computed" else label
            ax_s.plot(s["sweep"], s[label]["decay_rate"], ls=ls, marker=m, ms=4, label=name)
            ax_z.plot(s["sweep"], 100.0 * s[label]["damping_ratio"], ls=ls, marker=m, ms=4, label=name)
        markers = iter("osD^v<>")
    ax_s.set_ylabel("lag decay rate sigma = -Re(lambda) (1/s)")
    ax_z.set_ylabel("lag damping ratio (%)")
    ax_z.set_xlabel(_sweep_label(any_ds, dim) if dim else "case")
    for ax in (ax_s, ax_z):
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.4", lw=0.8)  # below: unstable
        ax.legend(fontsize=8)
    ax_s.set_title(f"Fig. 10 - {mode} decay rate and damping ratio against {dim.replace('_', ' ') if dim else 'case'}",
                   fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# --------------------------------------------------------------------------- the engine's entry point

def _open(files: dict[str, Path], name: str) -> xr.Dataset | None:
    from rotorstab.engine.results import open_dataset

    path = files.get(name)
    if path is None or not Path(path).exists():
        return None
    try:
        return open_dataset(path)
    except Exception:  # an unreadable file only costs its figures
        log.warning("figures: cannot read %s", path, exc_info=True)
        return None


def _case_value(ds: xr.Dataset) -> tuple[str, float] | None:
    from rotorstab.engine import provenance

    try:
        case = provenance.read(ds)["case"]
        return str(case["parameter"]), float(case["value"])
    except Exception:  # no case record: not a case file
        return None


def cases_dataset(directory: Path, step: str) -> xr.Dataset | None:
    """Concatenate the per-case step files ``directory/cases/*/<step>.nc`` along the sweep.

    The fallback when the assembled file (``identification.nc``, ...) is missing.  Variables on an
    unindexed dimension whose size differs between cases (e.g. the RMA's ``pole_count`` trials) are
    left out; indexed dimensions are outer-joined (NaN where a case has fewer entries).
    """
    from rotorstab.engine.results import open_dataset

    found: list[tuple[float, xr.Dataset]] = []
    param = None
    for path in sorted(Path(directory, "cases").glob(f"*/{step}.nc")):
        try:
            ds = open_dataset(path)
        except Exception:  # a broken cache file: skip that case
            log.warning("cannot read %s", path)
            continue
        cv = _case_value(ds)
        if cv is None:
            continue
        param = cv[0]
        found.append((cv[1], ds))
    if not found or param is None:
        return None
    found.sort(key=lambda x: x[0])
    sizes: dict[str, set[int]] = {}
    for _, ds in found:
        for dim, n in ds.sizes.items():
            if dim not in ds.indexes:
                sizes.setdefault(dim, set()).add(n)
    bad = {d for d, n in sizes.items() if len(n) > 1}
    parts = [ds.drop_vars([v for v in ds.variables if set(ds[v].dims) & bad]).drop_attrs(deep=False)
             for _, ds in found]
    values = np.array([v for v, _ in found])
    out = xr.concat(parts, dim=param, join="outer", coords="minimal", compat="override",
                    combine_attrs="drop_conflicts")
    unit = "degree" if param == "collective_pitch" else ""
    out = out.assign_coords({param: (param, values, {"units": unit, "long_name": param.replace("_", " ")})})
    out["case_status"] = ((param,), np.array(["ok"] * values.size), {"units": "1", "long_name": "case status"})
    for var in out.data_vars:
        if var in parts[0]:
            out[var].attrs = dict(parts[0][var].attrs)
    # the first case's provenance, workflow text and revision stand for the study's
    out.attrs.update({k: v for k, v in found[0][1].attrs.items()
                      if k in ("provenance", "workflow_text", "source_revision", "rotorstab_version")})
    return out


def load_study(directory: Path, files: dict[str, Path] | None = None) -> dict[str, xr.Dataset | None]:
    """Open ``results``, ``identification``, ``structure`` and ``trim`` of a study directory.

    A file that is missing or unreadable is rebuilt from the per-case step files (see
    :func:`cases_dataset`); None if that fails too.
    """
    directory = Path(directory)
    files = dict(files or {})
    steps = {"results": "stability", "identification": "identification", "structure": "structure",
             "trim": "trim"}
    out: dict[str, xr.Dataset | None] = {}
    for name, step in steps.items():
        files.setdefault(name, directory / f"{name}.nc")
        ds = _open(files, name)
        if ds is None:
            try:
                ds = cases_dataset(directory, step)
            except Exception as exc:  # the fallback is best effort
                log.warning("cannot rebuild %s from the case files: %s", name, exc)
                ds = None
            if ds is not None:
                log.warning("%s.nc missing: rebuilt from the case files", name)
        out[name] = ds
    return out


def figure_jobs(workflow: Any, data: dict[str, xr.Dataset | None],
                extra_results: dict[str, xr.Dataset] | None = None) -> dict[str, Callable[[Path], Path]]:
    """Name -> function(path) drawing that figure from the datasets ``data`` (``trim``,
    ``identification``, ``results``; missing ones None); ``extra_results`` adds other fidelities
    to Fig. 10."""
    trim, ident, res = data.get("trim"), data.get("identification"), data.get("results")
    radius = None
    if workflow is not None:
        try:
            radius = float(workflow.rotor.radius)
        except (AttributeError, TypeError, ValueError):
            radius = None
    lag_sets: dict[str, xr.Dataset] = {}
    if res is not None:
        lag_sets[_fidelity(res, workflow)] = res
    lag_sets.update(extra_results or {})
    jobs: dict[str, Callable[[Path], Path]] = {}
    if workflow is not None:
        jobs["fig02_campbell"] = lambda p: campbell_figure(workflow, p)
    jobs.update({
        "fig03_root_moments": lambda p: root_moments_figure(_require(trim), p),
        "fig04_induced_velocity": lambda p: induced_velocity_figure(_require(trim), p, radius=radius),
        "fig05_integral_coherence": lambda p: integral_coherence_figure(_require(ident), p),
        "fig06_coherence": lambda p: coherence_figure(_require(ident), p),
        "fig07_rma_validation": lambda p: rma_validation_figure(_require(ident), p),
        "fig08_pole_map": lambda p: pole_map_figure(_require(res), p),
        "fig09_root_locus": lambda p: root_locus_figure(_require(res), p),
        "fig10_lag_decay": lambda p: lag_decay_figure(lag_sets, p),
    })
    return jobs


def _fidelity(results: xr.Dataset, workflow: Any = None) -> str:
    """The aerodynamic plugin name, from the workflow or the provenance of ``results``."""
    if workflow is not None:
        try:
            return str(workflow.models["aerodynamics"][0])
        except (AttributeError, KeyError, TypeError, IndexError):
            pass
    from rotorstab.engine import provenance

    try:
        return str(provenance.read(results)["plugins"]["aerodynamics"]["name"])
    except Exception:  # no provenance: a plain label
        return "computed"


def draw_figures(jobs: dict[str, Callable[[Path], Path]], directory: Path, dpi: float | None = None) -> dict[str, Path]:
    """Run the figure jobs into ``directory``; a failing figure is logged and skipped.

    ``dpi`` overrides the resolution of the PNG files (smaller copies for the docs).
    """
    import matplotlib

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    done: dict[str, Path] = {}
    with matplotlib.rc_context({"savefig.dpi": dpi if dpi else "figure"}):
        for name, job in jobs.items():
            try:
                done[name] = job(directory / f"{name}.png")
            except Exception as exc:  # a figure without its data is skipped, never fatal
                log.warning("figure %s skipped: %s: %s", name, type(exc).__name__, exc)
                log.debug("figure %s", name, exc_info=True)
    return done


def study_figures(workflow: Any, directory: Path, files: dict[str, Path]) -> dict[str, Path]:
    """Write the study's PNG figures into ``directory/"figures"`` (called by the engine after a run).

    Parameters
    ----------
    workflow : rotorstab.engine.workflow.Workflow
    directory : Path
        The study's output directory.
    files : dict
        Name (``results``, ``identification``, ``structure``, ``trim``) -> path of the files written.

    Returns
    -------
    dict
        Figure name (``fig02_campbell``, ...) -> PNG path, for the figures drawn.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    data = load_study(Path(directory), files)
    try:
        jobs = figure_jobs(workflow, data)
    except Exception:  # defensive: never raise out of the engine's call
        log.warning("figures: cannot prepare the figures", exc_info=True)
        return {}
    return draw_figures(jobs, Path(directory) / "figures")
