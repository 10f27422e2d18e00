"""Fault-injection matrix for the README's Reliability table: what each kind of damage to a store gets.

For every kind of fault of ``tests/study/test_faults.py`` (deleted or garbled
chunks, arrays, array metadata, coordinates, root metadata), in a finished
store and in a killed one, ``--cases`` seeded cases each: the store is
damaged, ``summary`` (``rotorrub info``) and ``open_results`` are asked about
it, ``--resume`` is run, and the result is compared with an uninterrupted
run. Each case ends in one of

* ``reported, repaired``  — info named the damage, open_results refused, resume restored identical data;
* ``pending, recomputed`` — the damage only made points read as not done (a deleted ``done`` chunk, a lost
  chunk of points not done yet); resume restored identical data;
* ``refused``             — the store cannot be identified (root metadata and its copy lost): an error naming
  ``zarr.json``, never a traceback;
* ``WRONG``               — anything else (a traceback, a damaged store called complete, data not restored).

    .venv/bin/python benchmarks/fault_matrix.py [--cases 5]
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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=5, help="seeded cases per fault and store state")
    args = parser.parse_args()
    tf = _faults_module()
    from rotorrub.study.sweep import run_study

    kinds = list(tf.FAULTS) + ["delete-root-copy", "delete-root-and-copy"]
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        refs = {}
        for key, text in tf.STUDIES.items():
            refs[key] = (work / f"ref-{key}.zarr", text)
            refs[key] = (refs[key][0], run_study(text, refs[key][0], workers=0, progress=False).load(), text)
        for fault in kinds:
            for killed in (False, True):
                outcomes = Counter()
                for i in range(args.cases):
                    key = sorted(refs)[i % len(refs)]
                    ref_path, reference, text = refs[key]
                    outcomes[one_case(tf, ref_path, reference, text, fault, killed, 1000 * i + 7, work)] += 1
                rows.append((fault, "killed" if killed else "finished", args.cases, dict(outcomes)))
                print(f"{fault:<26} {'killed' if killed else 'finished':<9} {args.cases:>3}  "
                      + ", ".join(f"{n} {k}" for k, n in sorted(outcomes.items())), flush=True)
    total = sum(r[2] for r in rows)
    wrong = sum(r[3].get("WRONG", 0) for r in rows)
    print(f"{total} cases, {wrong} wrong, {time.perf_counter() - t0:.0f} s")
    return 1 if wrong else 0


if __name__ == "__main__":
    raise SystemExit(main())
