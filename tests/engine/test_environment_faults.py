"""Faults of the machine, not of the input (issue 12, item 5): one line, exit 2 or 1, never "this is a bug".

A full disk stops the run, keeps every step written before, removes the
partial file and writes no result file a later run or a reader would take for
a study; an output directory that cannot be written, an unreachable
scheduler, and an output directory in use by another run are refused before
anything is computed.  The disk is filled by a writer that raises ENOSPC as
the operating system does (after writing part of its file), and HDF5's own
report of a full disk (``RuntimeError: NetCDF: HDF error``, no errno) is
checked on its own.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import WORKFLOWS
from rotorstab.cli import main
from rotorstab.engine import results as results_module
from rotorstab.engine.lock import LOCK_NAME, process_start
from rotorstab.engine.results import open_dataset

STEPS = 3 * 10  # the toy study: 3 cases of 10 steps


@pytest.fixture()
def study_dir(tmp_path: Path) -> Path:
    for name in ("toy.yaml", "toy_rotor.yaml"):
        shutil.copy(WORKFLOWS / name, tmp_path / name)
    return tmp_path


def _run(capsys, directory: Path, *extra: str) -> tuple[int, str, str]:
    status = main(["run", str(directory / "toy.yaml"), "--out", str(directory / "out"), "--no-plots",
                   *(extra or ("--workers", "0"))])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one line, got: {err}"
    assert lines[0].startswith("rotorstab: error: ") and "bug" not in lines[0] and "Traceback" not in err
    return lines[0]


def _failing_writer(monkeypatch, fail, exc_of):
    """Make the netCDF writer fail on the writes ``fail(name, count)`` selects, after writing part of the file."""
    real = results_module._write_netcdf4
    count = {"n": 0}

    def writer(ds, path):
        count["n"] += 1
        if fail(Path(path).name, count["n"]):
            Path(path).write_bytes(b"\x89HDF partial")  # what a write cut short leaves
            raise exc_of(path)
        return real(ds, path)

    monkeypatch.setattr(results_module, "_write_netcdf4", writer)
    return count


def _no_space(path):
    return OSError(errno.ENOSPC, "No space left on device", path)


def _leftovers(directory: Path) -> list[Path]:
    return sorted(directory.rglob(".*.tmp")) + sorted(directory.rglob(LOCK_NAME))


# -- a full disk ------------------------------------------------------------------------------------------------

def test_full_disk_stops_the_run_keeps_the_steps_and_leaves_no_partial_file(capsys, monkeypatch, study_dir):
    """'NetCDF: HDF error' on every case and an all-NaN results.nc before (issue 12)."""
    _failing_writer(monkeypatch, lambda name, n: n == 8, _no_space)
    status, out, err = _run(capsys, study_dir)
    line = _one_line(err)
    assert status == 1
    # In process, the steps run in the order trim, structure, excitation of each case: the 8th write is the
    # excitation of the second case (its temporary file named as the result it was to become).
    assert line == (f"rotorstab: error: no space left on device: "
                    f"{study_dir / 'out' / 'cases' / 'collective_pitch_4' / 'excitation.nc'}; the run stopped, keeping "
                    "every step written so far: fix that and run the same command again to resume")
    out_dir = study_dir / "out"
    assert _leftovers(out_dir) == []
    assert not list(out_dir.glob("*.nc"))  # no results.nc of failed cases
    kept = sorted(out_dir.glob("cases/*/*.nc"))
    assert len(kept) >= 7
    for path in kept:  # every file left is whole
        open_dataset(path)
    assert "the sweep stops" in (out_dir / "rotorstab.log").read_text()

    monkeypatch.undo()  # space freed: the same command resumes
    status, out, err = _run(capsys, study_dir)
    assert status == 0, err
    assert f"{STEPS - len(kept)} step(s) computed, {len(kept)} reused" in out


def test_full_disk_on_a_local_cluster(capsys, monkeypatch, study_dir):
    """The same where a worker process writes the file: the fault comes back from it and stops the run."""
    from rotorstab.engine import executors

    real_init = executors.DaskExecutor.__init__

    def init(self, *args, **kwargs):
        real_init(self, *args, **kwargs)

        def fill_the_disk_on_the_third_write() -> None:  # runs in the worker (a local function: sent by value)
            from rotorstab.engine import results

            real, count = results._write_netcdf4, [0]

            def writer(ds, path):
                count[0] += 1
                if count[0] == 3:
                    Path(path).write_bytes(b"\x89HDF partial")
                    raise OSError(errno.ENOSPC, "No space left on device", path)
                return real(ds, path)

            results._write_netcdf4 = writer

        self.client.run(fill_the_disk_on_the_third_write)

    monkeypatch.setattr(executors.DaskExecutor, "__init__", init)
    status, out, err = _run(capsys, study_dir, "--workers", "1")
    line = _one_line(err)
    assert status == 1 and line.startswith(f"rotorstab: error: no space left on device: {study_dir / 'out'}")
    assert _leftovers(study_dir / "out") == []
    assert not list((study_dir / "out").glob("*.nc"))
    assert len(list((study_dir / "out").glob("cases/*/*.nc"))) >= 2


def test_hdf5_failure_on_a_full_disk_reads_as_no_space(monkeypatch, tmp_path):
    """netCDF4 reports HDF5's failed write as RuntimeError('NetCDF: HDF error'), without the errno."""
    import numpy as np
    import xarray as xr

    from rotorstab import errors
    from rotorstab.engine.results import write_dataset

    ds = xr.Dataset({"x": ("n", np.arange(3.0))})
    _failing_writer(monkeypatch, lambda name, n: True, lambda path: RuntimeError("NetCDF: HDF error"))
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(errors.shutil, "disk_usage", lambda path: usage._replace(free=4096))
    with pytest.raises(OSError) as info:
        write_dataset(ds, tmp_path / "a.nc")
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(tmp_path / "a.nc")
    assert errors.environment_fault(info.value, tmp_path) == f"no space left on device: {tmp_path / 'a.nc'}"
    assert list(tmp_path.iterdir()) == []
    # With space left, the same error is what it says: not a full disk.
    monkeypatch.setattr(errors.shutil, "disk_usage", lambda path: usage._replace(free=10 << 30))
    with pytest.raises(RuntimeError, match="NetCDF: HDF error"):
        write_dataset(ds, tmp_path / "a.nc")
    assert list(tmp_path.iterdir()) == []


