"""A Dask scheduler that dies mid-sweep (rotorrub.study.backends): one line, exit 1, a store that resumes.

A real scheduler and worker (``python -m distributed.cli.dask_scheduler`` /
``dask_worker``, processes of their own) run a sweep started by the CLI; the
scheduler is killed (SIGKILL) once the first results are in the store. The
sweep must exit 1 with one ``Error: lost the Dask scheduler ...`` line on
stderr — no traceback (on main at b30a259: the client's reconnect records,
tornado's and ``Client.__del__``'s tracebacks) — and ``--resume`` with local
workers must finish the store, keeping the points stored before.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

STUDY = """
[study]
name = "dask-lost"
[parameters]
e = 0.353
[grid]
speed = { start = 5.5, stop = 7.0, num = 40 }
[settings]
periods = 1000
keep = 20
samples_per_period = 16
[execution]
batch = 1
"""


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _daemon(*args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _wait_listening(port: int, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.2)
    raise AssertionError("the scheduler did not start")


def _stored_chunks(store: Path) -> int:
    return sum(1 for _ in (store / "done" / "c").rglob("*")) if (store / "done" / "c").exists() else 0


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


def test_a_scheduler_killed_mid_sweep_gives_one_line_and_a_resumable_store(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY, encoding="utf-8")
    store = tmp_path / "s.zarr"
    port = _port()
    scheduler = _daemon("distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
                        "--dashboard-address", ":0")
    worker = None
    try:
        _wait_listening(port)
        worker = _daemon("distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}", "--nworkers", "1",
                         "--nthreads", "1", "--no-dashboard")
        sweep = subprocess.Popen([sys.executable, "-m", "rotorrub", "sweep", str(study), "--out", str(store),
                                  "--scheduler", f"tcp://127.0.0.1:{port}"], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        t0 = time.monotonic()
        while _stored_chunks(store) < 2 and sweep.poll() is None and time.monotonic() - t0 < 240:
            time.sleep(0.05)
        assert sweep.poll() is None, "the sweep ended before the scheduler could be killed"
        _kill(scheduler)
        out, err = sweep.communicate(timeout=120)
    finally:
        _kill(scheduler)
        if worker is not None:
            _kill(worker)
    lines = [line for line in err.splitlines() if line.strip()]
    assert sweep.returncode == 1, (out, err)
    assert len(lines) == 1 and lines[0].startswith("Error: lost the Dask scheduler at tcp://127.0.0.1:"), lines
    assert "--resume" in lines[0] and "Traceback" not in err and "iB" not in err

    resumed = subprocess.run([sys.executable, "-m", "rotorrub", "sweep", str(study), "--out", str(store), "--resume",
                              "--workers", "1", "--quiet"], capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert resumed.stderr == ""
    import xarray as xr

    from rotorrub.study.store import open_results

    ds = open_results(store).load()
    assert bool(ds.done.all())
    local = tmp_path / "local.zarr"
    fresh = subprocess.run([sys.executable, "-m", "rotorrub", "sweep", str(study), "--out", str(local), "--workers",
                            "1", "--quiet"], capture_output=True, text=True, timeout=600)
    assert fresh.returncode == 0, fresh.stderr[-3000:]
    xr.testing.assert_identical(ds, open_results(local).load())  # the points stored before the loss are right
