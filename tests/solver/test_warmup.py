"""Kernels compiled ahead (rotorrub.solver.warmup, ``rotorrub compile``) and the cache written safely.

* ``rotorrub compile`` in an empty ``NUMBA_CACHE_DIR`` compiles a family and
  its check (a load in another process) finds it in the cache; run again, it
  only loads; a cache written for another CPU, or by another Numba version,
  is compiled again with exit code 0 and no error output.
* Two processes that write entries of one cached function at the same moment
  keep every entry, each with its own data (the lock of
  :func:`rotorrub.solver.compat.serialise_cache_writes`).
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rotorrub.solver import warmup


def _cli(args, cache: Path, **env):
    full = dict(os.environ, NUMBA_CACHE_DIR=str(cache), **env)
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], env=full, capture_output=True, text=True,
                          timeout=900)


def _compile(cache: Path, family: str, **env) -> dict:
    done = _cli(["compile", "--only", family, "--jobs", "1", "--json"], cache, **env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Error" not in done.stderr and "Traceback" not in done.stderr
    return json.loads(done.stdout)


def test_compile_fills_the_cache_and_a_stale_cache_is_rebuilt_without_error(tmp_path):
    cache = tmp_path / "cache"
    first = _compile(cache, "rotating")
    (fam,) = first["families"]
    assert fam["family"] == "rotating" and not fam["from_cache"]
    assert "rotorrub.solver.driver.integrate" in fam["compiled"]
    assert first["check"]["rotating"]["from_cache"]  # the check, in another process, only loaded it

    again = _compile(cache, "rotating")
    assert again["families"][0]["from_cache"] and again["families"][0]["compiled"] == []

    # another Numba version wrote the index: it is ignored and written anew
    for index in cache.rglob("driver.integrate-*.nbi"):
        data = index.read_bytes()
        version = pickle.loads(data)
        index.write_bytes(pickle.dumps("0.0.0-other", protocol=-1) + data[len(pickle.dumps(version, protocol=-1)):])
    other_version = _compile(cache, "rotating")
    assert "rotorrub.solver.driver.integrate" in other_version["families"][0]["compiled"]
    assert other_version["check"]["rotating"]["from_cache"]


TINY_FAMILY = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from numba import njit
    from rotorrub.solver import warmup

    @njit(cache=True)
    def tiny(x):
        return 2.0 * x

    def warm():
        tiny(np.float64(1.0))

    warmup.register_family("tiny", "a test", "tinyfamily:warm")
    if __name__ == "__main__":
        result = warmup.compile_families(["tiny"], jobs=1)
        print(json.dumps({"compiled": [list(r.compiled) for r in result["families"]],
                          "check": {n: r.to_dict() for n, r in result["checked"].items()}, "failed": result["failed"]}))
    """
)


def test_a_cache_written_for_another_cpu_is_compiled_again_without_error(tmp_path):
    """Numba keys its entries on the CPU: ``NUMBA_CPU_NAME=generic`` misses, compiles, and the check still loads."""
    (tmp_path / "tinyfamily.py").write_text(TINY_FAMILY)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))

    def compile_tiny(**extra):
        done = subprocess.run([sys.executable, str(tmp_path / "tinyfamily.py")], env=dict(env, **extra),
                              capture_output=True, text=True, timeout=300, cwd=tmp_path)
        assert done.returncode == 0 and done.stderr == "", done.stderr[-3000:]
        return json.loads(done.stdout)

    assert compile_tiny()["compiled"] == [["tinyfamily.tiny"]]
    assert compile_tiny()["compiled"] == [[]]
    other_cpu = compile_tiny(NUMBA_CPU_NAME="generic")
    assert other_cpu["compiled"] == [["tinyfamily.tiny"]] and not other_cpu["failed"]
    assert other_cpu["check"]["tiny"]["from_cache"]


WRITER = textwrap.dedent(
    """
    import sys
    from rotorrub.solver import compat  # installs the lock
    from numba.core.caching import IndexDataCacheFile

    cache = IndexDataCacheFile(sys.argv[1], "shared", ("stamp", 1))
    who = sys.argv[2]
    for i in range(int(sys.argv[3])):
        cache.save((who, i), f"{who}-{i}")
    """
)


def test_two_processes_writing_one_index_keep_every_entry(tmp_path):
    from numba.core.caching import IndexDataCacheFile

    n = 150
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), who, str(n)]) for who in "ab"]
    assert all(p.wait(timeout=300) == 0 for p in procs)
    cache = IndexDataCacheFile(str(tmp_path), "shared", ("stamp", 1))
    for who in "ab":
        for i in range(n):
            assert cache.load((who, i)) == f"{who}-{i}"  # present, and its own data


def test_the_lock_is_installed_and_wraps_numbas_save():
    from numba.core.caching import IndexDataCacheFile

    from rotorrub.solver import compat

    assert compat.serialise_cache_writes()
    assert hasattr(IndexDataCacheFile.save, "__wrapped__")