def test_full_disk_while_assembling_leaves_no_result_file(capsys, monkeypatch, study_dir):
    """No mix of this run's result files and an earlier run's."""
    status, _, err = _run(capsys, study_dir)
    assert status == 0, err
    _failing_writer(monkeypatch, lambda name, n: name.startswith(".identification.nc."), _no_space)
    (study_dir / "toy.yaml").write_text((study_dir / "toy.yaml").read_text().replace(
        "{plugin: direct_eigen}", "{plugin: direct_eigen, aero_threshold: 5}"))
    status, _, err = _run(capsys, study_dir)
    line = _one_line(err)
    assert status == 1
    assert line == (f"rotorstab: error: no space left on device: {study_dir / 'out' / 'identification.nc'}; every "
                    "step is saved, but the result files could not be written: fix that and run the same command "
                    "again")
    assert not list((study_dir / "out").glob("*.nc")) and _leftovers(study_dir / "out") == []
    monkeypatch.undo()
    status, out, err = _run(capsys, study_dir)
    assert status == 0 and "nothing to recompute" in out


def test_full_disk_in_another_command_is_no_bug(capsys, monkeypatch, study_dir):
    """Any command: an OSError of a full disk is one line and exit 1, not 'unexpected OSError ... a bug'."""
    _failing_writer(monkeypatch, lambda name, n: True, _no_space)
    status = main(["modes", str(study_dir / "toy.yaml"), "--out", str(study_dir / "m"), "--speeds", "3"])
    assert status == 1
    line = _one_line(capsys.readouterr().err)
    assert line == f"rotorstab: error: no space left on device: {study_dir / 'm' / 'campbell.nc'}"


# -- an output directory that cannot be written -------------------------------------------------------------------

def test_output_directory_that_cannot_be_created(capsys, study_dir):
    (study_dir / "a_file").write_text("")
    status = main(["run", str(study_dir / "toy.yaml"), "--out", str(study_dir / "a_file" / "out"), "--workers", "0"])
    assert status == 2
    assert _one_line(capsys.readouterr().err) == (
        f"rotorstab: error: cannot create the output directory {study_dir / 'a_file' / 'out'}: Not a directory; "
        "choose another one with --out")
    status = main(["run", str(study_dir / "toy.yaml"), "--out", str(study_dir / "a_file"), "--workers", "0"])
    assert status == 2
    assert _one_line(capsys.readouterr().err) == (
        f"rotorstab: error: the output directory {study_dir / 'a_file'} exists and is not a directory; choose "
        "another one with --out")


