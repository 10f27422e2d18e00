"""Repair of a results store: what :func:`rotorrub.study.integrity.verify` found damaged is made consistent again.

:func:`repair` (run by ``sweep --resume`` before it plans) deletes corrupt
chunks, rewrites damaged metadata and coordinates from the study (they are
determined by it), marks exactly the affected points not done, and
consolidates the metadata again; the normal resume then recomputes those
points, bit for bit as an uninterrupted run would have (docs/study-format.md,
"Crash safety and resume").
"""

from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

from ..store import records as chunk_records
from ..store.root import ROOT_COPY, atomic_copy, root_lost, write_root_copy
from ..store.zarr_io import quiet_zarr
from .integrity import IntegrityReport, _grid_slab, verify
from .skeleton import skeleton


def repair(path: str | Path, study, report: IntegrityReport | None = None) -> IntegrityReport:
    """Make the store consistent again; the affected points become not done (see the module docstring).

    The caller holds the writer lock. Returns the report the repair acted on.
    """
    import zarr

    path = Path(path)
    report = verify(path, study) if report is None else report
    if report.ok:
        if report.notes:
            write_root_copy(path)
        return report
    if root_lost(path):
        atomic_copy(path / ROOT_COPY, path / "zarr.json")
    with skeleton(study) as skel:
        for name in report.coordinates:
            shutil.rmtree(path / name, ignore_errors=True)
            shutil.copytree(skel / name, path / name)
        for name in report.metadata:
            (path / name).mkdir(exist_ok=True)
            atomic_copy(skel / name / "zarr.json", path / name / "zarr.json")
    with quiet_zarr():
        lost = [p for p in report.chunks if p.variable != "done" and p.points]
        if lost:
            store = chunk_records.RecordingStore(path, chunks_only=True)
            group = zarr.open_group(store=store, mode="r+", use_consolidated=False)
            done = group["done"].with_config({"write_empty_chunks": True})
            for p in lost:  # the whole chunk is gone: every point of it is to be computed again
                done[_grid_slab(p.chunk, study)] = False
        for p in report.chunks:  # after the done marks: a repair killed here is found again
            if p.kind == "corrupt":
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(p.file)
        zarr.consolidate_metadata(str(path), zarr_format=3)
    if report.records_lost:  # after the corrupt chunks are gone: what is left passed its own CRC-32C
        chunk_records.record_existing(path, [k for k in chunk_records.store_files(path)
                                             if chunk_records.is_chunk_key(k)])
    write_root_copy(path)
    return report


__all__ = ["repair"]
