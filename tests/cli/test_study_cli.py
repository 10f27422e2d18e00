"""`rotorrub sweep`, `info`, `plot` as a user calls them, including a SIGKILLed sweep that is resumed."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import zarr

from rotorrub.study.store import open_results
from rotorrub.study.sweep import run_study

STUDY = """
[study]
name = "cli-test"
[parameters]
e = 0.353
[grid]
speed = { start = 4.0, stop = 7.0, num = %d }
[settings]
periods = %d
keep = 30
samples_per_period = 32
[initial]
strategy = "%s"
[analysis]
spectrum = true
peaks = 2
lyapunov = %s
[execution]
batch = %d
"""


def rotorrub(*args, timeout=240, **kwargs):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True,
                          timeout=timeout, **kwargs)


def write_study(tmp_path, n=6, periods=150, strategy="continue-down", lyapunov="false", batch=2, name="study.toml"):
    path = tmp_path / name
    path.write_text(STUDY % (n, periods, strategy, lyapunov, batch))
    return path


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    study = write_study(tmp, n=5, lyapunov="true")
    out = tmp / "results.zarr"
    proc = rotorrub("sweep", str(study), "--out", str(out), "--workers", "1")
    assert proc.returncode == 0, proc.stderr
    return study, out, proc


def test_sweep_writes_the_store_and_says_so(results):
    _, out, proc = results
    assert "5 points computed" in proc.stdout and "5/5 done" in proc.stdout
    assert "%|" not in proc.stderr and "points [" not in proc.stderr  # no progress bar when not on a terminal
    ds = open_results(out)
    assert bool(ds.done.all()) and ds.lyapunov.dims == ("speed", "exponent")


def test_info_reports_grid_points_and_strategy(results):
    _, out, _ = results
    proc = rotorrub("info", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "speed" in proc.stdout and "5/5 done" in proc.stdout and "continue-down along speed" in proc.stdout
    info = json.loads(rotorrub("info", str(out), "--json").stdout)
    assert info["done"] == 5 and info["failed"] == 0 and info["strategy"] == "continue-down"
    assert info["grid"] == [{"name": "speed", "size": 5, "first": 4.0, "last": 7.0}]


@pytest.mark.parametrize("kind", ["bifurcation", "waterfall", "lyapunov", "motion-map"])
def test_plot_draws_each_figure(results, tmp_path, kind):
    _, out, _ = results
    png = tmp_path / f"{kind}.png"
    proc = rotorrub("plot", str(out), "--kind", kind, "--out", str(png))
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_bifurcation3d_needs_a_second_parameter(results, tmp_path):
    _, out, _ = results
    proc = rotorrub("plot", str(out), "--kind", "bifurcation3d", "--out", str(tmp_path / "b.png"))
    assert proc.returncode == 2 and "second swept parameter" in proc.stderr and "Traceback" not in proc.stderr


def test_an_existing_store_is_refused_without_resume_and_finished_with_it(results):
    study, out, _ = results
    proc = rotorrub("sweep", str(study), "--out", str(out))
    assert proc.returncode == 2 and "--resume" in proc.stderr and "Traceback" not in proc.stderr
    proc = rotorrub("sweep", str(study), "--out", str(out), "--resume")
    assert proc.returncode == 0 and "already done" in proc.stdout


@pytest.mark.parametrize(
    "text, key",
    [
        ("[grid]\nsped = [1.0]\n", "grid.sped"),
        ("[grid]\nspeed = [1.0]\n[initial]\nstrategy = 'sideways'\n", "initial.strategy"),
        ("[grid]\nspeed = [1.0]\n[settings]\nkeep = 0\n", "settings.keep"),
    ],
)
def test_a_bad_study_is_a_usage_error_naming_the_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    proc = rotorrub("sweep", str(path), "--out", str(tmp_path / "x.zarr"))
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"Error: {key}:") and "Traceback" not in proc.stderr
    assert not (tmp_path / "x.zarr").exists()


def _done_count(out):
    try:
        return int(np.sum(zarr.open_group(str(out), mode="r")["done"][...]))
    except Exception:  # not created yet
        return -1


def test_a_sigkilled_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    study = write_study(tmp_path, n=60, periods=300, strategy="rest", batch=2)
    out = tmp_path / "killed.zarr"
    proc = subprocess.Popen([sys.executable, "-m", "rotorrub", "sweep", str(study), "--out", str(out), "--workers", "1",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        done = -1
        while time.monotonic() < deadline and proc.poll() is None:
            done = _done_count(out)
            if 4 <= done:
                break
            time.sleep(0.02)
        assert proc.poll() is None, f"the sweep ended before it could be killed: {proc.communicate()[1].decode()}"
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, as a batch system would
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    killed_at = _done_count(out)
    assert 4 <= killed_at < 60, killed_at
    # a second writer is refused only while the first lives: the dead one's lock is stale
    lock = json.loads((out / "rotorrub.lock").read_text())
    assert lock["pid"] == proc.pid
    refused = rotorrub("sweep", str(study), "--out", str(out), "--quiet")
    assert refused.returncode == 2 and "--resume" in refused.stderr
    resumed = rotorrub("sweep", str(study), "--out", str(out), "--workers", "1", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert f"{60 - killed_at} points computed" in resumed.stdout
    reference = run_study(study, tmp_path / "reference.zarr", workers=0, progress=False).load()
    xr.testing.assert_identical(open_results(out).load(), reference)


def test_a_live_writer_is_refused_with_exit_code_2(tmp_path):
    from rotorrub.study.store import ResultStore
    from rotorrub.study.spec import load_study

    study = write_study(tmp_path, n=4)
    out = tmp_path / "busy.zarr"
    with ResultStore.open(out, load_study(study)):
        proc = rotorrub("sweep", str(study), "--out", str(out), "--resume", "--quiet")
    assert proc.returncode == 2
    assert f"being written by process {os.getpid()}" in proc.stderr and "Traceback" not in proc.stderr
