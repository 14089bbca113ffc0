"""Cost of the llfw plugin: time per step against wake age and panel count, memory, case estimate.

* wake age: one hover run of the Sharpe rotor (6 degree, 1000 rpm) from
  rest with the paper's wake (lattice 4 revolutions, particles to 8); the
  cost of each step is recorded against the wake age reached;
* panel count: runs with 6 .. 24 panels and a wake of 2 revolutions;
* memory: peak resident set size of the process and the size of the wake;
* estimate of one case (trim plus identification) on ``--workers`` cores:
  the steady hover march (one process, numba threads on all cores: the
  wall time per step), then ``--chirps`` prescribed-motion runs of
  ``--chirp-seconds`` (default: the design of ``workflows/sharpe_hover_llfw.yaml``,
  8 multiblade coordinates + 1 validation run of 2 s) plus the unperturbed
  twin of the reference subtraction, one per worker, spread over the
  single-threaded workers (the CPU time per step), for both
  ``perturbation_wake`` modes (``reference``: the runs take the twin's
  geometry and skip the convection; their cost per step is measured too);
  the trim's further iterations are frozen-wake solves, negligible.

Both wall-clock and process CPU time are reported (the cores may be shared).
A log-log plot goes to ``bench/llfw_cost.png``.

Run: ``python bench/bench_llfw.py [--quick] [--panels 12 --azimuth 10 --near 4 --age 8]``
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import time
from pathlib import Path

import numba
import numpy as np

from rotorstab import OperatingCondition, Rotor, SectionMotion
from rotorstab_llfw.plugin import LiftingLineFreeWake

SHARPE = {"blades": 2, "hub_radius": 0.091, "blade_length": 0.8705, "chord": 0.0864, "airfoil": "naca0012"}
OMEGA = 1000 * np.pi / 30
GOAL_CASE_S = 600.0
GOAL_MEMORY_MB = 2048.0


def run(n_panels: int, azimuth: float, near: float, age: float, revs: float, fast: str) -> list[tuple]:
    """March from rest; returns per step (wake age in revolutions, elements, wall s, cpu s)."""
    rotor = Rotor.from_dict(SHARPE)
    cond = OperatingCondition(rotor_speed=OMEGA, collective_pitch=np.radians(6.0))
    plugin = LiftingLineFreeWake(n_panels=n_panels, azimuth_step=azimuth, near_wake_revolutions=near,
                                 particle_max_age_revolutions=age, fast_summation=fast)
    motion = SectionMotion.zeros(2, n_panels)
    dt = np.radians(azimuth) / OMEGA
    sim = plugin.new_simulation(rotor, cond, motion, dt)
    sim.step(motion, dt)  # compile
    out = []
    for _ in range(int(round(revs * 360 / azimuth))):
        w0, c0 = time.perf_counter(), time.process_time()
        sim.step(motion, dt)
        w1, c1 = time.perf_counter(), time.process_time()
        w = sim.wake
        elements = w.nodes.shape[0] * (w.nodes.shape[1] * (w.nodes.shape[2] - 1) + w.gamma.shape[1] * w.nodes.shape[2])
        out.append((sim.time * OMEGA / (2 * np.pi), elements + w.n_particles, w1 - w0, c1 - c0))
    return out, sim


def follow_cost(sim, steps: int) -> float:
    """CPU s per step of a run that takes ``sim``'s recorded geometry (``perturbation_wake: reference``)."""
    import copy

    follower = copy.deepcopy(sim)
    sim.record_geometry = []
    motion = SectionMotion.zeros(2, sim.geom.n_panels)
    for _ in range(steps):
        sim.step(motion, sim.time_step)
    cpu = 0.0
    for k in range(steps):
        follower.follow_geometry = sim.record_geometry[k]
        c0 = time.process_time()
        follower.step(motion, sim.time_step)
        cpu += time.process_time() - c0
    return cpu / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer panel counts in the panel sweep")
    ap.add_argument("--panels", type=int, default=12)
    ap.add_argument("--azimuth", type=float, default=10.0)
    ap.add_argument("--fast", default="direct", choices=["tree", "direct"])
    # the design of workflows/sharpe_hover_llfw.yaml: 8 coordinates + 1 validation run, 2 s each
    ap.add_argument("--chirps", type=int, default=9)
    ap.add_argument("--chirp-seconds", type=float, default=2.0)
    ap.add_argument("--workers", type=int, default=2, help="worker processes sharing the runs (cores)")
    ap.add_argument("--steady-revolutions", type=float, default=12.0)
    ap.add_argument("--near", type=float, default=4.0, help="lattice revolutions (paper: 4)")
    ap.add_argument("--age", type=float, default=8.0, help="particle maximum age, revolutions (paper: 8)")
    ap.add_argument("--png", default=str(Path(__file__).with_name("llfw_cost.png")))
    args = ap.parse_args()
    print(f"machine: {platform.platform()}, cpu_count={os.cpu_count()}, numba threads={numba.get_num_threads()}, "
          f"load average={os.getloadavg()[0]:.2f}")
    near, age, revs = (args.near, args.age, args.age + 0.5)
    rec, sim = run(args.panels, args.azimuth, near, age, revs, args.fast)
    rec = np.array(rec)
    print(f"\nwake age sweep: {args.panels} panels, {args.azimuth} deg steps, lattice {near} rev, "
          f"particles to {age} rev, summation {args.fast}")
    print(" wake age (rev)  elements   wall s/step   cpu s/step")
    spr = int(round(360 / args.azimuth))
    for k in range(spr - 1, rec.shape[0], spr):
        sl = rec[max(0, k - spr // 4):k + 1]
        print(f"  {rec[k, 0]:8.2f}   {int(rec[k, 1]):9d}   {sl[:, 2].mean():10.4f}   {sl[:, 3].mean():10.4f}")
    full_wall = rec[-spr // 2:, 2].mean()
    full_cpu = rec[-spr // 2:, 3].mean()
    follow_cpu = follow_cost(sim, spr // 2)
    print(f"perturbed run on the twin's geometry (perturbation_wake: reference): {follow_cpu:.4f} cpu s/step "
          f"({follow_cpu / full_cpu:.2f} of a free step)")
    w = sim.wake
    wake_mb = sum(getattr(w, f).nbytes for f in w.__dataclass_fields__) / 1e6

    panels = [6, 8, 12, 16] if args.quick else [6, 8, 12, 16, 24]
    pan = []
    print(f"\npanel sweep: wake lattice 1 rev, particles to 2 rev, {args.azimuth} deg steps, summation {args.fast}")
    print(" panels  elements   wall s/step   cpu s/step")
    for n in panels:
        r, _ = run(n, args.azimuth, 1.0, 2.0, 2.5, args.fast)
        r = np.array(r)[-spr // 2:]
        pan.append((n, r[:, 1].mean(), r[:, 2].mean(), r[:, 3].mean()))
        print(f"  {n:5d}  {int(r[:, 1].mean()):8d}   {r[:, 2].mean():10.4f}   {r[:, 3].mean():10.4f}")
    pan = np.array(pan)

    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"\nmemory: peak RSS {rss_mb:.0f} MB, wake state {wake_mb:.2f} MB; goal <= {GOAL_MEMORY_MB:.0f} MB per case: "
          f"ratio {rss_mb / GOAL_MEMORY_MB:.2f}")

    steps_steady = args.steady_revolutions * spr
    steps_run = args.chirp_seconds * OMEGA / np.radians(args.azimuth)
    runs_per_worker = np.ceil(args.chirps / args.workers)
    for mode, run_cpu in (("free", full_cpu), ("reference", follow_cpu)):
        # per worker: its runs, and its twin (a free run) marched once
        total = steps_steady * full_wall + steps_run * (runs_per_worker * run_cpu + full_cpu)
        print(f"case estimate ({args.workers} workers, perturbation_wake: {mode}): steady {steps_steady:.0f} steps x "
              f"{full_wall:.3f} s (wall, all threads) + {args.chirps} runs of {steps_run:.0f} steps x {run_cpu:.3f} s "
              f"(cpu) over {args.workers} single-threaded workers + a twin each -> {total:.0f} s; goal "
              f"{GOAL_CASE_S:.0f} s: ratio {total / GOAL_CASE_S:.2f}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    m = rec[:, 0] > 0.25
    ax[0].loglog(rec[m, 0], rec[m, 3], ".", ms=3, label="cpu s/step")
    ax[0].loglog(rec[m, 0], rec[m, 2], ".", ms=3, alpha=0.4, label="wall s/step")
    ax[0].set_xlabel("wake age (revolutions)")
    ax[0].set_ylabel("time per step (s)")
    ax[0].set_title(f"{args.panels} panels, {args.azimuth:g} deg, {args.fast}")
    ax[0].legend()
    ax[1].loglog(pan[:, 0], pan[:, 3], "o-", label="cpu s/step")
    ax[1].loglog(pan[:, 0], pan[:, 2], "s--", alpha=0.5, label="wall s/step")
    ref = pan[0, 3] * (pan[:, 0] / pan[0, 0]) ** 2
    ax[1].loglog(pan[:, 0], ref, "k:", label="slope 2")
    ax[1].set_xlabel("panels per blade")
    ax[1].set_ylabel("time per step (s)")
    ax[1].set_title("wake 2 revolutions")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"plot: {args.png}")


if __name__ == "__main__":
    main()
