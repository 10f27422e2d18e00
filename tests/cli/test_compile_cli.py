"""`rotorrub compile` as a user calls it: bad input refused before any work (tests/solver/test_warmup.py compiles)."""

import os
import subprocess
import sys
from pathlib import Path


def _cli(args, cache: Path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], env=env, capture_output=True, text=True, timeout=300)


def test_unknown_family_and_bad_jobs_are_refused_before_any_work(tmp_path):
    done = _cli(["compile", "--jobs", "0"], tmp_path / "cache")
    assert done.returncode == 2 and "jobs" in done.stderr
    assert not (tmp_path / "cache").exists()
    # the families are known once the rooms that declare them are imported (Numba makes its empty folders then)
    done = _cli(["compile", "--only", "nonsense"], tmp_path / "cache")
    assert done.returncode == 2 and "family" in done.stderr and "trajectory" in done.stderr
    assert "Traceback" not in done.stderr
    assert not list((tmp_path / "cache").rglob("*.nb[ic]"))  # nothing compiled
