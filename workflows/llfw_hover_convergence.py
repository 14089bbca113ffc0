"""Convergence and hover validation of the llfw wake on the Sharpe rotor (docs/llfw.md).

``convergence``: the steady hover state of the ``llfw`` fidelity with its
default options and with one setting changed at a time (kept wake doubled,
far-wake depth doubled, lattice doubled, panel count, time step, sub-sampled
convection, no far-wake closure) at 3, 6 and 12 degree collective, and BEM with the same polar:

* ``docs/data/llfw_convergence.csv``: thrust, power, induced-power factor,
  inflow at r/R = 0.2 ... 0.9, root-panel angle of attack, marched
  revolutions and wall time per run;
* ``docs/figures/llfw_convergence.png``: change from the default per setting,
  and the spanwise inflow of llfw (default, kept wake doubled) against BEM.

``collective``: the defaults from 0 to 12 degree, with the default vortex core
(half a chord) and the earlier thin one (``core_radius: 0.2``), and BEM:
``docs/data/llfw_collective.csv`` and ``docs/figures/llfw_collective.png``
(thrust against BEM, induced-power factor, root-panel angle of attack).

``root``: the root treatment (issue 13, item 3): steady states of the undeformed
blade at 6 ... 12 degree with the root vortex left free and drawn onto the axis
(``root_vortex: hub``), same resolution and averaging as ``convergence``:
``docs/data/llfw_root.csv`` and ``docs/figures/llfw_root.png`` (root-panel
angle of attack and thrust against collective).

``hover BEM_DIR LLFW_DIR``: the trimmed hover states of the two Sharpe studies
(``rotorstab run workflows/sharpe_hover.yaml`` and ``..._llfw.yaml``) against
collective: thrust, induced-power factor, root-panel angle of attack, and the
spanwise inflow at 3, 6 and 12 degree side by side
(``docs/figures/llfw_hover_vs_bem.png``, a Markdown table on stdout).

Usage::

    python workflows/llfw_hover_convergence.py hover results/sharpe_hover results/sharpe_hover_llfw
    python workflows/llfw_hover_convergence.py convergence   # about 20 min on 2 cores
    python workflows/llfw_hover_convergence.py collective    # about 15 min
    python workflows/llfw_hover_convergence.py convergence --only default "kept wake x2"
    python workflows/llfw_hover_convergence.py root --options "{n_panels: 12, azimuth_step: 15}"
"""

from __future__ import annotations

import argparse
import csv
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from rotorstab import OperatingCondition, Rotor, SectionMotion  # noqa: E402
from rotorstab.engine.registry import get_registry  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "workflows" / "rotors" / "sharpe.yaml"
DATA = ROOT / "docs" / "data"
FIGURES = ROOT / "docs" / "figures"
COLLECTIVES = (3.0, 6.0, 12.0)
SWEEP = tuple(float(c) for c in range(13))
#: collectives of the root-treatment study (degree): where the trimmed sweep's root-panel angle of attack jumped
ROOT_SWEEP = tuple(float(c) for c in range(6, 13))
#: the root treatments compared there (option overrides)
ROOT_TREATMENTS = {"root vortex free": {"root_vortex": "free"}, "hub vortex": {"root_vortex": "hub"}}
#: the wake of llfw 0.4.0 and earlier, which the labels of ``convergence``, ``root`` and ``collective`` name
#: unless they name the hub vortex or a descent ("default": these; the plugin's defaults since 0.5.0 are the
#: run "hub vortex, accelerating descent"), so that their CSVs in docs/data are reproduced
WAKE_040 = {"root_vortex": "free", "far_wake_descent": "slipstream"}
#: the variants run at 3 and 12 degree (all of them at 6)
SHORT = ("default", "kept wake x2")
#: the variants run at 6 degree (``--all``: every variant at every collective)
FULL = ("default", "kept wake x2", "panels x2/3", "panels x4/3", "step x1.5", "step x0.75")
RPM = 1000.0
#: how every convergence run marches: at least 16 revolutions and the loads averaged over the last 8.  The
#: free wake's revolution-mean thrust scatters by about 1 % and drifts for ten revolutions or so after the
#: start (Sharpe rotor, 6 deg), so the plugin's default (the mean of the last 4 of at least 8) would leave
#: differences of the order of the 1 % target in the comparison
MEASURE = {"steady_min_revolutions": 16.0, "steady_average_revolutions": 8}


