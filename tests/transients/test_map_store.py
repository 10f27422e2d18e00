"""The map store on disk (rotorrub.transients.map_store): written, verified, damaged, repaired, resumed, read back.

The map is small (Ω 1..2 step 0.25 × ê 0.1, 0.3, 0.5 at μ0 = 0: the synchronous whirl's contact and fold curves in
(Ω, ê)), so that each store is made in seconds; every comparison is bit for bit against a map made in one go.
"""

import json
import shutil

import numpy as np
import pytest

from rotorrub import RotorParameters
from rotorrub.model.parameters import ParameterError
from rotorrub.store.root import store_kind
from rotorrub.transients.map_store import load_map, map_summary, run_map, verify_map
from rotorrub.transients.motion_map import motion_map

PARAMS = RotorParameters(speed=1.0, e=0.1, mu=0.0)
SPEEDS = [1.0, 1.25, 1.5, 1.75, 2.0]
ES = [0.1, 0.3, 0.5]
ARGS = (PARAMS, "speed", SPEEDS, "e", ES)


def _arrays(path):
    import zarr

    g = zarr.open_group(str(path), mode="r", use_consolidated=False)
    return {name: np.asarray(g[name][...]) for name in g.array_keys()}


def assert_same_store(a, b):
    """Every array of two map stores equal to the last bit, and the attributes but the timing."""
    x, y = _arrays(a), _arrays(b)
    assert sorted(x) == sorted(y)
    for name in x:
        assert x[name].dtype == y[name].dtype and np.array_equal(x[name], y[name]), name
    import zarr

    ax = dict(zarr.open_group(str(a), mode="r", use_consolidated=False).attrs)
    ay = dict(zarr.open_group(str(b), mode="r", use_consolidated=False).attrs)
    for attrs in (ax, ay):
        attrs.pop("timing")
    assert ax == ay


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The map in one go, in this process: its store and the in-memory map without a store."""
    path = tmp_path_factory.mktemp("map") / "ref.zarr"
    stored, repaired = run_map(*ARGS, path, workers=0)
    assert repaired is None
    return path, stored


def _copy(reference, tmp_path, name="m.zarr"):
    dst = tmp_path / name
    shutil.copytree(reference[0], dst)
    return dst


def test_written_store_is_intact_and_reads_back(reference):
    path, stored = reference
    assert store_kind(path) == "map" and verify_map(path).ok
    loaded = load_map(path)
    assert np.array_equal(loaded.regions, stored.regions) and np.array_equal(loaded.stable, stored.stable)
    kinds = sorted(c.kind for c in loaded.curves)
    assert {"contact", "fold"} <= set(kinds), kinds
    # the fold curve of the synchronous full rub at μ0 = 0 ends on the contact curve at its boundary folds
    # (docs/maps.md §3: Ω = 1.08040, ê = 0.019940 lies below this box; the upper end Ω = 1.64504, ê = 0.525174 above)
    fold = next(c for c in loaded.curves if c.kind == "fold")
    assert fold.values("e").min() >= ES[0] - 1e-12 and fold.values("e").max() <= ES[-1] + 1e-12
    info = map_summary(path)
    assert info["complete"] and info["intact"] and info["rows_done"] == 3
    assert info["axes"][0] == {"name": "speed", "start": 1.0, "stop": 2.0, "num": 5}
    assert sum(info["counts"].values()) == 15
    assert info["model_identity"]["digest"]


def test_the_store_holds_what_the_map_computes_without_a_store(reference):
    plain = motion_map(*ARGS, workers=0)
    stored = load_map(reference[0])
    assert np.array_equal(plain.stable, stored.stable) and np.array_equal(plain.exists, stored.exists)
    assert np.array_equal(plain.sync_contact, stored.sync_contact)
    assert plain.row_points == stored.row_points
    assert [(c.kind, len(c.points)) for c in plain.curves] == [(c.kind, len(c.points)) for c in stored.curves]
    for a, b in zip(plain.curves, stored.curves):
        assert np.array_equal(a.values("speed"), b.values("speed")) and np.array_equal(a.values("e"), b.values("e"))


def test_damaged_row_chunk_is_found_refused_and_recomputed(reference, tmp_path):
    path = _copy(reference, tmp_path)
    chunk = path / "stable" / "c" / "1" / "0"
    chunk.write_bytes(b"garbage" + chunk.read_bytes()[7:])
    report = verify_map(path)
    assert not report.ok and report.rows_affected() == [1]
    assert any(line.startswith("rows: 1 row(s)") for line in report.lines())
    with pytest.raises(ParameterError, match=r"^store: .*stable/c/1/0.*--resume"):
        load_map(path)
    mm, repaired = run_map(*ARGS, path, resume=True, workers=0)
    assert repaired is not None and mm.timing["rows_computed"] == 1
    assert verify_map(path).ok
    assert_same_store(path, reference[0])


def test_chunk_copied_to_another_row_is_damage(reference, tmp_path):
    path = _copy(reference, tmp_path)
    shutil.copyfile(path / "exists" / "c" / "0" / "0", path / "exists" / "c" / "2" / "0")
    report = verify_map(path)
    assert report.rows_affected() == [2], report.problems
    run_map(*ARGS, path, resume=True, workers=0)
    assert_same_store(path, reference[0])


def test_damaged_curves_are_continued_again_and_a_lost_root_restored(reference, tmp_path):
    path = _copy(reference, tmp_path)
    (path / "curve_first" / "c" / "0").write_bytes(b"\0" * 16)
    (path / "zarr.json").unlink()
    report = verify_map(path)
    assert report.root_lost and report.curves_damaged() and report.rows_affected() == []
    mm, repaired = run_map(*ARGS, path, resume=True, workers=0)
    assert mm.timing["rows_computed"] == 0
    assert_same_store(path, reference[0])


def test_resume_after_a_partial_write(reference, tmp_path):
    path = tmp_path / "partial.zarr"

    def stop(j):
        raise KeyboardInterrupt  # killed after the first row is written

    with pytest.raises(KeyboardInterrupt):
        run_map(*ARGS, path, workers=0, on_row=stop)
    info = map_summary(path)
    assert info["rows_done"] == 1 and not info["complete"] and info["intact"]
    with pytest.raises(ParameterError, match="^store: .*unfinished"):
        load_map(path)
    mm, _ = run_map(*ARGS, path, resume=True, workers=0)
    assert mm.timing["rows_computed"] == 2
    assert_same_store(path, reference[0])


def test_one_and_two_workers_give_the_same_store(reference, tmp_path):
    one, _ = run_map(*ARGS, tmp_path / "w1.zarr", workers=1)
    two, _ = run_map(*ARGS, tmp_path / "w2.zarr", workers=2)
    assert two.timing["workers"] == 2 and two.timing["cpu_s"] > 0
    assert_same_store(tmp_path / "w1.zarr", tmp_path / "w2.zarr")
    assert_same_store(tmp_path / "w2.zarr", reference[0])


def test_refusals_before_any_work(reference, tmp_path):
    with pytest.raises(ParameterError, match="^out: .*exists.*--resume"):
        run_map(*ARGS, reference[0])
    with pytest.raises(ParameterError, match="^resume: .*another map"):
        run_map(PARAMS, "speed", SPEEDS, "e", [0.1, 0.3], _copy(reference, tmp_path), resume=True)
    with pytest.raises(ParameterError, match="^e: .*cells"):
        run_map(PARAMS, "speed", np.arange(1e4) + 1.0, "e", np.arange(1e4) * 1e-4, tmp_path / "big.zarr")
    with pytest.raises(ParameterError, match="^workers: "):
        run_map(*ARGS, tmp_path / "w.zarr", workers=-1)
    assert not (tmp_path / "big.zarr").exists() and not (tmp_path / "w.zarr").exists()


def test_info_json_of_a_map_store(reference):
    from click.testing import CliRunner

    from rotorrub.cli import cli

    out = CliRunner().invoke(cli, ["info", str(reference[0]), "--json"])
    assert out.exit_code == 0, out.output
    info = json.loads(out.output)
    assert info["kind"] == "map" and info["complete"] and info["rows"] == 3
    text = CliRunner().invoke(cli, ["info", str(reference[0])])
    assert "(map store, rotorrub" in text.output and "rows   3/3 done — complete" in text.output
