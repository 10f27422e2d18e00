"""Verification of a store's files against its chunk records, and the repair every kind shares.

A store that keeps chunk records (root attribute ``chunk_records``,
:mod:`rotorrub.store.records`) is *intact* when every file recorded is there
and every file there is one rotorrub wrote at that place: a deleted, garbled,
emptied, moved or copied file is damage, named by its key. :func:`records_of`
reads the records and says what their absence means (lost: the root names them;
an older store: it never kept any); :func:`check_files` compares the files
with them; :class:`FileReport` is what was found.

:func:`repair_bookkeeping` is the part of a repair that every kind does alike:
a lost ``zarr.json`` restored from its copy, lost records written again from
the files as they are (after their own CRC-32C check, their positions can no
longer be checked), and the root copy refreshed. What a damaged data file
costs — a row recomputed, a branch continued again, a ramp run again — is the
kind's own (the basin, branch, study and ramp stores).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import records as chunk_records
from .root import ROOT_COPY, restore_root, write_root_copy

#: the line that says a store lost its chunk records
RECORDS_LOST = (f"{chunk_records.RECORDS} (the chunk records) is missing: the files cannot be checked; "
                "--resume records them again as they are")


@dataclass
class FileReport:
    """What :func:`check_files` found: damaged files by key, a lost root, lost records, notes."""

    path: str
    attrs: dict
    problems: list[tuple[str, str]] = field(default_factory=list)  # (file key, what is wrong)
    root_lost: bool = False
    records_lost: bool = False
    legacy: bool = False  # written before chunk records: only decoding can be checked
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not (self.problems or self.root_lost or self.records_lost)

    def root_line(self) -> str:
        return f"root: {Path(self.path) / 'zarr.json'} is lost or unreadable (its copy {ROOT_COPY} is intact)"

    def lines(self, limit: int = 8) -> list[str]:
        """One line per damaged array (at most ``limit`` files named), the lost root and records, the notes."""
        out = [self.root_line()] if self.root_lost else []
        by_array: dict[str, list[str]] = {}
        for key, why in self.problems:
            by_array.setdefault(key.split("/")[0] if "/" in key else "root", []).append(f"{key} ({why})")
        for name, items in by_array.items():
            shown = ", ".join(items[:limit]) + (", …" if len(items) > limit else "")
            out.append(f"{name}: {len(items)} damaged file(s): {shown}")
        if self.records_lost:
            out.append(RECORDS_LOST)
        out += [f"note: {n}" for n in self.notes]
        return out


def records_of(path: str | Path, attrs: dict) -> tuple[dict[str, set[int]] | None, bool]:
    """``(records, lost)``: the store's chunk records (None when it has none), and whether its root says it keeps
    them (then their absence is damage; else the store is older than the records)."""
    records = chunk_records.read(path)
    return records, records is None and bool(attrs.get(chunk_records.ATTRIBUTE))


def check_files(path: str | Path, root: dict, lost: bool, prefix: str = "",
                skip_missing: Callable[[str], bool] | None = None, legacy_note: str = "") -> tuple[FileReport, dict | None]:
    """Check the files of the store at ``path`` (under ``prefix``) against its records; ``(report, records)``.

    ``root``, ``lost``: as :func:`rotorrub.store.root.find_root` gave them; ``skip_missing(key)``: a recorded file
    whose absence is no damage (one being written again). A lost ``zarr.json`` is the report's ``root_lost``, not
    a problem of its own. Without records the report is ``legacy`` (with ``legacy_note``) or ``records_lost``.
    """
    attrs = root["attributes"]
    report = FileReport(str(path), attrs, root_lost=lost)
    records, report.records_lost = records_of(path, attrs)
    if records is None:
        if not report.records_lost:
            report.legacy = True
            if legacy_note:
                report.notes.append(legacy_note)
        return report, None
    skip = (lambda key: (key == "zarr.json" and lost) or (skip_missing is not None and skip_missing(key)))
    report.problems += chunk_records.check_tree(path, records, prefix=prefix, skip_missing=skip,
                                                skip_present=("zarr.json",) if lost else ())
    return report, records


def repair_bookkeeping(path: str | Path, report: FileReport) -> dict[str, set[int]] | None:
    """Restore a lost root from its copy and record the files again when the records were lost; the records."""
    path = Path(path)
    if report.root_lost:
        restore_root(path)
    if report.records_lost:
        chunk_records.record_existing(path, chunk_records.store_files(path))
    return chunk_records.read(path)


__all__ = ["RECORDS_LOST", "FileReport", "check_files", "records_of", "repair_bookkeeping", "write_root_copy"]
