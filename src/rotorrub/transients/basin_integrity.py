"""Does a basin store hold what it claims? Verification and repair (the sweep's rules, docs/study-format.md).

A basin store (:mod:`rotorrub.transients.basin_store`) keeps chunk records
(:mod:`rotorrub.store.records`): every file it writes — chunks and metadata —
is recorded with its key before it is written. :func:`verify_basin` checks
every recorded file is there, and every file there is one rotorrub wrote at
that place (:func:`rotorrub.store.verify.check_files`: a deleted, garbled,
emptied, moved or copied file is damage; so is a ``zarr.json`` emptied by
hand), and reads the root metadata, falling back to its copy
(:mod:`rotorrub.store.root`). The report says, per file, what is wrong and
which rows of the map it costs.

:func:`rotorrub.transients.basin_store.repair_basin` (run by ``basin --resume``) acts on the report:

* a damaged per-start chunk (``r_max/c/3/0``), ``done`` chunk or
  ``initial_state`` chunk: that row is marked not done (its chunks written
  again with fill values), and recomputed by the resume, bit for bit;
* damaged metadata of such an array: rewritten from a skeleton the request
  implies, but only when the rewritten bytes are exactly the ones recorded;
* a damaged coordinate: its values written again (they are the slice's);
* a damaged label or attractor table: dropped, the map marked unfinished
  (the labels are recomputed from the rows);
* a damaged reference attractor (the early stopping depends on it), or
  metadata that cannot be restored exactly: the map is started again;
* a lost root ``zarr.json``: restored from its copy. Both lost: the store
  cannot be identified, and is refused (never overwritten).

A store written before the records (no ``chunk_records`` attribute) is checked
by decoding every array, with a note that deleted chunks may read as fill values.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import ParameterError
from ..store.identity import describe
from ..store.root import find_root
from ..store.verify import FileReport, check_files
from ..store.zarr_io import recording_group

#: arrays with one chunk per row of the map (the first axis)
ROW_ARRAYS = ("settled", "periods", "status", "motion", "r_min", "r_max", "periodicity", "reason", "steps",
              "initial_state", "done")
REFERENCE_ARRAYS = ("reference_poincare", "reference_motion", "reference_periodicity", "reference_r_min",
                    "reference_r_max", "reference_start")
FINAL_ARRAYS = ("label", "early_stopped", "attractor_motion", "attractor_periodicity", "attractor_r_min",
                "attractor_r_max", "share", "share_low", "share_high")


@dataclass
class BasinReport(FileReport):
    """What :func:`verify_basin` found (``ok`` when nothing): the files' report, and what it costs the map."""

    def rows_affected(self) -> list[int]:
        """Rows of the map whose stored data a problem costs."""
        rows = set()
        for key, _ in self.problems:
            parts = key.split("/")
            if parts[0] in ROW_ARRAYS and len(parts) >= 3 and parts[1] == "c" and parts[2].isdigit():
                rows.add(int(parts[2]))
        return sorted(rows)

    def restart_reasons(self) -> list[str]:
        return [key for key, _ in self.problems if key.split("/")[0] in REFERENCE_ARRAYS]

    def lines(self, limit: int = 8) -> list[str]:
        out = super().lines(limit)
        notes = [line for line in out if line.startswith("note: ")]
        out = out[: len(out) - len(notes)]
        rows = self.rows_affected()
        if rows:
            out.append(f"rows: {len(rows)} row(s) of the map to recompute ({', '.join(map(str, rows[:limit]))}"
                       + (", …" if len(rows) > limit else "") + ")")
        if self.restart_reasons():
            out.append("reference attractors damaged: --resume computes the map again from the start")
        return out + notes

    def message(self) -> str:
        return (f"{self.path} is damaged: " + "; ".join(self.lines(limit=3))
                + ". Run the same `rotorrub basin ... --out STORE --resume` to repair it")


# ---------------------------------------------------------------- reading


def _is_basin(attrs: dict) -> bool:
    return attrs.get("kind") == "basin"


