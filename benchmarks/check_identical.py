"""Check that a change left every result unchanged to the last bit.

Runs ``rotorrub reproduce --quick`` and one small sweep per initial-state
strategy (the study files beside this script, in ``identity/``), and reduces
each result to a fingerprint: the SHA-256 of the raw bytes of every data
variable and coordinate of every store, and of each claim's measured values,
verdict and reason in ``claims.json``. ``--record`` writes the fingerprints
to ``identity/fingerprints.json``; without it, they are compared with that
file and every difference is listed (exit 1 if any).

    python benchmarks/check_identical.py --record   # on the commit to compare against
    python benchmarks/check_identical.py            # on the changed code

The recorded file is the reference of the last deliberate change of results;
a change that means to alter results records it again and says why in its
commit message.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent / "identity"
STRATEGIES = ("rest", "continue-up", "continue-down", "multi-start")
MEASURED = ("ours", "data")
VOLATILE = {"seconds", "elapsed", "timings", "version", "wall_s", "time", "generated"}


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def store_fingerprint(path: Path) -> dict[str, str]:
    """SHA-256 of the bytes of every variable and coordinate of the Zarr store at ``path``."""
    import numpy as np
    import xarray as xr

    out = {}
    with xr.open_zarr(path, consolidated=None) as ds:
        for name in sorted(list(ds.variables)):
            values = np.ascontiguousarray(ds[name].values)
            if values.dtype.kind in "OUS":
                payload = json.dumps(values.tolist()).encode()
            else:
                payload = values.tobytes()
            out[name] = _digest(f"{values.dtype.str}{values.shape}".encode() + payload)
    return out


def _strip(obj):
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


def claim_outcome(claim: dict) -> tuple[str, str]:
    """``(verdict, reason)`` of a claim row.

    Since the vocabulary change a row carries ``verdict`` (a
    :class:`rotorrub.vocabulary.Verdict` value) and ``reason`` apart; a row
    written before it has the two in one text (``"differs: <reason>"``,
    ``"agrees (<qualification>)"``, ``"agrees (<choices>); differs: <why>"``),
    read here so that a reference recorded on older code still compares.
    """
    verdict = claim["verdict"]
    if "reason" in claim:
        return verdict, claim["reason"]
    partly = re.fullmatch(r"agrees \((.*?)\); differs: (.*)", verdict, flags=re.S)
    if partly:
        return "agrees in part", f"agrees: {partly[1]}; differs: {partly[2]}"
    if verdict.startswith("differs: "):
        return "differs", verdict[len("differs: "):]
    qualified = re.fullmatch(r"agrees \((.*)\)", verdict, flags=re.S)
    if qualified:
        return "agrees", qualified[1]
    return verdict, ""


def claim_fingerprint(claim: dict) -> str:
    verdict, reason = claim_outcome(claim)
    measured = {k: claim.get(k) for k in MEASURED} | {"verdict": verdict, "reason": reason}
    return _digest(json.dumps(measured, sort_keys=True).encode())


def fingerprints(work: Path) -> dict[str, dict[str, str]]:
    exe = [sys.executable, "-m", "rotorrub"]
    result: dict[str, dict[str, str]] = {}
    for strategy in STRATEGIES:
        store = work / f"{strategy}.zarr"
        subprocess.run([*exe, "sweep", str(HERE / f"{strategy}.toml"), "--out", str(store), "--workers", "2", "-q"],
                       check=True)
        result[f"sweep/{strategy}"] = store_fingerprint(store)
    paper = work / "paper"
    subprocess.run([*exe, "reproduce", "--quick", "--out", str(paper), "--workers", "2", "--quiet"], check=True)
    claims = _strip(json.loads((paper / "claims.json").read_text()))["claims"]
    # per claim: what was measured, the verdict and its reason (the wording of statements and notes may change)
    result["reproduce/claims.json"] = {c["id"]: claim_fingerprint(c) for c in claims}
    for store in sorted((paper / "data").glob("*.zarr")):
        result[f"reproduce/{store.name}"] = store_fingerprint(store)
    return result


def compare(reference: dict, current: dict) -> tuple[list[str], list[str]]:
    """``(diffs, added)``: recorded fingerprints that changed or are missing, and new ones (new results)."""
    diffs, added = [], []
    for group in sorted(set(reference) | set(current)):
        ref, cur = reference.get(group), current.get(group)
        if ref is None:
            added.append(f"{group} (new)")
            continue
        if cur is None:
            diffs.append(f"{group}: missing")
            continue
        for name in sorted(set(ref) | set(cur)):
            if name not in ref:
                added.append(f"{group}: {name} (new)")
            elif ref[name] != cur.get(name):
                diffs.append(f"{group}: {name} {'missing' if name not in cur else 'differs'}")
    return diffs, added


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true", help="write the fingerprints instead of comparing")
    parser.add_argument("--reference", type=Path, default=HERE / "fingerprints.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        current = fingerprints(Path(tmp))
    if args.record:
        args.reference.write_text(json.dumps(current, indent=1, sort_keys=True) + "\n")
        print(f"recorded {sum(len(v) for v in current.values())} fingerprints in {args.reference}")
        return 0
    reference = json.loads(args.reference.read_text())
    diffs, added = compare(reference, current)
    n = sum(len(v) for v in reference.values())
    if added:
        print(f"{len(added)} new results (not in the reference; record again to include them):")
        print("\n".join(f"  {a}" for a in added))
    if diffs:
        print(f"{len(diffs)} of {n} fingerprints differ:")
        print("\n".join(f"  {d}" for d in diffs))
        return 1
    print(f"identical: all {n} fingerprints match {args.reference.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
