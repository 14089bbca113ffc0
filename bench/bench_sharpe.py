"""The main job's wall time: ``rotorstab run workflows/sharpe_hover.yaml`` into an empty directory.

Goal (issue 7): under 2 minutes on 2 cores from a fresh install.  The run is a
subprocess, as a user would start it, with a fresh output directory (nothing
cached); numba's on-disk cache of the compiled kernels is removed first when
``--cold`` is given, to include the compilation a fresh install pays.

Run:  python bench/bench_sharpe.py [--cold] [--workers N]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOAL = 120.0  # s


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--cold", action="store_true", help="remove numba caches of the plugins first")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    if args.cold:
        for cache in ROOT.glob("plugins/*/*/__pycache__"):
            for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
                f.unlink()
    out = Path(tempfile.mkdtemp(prefix="bench_sharpe_"))
    cmd = [sys.executable, "-m", "rotorstab.cli", "run", str(ROOT / "workflows" / "sharpe_hover.yaml"),
           "--out", str(out), "--no-progress"]
    if args.workers is not None:
        cmd += ["--workers", str(args.workers)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    print(proc.stdout.strip())
    if proc.returncode:
        print(proc.stderr, file=sys.stderr)
    print(f"machine: {platform.platform()}, {os.cpu_count()} cpus, python {platform.python_version()}")
    print(f"main job wall time {wall:.1f} s (goal < {GOAL:.0f} s, ratio to goal {wall / GOAL:.2f})"
          f"{' cold numba cache' if args.cold else ''}")
    shutil.rmtree(out, ignore_errors=True)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