def measure(average: int) -> dict:
    """How the runs march with ``--average N``: at least 2 N revolutions, the last N averaged.

    The default (N = 8) is :data:`MEASURE`; N = 16 resolves differences of under 1 % with the local
    descent, whose revolution means scatter by 0.6-0.8 N at 6 deg (docs/llfw.md).
    """
    return {"steady_min_revolutions": 2.0 * average, "steady_average_revolutions": int(average),
            "steady_max_revolutions": max(40.0, 2.0 * average + 8.0)}
#: radii (r/R) where the inflow of runs with different panels is compared (linear interpolation)
STATIONS = np.array([0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])


def variants(defaults: dict) -> dict[str, dict]:
    """Option overrides of each run, by label, over the plugin's defaults and :data:`WAKE_040`."""
    d = defaults
    # every length of the kept wake doubled: the depths and the age backstops
    doubled = {k: 2 * d[k] for k in ("near_wake_depth", "far_wake_depth", "near_wake_revolutions",
                                     "free_wake_revolutions", "particle_max_age_revolutions")}
    hub = {"root_vortex": "hub"}  # the root vortex drawn onto the axis, the hub vortex carried on in the far wake
    local = {"far_wake_descent": "local"}  # the prescribed particles continue each band's free-wake descent
    return {
        "default": {},
        "kept wake x2": doubled,
        # the lattice kept to 1 R below the disk (at most 6 revolutions), particles prescribed from its end
        "lattice to 1 R": {"near_wake_depth": 1.0, "near_wake_revolutions": 6.0, "free_wake_revolutions": 6.0},
        "lattice to 1 R, kept wake x2": {"near_wake_depth": 2.0, "near_wake_revolutions": 12.0,
                                         "free_wake_revolutions": 12.0,
                                         "far_wake_depth": 2 * d["far_wake_depth"],
                                         "particle_max_age_revolutions": 2 * d["particle_max_age_revolutions"]},
        "hub vortex": hub,
        "hub vortex, kept wake x2": {**hub, **doubled},
        "local descent": local,
        "local descent, kept wake x2": {**local, **doubled},
        "hub vortex, local descent": {**hub, **local},
        "hub vortex, local descent, kept wake x2": {**hub, **local, **doubled},
        # the local descent accelerating below each band's hand-over depth as the slipstream does
        "hub vortex, accelerating descent": {**hub, "far_wake_descent": "accelerating"},
        "hub vortex, accelerating descent, kept wake x2": {**hub, "far_wake_descent": "accelerating", **doubled},
        "far-wake depth x2": {"far_wake_depth": 2 * d["far_wake_depth"]},
        "lattice x2": {"near_wake_depth": 2 * d["near_wake_depth"],
                       "near_wake_revolutions": 2 * d["near_wake_revolutions"]},
        "free wake x2": {"free_wake_revolutions": 2 * d["free_wake_revolutions"]},
        "panels x2/3": {"n_panels": int(round(d["n_panels"] * 2 / 3))},
        "panels x4/3": {"n_panels": int(round(d["n_panels"] * 4 / 3))},
        "step x1.5": {"azimuth_step": 1.5 * d["azimuth_step"]},
        "step x0.75": {"azimuth_step": 0.75 * d["azimuth_step"]},
        "update interval 2": {"wake_update_interval": 2},
        "no far wake": {"far_wake": "none", "particle_max_age_revolutions": 8.0},
    }


