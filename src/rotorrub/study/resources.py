"""What a study will need before any of it runs: store size on disk and memory, from its shape alone.

Nothing is allocated to find out: the estimate multiplies the grid shape by
the stored size of one point (the trailing sizes of every variable,
:func:`rotorrub.study.store.variables`) and the memory of one run by the
number of samples it keeps. :func:`check_resources` refuses a study whose
estimate exceeds the free disk space under the store or the memory this
machine has available, with a message that says which setting drives it.
The estimates are upper bounds (chunks are stored compressed).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .spec import Study

#: bytes assumed per stored string (``reason``, ``periodicity``, ``lyapunov_status``)
STRING_BYTES = 64
#: arrays of the kept window's size one run and its analyses hold at once (samples, r, Z, FFT, windows, ...)
RUN_COPIES = 12
#: share of the free disk / available memory a study may plan to use
HEADROOM = 0.9


@dataclass(frozen=True)
class ResourceEstimate:
    """Upper bounds (bytes) of what a study needs."""

    points: int
    point_bytes: int  # stored bytes of one grid point (all its starts)
    store_bytes: int  # the whole store, uncompressed
    run_bytes: int  # memory of one run and its analyses
    task_bytes: int  # the results of one task in memory
    plan_bytes: int  # the writer's planning arrays (done mask, status, segments)

    def memory_bytes(self, workers: int) -> int:
        """Workers running (each a run and a task) plus the writer holding two tasks per worker."""
        w = max(1, workers)
        return w * (self.run_bytes + self.task_bytes) + 2 * w * self.task_bytes + self.plan_bytes


def estimate_resources(study: Study) -> ResourceEstimate:
    """The store size and memory ``study`` needs, from its shape and settings (nothing is allocated)."""
    from .layout import _dims, _trailing_sizes, variables

    sizes = _trailing_sizes(study)
    point = 0
    for var in variables(study):
        n = 1
        for d in _dims(study, var)[len(study.dims):]:
            n *= sizes[d]
        item = STRING_BYTES if var.dtype is str else np.dtype(var.dtype).itemsize
        point += n * item
    points = study.size
    s = study.settings
    samples = s.keep * s.samples_per_period
    run = RUN_COPIES * samples * 4 * 8
    if study.analysis.lyapunov:
        run += samples * 20 * 8
    task = study.batch * point
    plan = points * (1 + study.starts) + (points // max(1, study.batch) + 1) * 400
    return ResourceEstimate(points=points, point_bytes=point, store_bytes=points * point, run_bytes=run,
                            task_bytes=task, plan_bytes=plan)


def available_memory() -> int | None:
    """Bytes of memory available to new allocations (``MemAvailable``), ``None`` when unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def free_disk(path: str | Path) -> int | None:
    """Free bytes on the file system that will hold ``path`` (its nearest existing ancestor)."""
    p = Path(path).absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return shutil.disk_usage(p).free
    except OSError:
        return None


def _gb(n: float) -> str:
    return f"{n / 1e9:.3g} GB"


def check_resources(study: Study, path: str | Path | None = None, workers: int | None = None) -> ResourceEstimate:
    """Refuse (:class:`~rotorrub.study.store.StoreError`, exit code 2) a study that cannot fit this machine."""
    from .errors import ResourceError

    est = estimate_resources(study)
    if workers is None:
        try:
            workers = len(os.sched_getaffinity(0))
        except AttributeError:  # pragma: no cover - not Linux
            workers = os.cpu_count() or 1
    memory = available_memory()
    if memory is not None:
        s = study.settings
        if est.run_bytes > HEADROOM * memory:
            raise ResourceError(
                f"settings.samples_per_period: one run keeps keep × samples_per_period = "
                f"{s.keep} × {s.samples_per_period} samples, about {_gb(est.run_bytes)} of memory, and this machine "
                f"has {_gb(memory)} available; allowed: fewer kept samples (settings.keep, settings.samples_per_period)")
        need = est.memory_bytes(workers)
        if need > HEADROOM * memory:
            raise ResourceError(
                f"grid: the sweep needs about {_gb(need)} of memory on {workers} worker(s) "
                f"({est.points} points, {est.task_bytes / 1e6:.3g} MB per task of {study.batch}) and this machine "
                f"has {_gb(memory)} available; allowed: a smaller grid, execution.batch, settings.keep or fewer workers")
    if path is not None:
        free = free_disk(path)
        if free is not None and est.store_bytes > HEADROOM * free:
            raise ResourceError(
                f"grid: the store would take up to {_gb(est.store_bytes)} ({est.points} points × "
                f"{est.point_bytes / 1e3:.3g} kB, uncompressed) and {Path(path).absolute().parent} has {_gb(free)} "
                "free; allowed: a smaller grid, fewer kept periods (settings.keep), no spectrum "
                "(analysis.spectrum = false), or another --out")
    return est


__all__ = ["ResourceEstimate", "available_memory", "check_resources", "estimate_resources", "free_disk"]
