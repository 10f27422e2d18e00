"""Store integrity from the outside: checksummed chunks, the directory lock, messages a user can act on."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from rotorrub.study.integrity import verify
from rotorrub.study.spec import load_study
from rotorrub.study.store import LOCK_NAME, ResultStore, StoreLockedError, read_lock, summary
from rotorrub.study.sweep import run_study

TEXT = """
[study]
name = "integrity"
[parameters]
e = 0.353
mu = 0.1
[grid]
speed = [5.0, 6.0, 7.0]
[settings]
periods = 30
keep = 10
samples_per_period = 16
[analysis]
peaks = 2
fmax = 4.0
frequency_step = 0.1
[execution]
batch = 2
"""


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "rotorrub", *map(str, args)], capture_output=True, text=True,
                          timeout=120, **kw)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    path = tmp_path_factory.mktemp("integrity") / "s.zarr"
    return path, run_study(TEXT, path, workers=0, progress=False).load()


def test_every_array_carries_a_checksum_and_every_chunk_is_written(finished):
    path, _ = finished
    names = [p.name for p in path.iterdir() if (p / "zarr.json").is_file()]
    assert "reason" in names and "speed" in names
    for name in names:
        codecs = json.loads((path / name / "zarr.json").read_text())["codecs"]
        assert codecs[-1]["name"] == "crc32c", name
    # `reason` is empty for every ok point (its fill value): its chunks are still there
    assert sorted(p.name for p in (path / "reason" / "c").iterdir()) == ["0", "1"]
    assert verify(path).ok and summary(path)["complete"]


def test_the_checksum_changes_the_bytes_not_the_data(finished, tmp_path):
    """The same study stored without the checksum codec decodes to the same values."""
    import zarr

    path, ds = finished
    plain = tmp_path / "plain.zarr"
    ds2 = ds.copy()
    for v in ds2.variables.values():
        v.encoding = {}
    ds2.to_zarr(plain, zarr_format=3, consolidated=True)
    back = xr.open_zarr(plain).load()
    xr.testing.assert_identical(back.drop_encoding(), ds.drop_encoding())
    assert json.loads((plain / "r_max" / "zarr.json").read_text())["codecs"][-1]["name"] != "crc32c"
    assert zarr.open_array(str(path), path="r_max", mode="r")[...].tobytes() == ds.r_max.values.tobytes()


def test_info_on_a_damaged_store_names_the_file_and_says_how_to_repair(finished, tmp_path):
    path, _ = finished
    copy = tmp_path / "s.zarr"
    shutil.copytree(path, copy)
    (copy / "r_max" / "c" / "1").unlink()
    out = _cli("info", copy)
    assert out.returncode == 0, out.stderr
    assert "complete" not in out.stdout and "r_max/c/1" in out.stdout and "--resume" in out.stdout
    info = json.loads(_cli("info", copy, "--json").stdout)
    assert info["complete"] is False and info["integrity"]["variables"]["r_max"]["missing"] == [str(copy / "r_max" / "c" / "1")]
    plot = _cli("plot", copy, "--kind", "bifurcation", "--out", tmp_path / "f.png")
    assert plot.returncode == 2 and "Traceback" not in plot.stderr and "r_max/c/1" in plot.stderr


def test_a_corrupt_root_is_reported_from_its_copy_or_is_an_error_naming_the_file(finished, tmp_path):
    from rotorrub.study.integrity import ROOT_COPY

    path, _ = finished
    copy = tmp_path / "s.zarr"
    shutil.copytree(path, copy)
    (copy / "zarr.json").write_bytes(b"\x28\xb5\x2f\xfd garbage")
    out = _cli("info", copy)  # the copy still says what the store is
    assert out.returncode == 0 and "DAMAGED root" in out.stdout and "zarr.json" in out.stdout, out.stdout
    (copy / ROOT_COPY).unlink()
    for args in (("info", copy), ("plot", copy, "--kind", "bifurcation", "--out", tmp_path / "f.png")):
        out = _cli(*args)
        assert out.returncode == 2 and "Traceback" not in out.stderr and "zarr.json" in out.stderr, out.stderr


@pytest.mark.parametrize("resume", [False, True])
def test_an_empty_or_half_created_directory_gets_advice_that_works(tmp_path, resume):
    study = tmp_path / "s.toml"
    study.write_text(TEXT)
    empty = tmp_path / "empty.zarr"
    empty.mkdir()
    flags = ["--resume"] if resume else []
    out = _cli("sweep", study, "--out", empty, "--workers", "0", "-q", *flags)
    assert out.returncode == 0 and summary(empty)["complete"], out.stderr
    half = tmp_path / "half.zarr"
    (half / "r_max").mkdir(parents=True)
    out = _cli("sweep", study, "--out", half, "--workers", "0", "-q", *flags)
    assert out.returncode == 2 and "remove it or choose another --out" in out.stderr and "Traceback" not in out.stderr


HOLDER = """
import sys, time
from rotorrub.study.spec import load_study
from rotorrub.study.store import ResultStore
store = ResultStore.open(sys.argv[1], load_study(sys.argv[2]), resume=True)
print("holding", flush=True)
time.sleep(60)
"""


def test_removing_the_lock_note_does_not_let_a_second_writer_in(finished, tmp_path):
    """Two real processes: the writer holds a lock on the store directory, not on a file that can be removed."""
    path, _ = finished
    copy = tmp_path / "s.zarr"
    shutil.copytree(path, copy)
    study = tmp_path / "s.toml"
    study.write_text(TEXT)
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(copy), str(study)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "holding"
        assert read_lock(copy)["pid"] == holder.pid
        os.unlink(copy / LOCK_NAME)  # what a user might do to "unlock" it
        assert read_lock(copy) == {}  # still held, holder unknown
        with pytest.raises(StoreLockedError, match="another process"):
            ResultStore.open(copy, load_study(TEXT), resume=True)
        out = _cli("sweep", study, "--out", copy, "--workers", "0", "--resume")
        assert out.returncode == 2 and "second writer is refused" in out.stderr, out.stderr
        rm = subprocess.run(["rm", "-rf", str(copy / LOCK_NAME)], check=True)
        assert rm.returncode == 0
        with pytest.raises(StoreLockedError):
            ResultStore.open(copy, load_study(TEXT), resume=True)
    finally:
        holder.kill()
        holder.wait()
    # the kernel released the lock with the process: the store is free again
    deadline = time.monotonic() + 10
    while read_lock(copy) is not None and time.monotonic() < deadline:
        time.sleep(0.05)
    with ResultStore.open(copy, load_study(TEXT), resume=True) as store:
        assert store.done().all()


def test_a_store_made_without_checksums_still_verifies(finished, tmp_path):
    """Stores written before the checksum codec: missing chunks are still found; the report says what it cannot see."""
    path, ds = finished
    old = tmp_path / "old.zarr"
    ds2 = ds.copy()
    ds2.attrs.pop("chunk_records")  # nor chunk records (rotorrub.store.records): both came later
    for name, v in ds2.variables.items():
        keep = {k: v.encoding[k] for k in ("chunks", "_FillValue") if k in v.encoding}
        if "preferred_chunks" in v.encoding and "chunks" not in keep:
            keep["chunks"] = tuple(v.encoding["preferred_chunks"].values())
        v.encoding = keep
    ds2.to_zarr(old, zarr_format=3, consolidated=True, write_empty_chunks=True)
    report = verify(old)
    assert report.ok and not report.checksums
    (old / "r_min" / "c" / "0").unlink()
    report = verify(old)
    assert not report.ok and report.by_variable()["r_min"]["missing"] == [str(old / "r_min" / "c" / "0")]
    assert np.array_equal(report.affected, [True, True, False])


def test_coordinates_of_fill_values_only_are_stored_and_not_called_missing(tmp_path):
    """A one-value axis [0.0], one peak, one start: coordinates equal to Zarr's fill value are still written."""
    text = (TEXT.replace("mu = 0.1\n", "").replace("speed = [5.0, 6.0, 7.0]", "speed = [5.0, 6.0]\nmu = [0.0]")
            .replace("peaks = 2", "peaks = 1") + '[initial]\nstrategy = "multi-start"\nstarts = 1\n')
    path = tmp_path / "one.zarr"
    run_study(text, path, workers=0, progress=False)
    for name in ("mu", "peak", "start"):
        assert (path / name / "c" / "0").is_file(), name
    assert verify(path).ok and summary(path)["complete"]
    (path / "peak" / "c" / "0").unlink()
    assert "peak" in verify(path).coordinates
