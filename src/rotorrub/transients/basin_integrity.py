"""Does a basin store hold what it claims? Verification and repair (the sweep's rules, docs/study-format.md).

A basin store (:mod:`rotorrub.transients.basin_store`) keeps chunk records
(:mod:`rotorrub.study.records`): every file it writes — chunks and metadata —
is recorded with its key before it is written. :func:`verify_basin` checks
every recorded file is there, and every file there is one rotorrub wrote at
that place (a deleted, garbled, emptied, moved or copied file is damage; so
is a ``zarr.json`` emptied by hand), and reads the root metadata, falling
back to its copy (:data:`~rotorrub.study.integrity.ROOT_COPY`). The report
says, per file, what is wrong and which rows of the map it costs.

:func:`repair_basin` (run by ``basin --resume``) acts on the report:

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
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import ParameterError
from ..study import records as chunk_records
from ..study.integrity import ROOT_COPY

#: arrays with one chunk per row of the map (the first axis)
ROW_ARRAYS = ("settled", "periods", "status", "motion", "r_min", "r_max", "periodicity", "reason", "steps",
              "initial_state", "done")
REFERENCE_ARRAYS = ("reference_poincare", "reference_motion", "reference_periodicity", "reference_r_min",
                    "reference_r_max", "reference_start")
FINAL_ARRAYS = ("label", "early_stopped", "attractor_motion", "attractor_periodicity", "attractor_r_min",
                "attractor_r_max", "share", "share_low", "share_high")


@dataclass
class BasinReport:
    """What :func:`verify_basin` found (``ok`` when nothing)."""

    path: str
    root: dict
    problems: list[tuple[str, str]] = field(default_factory=list)  # (file key, what is wrong)
    notes: list[str] = field(default_factory=list)
    root_lost: bool = False
    records_lost: bool = False
    legacy: bool = False

    @property
    def attrs(self) -> dict:
        return self.root.get("attributes", {})

    @property
    def ok(self) -> bool:
        return not (self.problems or self.root_lost or self.records_lost)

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
        out = []
        if self.root_lost:
            out.append(f"root: {Path(self.path) / 'zarr.json'} is lost or unreadable (its copy {ROOT_COPY} is intact)")
        by_array: dict[str, list[str]] = {}
        for key, why in self.problems:
            by_array.setdefault(key.split("/")[0] if "/" in key else "root", []).append(f"{key} ({why})")
        for name, items in by_array.items():
            shown = ", ".join(items[:limit]) + (", …" if len(items) > limit else "")
            out.append(f"{name}: {len(items)} damaged file(s): {shown}")
        rows = self.rows_affected()
        if rows:
            out.append(f"rows: {len(rows)} row(s) of the map to recompute ({', '.join(map(str, rows[:limit]))}"
                       + (", …" if len(rows) > limit else "") + ")")
        if self.restart_reasons():
            out.append("reference attractors damaged: --resume computes the map again from the start")
        if self.records_lost:
            out.append(f"{chunk_records.RECORDS} (the chunk records) is missing: the files cannot be checked; "
                       "--resume records them again as they are")
        out += [f"note: {n}" for n in self.notes]
        return out

    def message(self) -> str:
        return (f"{self.path} is damaged: " + "; ".join(self.lines(limit=3))
                + ". Run the same `rotorrub basin ... --out STORE --resume` to repair it")


# ---------------------------------------------------------------- reading


def _parse(file: Path) -> dict | None:
    try:
        root = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(root, dict) or not isinstance(root.get("attributes"), dict):
        return None
    return root


def read_basin_root(path: str | Path) -> tuple[dict, bool]:
    """``(root metadata, lost)`` of a basin store: from ``zarr.json``, or its copy when that is lost."""
    path = Path(path)
    root = _parse(path / "zarr.json")
    if root is not None and root["attributes"].get("kind") == "basin":
        return root, False
    copy = _parse(path / ROOT_COPY)
    if copy is not None and copy["attributes"].get("kind") == "basin":
        return copy, True
    raise ParameterError("store", f"{str(path)!r}: its root metadata (zarr.json) is lost or unreadable and has no "
                                  "intact copy, so the map it holds cannot be identified; allowed: a basin store "
                                  "(remove this one and run the map again)")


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
    report = BasinReport(str(path), root, root_lost=lost)
    records = chunk_records.read(path)
    if records is None:
        if root["attributes"].get(chunk_records.ATTRIBUTE):
            report.records_lost = True
        else:
            report.legacy = True
            report.notes.append("a store written before chunk records: deleted chunks may read as fill values")
        _decode_all(path, report)
        return report
    complete = bool(root["attributes"].get("complete"))
    # final arrays of an unfinished map: being written again by a finish that was interrupted
    report.problems += chunk_records.check_tree(
        path, records, skip_missing=lambda key: (key == "zarr.json" and lost)
        or (key.split("/")[0] in FINAL_ARRAYS and not complete),
        skip_present=("zarr.json",) if lost else ())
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


# ---------------------------------------------------------------- repair


def repair_basin(path: str | Path, report: BasinReport, request: dict, slice_) -> str:
    """Make a damaged basin store consistent (module docstring); ``"restart"`` or ``"resume"``.

    ``"restart"``: the store was emptied, the map is to be computed from the start.
    """
    import zarr

    path = Path(path)
    if report.ok:
        _write_root_copy(path)
        return "resume"
    if report.legacy or report.restart_reasons():
        return _restart(path)
    if report.root_lost:
        shutil.copyfile(path / ROOT_COPY, path / "zarr.json")
    records = chunk_records.read(path)
    if report.records_lost:
        chunk_records.record_existing(path, chunk_records.store_files(path))
        records = chunk_records.read(path)
    keys = [key for key, _ in report.problems]
    metadata = sorted({k.split("/")[0] for k in keys if k.endswith("/zarr.json") and k.count("/") == 1})
    final_damaged = any(k.split("/")[0] in FINAL_ARRAYS for k in keys)
    if "zarr.json" in keys and not report.root_lost:
        if _parse(path / ROOT_COPY) is None:
            return _restart(path)
        shutil.copyfile(path / ROOT_COPY, path / "zarr.json")
    restorable = set(ROW_ARRAYS) | {slice_.x.name, slice_.y.name}
    if any(name not in restorable and name not in FINAL_ARRAYS for name in metadata):
        return _restart(path)
    if any(name in restorable for name in metadata):
        if not _restore_metadata(path, [n for n in metadata if n in restorable], request, slice_, records or {}):
            return _restart(path)
    for key in keys:  # damaged chunks go: the rows below are written again
        if chunk_records.is_chunk_key(key):
            with contextlib.suppress(FileNotFoundError):
                (path / key).unlink()
    from .basin_store import BasinStore, _quiet_open

    store = BasinStore(path, request, slice_)
    group = _quiet_open(path)
    for name in (slice_.x.name, slice_.y.name):
        if any(k.split("/")[0] == name for k in keys):
            group[name][...] = (slice_.x if name == slice_.x.name else slice_.y).values
    rows = report.rows_affected()
    if rows:
        store.reset_rows(rows)
    if final_damaged or rows:
        store.unfinish()
    _write_root_copy(path)
    return "resume"


def _restore_metadata(path: Path, names: list[str], request: dict, slice_, records: dict) -> bool:
    """Rewrite the ``zarr.json`` of ``names`` from a skeleton, if its bytes are the recorded ones."""
    from ..vocabulary import Motion
    from .basin_store import BasinStore
    from .early_stop import Attractor

    with tempfile.TemporaryDirectory(prefix="rotorrub-basin-skeleton-") as tmp:
        skel = BasinStore(Path(tmp) / "s.zarr", request, slice_)
        dummy = Attractor(0, Motion.NO_CONTACT, "period-1", 0.0, 0.0, np.zeros((1, 4)))
        skel.create([dummy], np.zeros((1, 4)), record=False)
        for name in names:
            key = f"{name}/zarr.json"
            data = (Path(tmp) / "s.zarr" / key).read_bytes()
            if chunk_records.position_crc(key, data) not in records.get(key, set()):
                return False
            (path / name).mkdir(exist_ok=True)
            (path / key).write_bytes(data)
    return True


def _restart(path: Path) -> str:
    """Empty the store (its folder stays): the map is computed again from the start."""
    for entry in list(path.iterdir()):
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
    return "restart"


def _write_root_copy(path: Path) -> None:
    """Copy the root metadata to :data:`ROOT_COPY` (after the store is created, finished or repaired)."""
    if _parse(path / "zarr.json") is not None:
        tmp = path / (ROOT_COPY + ".partial")
        shutil.copyfile(path / "zarr.json", tmp)
        tmp.replace(path / ROOT_COPY)


def basin_summary(path: str | Path) -> dict[str, Any]:
    """What ``rotorrub info`` prints for a basin store: the slice, rows done, complete, the attractors, the damage."""
    import zarr

    from .basin_store import _quiet_open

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
        group = _quiet_open(path, mode="r")
        mask = np.asarray(group["done"][...], dtype=bool)
        done = int(sum(1 for i, d in enumerate(mask) if d and i not in lost))
        if attrs.get("complete") and not any(k.split("/")[0] in FINAL_ARRAYS for k, _ in report.problems):
            from ..vocabulary import Motion

            motions = np.asarray(group["attractor_motion"][...])
            for k in range(motions.size):
                attractors.append({"label": k, "motion": Motion(int(motions[k])).label,
                                   "periodicity": str(group["attractor_periodicity"][k]),
                                   "share": float(group["share"][k])})
    del zarr
    return {
        "path": str(path), "kind": "basin", "title": "basin map", "rotorrub_version": attrs.get("rotorrub_version"),
        "slice": {"x": x, "y": y, "fixed": sl.get("fixed", {})},
        "params": request.get("params", {}), "rows": rows, "rows_done": done,
        "complete": bool(attrs.get("complete")) and report.ok and done == rows,
        "intact": report.ok, "problems": report.lines(), "attractors": attractors,
    }


__all__ = ["BasinReport", "basin_summary", "is_basin_store", "read_basin_root", "repair_basin", "verify_basin"]
