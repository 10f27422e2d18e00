"""Fault injection: damage a store's files at random; `info` names the damage, `--resume` restores it.

A store is a directory of small files (docs/study-format.md, "The results
store"); each kind of file is deleted or overwritten with garbage, at random
(Hypothesis, derandomised: the same cases on every run), in a finished store
and in a killed one. For every case:

* :func:`~rotorrub.study.integrity.verify` and ``summary`` (``rotorrub info``)
  report the damage, naming the file, and do not call the store complete;
* reading the results (``open_results``) refuses with an error naming the
  damage instead of returning NaN or failing inside a decompressor;
* ``--resume`` restores a store whose decoded data and attributes are
  identical to those of an uninterrupted run (an independent run of the same
  study, made here from scratch).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotorrub.study.integrity import ROOT_COPY, StoreCorruptError, verify
from rotorrub.store.records import RECORDS
from rotorrub.study.spec import load_study
from rotorrub.study.store import NotAStoreError, open_results, summary
from rotorrub.study.sweep import execute, run_study

# tiny but complete: two continuation chains over 5 speeds (a chain's later points depend on its earlier
# ones, so a wrong restart would show), chunks of 2 points, every analysis
CHAIN = """
[study]
name = "faults"
[parameters]
e = 0.353
[grid]
speed = { start = 5.0, stop = 7.0, step = 0.5 }
mu = [0.0, 0.1]
[settings]
periods = 30
keep = 10
samples_per_period = 16
[initial]
strategy = "continue-down"
[analysis]
peaks = 2
fmax = 4.0
frequency_step = 0.1
[execution]
batch = 2
"""

MULTI = """
[study]
name = "faults-multi"
seed = 3
[parameters]
e = 0.353
mu = 0.1
[grid]
speed = [5.0, 6.0, 7.0]
[settings]
periods = 30
keep = 10
samples_per_period = 16
[initial]
strategy = "multi-start"
starts = 2
[analysis]
peaks = 2
fmax = 4.0
frequency_step = 0.1
[execution]
batch = 2
"""

STUDIES = {"chain": CHAIN, "multi": MULTI}
COORDINATES = ("speed", "mu", "section", "period", "state", "frequency", "peak", "start", "exponent")


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """An uninterrupted run of each study: the store and its decoded Dataset."""
    out = {}
    for key, text in STUDIES.items():
        path = tmp_path_factory.mktemp("ref") / f"{key}.zarr"
        out[key] = (path, run_study(text, path, workers=0, progress=False).load())
    return out


# ---------------------------------------------------------------- the faults


def _arrays(path: Path) -> list[str]:
    return sorted(p.name for p in path.iterdir() if (p / "zarr.json").is_file())


def _chunks(path: Path, name: str) -> list[Path]:
    return sorted(p for p in (path / name).rglob("*") if p.is_file() and p.name != "zarr.json")


def _garbage(rng: np.random.Generator, file: Path, how: str) -> None:
    data = file.read_bytes()
    if how == "truncate":
        file.write_bytes(data[: len(data) // 2])
    elif how == "flip":  # one flipped byte somewhere: only the checksum can tell
        i = int(rng.integers(len(data)))
        file.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:])
    elif how == "empty":
        file.write_bytes(b"")
    else:  # random bytes of the same length
        file.write_bytes(rng.integers(0, 256, len(data), dtype=np.uint8).tobytes())


def inject(path: Path, fault: str, rng: np.random.Generator) -> str:
    """Apply one fault of kind ``fault`` to the store at ``path``; returns the damaged file or folder."""
    arrays = _arrays(path)
    data = [a for a in arrays if a not in COORDINATES]
    coords = [a for a in arrays if a in COORDINATES]
    if fault in ("delete-chunk", "garble-chunk"):
        name = data[int(rng.integers(len(data)))] if rng.random() < 0.7 else str(rng.choice(["poincare", "done", "status"]))
        files = _chunks(path, name) if name in data else []
        if not files:  # that array is gone already: another one
            name = next(a for a in data if _chunks(path, a))
            files = _chunks(path, name)
        file = files[int(rng.integers(len(files)))]
        if fault == "delete-chunk":
            file.unlink()
        else:
            _garbage(rng, file, str(rng.choice(["truncate", "flip", "empty", "random"])))
        return str(file)
    if fault == "delete-array":
        name = data[int(rng.integers(len(data)))]
        shutil.rmtree(path / name)
        return str(path / name)
    if fault in ("delete-array-metadata", "garble-array-metadata"):
        name = arrays[int(rng.integers(len(arrays)))]
        file = path / name / "zarr.json"
        if fault == "delete-array-metadata":
            file.unlink()
        else:
            _garbage(rng, file, str(rng.choice(["truncate", "random", "empty"])))
        return str(file)
    if fault == "delete-coordinate-chunk":
        name = coords[int(rng.integers(len(coords)))]
        file = _chunks(path, name)[0]
        file.unlink()
        return str(file)
    if fault in ("delete-root", "garble-root"):  # the study itself: restored from its copy
        file = path / "zarr.json"
        if fault == "delete-root":
            file.unlink()
        else:
            _garbage(rng, file, str(rng.choice(["truncate", "random", "empty"])))
        return str(file)
    if fault in ("move-chunk", "copy-chunk"):  # a whole, valid chunk in the place of another of its array
        return _misplace(path, data, fault == "move-chunk", rng)
    if fault == "delete-records":
        file = path / RECORDS
        file.unlink()
        return str(file)
    if fault == "strip-consolidated":
        file = path / "zarr.json"
        root = json.loads(file.read_text())
        root.pop("consolidated_metadata", None)
        file.write_text(json.dumps(root))
        return str(file)
    raise AssertionError(fault)


FAULTS = ("delete-chunk", "garble-chunk", "delete-array", "delete-array-metadata", "garble-array-metadata",
          "delete-coordinate-chunk", "strip-consolidated", "delete-root", "garble-root", "move-chunk", "copy-chunk",
          "delete-records")


def misplace(files: list[Path], move: bool, rng: np.random.Generator) -> str | None:
    """Copy (or move) one of ``files`` over another whose bytes differ; the target, or None if all are alike."""
    pairs = [(a, b) for a in files for b in files if a != b and a.read_bytes() != b.read_bytes()]
    if not pairs:
        return None
    src, dst = pairs[int(rng.integers(len(pairs)))]
    if move:
        os.replace(src, dst)
    else:
        shutil.copyfile(src, dst)
    return str(dst)


def _misplace(path: Path, data: list[str], move: bool, rng: np.random.Generator) -> str:
    names = [data[int(i)] for i in rng.permutation(len(data))]
    for name in names:
        target = misplace(_chunks(path, name), move, rng)
        if target is not None:
            return target
    raise AssertionError("no two chunks of an array differ")


def _kill_store(path: Path, rng: np.random.Generator) -> None:
    """What a run killed at a random instant leaves: a suffix of each chain not done, some chunks never written."""
    import zarr

    from rotorrub.store.records import RecordingStore

    # written as the writer writes (its chunks recorded: rotorrub.store.records)
    group = zarr.open_group(store=RecordingStore(path, chunks_only=True), mode="r+", use_consolidated=False)
    done = group["done"].with_config({"write_empty_chunks": True})
    mask = np.asarray(done[...], dtype=bool)
    flat = mask.reshape(mask.shape[0], -1)
    for j in range(flat.shape[1]):
        keep = int(rng.integers(0, flat.shape[0] + 1))  # points done of this line, in computing order
        flat[: flat.shape[0] - keep, j] = False  # continue-down / along speed: the high speeds come first
    done[...] = flat.reshape(mask.shape)
    # a chunk with no done point may never have been written
    chunk = int(group["done"].chunks[0])
    for name in _arrays(path):
        arr = group[name]
        if arr.ndim and arr.shape[:mask.ndim] == mask.shape and name != "done":
            for c in range(-(-mask.shape[0] // chunk)):
                if not mask[c * chunk:(c + 1) * chunk].any() and rng.random() < 0.5:
                    for f in (path / name / "c" / str(c)).rglob("*"):
                        if f.is_file():
                            f.unlink()


# ---------------------------------------------------------------- the property


def _named(path: Path, item: str, problems: list[str]) -> bool:
    rel = Path(item).relative_to(path)
    text = " ".join(problems)
    return rel.parts[0] in text and (len(rel.parts) == 1 or str(path / rel.parts[0]) in text or rel.parts[0] == "zarr.json")


def _silent_fault(item: str) -> bool:
    """A deleted chunk of ``done``: its points read as not done (pending), which is what they then are."""
    return "/done/c/" in item and not os.path.exists(item)


def _check_reported_and_repaired(path: Path, reference, text: str, damaged: list[str], killed: bool = False) -> None:
    # info never says "complete"; info / verify name what is damaged
    try:
        info = summary(path)
    except NotAStoreError as exc:  # only the root metadata itself can make the store unidentifiable
        pytest.fail(f"summary refused a repairable store: {exc}")
    assert not info["complete"], info
    loud = [d for d in damaged if not _silent_fault(d)]
    if not killed:  # in a finished store every fault but a deleted done chunk is damage, named by its file
        assert bool(loud) == (not info["intact"]), (damaged, info["problems"])
        for item in loud:
            assert _named(path, item, info["problems"]), (item, info["problems"])
        if not loud:
            assert info["done"] < info["points"]
    if not info["intact"]:
        with pytest.raises(StoreCorruptError, match="damaged|cannot be read"):
            open_results(path)
    # --resume repairs it: identical to the uninterrupted run
    execute(load_study(text), path, workers=0, resume=True, progress=False)
    xr.testing.assert_identical(open_results(path).load(), reference)  # open_results verifies first


@settings(max_examples=16, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(study=st.sampled_from(sorted(STUDIES)), faults=st.lists(st.sampled_from(FAULTS), min_size=1, max_size=3),
       killed=st.booleans(), seed=st.integers(0, 2**32 - 1))
def test_damage_is_reported_and_resume_restores_the_uninterrupted_store(references, tmp_path_factory, study, faults,
                                                                       killed, seed):
    ref_path, reference = references[study]
    path = tmp_path_factory.mktemp("fault") / "s.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(seed)
    if killed:
        _kill_store(path, rng)
    damaged = [inject(path, f, rng) for f in faults]
    _check_reported_and_repaired(path, reference, STUDIES[study], damaged, killed)


@pytest.mark.parametrize("fault", FAULTS)
def test_each_kind_of_fault_in_a_finished_store(references, tmp_path, fault):
    """Every category at least once, deterministically (the random suite may miss one)."""
    ref_path, reference = references["chain"]
    path = tmp_path / "s.zarr"
    shutil.copytree(ref_path, path)
    damaged = inject(path, fault, np.random.default_rng(7))
    _check_reported_and_repaired(path, reference, CHAIN, [damaged])


@pytest.mark.parametrize("variable", ["poincare", "done", "status", "reason", "r_max"])
def test_garbage_in_a_chunk_is_found_by_its_checksum(references, tmp_path, variable):
    ref_path, reference = references["chain"]
    path = tmp_path / "s.zarr"
    shutil.copytree(ref_path, path)
    file = _chunks(path, variable)[1]
    _garbage(np.random.default_rng(1), file, "flip")
    report = verify(path)
    assert [p.file for p in report.chunks] == [str(file)] and report.chunks[0].kind == "corrupt"
    assert "checksum" in report.chunks[0].detail or variable == "reason"
    _check_reported_and_repaired(path, reference, CHAIN, [str(file)])


def test_only_the_affected_points_are_recomputed(references, tmp_path):
    ref_path, reference = references["chain"]
    path = tmp_path / "s.zarr"
    shutil.copytree(ref_path, path)
    os.unlink(path / "r_max" / "c" / "1" / "0")  # speeds 6.0, 6.5 at mu = 0
    info = summary(path)
    assert info["done"] == 8 and info["integrity"]["variables"]["r_max"]["points"] == 2
    stats = execute(load_study(CHAIN), path, workers=0, resume=True, progress=False)
    assert stats.points_before == 8 and stats.points_computed == 2
    xr.testing.assert_identical(open_results(path).load(), reference)


def test_a_lost_copy_of_the_root_is_a_note_and_resume_writes_it_again(references, tmp_path):
    ref_path, reference = references["chain"]
    path = tmp_path / "s.zarr"
    shutil.copytree(ref_path, path)
    (path / ROOT_COPY).unlink()
    report = verify(path)
    assert report.ok and ROOT_COPY in " ".join(report.lines())
    assert summary(path)["complete"]
    stats = execute(load_study(CHAIN), path, workers=0, resume=True, progress=False)
    assert stats.points_computed == 0 and (path / ROOT_COPY).read_bytes() == (path / "zarr.json").read_bytes()
    assert verify(path).lines() == []


@pytest.mark.parametrize("damage", ["delete", "garble"])
def test_a_root_lost_with_its_copy_is_refused_naming_the_file(references, tmp_path, damage):
    ref_path, _ = references["chain"]
    path = tmp_path / "s.zarr"
    shutil.copytree(ref_path, path)
    (path / ROOT_COPY).unlink()
    if damage == "delete":
        (path / "zarr.json").unlink()
    else:
        (path / "zarr.json").write_bytes(b"\x00garbage")
    for call in (lambda: summary(path), lambda: open_results(path),
                 lambda: execute(load_study(CHAIN), path, workers=0, resume=True, progress=False)):
        with pytest.raises(NotAStoreError, match="zarr.json"):
            call()


def test_a_store_killed_for_real_resumes_to_the_uninterrupted_store(references, tmp_path):
    """SIGKILL a real sweep once it has stored something, then resume it."""
    ref_path, reference = references["chain"]
    study_file = tmp_path / "chain.toml"
    study_file.write_text(CHAIN)
    path = tmp_path / "killed.zarr"
    proc = subprocess.Popen([sys.executable, "-m", "rotorrub", "sweep", str(study_file), "--out", str(path),
                             "--workers", "0", "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if (path / "done" / "c").exists():
                break
            time.sleep(0.005)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert verify(path).ok  # a kill leaves no damage, only points not done
    execute(load_study(CHAIN), path, workers=0, resume=True, progress=False)
    xr.testing.assert_identical(open_results(path).load(), reference)