def test_families_are_checked_by_name():
    from rotorrub.cli.compile import collect_families
    from rotorrub.model.parameters import ParameterError

    collect_families()
    assert warmup.family_names() == list(warmup.FAMILIES)
    assert set(warmup.FAMILIES) == {"trajectory", "lyapunov", "monodromy", "rotating", "rotating_tangent"}
    assert warmup.longest_first(warmup.FAMILIES) == ["lyapunov", "monodromy", "rotating_tangent", "trajectory",
                                                     "rotating"]
    with pytest.raises(ParameterError, match="allowed: trajectory"):
        warmup.family_names(["trajectory", "nope"])


FAMILIES_OF_A_PROCESS = textwrap.dedent(
    """
    import json, sys
    from rotorrub.solver import warmup
    before = {n: list(f.warms) for n, f in warmup.FAMILIES.items()}
    import rotorrub.analysis.point, rotorrub.analysis.pipeline  # what `rotorrub run` imports
    run = {n: list(f.warms) for n, f in warmup.FAMILIES.items()}
    from rotorrub.cli.compile import collect_families
    collect_families()
    print(json.dumps([before, run, {n: list(f.warms) for n, f in warmup.FAMILIES.items()},
                      sorted(m for m in sys.modules if m.startswith("rotorrub."))]))
    """
)


def test_each_room_declares_its_families_and_the_solver_imports_none_of_them():
    """The registry is assembled above the rooms: the solver alone knows its own two families, nothing above it."""
    done = subprocess.run([sys.executable, "-c", FAMILIES_OF_A_PROCESS], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    before, run, everything, _ = json.loads(done.stdout)
    assert before == {"trajectory": ["rotorrub.solver.warmup:_warm_trajectory"],
                      "monodromy": ["rotorrub.solver.warmup:_warm_monodromy"]}
    assert "rotorrub.analysis.spectrum:_warm_kernels" in run["trajectory"]  # the run's peak refinement
    assert everything["trajectory"][0] == "rotorrub.solver.warmup:_warm_trajectory"
    assert set(everything["trajectory"]) == {"rotorrub.solver.warmup:_warm_trajectory",
                                             "rotorrub.analysis.spectrum:_warm_kernels",
                                             "rotorrub.transients.early_stop:_warm_kernels"}
    assert everything["lyapunov"] == ["rotorrub.analysis.lyapunov:_warm_kernels"]
    assert everything["rotating"] == ["rotorrub.continuation.frame:_warm_rotating"]
    solo = subprocess.run([sys.executable, "-c", "import json, sys; import rotorrub.solver.warmup, "
                           "rotorrub.solver.integrator, rotorrub.solver.simulate; "
                           "print(json.dumps(sorted(m for m in sys.modules if m.startswith('rotorrub.'))))"],
                          capture_output=True, text=True, timeout=300)
    imported = json.loads(solo.stdout)
    assert not [m for m in imported if m.split(".")[1] in ("analysis", "transients", "continuation", "study",
                                                            "plots", "paper", "cli")], imported


def test_a_family_that_fails_is_reported_and_the_others_go_on(monkeypatch):
    monkeypatch.setitem(warmup.FAMILIES, "broken", warmup.KernelFamily("broken", "a test",
                                                                         ("rotorrub.no_such_module:warm",)))
    monkeypatch.setitem(warmup.FAMILIES, "fine", warmup.KernelFamily("fine", "a test", ("os:getpid",)))
    result = warmup.compile_families(["broken", "fine"], jobs=1, check=False)
    assert list(result["failed"]) == ["broken"] and "ModuleNotFoundError" in result["failed"]["broken"]
    assert [r.family for r in result["families"]] == ["fine"] and result["families"][0].from_cache


def test_a_second_load_in_one_process_costs_nothing_and_says_so():
    warmup.load(["trajectory"])
    again = warmup.load(["trajectory"])["trajectory"]
    assert again.already_loaded and again.seconds == 0.0 and again.compiled == ()
    assert warmup._LOADED["trajectory"].seconds > 0.0


RUN_LOGGING_COMPILES = textwrap.dedent(
    """
    import json, sys
    from rotorrub.solver.warmup import _CompileLog
    from rotorrub.cli.group import cli

    with _CompileLog() as log:
        try:
            cli.main(["run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--json"], standalone_mode=False)
        finally:
            print("COMPILED " + json.dumps(log.names), file=sys.stderr)
    """
)


def test_the_first_run_after_compile_compiles_nothing(tmp_path):
    """Everything the README's first command calls is in the trajectory family (the peak refinement included)."""
    cache = tmp_path / "cache"
    _compile(cache, "trajectory")
    done = subprocess.run([sys.executable, "-c", RUN_LOGGING_COMPILES], env=dict(os.environ, NUMBA_CACHE_DIR=str(cache)),
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    compiled = json.loads(done.stderr.rsplit("COMPILED ", 1)[1])
    assert compiled == [], compiled
    assert json.loads(done.stdout)["kernels"]["families"]["trajectory"]["from_cache"]