def _expected_read_only(directory: Path) -> str:
    return (f"rotorstab: error: cannot write in the output directory {directory}: Permission denied; choose another "
            "one with --out")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only directory")
def test_read_only_output_directory(capsys, study_dir):
    """'unexpected PermissionError ... this is a bug in rotorstab', exit 3 before (issue 12)."""
    out = study_dir / "out"
    out.mkdir()
    out.chmod(0o555)
    try:
        status, _, err = _run(capsys, study_dir)
    finally:
        out.chmod(0o755)
    assert status == 2 and _one_line(err) == _expected_read_only(out)


def test_read_only_output_directory_simulated(capsys, monkeypatch, study_dir):
    """As the previous test, for a user (root) whom the permission bits do not stop: the first write is denied."""
    out = study_dir / "out"
    out.mkdir()
    real_open = os.open

    def denied(path, *args, **kwargs):
        if Path(path).parent == out:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", denied)
    status, _, err = _run(capsys, study_dir)
    monkeypatch.undo()
    assert status == 2 and _one_line(err) == _expected_read_only(out)
    assert list(out.iterdir()) == []


def test_write_denied_midway_stops_the_run(capsys, monkeypatch, study_dir):
    _failing_writer(monkeypatch, lambda name, n: n == 3,
                    lambda path: PermissionError(errno.EACCES, "Permission denied", path))
    status, _, err = _run(capsys, study_dir)
    line = _one_line(err)
    assert status == 1 and line.startswith(f"rotorstab: error: permission denied: {study_dir / 'out' / 'cases'}")
    assert _leftovers(study_dir / "out") == []


# -- an unreachable scheduler -----------------------------------------------------------------------------------

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture()
def fake_server():
    """A TCP server on 127.0.0.1 that either never answers ('silent') or answers as a web server ('http')."""
    servers = []

    def start(kind: str) -> str:
        server = socket.socket()
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        servers.append(server)

        def serve() -> None:
            while True:
                try:
                    conn, _ = server.accept()
                except OSError:
                    return
                if kind == "http":
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\ncontent-length: 0\r\n\r\n")
                    conn.close()
                else:
                    servers.append(conn)  # held open, never answered

        threading.Thread(target=serve, daemon=True).start()
        return f"tcp://127.0.0.1:{server.getsockname()[1]}"

    yield start
    for s in servers:
        s.close()


def _scheduler_run(capsys, study_dir: Path, address: str) -> tuple[int, str, float]:
    """The run, in a thread so that a hang fails the test instead of holding it (Dask's own wait has no end
    for a server that accepts and never answers)."""
    out: dict = {}
    t0 = time.perf_counter()
    thread = threading.Thread(target=lambda: out.setdefault("run", _run(capsys, study_dir, "--scheduler", address)),
                              daemon=True)
    thread.start()
    thread.join(15)
    assert "run" in out, "no answer within 15 s"
    status, _, err = out["run"]
    return status, _one_line(err), time.perf_counter() - t0


def test_unreachable_scheduler_answers_within_10_s(capsys, study_dir, fake_server):
    """'unexpected OSError ... this is a bug' after 30 s before (issue 12)."""
    address = fake_server("silent")  # accepts the connection, never answers: the slowest case
    status, line, elapsed = _scheduler_run(capsys, study_dir, address)
    assert status == 2 and elapsed < 10
    assert line == (f"rotorstab: error: no dask scheduler answered at {address} within 5 s (TimeoutError: no answer "
                    "after 5 s); check --scheduler (or execution.scheduler), e.g. tcp://HOST:8786, and that the "
                    "scheduler is running")
    assert _leftovers(study_dir / "out") == [] and not (study_dir / "out" / "cases").exists()


def test_scheduler_address_with_nothing_or_something_else_there(capsys, study_dir, fake_server):
    port = _free_port()
    status, line, elapsed = _scheduler_run(capsys, study_dir, f"tcp://127.0.0.1:{port}")
    assert status == 2 and elapsed < 3
    assert line.startswith(f"rotorstab: error: cannot reach a dask scheduler at tcp://127.0.0.1:{port} "
                           "(ConnectionRefusedError: ")
    address = fake_server("http")
    status, line, elapsed = _scheduler_run(capsys, study_dir, address)
    assert status == 2 and elapsed < 3
    assert line.startswith(f"rotorstab: error: the server at {address} does not answer as a dask scheduler (")
    status, line, _ = _scheduler_run(capsys, study_dir, "localhost")
    assert status == 2 and line.startswith("rotorstab: error: localhost is not a scheduler address (ValueError: ")