def run(rotor: Rotor, collective: float, options: dict) -> dict:
    """One steady llfw hover state; its figures, and the scatter of the revolution-mean thrust averaged.

    ``thrust_scatter`` is the standard deviation of the averaged revolutions' mean thrust over the square
    root of their number (N): the standard error of the mean, were the revolutions independent.
    """
    plugin = get_registry().create("aerodynamics", "llfw", options)
    cond = OperatingCondition(rotor_speed=RPM * np.pi / 30.0, collective_pitch=np.radians(collective))
    t0 = time.perf_counter()
    ds = plugin.steady(rotor, cond, SectionMotion.zeros(rotor.blades, len(plugin.stations(rotor))))
    wall = time.perf_counter() - t0
    last = np.asarray(ds.attrs["thrust_history"])[-int(plugin.options["steady_average_revolutions"]):]
    return {**_figures(ds, rotor), "revolutions": float(ds.attrs["revolutions"]),
            "converged": int(ds.attrs["converged"]), "thrust_scatter": float(np.std(last) / np.sqrt(last.size)),
            "thrust_se": standard_error(last), "wall_time": wall,
            "thrust_history": [float(x) for x in ds.attrs["thrust_history"]]}


def _scalars(row: dict) -> dict:
    """A run's figures without its thrust history (the CSV columns)."""
    return {k: v for k, v in row.items() if k != "thrust_history"}


def standard_error(x: np.ndarray) -> float:
    """Standard error of the mean of the revolution means ``x``, corrected for their correlation (same unit).

    Successive revolution means of a free wake are correlated (it drifts), so ``std / sqrt(n)`` understates
    the error; with the lag-1 autocorrelation ``r`` (clipped to [0, 0.9]) the effective number of independent
    samples is ``n (1 - r) / (1 + r)`` (the AR(1) variance inflation, e.g. Wilks 2011, Statistical Methods in
    the Atmospheric Sciences, eq. 5.12).
    """
    x = np.asarray(x, float)
    if x.size < 3:
        return float("nan")
    d = x - x.mean()
    r = float(np.clip(np.sum(d[1:] * d[:-1]) / max(np.sum(d * d), 1e-300), 0.0, 0.9))
    return float(np.std(x, ddof=1) / np.sqrt(x.size) * np.sqrt((1.0 + r) / (1.0 - r)))


def _figures(ds, rotor: Rotor) -> dict:
    """Thrust, power, induced-power factor and inflow at STATIONS of a steady dataset."""
    thrust = float(ds.thrust)
    area = np.pi * rotor.radius**2
    rho = 1.225
    v_h = np.sqrt(max(thrust, 0.0) / (2.0 * rho * area))
    r = ds.station.values
    edges = np.concatenate([[rotor.root_cutout], 0.5 * (r[1:] + r[:-1]), [rotor.radius]])
    dthrust = rotor.blades * ds.force.sel(component="z").values * np.diff(edges)
    vi = ds.induced_velocity.values
    kappa = float(np.sum(dthrust * vi) / (thrust * v_h)) if thrust > 0 else float("nan")
    out = {"thrust": thrust, "power": float(ds.power), "kappa": kappa,
           "root_alpha_deg": float(np.degrees(ds.angle_of_attack.values[0]))}
    out.update({f"inflow_{x:.1f}": float(np.interp(x * rotor.radius, r, vi)) for x in STATIONS})
    return out


def _bem_row(rotor: Rotor, collective: float) -> dict:
    bem = get_registry().create("aerodynamics", "bem", {"stations": 40})
    cond = OperatingCondition(rotor_speed=RPM * np.pi / 30.0, collective_pitch=np.radians(collective))
    ds = bem.steady(rotor, cond, SectionMotion.zeros(1, 40))
    return {"label": "bem", "collective": collective, **_figures(ds, rotor), "revolutions": 0.0, "converged": 1,
            "thrust_scatter": 0.0, "thrust_se": 0.0, "wall_time": 0.0}


def _write(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, restval="nan")
        writer.writeheader()
        writer.writerows(rows)


