"""Engine benchmark: a sweep of 8 CPU-bound cases of about 2 s each on 1 and 2 workers.

Goals (issue 2, item 10): wall-time speedup >= 1.8 with 2 workers against 1 on
2 cores, and an engine overhead below 50 ms per case.  The overhead is the
single-worker wall time minus the compute time of the steps (their own wall
times, from the provenance records), divided by the number of cases; cluster
start-up is reported separately.

It also measures the time from the start of ``rotorstab run FILE`` (a new process, as the user types it)
to its first line of output, to the line that the workflow is loaded, and to the Dask dashboard's address
(the local cluster is up).

Run:  python bench/bench_engine.py   (uses the toy plugins of tests/third_party)
"""

from __future__ import annotations

import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
TOY = HERE.parent / "tests" / "third_party" / "rotorstab_toy"

WORKFLOW = """
name: bench_engine
rotor: rotor.yaml
condition: {rotor_speed: 1000, collective_pitch: 6}
sweep: {parameter: collective_pitch, values: [0, 1, 2, 3, 4, 5, 6, 7]}
models:
  aerodynamics: {plugin: strip, stations: 40}
  structure: {plugin: rigid_hinge}
  identifier: {plugin: least_squares, duration: DURATION}
  stability: {plugin: direct_eigen}
identification: {azimuth_step: 2}
"""


def first_output(workflow: Path, out: Path) -> dict[str, float]:
    """Seconds from the start of ``rotorstab run`` to its status lines on stderr (no terminal: ``--log-level``).

    ``first``: the first line; ``loaded``: the workflow loaded (its cases counted); ``dashboard``: the local
    cluster started (the run is interrupted then).
    """
    cmd = [sys.executable, "-m", "rotorstab.cli", "--log-level", "warning", "run", str(workflow), "--out", str(out),
           "--workers", "1", "--no-plots"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen: dict[str, float] = {}
    for line in proc.stderr:
        t = time.perf_counter() - t0
        seen.setdefault("first", t)
        if " cases of " in line:
            seen.setdefault("loaded", t)
        if "dashboard" in line:
            seen.setdefault("dashboard", t)
            proc.send_signal(signal.SIGINT)  # what comes after is the sweep, measured above
    proc.wait()
    return seen


def main() -> int:
    tmp = Path(tempfile.mkdtemp(prefix="bench_engine_"))
    site = tmp / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site), str(TOY)],
                   check=True)
    sys.path.insert(0, str(site))
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")]))
    import rotorstab
    from rotorstab.engine import provenance

    shutil.copy(HERE.parent / "tests" / "workflows" / "toy_rotor.yaml", tmp / "rotor.yaml")
    duration = float(os.environ.get("BENCH_DURATION", "1.2"))
    (tmp / "wf.yaml").write_text(WORKFLOW.replace("DURATION", str(duration)))
    walls = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        study = rotorstab.run(tmp / "wf.yaml", out=tmp / f"out{workers}", workers=workers, plots=False)
        walls[workers] = (time.perf_counter() - t0, study)
    wall1, study1 = walls[1]
    wall2, study2 = walls[2]
    sweep1, sweep2 = study1.report.wall_time, study2.report.wall_time
    steps = [s for s in provenance.read(study1.results)["steps"] if not s.get("cached")]
    compute = sum(s["wall_time"] for s in steps)
    writing = sum(s.get("write_time", 0.0) for s in steps)
    sweep_wall = study1.report.wall_time
    n = len(study1.workflow.cases)
    overhead = (sweep_wall - compute - writing) / n
    print(f"machine: {platform.platform()}, {os.cpu_count()} cpus, python {platform.python_version()}")
    print(f"cases: {n}, compute per case {compute / n:.2f} s (goal about 2 s)")
    print(f"sweep wall time 1 worker {sweep1:.2f} s, 2 workers {sweep2:.2f} s; speedup {sweep1 / sweep2:.2f} "
          f"(goal >= 1.8, ratio to goal {sweep1 / sweep2 / 1.8:.2f})")
    print(f"whole run() incl. cluster start-up and result assembly: 1 worker {wall1:.2f} s, 2 workers "
          f"{wall2:.2f} s; speedup {wall1 / wall2:.2f}")
    print(f"writing the step files (netCDF4 + provenance) {writing / n * 1e3:.0f} ms per case, "
          f"{writing / len(steps) * 1e3:.0f} ms per file")
    print(f"engine overhead per case {overhead * 1e3:.1f} ms (goal < 50 ms, ratio to goal {overhead / 0.05:.2f}); "
          f"run() overhead incl. cluster start and result assembly {(wall1 - compute) / n * 1e3:.0f} ms/case")
    starts = [first_output(tmp / "wf.yaml", tmp / f"first{i}") for i in range(3)]
    best = {k: min(s.get(k, float("nan")) for s in starts) for k in ("first", "loaded", "dashboard")}
    print(f"rotorstab run, time to first output {best['first']:.2f} s (goal < 1 s), workflow loaded "
          f"{best['loaded']:.2f} s, local cluster up (dashboard address) {best['dashboard']:.2f} s; best of 3")
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
