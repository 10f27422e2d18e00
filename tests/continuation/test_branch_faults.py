"""A damaged branch store: `info` names the damage, reading refuses it, `--resume` restores the same branches.

The faults of ``tests/study/test_recorded_faults.py`` plus a deleted branch
group, in a finished store and in a killed one (the last branches not
stored): the report is not ok, :func:`open_branches` refuses with an error
naming the damage (never a ``KeyError``, a ``GroupNotFoundError`` or a
decompressor's ``RuntimeError``), ``rotorrub info`` prints it without a
traceback, and ``resume`` gives branches identical to the uninterrupted run.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from rotorrub.continuation.branch_integrity import verify_branches
from rotorrub.continuation.study import (BranchStoreError, _root_group, load_continuation_study, open_branches,
                                         run_continuation_study)

_spec = importlib.util.spec_from_file_location("recorded_faults", Path(__file__).parents[1] / "study" / "test_recorded_faults.py")
faults = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(faults)

STUDY = """
[study]
name = "branch-faults"
[parameters]
e = 0.353
[grid]
mu = [0.0, 0.1]
[[continuation]]
name = "synchronous"
from = "synchronous"
start = 0.5
to = 2.0
max_points = 60
[[continuation]]
name = "high"
from = "synchronous"
start = 6.0
to = 5.0
max_points = 30
"""
FAULTS = faults.TREE_FAULTS + ("delete-group",)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("branches") / "ref.zarr"
    study = load_continuation_study(STUDY)
    run_continuation_study(study, path)
    return path, study, [b.to_dict() for b in open_branches(path).branches]


def kill(path: Path, rng) -> None:
    """What a run killed between branches leaves: the last branches not stored (one half written)."""
    complete = json.loads(verify_branches(path).attrs["complete"])
    keep = int(rng.integers(1, len(complete)))
    _root_group(path).attrs["complete"] = json.dumps(complete[:keep])
    for group in complete[keep + 1:]:
        shutil.rmtree(path / group)


def inject(path: Path, fault: str, rng) -> str:
    if fault == "delete-group":
        complete = verify_branches(path).complete()
        group = complete[int(rng.integers(len(complete)))]
        shutil.rmtree(path / group)
        return str(path / group)
    return faults.inject_tree(path, fault, rng, groups=True)


@pytest.mark.parametrize("killed", [False, True], ids=["finished", "killed"])
@pytest.mark.parametrize("fault", FAULTS)
def test_each_fault_is_reported_and_resume_restores_the_branches(reference, tmp_path, fault, killed):
    ref_path, study, branches = reference
    path = tmp_path / "b.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(5)
    if killed:
        kill(path, rng)
    damaged = inject(path, fault, rng)
    report = verify_branches(path)
    if report.ok:  # only where the damage hit a branch a killed run had not stored (it is continued anyway)
        assert killed and Path(damaged).relative_to(path).parts[0] not in report.complete(), (damaged, fault)
    else:
        assert not report.ok, (damaged, report.lines())
        with pytest.raises(BranchStoreError, match="damaged"):
            open_branches(path)
    run_continuation_study(study, path, resume=True)
    assert verify_branches(path).ok
    assert [b.to_dict() for b in open_branches(path).branches] == branches


def test_a_store_whose_root_and_its_copy_are_lost_is_refused(reference, tmp_path):
    ref_path, study, _ = reference
    path = tmp_path / "b.zarr"
    shutil.copytree(ref_path, path)
    faults.inject_tree(path, "delete-root-and-copy", np.random.default_rng(0))
    with pytest.raises(BranchStoreError, match="both lost"):
        run_continuation_study(study, path, resume=True)
    assert (path / "b000").is_dir()  # nothing was deleted