def _merge_history(key: str, history: list[float], path: Path) -> None:
    """The revolution-mean thrust (N) of a run, by ``label|collective``, into the JSON file at ``path``."""
    import fcntl
    import json

    with (Path(tempfile.gettempdir()) / f"rotorstab_{path.name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        data = json.loads(path.read_text()) if path.is_file() else {}
        data[key] = history
        path.write_text(json.dumps(data, indent=1) + "\n")


def _merge(rows: list[dict], path: Path) -> list[dict]:
    """``rows`` written into the CSV at ``path``: its rows of other (label, collective) pairs are kept.

    The file is re-read and written under an exclusive lock, so that two runs of the script in parallel
    (``--only`` different labels) do not drop each other's rows.
    """
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with (Path(tempfile.gettempdir()) / f"rotorstab_{path.name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        new = {(r["label"], r["collective"]) for r in rows}
        kept = [r for r in _read(path) if (r["label"], r["collective"]) not in new] if path.is_file() else []
        merged = sorted(kept + rows, key=lambda r: r["collective"])
        _write(merged, path)
    return merged


def _print(row: dict) -> None:
    print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()), flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=["convergence", "collective", "root", "tables", "hover"],
                        help="tables: print the Markdown tables of docs/llfw.md from the CSV files and "
                             "redraw the convergence figure")
    parser.add_argument("directories", nargs="*", type=Path, help="hover: the BEM and llfw output directories")
    parser.add_argument("--only", nargs="*", help="convergence: labels of the variants to run")
    parser.add_argument("--collectives", nargs="*", type=float, default=list(COLLECTIVES),
                        help="convergence: collectives to run (degree; rows of others already in the CSV are kept)")
    parser.add_argument("--options", type=yaml.safe_load, default={},
                        help="convergence: options of every run, over the plugin defaults (a YAML/JSON mapping, "
                             "e.g. '{n_panels: 8, azimuth_step: 15}'; default the shipped resolution)")
    parser.add_argument("--average", type=int, default=8,
                        help="convergence: revolutions averaged, after at least twice as many marched (default 8)")
    parser.add_argument("--csv", type=Path, default=None,
                        help="convergence: the CSV the rows go to (default docs/data/llfw_convergence.csv; "
                             "tables: also print the difference table of this file)")
    parser.add_argument("--all", action="store_true",
                        help="convergence: every variant at every collective (default: the wake, panel and step "
                             "changes at 6 degree, the wake doubled at 3 and 12)")
    args = parser.parse_args(argv)
    if args.study == "hover":
        if len(args.directories) != 2:
            parser.error("hover needs the BEM and the llfw output directory")
        print(hover(*args.directories, FIGURES / "llfw_hover_vs_bem.png"))
        return
    if args.study == "tables":  # and the figure again, from the CSV
        print(tables())
        if args.csv is not None:
            print(difference_table(_read(args.csv)))
            history = args.csv.with_name(args.csv.stem + "_history.json")
            if history.is_file():
                plot_history(history, FIGURES / f"{args.csv.stem}_history.png")
            plot(_read(args.csv), FIGURES / f"{args.csv.stem}.png")
        if (DATA / "llfw_root.csv").is_file():
            print(root_table())
            plot_root(_read(DATA / "llfw_root.csv"), FIGURES / "llfw_root.png")
        if (DATA / "llfw_convergence.csv").is_file():
            plot(_read(DATA / "llfw_convergence.csv"), FIGURES / "llfw_convergence.png")
        return
    rotor = Rotor.from_dict(yaml.safe_load(ROTOR.read_text()))
    rows = []
    if args.study == "convergence":
        base = {**WAKE_040, **(MEASURE if args.average == 8 else measure(args.average)), **args.options}
        runs = {label: {**base, **change} for label, change in
                variants(dict(get_registry().create("aerodynamics", "llfw", base).options)).items()}
        path = args.csv or DATA / "llfw_convergence.csv"

        def planned(collective: float) -> list[str]:
            return args.only or (list(runs) if args.all else FULL if collective == 6.0 else SHORT)

        # the rows of other collectives and other variants already in the CSV are kept; each run is
        # written as soon as it ends
        for collective in args.collectives:
            rows = _merge([_bem_row(rotor, collective)], path)
            for label in planned(collective):
                row = {"label": label, "collective": collective, **run(rotor, collective, runs[label])}
                history = row.pop("thrust_history")
                _print(row)
                rows = _merge([row], path)
                _merge_history(f"{label}|{collective:g}", history, path.with_name(path.stem + "_history.json"))
        if path == DATA / "llfw_convergence.csv":
            plot(rows, FIGURES / "llfw_convergence.png")
    elif args.study == "root":
        for collective in ROOT_SWEEP:
            for label, change in ROOT_TREATMENTS.items():
                rows.append({"label": label, "collective": collective,
                             **_scalars(run(rotor, collective, {**WAKE_040, **MEASURE, **args.options,
                                                                 **change}))})
                _print(rows[-1])
        _write(rows, DATA / "llfw_root.csv")
        plot_root(rows, FIGURES / "llfw_root.png")
    else:
        for collective in SWEEP:
            rows.append(_bem_row(rotor, collective))
            for label, options in (("default", {}), ("thin core", {"core_radius": 0.2})):
                rows.append({"label": label, "collective": collective,
                             **_scalars(run(rotor, collective, {**WAKE_040, **options}))})
                _print(rows[-1])
        _write(rows, DATA / "llfw_collective.csv")
        plot_collective(rows, FIGURES / "llfw_collective.png")