# -- two runs on one output directory ---------------------------------------------------------------------------

def _lock(directory: Path, **record) -> Path:
    directory.mkdir(exist_ok=True)
    path = directory / LOCK_NAME
    path.write_text(json.dumps({"since": "2026-12-15T10:00:00+00:00", "command": "rotorstab run toy.yaml", **record}))
    return path


def _busy(directory: Path, pid: int, host: str) -> str:
    return (f"rotorstab: error: the output directory {directory} is in use by another rotorstab run (pid {pid} on "
            f"host {host}, since 2026-12-15T10:00:00+00:00); wait for it to finish or choose another --out (if that "
            f"run is gone, delete {directory / LOCK_NAME})")


@pytest.fixture()
def sleeper():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    yield proc
    proc.kill()
    proc.wait()


def test_second_run_on_the_same_output_directory_is_refused(capsys, monkeypatch, study_dir):
    """Two runs on one --out both computed everything without a word (issue 12)."""
    from rotorstab.engine import study as study_module

    real = study_module.run_sweep
    seen = {}

    def sweep_with_a_second_run(*args, **kwargs):
        seen["lock"] = json.loads((study_dir / "out" / LOCK_NAME).read_text())
        seen["second"] = main(["run", str(study_dir / "toy.yaml"), "--out", str(study_dir / "out"), "--workers", "0"])
        seen["err"] = capsys.readouterr().err
        return real(*args, **kwargs)

    monkeypatch.setattr(study_module, "run_sweep", sweep_with_a_second_run)
    status, out, err = _run(capsys, study_dir)
    assert status == 0, err
    assert seen["lock"]["pid"] == os.getpid() and seen["lock"]["host"] == socket.gethostname()
    assert seen["lock"]["process_start"] == process_start(os.getpid())
    assert seen["second"] == 2
    line = _one_line(seen["err"])
    assert line.startswith(f"rotorstab: error: the output directory {study_dir / 'out'} is in use by another "
                           f"rotorstab run (pid {os.getpid()} on host {socket.gethostname()}, since ")
    assert f"{STEPS} step(s) computed, 0 reused" in out  # the second run computed nothing
    assert _leftovers(study_dir / "out") == []  # released at the end


def test_lock_of_a_live_process_is_respected(capsys, study_dir, sleeper):
    host = socket.gethostname()
    lock = _lock(study_dir / "out", pid=sleeper.pid, host=host, process_start=process_start(sleeper.pid))
    before = lock.read_text()
    status, _, err = _run(capsys, study_dir)
    assert status == 2 and _one_line(err) == _busy(study_dir / "out", sleeper.pid, host)
    assert lock.read_text() == before and not (study_dir / "out" / "cases").exists()


def test_lock_from_another_host_is_respected(capsys, study_dir):
    _lock(study_dir / "out", pid=1, host="node17.example", process_start="42")
    status, _, err = _run(capsys, study_dir)
    assert status == 2 and _one_line(err) == _busy(study_dir / "out", 1, "node17.example")


def test_stale_lock_is_taken_over(capsys, study_dir, sleeper):
    """A run killed with kill -9 leaves its lock: a holder that no longer runs here does not block the directory."""
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    host = socket.gethostname()
    for record in ({"pid": gone.pid, "host": host, "process_start": None},
                   # the pid runs again, but another process: the start time differs
                   {"pid": sleeper.pid, "host": host, "process_start": "1"}):
        _lock(study_dir / "out", **record)
        status, _, err = _run(capsys, study_dir)
        assert status == 0, err
        assert _leftovers(study_dir / "out") == []
    # A lock file with no record (its writer killed mid-write): stale once older than a minute, not before.
    lock = study_dir / "out" / LOCK_NAME
    lock.write_text("")
    status, _, err = _run(capsys, study_dir)
    assert status == 2 and "is in use by another rotorstab run; wait for it" in _one_line(err)
    os.utime(lock, (time.time() - 120, time.time() - 120))
    status, _, err = _run(capsys, study_dir)
    assert status == 0, err
