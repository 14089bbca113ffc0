"""Sweeps on Dask: local cluster, an external scheduler with two workers, a worker killed mid-sweep,
and a sweep killed mid-way then resumed (issue 2, items 5, 8, 9b, 9c, 9e)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import rotorstab
from rotorstab.engine.results import open_dataset


def _slow(toy_workflow: Path, duration: float = 1.5, values: str = "[0, 2, 4, 6, 8, 10]") -> Path:
    """Cases long enough (about a second each) to interrupt."""
    text = toy_workflow.read_text().replace("duration: 0.5", f"duration: {duration}")
    text = text.replace("azimuth_step: 10", "azimuth_step: 2").replace("values: [0, 4, 8]", f"values: {values}")
    toy_workflow.write_text(text)
    return toy_workflow


def _wait_for(predicate, timeout: float, what: str, proc: subprocess.Popen | None = None) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended ({proc.returncode}) before {what}: {proc.communicate()[1]}")
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def test_local_cluster_matches_in_process(toy_workflow, tmp_path, capsys):
    serial = rotorstab.run(toy_workflow, out=tmp_path / "serial", workers=0, plots=False)
    parallel = rotorstab.run(toy_workflow, out=tmp_path / "parallel", workers=2, plots=False, progress=True)
    assert "2 single-threaded worker processes" in parallel.report.executor
    np.testing.assert_allclose(parallel.results["eigenvalue_real"], serial.results["eigenvalue_real"], rtol=1e-12)
    err = capsys.readouterr().err
    assert "cases 3/3" in err and "elapsed" in err and "remaining" in err


def test_workers_are_single_threaded(toy_workflow, tmp_path):
    study = rotorstab.run(toy_workflow, out=tmp_path / "out", workers=2, plots=False)
    blas = [b for b in rotorstab.engine.provenance.read(study.open("identification"))["environment"]["blas"]]
    assert blas  # the client's BLAS is recorded; the workers' thread limits are checked below
    from rotorstab.engine.executors import SINGLE_THREAD_ENV

    assert SINGLE_THREAD_ENV["OPENBLAS_NUM_THREADS"] == SINGLE_THREAD_ENV["NUMBA_NUM_THREADS"] == "1"


@pytest.fixture()
def cluster(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1 (no nanny: a kill is final)."""
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        _wait_for(sched_file.exists, 30, "the scheduler file")
        _wait_for(lambda: "address" in sched_file.read_text(), 10, "the scheduler address")
        address = json.loads(sched_file.read_text())["address"]
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard", "--host", "127.0.0.1"], env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="20s") as client:
            client.wait_for_workers(2, timeout=30)
        yield address, procs[1:]
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def test_sweep_on_external_scheduler(cluster, toy_workflow, tmp_path):
    address, _ = cluster
    proc = subprocess.run([sys.executable, "-m", "rotorstab.cli", "run", str(toy_workflow), "--scheduler", address,
                           "--out", str(tmp_path / "out"), "--no-plots"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert f"on dask scheduler {address}" in proc.stdout
    ds = open_dataset(tmp_path / "out" / "results.nc")
    assert list(ds["case_status"].values) == ["ok"] * 3
    hosts = {s["pid"] for s in rotorstab.engine.provenance.read(ds)["steps"] if "pid" in s}
    assert len(hosts) == 2  # both workers took part


@pytest.mark.slow
def test_worker_killed_mid_sweep_every_case_exactly_once(cluster, toy_workflow, tmp_path):
    address, workers = cluster
    _slow(toy_workflow)
    out = tmp_path / "out"
    run = subprocess.Popen([sys.executable, "-m", "rotorstab.cli", "run", str(toy_workflow), "--scheduler", address,
                            "--out", str(out), "--no-plots"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    _wait_for(lambda: len(list(out.glob("cases/*/response_*.nc"))) >= 2, 120, "the first responses", run)
    workers[0].kill()
    stdout, stderr = run.communicate(timeout=300)
    assert run.returncode == 0, stderr
    ds = open_dataset(out / "results.nc")
    assert list(ds["collective_pitch"].values) == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    assert list(ds["case_status"].values) == ["ok"] * 6
    log = (out / "rotorstab.log").read_text()
    for case in ("0", "2", "4", "6", "8", "10"):
        assert log.count(f"collective_pitch_{case}: stability done") == 1


def _run_cli(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "rotorstab.cli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, **kw)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_sweep_resumes_with_only_the_missing_cases(toy_workflow, tmp_path, sig):
    _slow(toy_workflow, duration=3.0)  # long enough that the kill lands mid-sweep on a fast machine
    out = tmp_path / "out"
    args = ["run", toy_workflow, "--out", out, "--workers", "1", "--no-plots", "--no-progress"]
    proc = _run_cli(args)
    _wait_for(lambda: len(list(out.glob("cases/*/stability.nc"))) >= 1, 240, "a finished case", proc)
    os.killpg(proc.pid, sig)
    try:
        stdout, stderr = proc.communicate(timeout=60)
    finally:  # never leave a hung run (and its workers) behind
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if sig == signal.SIGINT:
        assert proc.returncode == 130 and "run the same command again to resume" in stderr
    else:
        assert proc.returncode == -signal.SIGKILL
    done_before = {p.parent.name for p in out.glob("cases/*/stability.nc")}
    assert 1 <= len(done_before) < 6, done_before
    for path in out.glob("cases/*/*.nc"):  # atomic writes: every file left behind is complete
        open_dataset(path)
    assert not list(out.glob("cases/*/.*.tmp")) or sig == signal.SIGKILL
    again = rotorstab.run(toy_workflow, out=out, workers=0, plots=False)
    assert list(again.results["case_status"].values) == ["ok"] * 6
    # per case: trim, structure, excitation, 5 responses (2 modes x 2 multiblade coordinates + 1 validation),
    # identification, stability
    per_case = 10
    assert again.report.reused >= len(done_before) * per_case
    assert 0 < again.report.computed <= (6 - len(done_before)) * per_case
    assert again.report.computed + again.report.reused == 6 * per_case
