"""Fault-injection matrix for the README's Reliability table: what each kind of damage to a store gets.

Three kinds of store: a sweep's results, a basin map and a branch store (a
``[continuation]`` study). For every kind of fault of
``tests/study/test_faults.py`` (sweeps) and ``tests/study/test_recorded_faults.py``
(basin and branch stores): deleted, garbled, moved or copied chunks, arrays,
array metadata, coordinates, root metadata, lost chunk records, in a finished
store and in a killed one, ``--cases`` seeded cases each: the store is
damaged, its summary (``rotorrub info``) and its reader (``open_results``,
``load_basin``, ``open_branches``) are asked about it, ``--resume`` is run,
and the result is compared with an uninterrupted run. Each case ends in one of

* ``reported, repaired``  — info named the damage, open_results refused, resume restored identical data;
* ``pending, recomputed`` — the damage only made points read as not done (a deleted ``done`` chunk, a lost
  chunk of points not done yet); resume restored identical data;
* ``refused``             — the store cannot be identified (root metadata and its copy lost): an error naming
  ``zarr.json``, never a traceback;
* ``WRONG``               — anything else (a traceback, a damaged store called complete, data not restored).

    .venv/bin/python benchmarks/fault_matrix.py [--cases 5] [--stores sweep,basin,branches]
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _faults_module():
    spec = importlib.util.spec_from_file_location("test_faults", HERE.parent / "tests" / "study" / "test_faults.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def one_case(tf, ref_path, reference, text, fault, killed, seed, work: Path) -> str:
    import xarray as xr

    from rotorrub.study.integrity import ROOT_COPY, StoreCorruptError
    from rotorrub.study.spec import load_study
    from rotorrub.study.store import NotAStoreError, open_results, summary
    from rotorrub.study.sweep import execute

    path = work / f"case-{seed}.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(seed)
    if killed:
        tf._kill_store(path, rng)
    if fault == "delete-root-and-copy":
        (path / "zarr.json").unlink()
        (path / ROOT_COPY).unlink()
        damaged = str(path / "zarr.json")
    elif fault == "delete-root-copy":
        (path / ROOT_COPY).unlink()
        damaged = str(path / ROOT_COPY)
    else:
        damaged = tf.inject(path, fault, rng)
    try:
        try:
            info = summary(path)
        except NotAStoreError as exc:
            ok = "zarr.json" in str(exc)
            try:
                execute(load_study(text), path, workers=0, resume=True, progress=False)
                ok = False
            except NotAStoreError:
                pass
            return "refused" if ok else "WRONG"
        if info["complete"] and fault != "delete-root-copy":
            return "WRONG"
        reported = not info["intact"]
        if reported:
            if not tf._named(path, damaged, info["problems"]) and not killed:
                return "WRONG"
            try:
                open_results(path)
                return "WRONG"
            except StoreCorruptError:
                pass
        execute(load_study(text), path, workers=0, resume=True, progress=False)
        xr.testing.assert_identical(open_results(path).load(), reference)
        if fault == "delete-root-copy":
            return "noted, rewritten"
        return "reported, repaired" if reported else "pending, recomputed"
    except Exception as exc:  # noqa: BLE001 - counted, and shown
        print(f"  WRONG {fault} killed={killed} seed={seed}: {type(exc).__name__}: {exc}"[:300], file=sys.stderr)
        return "WRONG"
    finally:
        shutil.rmtree(path, ignore_errors=True)


def _load(relative: str, name: str):
    spec = importlib.util.spec_from_file_location(name, HERE.parent / "tests" / relative)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _outcome(reported: bool, refused_read: bool, restored: bool) -> str:
    if not restored:
        return "WRONG"
    if reported:
        return "reported, repaired" if refused_read else "WRONG"
    return "pending, recomputed"


def basin_case(mod, ref_path, whole, fault, killed, seed, work: Path) -> str:
    """One damaged basin store: reported by basin_summary, refused by load_basin, repaired by resume."""
    from rotorrub.model.parameters import ParameterError
    from rotorrub.transients.basin_integrity import basin_summary
    from rotorrub.transients.basin_store import load_basin

    path = work / f"basin-{seed}.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(seed)
    try:
        if killed:
            mod.kill(path, rng)
        mod.faults.inject_tree(path, fault, rng)
        if fault == "delete-root-and-copy":
            try:
                mod.run(path, resume=True)
                return "WRONG"
            except ParameterError as exc:
                return "refused" if "cannot be identified" in str(exc) and (path / "r_max").exists() else "WRONG"
        info = basin_summary(path)
        if info["complete"]:
            return "WRONG"
        try:
            load_basin(path)
            refused = False
        except ParameterError:
            refused = True
        mod.same_map(mod.run(path, resume=True), whole)
        mod.same_map(load_basin(path), whole)
        return _outcome(not info["intact"], refused, True)
    except Exception as exc:  # noqa: BLE001 - counted, and shown
        print(f"  WRONG basin {fault} killed={killed} seed={seed}: {type(exc).__name__}: {exc}"[:300], file=sys.stderr)
        return "WRONG"
    finally:
        shutil.rmtree(path, ignore_errors=True)


def branch_case(mod, ref_path, study, branches, fault, killed, seed, work: Path) -> str:
    """One damaged branch store: reported by verify_branches, refused by open_branches, repaired by resume."""
    from rotorrub.continuation.branch_integrity import verify_branches
    from rotorrub.continuation.study import BranchStoreError, open_branches, run_continuation_study

    path = work / f"branches-{seed}.zarr"
    shutil.copytree(ref_path, path)
    rng = np.random.default_rng(seed)
    try:
        if killed:
            mod.kill(path, rng)
        if fault == "delete-root-and-copy":
            mod.faults.inject_tree(path, fault, rng, groups=True)
            try:
                run_continuation_study(study, path, resume=True)
                return "WRONG"
            except BranchStoreError as exc:
                return "refused" if "both lost" in str(exc) and (path / "b000").exists() else "WRONG"
        mod.inject(path, fault, rng)
        report = verify_branches(path)
        try:
            open_branches(path)
            refused = False
        except BranchStoreError:
            refused = True
        run_continuation_study(study, path, resume=True)
        restored = verify_branches(path).ok and [b.to_dict() for b in open_branches(path).branches] == branches
        return _outcome(not report.ok, refused, restored)
    except Exception as exc:  # noqa: BLE001 - counted, and shown
        print(f"  WRONG branches {fault} killed={killed} seed={seed}: {type(exc).__name__}: {exc}"[:300], file=sys.stderr)
        return "WRONG"
    finally:
        shutil.rmtree(path, ignore_errors=True)


def _matrix(label, kinds, cases, run_case, rows) -> None:
    for fault in kinds:
        for killed in (False, True):
            outcomes = Counter(run_case(fault, killed, 1000 * i + 7) for i in range(cases))
            rows.append((label, fault, "killed" if killed else "finished", cases, dict(outcomes)))
            print(f"{label:<9} {fault:<26} {'killed' if killed else 'finished':<9} {cases:>3}  "
                  + ", ".join(f"{n} {k}" for k, n in sorted(outcomes.items())), flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=5, help="seeded cases per fault and store state")
    parser.add_argument("--stores", default="sweep,basin,branches", help="which kinds of store (comma-separated)")
    args = parser.parse_args()
    stores = set(args.stores.split(","))
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if "basin" in stores:
            mod = _load("transients/test_basin_faults.py", "basin_faults")
            ref = work / "ref-basin.zarr"
            whole = mod.run(ref)
            _matrix("basin", list(mod.faults.TREE_FAULTS) + ["delete-root-and-copy"], args.cases,
                    lambda f, k, seed: basin_case(mod, ref, whole, f, k, seed, work), rows)
        if "branches" in stores:
            from rotorrub.continuation.study import load_continuation_study, open_branches, run_continuation_study

            mod = _load("continuation/test_branch_faults.py", "branch_faults")
            ref = work / "ref-branches.zarr"
            study = load_continuation_study(mod.STUDY)
            run_continuation_study(study, ref)
            branches = [b.to_dict() for b in open_branches(ref).branches]
            _matrix("branches", list(mod.FAULTS) + ["delete-root-and-copy"], args.cases,
                    lambda f, k, seed: branch_case(mod, ref, study, branches, f, k, seed, work), rows)
        if "sweep" in stores:
            _sweep_matrix(args, work, rows)
    total = sum(r[3] for r in rows)
    wrong = sum(r[4].get("WRONG", 0) for r in rows)
    print(f"{total} cases, {wrong} wrong, {time.perf_counter() - t0:.0f} s")
    return 1 if wrong else 0


def _sweep_matrix(args, work: Path, rows) -> None:
    tf = _faults_module()
    from rotorrub.study.sweep import run_study

    kinds = list(tf.FAULTS) + ["delete-root-copy", "delete-root-and-copy"]
    if True:
        refs = {}
        for key, text in tf.STUDIES.items():
            refs[key] = (work / f"ref-{key}.zarr", text)
            refs[key] = (refs[key][0], run_study(text, refs[key][0], workers=0, progress=False).load(), text)

        def case(fault, killed, seed):
            i = (seed - 7) // 1000
            ref_path, reference, text = refs[sorted(refs)[i % len(refs)]]
            return one_case(tf, ref_path, reference, text, fault, killed, seed, work)

        _matrix("sweep", kinds, args.cases, case, rows)


if __name__ == "__main__":
    raise SystemExit(main())
