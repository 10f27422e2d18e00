"""Does a branch store hold the branches it claims? Verification and repair (the sweep's rules).

A branch store (:func:`rotorrub.continuation.study.run_continuation_study`)
keeps chunk records (:mod:`rotorrub.store.records`): every file it writes is
recorded with its key before it is written, and its root metadata has a copy
(:mod:`rotorrub.store.root`). A branch listed as complete is
*intact* when every file recorded under its group (``b003/…``) is there and
is one rotorrub wrote at that place; a deleted array folder or group, a
garbage, emptied, moved or copied chunk, an emptied ``zarr.json`` each make
the branch *damaged*. :func:`verify_branches` reports them;
:func:`repair_branches` (``rotorrub sweep STUDY --out STORE --resume``)
removes each damaged branch and takes it off the complete list, so the
resume continues it again (the branches are independent, so the others are
kept as they are). A lost root ``zarr.json`` is restored from its copy; with
both lost the store cannot be identified and is refused.

A store written before the records is checked by reading each complete branch back.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from ..store import records as chunk_records
from ..store.errors import StoreError
from ..store.root import copy_intact, find_root
from ..store.root import write_root_copy as _write_root_copy
from ..store.verify import RECORDS_LOST, FileReport, records_of, repair_bookkeeping
from ..store.zarr_io import recording_group

STORE_KIND = "rotorrub-branches"


class BranchStoreError(StoreError):
    """A branch store that cannot be written or read (exists, made by another study, not a branch store).

    A :class:`~rotorrub.store.errors.StoreError`, so the commands that map store errors to usage errors
    (exit 2: ``rotorrub sweep``, ``rotorrub reproduce``) treat it alike.
    """


@dataclass
class BranchReport:
    """What :func:`verify_branches` found."""

    path: str
    attrs: dict
    damaged: dict[str, list[str]] = field(default_factory=dict)  # group → what is wrong with its files
    root_lost: bool = False
    records_lost: bool = False
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not (self.damaged or self.root_lost or self.records_lost)

    def complete(self) -> list[str]:
        try:
            return list(json.loads(self.attrs.get("complete", "[]")))
        except (TypeError, ValueError):
            return []

    def lines(self, limit: int = 4) -> list[str]:
        out = []
        if self.root_lost:
            out.append(FileReport(self.path, self.attrs).root_line())
        for group, items in self.damaged.items():
            shown = ", ".join(items[:limit]) + (", …" if len(items) > limit else "")
            out.append(f"{group}: branch damaged ({shown}); --resume continues it again")
        if self.records_lost:
            out.append(RECORDS_LOST)
        out += [f"note: {n}" for n in self.notes]
        return out

    def message(self) -> str:
        return (f"{self.path} is damaged: " + "; ".join(self.lines(limit=2))
                + ". Run `rotorrub sweep STUDY.toml --out STORE --resume` with its study to repair it")


def _is_branches(attrs: dict) -> bool:
    return attrs.get("rotorrub_kind") == STORE_KIND


def read_branch_root(path: str | Path) -> tuple[dict, bool] | None:
    """``(root metadata, lost)``: from ``zarr.json``, or from its copy when that is lost; None: no branch store."""
    return find_root(path, _is_branches)


def verify_branches(path: str | Path) -> BranchReport:
    """Check every complete branch of a branch store (module docstring)."""
    path = Path(path)
    found = read_branch_root(path)
    if found is None:
        raise BranchStoreError(f"{path}: not a branch store, or its root metadata (zarr.json) and the copy of it "
                               "are both lost (the study it holds cannot be identified): remove it and run again")
    root, lost = found
    report = BranchReport(str(path), root["attributes"], root_lost=lost)
    records, report.records_lost = records_of(path, report.attrs)
    if records is None:
        if not report.records_lost:
            report.notes.append("a store written before chunk records: a copied chunk may go unseen")
        _read_back(path, report)
        return report
    for group in report.complete():
        problems = chunk_records.check_tree(path, records, prefix=f"{group}/")
        if not any(k.startswith(f"{group}/") for k in records):
            problems.append((f"{group}/zarr.json", "no record of it being written"))
        if problems:
            report.damaged[group] = [f"{key} {why}" for key, why in problems]
    if not lost:  # the root itself: one of the versions written
        why = chunk_records.check_file(path / "zarr.json", "zarr.json", records)
        if why is not None:
            report.root_lost = copy_intact(path)
            if not report.root_lost:
                report.notes.append(f"zarr.json {why}")
    return report


def _read_back(path: Path, report: BranchReport) -> None:
    """An older store: every complete branch must at least read back."""
    import xarray as xr

    from .branch import branch_from_dataset

    for group in report.complete():
        try:
            branch_from_dataset(xr.open_zarr(str(path), group=group, consolidated=False).load())
        except Exception as exc:  # noqa: BLE001 - any failure to read it back is damage
            report.damaged[group] = [f"unreadable ({type(exc).__name__})"]


def repair_branches(path: str | Path, report: BranchReport) -> None:
    """Remove the damaged branches (they are continued again), restore the root, record what is left."""
    path = Path(path)
    repair_bookkeeping(path, report)
    if report.damaged:
        for group in report.damaged:
            shutil.rmtree(path / group, ignore_errors=True)
        kept = sorted(set(report.complete()) - set(report.damaged))
        recording_group(path, mode="a").attrs["complete"] = json.dumps(kept)
    write_root_copy(path)


def write_root_copy(path: str | Path) -> None:
    """Copy the root metadata to its copy (after every change of the root attributes), if it is a branch store's."""
    found = read_branch_root(path)
    if found is not None and not found[1]:  # zarr.json itself is a branch store's root
        _write_root_copy(path)


__all__ = ["STORE_KIND", "BranchReport", "BranchStoreError", "read_branch_root", "repair_branches", "verify_branches", "write_root_copy"]