def hover(bem_dir: Path, llfw_dir: Path, path: Path) -> str:
    """Trimmed hover states of the two studies against collective: Markdown table, and the figure at ``path``."""
    import xarray as xr

    rotor = Rotor.from_dict(yaml.safe_load(ROTOR.read_text()))
    trims = {name: xr.open_dataset(Path(d) / "trim.nc") for name, d in (("BEM", bem_dir), ("llfw", llfw_dir))}
    rows = {}
    for name, ds in trims.items():
        for c in ds.collective_pitch.values:
            case = ds.sel(collective_pitch=c)
            if str(case.case_status.values) != "ok":
                continue
            rows[(name, float(c))] = _figures(case, rotor)
    lines = ["| collective (deg) | BEM thrust (N) | llfw thrust (N) | difference (%) | BEM kappa | llfw kappa | "
             "BEM root alpha (deg) | llfw root alpha (deg) |", "|---|---|---|---|---|---|---|---|"]
    for c in sorted({k[1] for k in rows}):
        b, f = rows.get(("BEM", c)), rows.get(("llfw", c))
        if b is None or f is None:
            lines.append(f"| {c:g} | " + " | ".join(["-"] * 7) + " |")
            continue
        diff = 100 * (f["thrust"] / b["thrust"] - 1) if b["thrust"] > 0.5 else float("nan")
        lines.append(f"| {c:g} | {b['thrust']:.2f} | {f['thrust']:.2f} | {diff:+.1f} | {b['kappa']:.3f} | "
                     f"{f['kappa']:.3f} | {b['root_alpha_deg']:.2f} | {f['root_alpha_deg']:.2f} |")
    fig, axes = plt.subplots(1, 3 + len(COLLECTIVES), figsize=(4.0 * (3 + len(COLLECTIVES)), 3.6))
    for name, style in (("BEM", "k-"), ("llfw", "C0o-")):
        cs = sorted(c for n, c in rows if n == name)
        for ax, key in zip(axes[:3], ("thrust", "kappa", "root_alpha_deg"), strict=True):
            ax.plot(cs, [rows[(name, c)][key] for c in cs], style, label=name, ms=4)
    axes[1].axhspan(1.1, 1.25, color="0.9", zorder=0)
    axes[1].set_ylim(0.9, 1.4)
    for ax, label in zip(axes[:3], ("thrust (N)", "induced-power factor (1)", "root panel angle of attack (deg)"),
                         strict=True):
        ax.set_xlabel("collective pitch (deg)")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    for ax, c in zip(axes[3:], COLLECTIVES, strict=True):
        for name, style in (("BEM", "k-"), ("llfw", "C0o-")):
            ds = trims[name]
            if float(c) in ds.collective_pitch.values:
                case = ds.sel(collective_pitch=c)
                ax.plot(case.station.values / rotor.radius, case.induced_velocity.values, style, label=name, ms=4)
        ax.set_title(f"trimmed, {c:g} deg")
        ax.set_xlabel("r/R")
        ax.set_ylabel("induced velocity (m/s)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return "\n".join(lines) + f"\n\nwrote {path}"


def _read(path: Path) -> list[dict]:
    with path.open() as f:
        return [{k: (v if k == "label" else float(v)) for k, v in row.items()} for row in csv.DictReader(f)]


def _reference(label: str) -> str:
    """The run a variant is compared with: ``X`` for ``X, kept wake x2``, the default for the others."""
    return label.removesuffix(", kept wake x2") if label.endswith(", kept wake x2") else "default"


def tables() -> str:
    """Markdown: change from the default per variant (convergence), and llfw against BEM per collective.

    A row ``X, kept wake x2`` gives the change from the row ``X``, the others the change from ``default``.
    """
    out = []
    conv = DATA / "llfw_convergence.csv"
    if conv.is_file():
        rows = _read(conv)
        keys = [f"inflow_{x:.1f}" for x in STATIONS]
        out += ["| setting | " + " | ".join(f"{c:g} deg: thrust, power, inflow (%)" for c in COLLECTIVES) + " |",
                "|---|" + "---|" * len(COLLECTIVES)]
        labels = list(dict.fromkeys(r["label"] for r in rows if r["label"] != "bem"))
        for label in labels:
            cells = []
            for c in COLLECTIVES:
                by = {r["label"]: r for r in rows if r["collective"] == c}
                ref = _reference(label)
                if label not in by or ref not in by:
                    cells.append("-")
                    continue
                a, b = by[label], by[ref]
                if label == "default":
                    cells.append(f"{a['thrust']:.2f} N (± {a.get('thrust_scatter', float('nan')):.2f}), "
                                 f"{a['power']:.1f} W, kappa {a['kappa']:.3f} ({a['wall_time']:.0f} s)")
                    continue
                vi = np.array([a[k] for k in keys])
                v0 = np.array([b[k] for k in keys])
                dv = 100.0 * np.sqrt(np.mean((vi - v0) ** 2)) / np.sqrt(np.mean(v0 ** 2))
                dt, dp = 100 * (a["thrust"] / b["thrust"] - 1), 100 * (a["power"] / b["power"] - 1)
                cells.append(f"{dt:+.2f}, {dp:+.2f}, {dv:.2f} ({a['wall_time']:.0f} s)")
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        out.append("")
    coll = DATA / "llfw_collective.csv"
    if coll.is_file():
        rows = _read(coll)
        out += ["| collective (deg) | BEM thrust (N) | llfw thrust (N) | difference (%) | BEM kappa | llfw kappa "
                "| llfw root alpha (deg) | thin core: thrust (N), kappa, root alpha (deg) |",
                "|---|---|---|---|---|---|---|---|"]
        for c in sorted({r["collective"] for r in rows}):
            by = {r["label"]: r for r in rows if r["collective"] == c}
            b, d, t = by.get("bem"), by.get("default"), by.get("thin core")
            if b is None or d is None:
                continue
            diff = 100 * (d["thrust"] / b["thrust"] - 1) if b["thrust"] > 1e-6 else float("nan")
            thin = f"{t['thrust']:.2f}, {t['kappa']:.3f}, {t['root_alpha_deg']:.2f}" if t else "-"
            out.append(f"| {c:g} | {b['thrust']:.2f} | {d['thrust']:.2f} | {diff:+.1f} | {b['kappa']:.3f} | "
                       f"{d['kappa']:.3f} | {d['root_alpha_deg']:.2f} | {thin} |")
    return "\n".join(out)


def difference_table(rows: list[dict]) -> str:
    """Markdown: per collective and variant ``X, kept wake x2`` (or any other), its change from its reference.

    Thrust change with the standard error of the difference (the two runs' errors of the mean,
    :func:`standard_error`, added in quadrature; % of the reference thrust), power change, RMS inflow
    change over r/R 0.2-0.9 (% of the RMS inflow), and the inflow change at each station (%).
    """
    keys = [f"inflow_{x:.1f}" for x in STATIONS]
    out = ["| collective (deg) | setting | thrust (N) | thrust (%) ± SE | power (%) | inflow RMS (%) | inflow at r/R "
           + " ".join(f"{x:.1f}" for x in STATIONS) + " (%) | revolutions |", "|---|---|---|---|---|---|---|---|"]
    for c in sorted({r["collective"] for r in rows}):
        by = {r["label"]: r for r in rows if r["collective"] == c}
        for label, a in by.items():
            ref = _reference(label)
            if label == "bem" or label == ref or ref not in by:
                continue
            b = by[ref]
            se = 100.0 * np.hypot(a.get("thrust_se", np.nan), b.get("thrust_se", np.nan)) / b["thrust"]
            vi, v0 = np.array([a[k] for k in keys]), np.array([b[k] for k in keys])
            dv = 100.0 * np.sqrt(np.mean((vi - v0) ** 2)) / np.sqrt(np.mean(v0**2))
            station = " ".join(f"{x:+.1f}" for x in 100.0 * (vi / v0 - 1.0))
            out.append(f"| {c:g} | {label} | {b['thrust']:.2f} → {a['thrust']:.2f} | "
                       f"{100 * (a['thrust'] / b['thrust'] - 1):+.2f} ± {se:.2f} | "
                       f"{100 * (a['power'] / b['power'] - 1):+.2f} | {dv:.2f} | {station} | "
                       f"{b['revolutions']:.0f}, {a['revolutions']:.0f} |")
    return "\n".join(out)


def root_table() -> str:
    """Markdown: root-panel angle of attack and thrust per collective and root treatment (``root`` study)."""
    rows = _read(DATA / "llfw_root.csv")
    labels = list(ROOT_TREATMENTS)
    out = ["| collective (deg) | " + " | ".join(f"{lb}: root alpha (deg), thrust (N)" for lb in labels) + " |",
           "|---|" + "---|" * len(labels)]
    for c in sorted({r["collective"] for r in rows}):
        by = {r["label"]: r for r in rows if r["collective"] == c}
        cells = [f"{by[lb]['root_alpha_deg']:.2f}, {by[lb]['thrust']:.2f}" if lb in by else "-" for lb in labels]
        out.append(f"| {c:g} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def plot_history(history: Path, path: Path, average: int = 16) -> None:
    """The revolution-mean thrust of each run against revolutions, one panel per collective.

    The last ``average`` revolutions (the averaged window) are marked: the doubled kept wake's start
    transient lasts about twice as long as the default's (docs/llfw.md).
    """
    import json

    data = json.loads(history.read_text())
    collectives = sorted({float(k.rsplit("|", 1)[1]) for k in data})
    fig, axes = plt.subplots(1, len(collectives), figsize=(4.6 * len(collectives), 3.6), squeeze=False)
    for ax, c in zip(axes[0], collectives, strict=True):
        runs = {k.rsplit("|", 1)[0]: np.asarray(v) for k, v in data.items() if float(k.rsplit("|", 1)[1]) == c}
        for k, (label, thrust) in enumerate(sorted(runs.items())):
            rev = np.arange(1, thrust.size + 1)
            ax.plot(rev[1:], thrust[1:], f"C{k}-", lw=1, label=label)
            ax.plot(rev[-average:], thrust[-average:], f"C{k}-", lw=2.5)
        ax.set_title(f"collective {c:g} deg")
        ax.set_xlabel("revolution")
        ax.set_ylabel("revolution-mean thrust (N)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


def plot_root(rows: list[dict], path: Path) -> None:
    """Root-panel angle of attack and thrust against collective, per root treatment."""
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6))
    for (label, _), style in zip(ROOT_TREATMENTS.items(), ("C3s--", "C0o-"), strict=False):
        sel = sorted((r for r in rows if r["label"] == label), key=lambda r: r["collective"])
        x = [r["collective"] for r in sel]
        axes[0].plot(x, [r["root_alpha_deg"] for r in sel], style, label=label, ms=4)
        axes[1].plot(x, [r["thrust"] for r in sel], style, label=label, ms=4)
    for ax, label in zip(axes, ("root panel angle of attack (deg)", "thrust (N)"), strict=True):
        ax.set_xlabel("collective pitch (deg)")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


def plot_collective(rows: list[dict], path: Path) -> None:
    """Thrust against BEM, induced-power factor and root-panel angle of attack against collective."""
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.8))
    for label, style in (("bem", "k-"), ("default", "C0o-"), ("thin core", "C3s--")):
        sel = [r for r in rows if r["label"] == label]
        x = [r["collective"] for r in sel]
        name = "BEM" if label == "bem" else f"llfw, {label}"
        axes[0].plot(x, [r["thrust"] for r in sel], style, label=name, ms=4)
        axes[1].plot(x, [r["kappa"] for r in sel], style, label=name, ms=4)
        axes[2].plot(x, [r["root_alpha_deg"] for r in sel], style, label=name, ms=4)
    axes[1].axhspan(1.1, 1.25, color="0.9", zorder=0)
    for ax, label in zip(axes, ("thrust (N)", "induced-power factor (1)", "root panel angle of attack (deg)"),
                         strict=True):
        ax.set_xlabel("collective pitch (deg)")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    axes[1].set_ylim(0.9, 1.5)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


