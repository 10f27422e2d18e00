"""A damaged basin store: `info` names the damage, reading refuses it, `--resume` restores the same map.

Each kind of fault of ``tests/study/test_recorded_faults.py`` (deleted,
garbled, moved or copied chunks; deleted or emptied array metadata; deleted
arrays; a deleted or truncated root; lost chunk records), in a finished map
and in a killed one: the report is not ok, :func:`load_basin` refuses with a
usage error naming the damage (never fill values read as results), and
``resume`` gives a map identical to the uninterrupted one, every array
compared bit for bit. The cases the issue lists are among them.
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.transients.basin_integrity import basin_summary, verify_basin
from rotorrub.transients.basin_store import BasinStore, load_basin
from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map

_spec = importlib.util.spec_from_file_location("recorded_faults", Path(__file__).parents[1] / "study" / "test_recorded_faults.py")
faults = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(faults)

POINT = RotorParameters(speed=3.39, e=0.353, mu=0.1)
SLICE = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, 5), BasinAxis("dphi_y", -1.0, 1.0, 3), {"phi_y": 0.3})
SETTINGS = SimulationSettings(periods=150, keep=40)
OPTIONS = dict(workers=0, reference_grid=2)
COMPARED = ("labels", "r_max", "r_min", "periods", "motion", "status", "early_stopped", "states", "reference_starts")


def run(path, resume=False):
    return basin_map(POINT, SLICE, SETTINGS, out=path, resume=resume, **OPTIONS)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("basin") / "ref.zarr"
    return path, run(path)


def kill(path: Path, rng) -> None:
    """What a map killed at a random row leaves: the last rows pending, no labels (written as the writer writes)."""
    from rotorrub.transients.basin_store import _quiet_open  # noqa: F401 - the same recorded writes
    import json

    root = json.loads((path / "zarr.json").read_text())
    store = BasinStore(path, json.loads(root["attributes"]["request"]), SLICE)
    first = int(rng.integers(1, SLICE.shape[0]))
    store.reset_rows(range(first, SLICE.shape[0]))
    store.unfinish()


def same_map(a, b) -> None:
    for name in COMPARED:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.shares() == b.shares()


def check(path: Path, whole, damaged: str, killed: bool) -> None:
    info = basin_summary(path)
    assert not info["complete"] and not info["intact"], info
    assert any(Path(damaged).name in line or Path(damaged).parent.name in line or "zarr.json" in line
               for line in info["problems"]), (damaged, info["problems"])
    with pytest.raises(ParameterError, match="damaged") as err:
        load_basin(path)
    assert err.value.field == "store"
    same_map(run(path, resume=True), whole)
    assert verify_basin(path).ok
    same_map(load_basin(path), whole)


@pytest.mark.parametrize("killed", [False, True], ids=["finished", "killed"])
@pytest.mark.parametrize("fault", faults.TREE_FAULTS)
def test_each_fault_is_reported_and_resume_restores_the_map(reference, tmp_path, fault, killed):
    ref_path, whole = reference
    path = tmp_path / "b.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(11)
    if killed:
        kill(path, rng)
    damaged = faults.inject_tree(path, fault, rng)
    check(path, whole, damaged, killed)


def test_the_cases_of_the_issue(reference, tmp_path):
    """A deleted reference_start chunk; a deleted label chunk with a garbage r_max chunk; cp r_max/c/0 r_max/c/1."""
    ref_path, whole = reference
    for name, damage in (
        ("refstart", lambda p: (p / "reference_start" / "c" / "0" / "0").unlink()),
        ("label-rmax", lambda p: ((p / "label" / "c" / "0" / "0").unlink(),
                                  (p / "r_max" / "c" / "2" / "0").write_bytes(b"\x00garbage" * 4))),
        ("copied", lambda p: shutil.copyfile(p / "r_max" / "c" / "0" / "0", p / "r_max" / "c" / "1" / "0")),
        ("emptied-metadata", lambda p: (p / "r_max" / "zarr.json").write_text("")),
    ):
        path = tmp_path / f"{name}.zarr"
        shutil.copytree(ref_path, path)
        damage(path)
        report = verify_basin(path)
        assert not report.ok, name
        with pytest.raises(ParameterError, match="damaged"):
            load_basin(path)
        same_map(run(path, resume=True), whole)


def test_a_store_whose_root_and_its_copy_are_lost_is_refused_never_overwritten(reference, tmp_path):
    ref_path, _ = reference
    path = tmp_path / "b.zarr"
    shutil.copytree(ref_path, path)
    faults.inject_tree(path, "delete-root-and-copy", np.random.default_rng(0))
    with pytest.raises(ParameterError, match="cannot be identified") as err:
        run(path, resume=True)
    assert err.value.field == "resume"
    assert (path / "r_max").is_dir()  # nothing was deleted