def read_basin_root(path: str | Path) -> tuple[dict, bool]:
    """``(root metadata, lost)`` of a basin store: from ``zarr.json``, or its copy when that is lost."""
    found = find_root(path, _is_basin)
    if found is None:
        raise ParameterError("store", f"{str(path)!r}: its root metadata (zarr.json) is lost or unreadable and has no "
                                      "intact copy, so the map it holds cannot be identified; allowed: a basin store "
                                      "(remove this one and run the map again)")
    return found


def is_basin_store(path: str | Path) -> bool:
    """Whether ``path`` looks like a basin store (its root, or the copy of it, says ``kind = "basin"``)."""
    try:
        read_basin_root(path)
    except ParameterError:
        return False
    return Path(path).is_dir()


def verify_basin(path: str | Path) -> BasinReport:
    """Check a basin store's files (module docstring); ParameterError when it cannot be identified."""
    path = Path(path)
    root, lost = read_basin_root(path)
    complete = bool(root["attributes"].get("complete"))
    # final arrays of an unfinished map: being written again by a finish that was interrupted
    files, records = check_files(path, root, lost, skip_missing=lambda key: key.split("/")[0] in FINAL_ARRAYS
                                 and not complete,
                                 legacy_note="a store written before chunk records: deleted chunks may read as fill values")
    report = BasinReport(**vars(files))
    if records is None:
        _decode_all(path, report)
    return report


def _decode_all(path: Path, report: BasinReport) -> None:
    """An older store (no records): every array must at least decode."""
    import zarr

    try:
        group = zarr.open_group(str(path), mode="r", use_consolidated=False)
        names = list(group.array_keys())
    except Exception as exc:  # noqa: BLE001 - unreadable as a group
        report.problems.append(("zarr.json", f"unreadable ({type(exc).__name__})"))
        return
    for name in ROW_ARRAYS + REFERENCE_ARRAYS:
        if name not in names:
            report.problems.append((f"{name}/zarr.json", "missing"))
    for name in names:
        try:
            group[name][...]
        except Exception as exc:  # noqa: BLE001 - a chunk or the metadata does not decode
            report.problems.append((f"{name}/zarr.json", f"does not decode ({type(exc).__name__})"))


def basin_summary(path: str | Path) -> dict[str, Any]:
    """What ``rotorrub info`` prints for a basin store: the slice, rows done, complete, the attractors, the damage."""
    path = Path(path)
    report = verify_basin(path)
    attrs = report.attrs
    request = json.loads(attrs.get("request", "{}"))
    sl = request.get("slice", {})
    x, y = sl.get("x", {}), sl.get("y", {})
    rows = int(x.get("num", 0))
    lost = set(report.rows_affected())
    done = 0
    attractors = []
    with contextlib.suppress(Exception):
        group = recording_group(path, mode="r", use_consolidated=False)
        mask = np.asarray(group["done"][...], dtype=bool)
        done = int(sum(1 for i, d in enumerate(mask) if d and i not in lost))
        if attrs.get("complete") and not any(k.split("/")[0] in FINAL_ARRAYS for k, _ in report.problems):
            from ..vocabulary import Motion

            motions = np.asarray(group["attractor_motion"][...])
            for k in range(motions.size):
                attractors.append({"label": k, "motion": Motion(int(motions[k])).label,
                                   "periodicity": str(group["attractor_periodicity"][k]),
                                   "share": float(group["share"][k])})
    return {
        "path": str(path), "kind": "basin", "title": "basin map", "rotorrub_version": attrs.get("rotorrub_version"),
        "slice": {"x": x, "y": y, "fixed": sl.get("fixed", {})},
        "params": request.get("params", {}), "rows": rows, "rows_done": done,
        "complete": bool(attrs.get("complete")) and report.ok and done == rows,
        "intact": report.ok, "problems": report.lines(), "attractors": attractors,
        "model_identity": describe(attrs),
    }


__all__ = ["BasinReport", "basin_summary", "is_basin_store", "read_basin_root", "verify_basin"]