def plot(rows: list[dict], path: Path) -> None:
    """Change from the default per variant (thrust, power, inflow) and inflow against BEM."""
    fig, axes = plt.subplots(1, 1 + len(COLLECTIVES), figsize=(4.2 * (1 + len(COLLECTIVES)), 3.8))
    keys = [f"inflow_{x:.1f}" for x in STATIONS]
    labels = list(dict.fromkeys(r["label"] for r in rows if r["label"] not in ("bem", "default")))
    ax = axes[0]
    width = 0.8 / len(COLLECTIVES)
    for k, collective in enumerate(COLLECTIVES):
        by = {r["label"]: r for r in rows if r["collective"] == collective}
        if "default" not in by:
            continue
        change = [100.0 * (by[lb]["thrust"] / by[_reference(lb)]["thrust"] - 1.0)
                  if lb in by and _reference(lb) in by else np.nan for lb in labels]
        ax.barh(np.arange(len(change)) + k * width, change, height=width, label=f"{collective:g} deg")
    ax.axvline(-1.0, color="0.5", lw=0.8, ls="--")
    ax.axvline(1.0, color="0.5", lw=0.8, ls="--")
    ax.set_yticks(np.arange(len(labels)) + width)
    ax.set_yticklabels(labels)
    ax.set_xlabel("thrust change (%) from the default (X, kept wake x2: from X)")
    ax.legend(fontsize=8)
    for ax, collective in zip(axes[1:], COLLECTIVES, strict=True):
        by = {r["label"]: r for r in rows if r["collective"] == collective}
        for label, style in (("bem", "k-"), ("default", "C0o-"), ("kept wake x2", "C1s--"), ("no far wake", "C3:"),
                             ("hub vortex", "C2^-"), ("hub vortex, kept wake x2", "C4v--"),
                             ("local descent", "C5d-"), ("local descent, kept wake x2", "C6x--"),
                             ("hub vortex, accelerating descent", "C8o-"),
                             ("hub vortex, accelerating descent, kept wake x2", "C9+--")):
            if label in by:
                ax.plot(STATIONS, [by[label][k] for k in keys], style, label="BEM" if label == "bem" else
                        f"llfw {label}", ms=4)
        ax.set_title(f"collective {collective:g} deg")
        ax.set_xlabel("r/R")
        ax.set_ylabel("induced velocity (m/s)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
