"""A damaged compiled-code cache heals (rotorrub.solver.cache_heal): every run succeeds and gives the same numbers.

A session cache is filled by one ``rotorrub run`` on an empty
``NUMBA_CACHE_DIR`` (everything compiled: the *uncached* run, whose report
is the reference). Each test garbles one file of a copy of it — an index
(``.nbi``) or a data file (``.nbc``), truncated or with bytes flipped — and
runs again in a fresh process: exit 0, no traceback, no "Aborted", at most one
warning line on stderr (naming the file when it healed), and a report equal
to the uncached run's bit for bit (timings aside). On main at b30a259 the
flipped data file made LLVM abort the process (exit 134) and the truncated
files gave an UnpicklingError traceback.

``rotorrub compile --check`` loads in a new process, reports the healing,
and names the folder Numba really used (``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

RUN = ["run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--periods", "60", "--keep", "20", "--json"]


def _cli(args, cache: Path, timeout: float = 600):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


def _numbers(stdout: str) -> dict:
    """The report without what depends on the machine's speed or the cache (timings, the kernels' provenance)."""
    report = json.loads(stdout)
    report.pop("kernels", None)
    report.get("stats", {}).pop("elapsed_s", None)
    for key in [k for k in report if k.endswith("_s") or k == "timing"]:
        report.pop(key)
    return report


@pytest.fixture(scope="module")
def filled_cache(tmp_path_factory):
    """``(cache, report)``: a cache filled by an uncached run, and that run's report."""
    cache = tmp_path_factory.mktemp("numba") / "cache"
    done = _cli(RUN, cache)
    assert done.returncode == 0, done.stderr[-3000:]
    assert json.loads(done.stdout)["kernels"]["from_cache"] is False
    return cache, _numbers(done.stdout)


def _garbled_copy(filled, tmp_path: Path, pattern: str, how: str) -> tuple[Path, Path]:
    cache = tmp_path / "cache"
    shutil.copytree(filled, cache)
    (target,) = list(cache.rglob(pattern))
    data = bytearray(target.read_bytes())
    if how == "truncate":
        data = data[: len(data) // 2]
    else:  # flip 64 bytes a third of the way in
        start = len(data) // 3
        data[start:start + 64] = bytes(b ^ 0xFF for b in data[start:start + 64])
    target.write_bytes(bytes(data))
    return cache, target


def _assert_healthy(done, target: Path | None = None) -> None:
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Traceback" not in done.stderr and "Aborted" not in done.stderr, done.stderr[-3000:]
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) <= 1, lines
    if lines:
        assert lines[0].startswith("rotorrub: warning: ") and "compiled again" in lines[0], lines
        if target is not None:
            assert target.name in lines[0]


@pytest.mark.parametrize(
    "pattern, how, must_warn",
    [
        ("driver.integrate-*.py*.1.nbc", "flip", True),  # LLVM aborted the process on this one
        ("spectrum.dtft_magnitude-*.py*.nbi", "truncate", True),
        ("spectrum.dtft_magnitude-*.py*.1.nbc", "truncate", True),
        ("spectrum.dtft_magnitude-*.py*.nbi", "flip", False),  # may still read: then no warning is due
    ],
    ids=["data-flipped", "index-truncated", "data-truncated", "index-flipped"],
)
def test_a_run_heals_a_garbled_cache_file_and_gives_the_uncached_numbers(filled_cache, tmp_path, pattern, how,
                                                                        must_warn):
    filled, reference = filled_cache
    cache, target = _garbled_copy(filled, tmp_path, pattern, how)
    done = _cli(RUN, cache)
    _assert_healthy(done, target)
    assert bool(done.stderr.strip()) >= must_warn, done.stderr
    assert _numbers(done.stdout) == reference

    again = _cli(RUN, cache)  # healed for good: silent, from the cache, the same numbers
    assert again.returncode == 0 and again.stderr.strip() == "", again.stderr
    assert json.loads(again.stdout)["kernels"]["from_cache"] is True
    assert _numbers(again.stdout) == reference


def test_compile_check_heals_in_a_new_process_and_names_the_cache_folder(filled_cache, tmp_path):
    filled, reference = filled_cache
    cache, target = _garbled_copy(filled, tmp_path, "driver.integrate-*.py*.nbi", "truncate")
    done = _cli(["compile", "--check", "--only", "trajectory", "--json"], cache)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Traceback" not in done.stderr and "Aborted" not in done.stderr
    report = json.loads(done.stdout)
    assert report["cache"] == str(cache.resolve())
    assert report["cache_folders"] and all(Path(f).parent == cache.resolve() for f in report["cache_folders"])
    check = report["check"]["trajectory"]
    assert len(check["healed"]) == 1 and target.name in check["healed"][0] and "Unpickling" in check["healed"][0]
    assert "rotorrub.solver.driver.integrate" in check["compiled"]

    human = _cli(["compile", "--check", "--only", "trajectory"], cache)  # healed: loads from the cache
    assert human.returncode == 0 and human.stderr == ""
    assert f"cache {cache.resolve()}" in human.stdout and "every family loads from the cache" in human.stdout
    run = _cli(RUN, cache)
    _assert_healthy(run)
    assert run.stderr == "" and _numbers(run.stdout) == reference


def test_a_verified_cache_starts_no_checking_child(filled_cache, tmp_path):
    """Ordinary runs stay fast: a cache this machine wrote (or verified once) is only compared by its digest."""
    from rotorrub.solver import cache_heal

    filled, _ = filled_cache
    indexes = sorted(filled.rglob("*.nbi"))
    assert indexes and all(cache_heal.is_verified(str(i)) for i in indexes)
    for index in indexes:
        assert Path(str(index) + cache_heal.VERIFIED_SUFFIX).read_text() == cache_heal.digest(str(index))
