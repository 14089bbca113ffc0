"""Wall time and memory of the Sharpe study at lifting-line / free-wake fidelity, as a user runs it.

``workflows/sharpe_hover_llfw.yaml`` (the paper's wake resolution: 12 panels,
10 degree steps, lattice 4 revolutions, far-wake closure) for one collective
(default 6 degree: trim, structure, 9 prescribed-motion runs, identification,
stability) or, with ``--sweep``, all 13 cases, run as a subprocess into an
empty directory (nothing cached).  Goals (issue 13): one case in 300 s on 2
cores (stretch 120 s), the sweep in 60 min, below 2 GB a case (the largest
resident set of any process of the run).

Run:  python bench/bench_llfw_case.py [--collective 6] [--sweep] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
WORKFLOW = ROOT / "workflows" / "sharpe_hover_llfw.yaml"
GOAL_CASE = 300.0  # s
GOAL_SWEEP = 3600.0  # s
GOAL_MEMORY_MB = 2048.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--collective", type=float, default=6.0, help="the one case's collective (degree)")
    parser.add_argument("--sweep", action="store_true", help="all cases of the workflow")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_llfw_"))
    spec = yaml.safe_load(WORKFLOW.read_text())
    spec["rotor"] = str((WORKFLOW.parent / spec["rotor"]).resolve())
    if not args.sweep:
        spec["sweep"] = {"parameter": spec["sweep"]["parameter"], "values": [args.collective]}
    spec["output"]["plots"] = False
    workflow = work / "workflow.yaml"
    workflow.write_text(yaml.safe_dump(spec, sort_keys=False))
    cmd = [sys.executable, "-m", "rotorstab.cli", "run", str(workflow), "--out", str(work / "out"), "--no-progress"]
    if args.workers is not None:
        cmd += ["--workers", str(args.workers)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    print(proc.stdout.strip())
    if proc.returncode:
        print(proc.stderr, file=sys.stderr)
    goal = GOAL_SWEEP if args.sweep else GOAL_CASE
    what = "13-case sweep" if args.sweep else f"one case at {args.collective:g} deg"
    print(f"machine: {platform.platform()}, {os.cpu_count()} cpus, python {platform.python_version()}, "
          f"load average before {os.getloadavg()[2]:.2f} (15 min)")
    print(f"llfw {what}: wall time {wall:.1f} s (goal {goal:.0f} s, ratio {wall / goal:.2f}); largest process "
          f"{rss_mb:.0f} MB (goal {GOAL_MEMORY_MB:.0f} MB, ratio {rss_mb / GOAL_MEMORY_MB:.2f})")
    shutil.rmtree(work, ignore_errors=True)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
