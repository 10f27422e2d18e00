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

from ..model.parameters import ParameterError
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
    n = study.n_states
    run = RUN_COPIES * samples * n * 8
    if study.analysis.lyapunov:
        run += samples * tangent_entries(n) * 8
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

    if study.analysis.lyapunov:
        check_tangent(study.n_states, "analysis.lyapunov")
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


# ---------------------------------------------------------------- sizes of the other commands, before their work

#: the most states × exponents of a full Lyapunov spectrum (the tangent system is n + n² + 1 entries and costs
#: about n³ per step): 500 states in full; an N-DOF rotor with every dof kept is past it, ``model.modes`` is not
MAX_TANGENT = 250_000
#: the most starts of one basin map (the built-in's bound, :data:`rotorrub.transients.slice.MAX_STARTS`)
MAX_BASIN_STARTS = 4_000_000
#: the most branches of one continuation study (grid points × continuations), each a group of its store
MAX_BRANCHES = 10_000


def tangent_entries(n_states: int) -> int:
    """Entries of the variational system of a full spectrum: ``n + n² + 1`` (docs/models.md §1)."""
    return n_states + n_states * n_states + 1


def check_tangent(n_states: int, field: str = "lyapunov") -> int:
    """Refuse a full Lyapunov spectrum of more than ``MAX_TANGENT`` states × exponents (``ParameterError``)."""
    n = int(n_states)
    if n * n > MAX_TANGENT:
        raise ParameterError(field, f"a model of {n:,} states has {n:,} exponents: its tangent system holds "
                             f"{tangent_entries(n):,} entries ({_gb(tangent_entries(n) * 8)} a state, about {n:,}³ "
                             f"operations a step); allowed: at most {MAX_TANGENT:,} states × exponents "
                             f"(e.g. {int(MAX_TANGENT ** 0.5)} states): fewer modes (model.modes) or no spectrum")
    return n


def _axis_num(text) -> int | None:
    """The NUM of ``"NAME:START:STOP:NUM"`` without making the axis (``None``: not that form; its parser says why);
    an int is a count already."""
    if isinstance(text, int):
        return text
    parts = str(text).split(":")
    try:
        return int(float(parts[3])) if len(parts) == 4 else None
    except (ValueError, OverflowError):
        return None


def check_basin_size(x_axis, y_axis, n_states: int, workers: int | None = 0) -> int:
    """Refuse a basin map over ``"NAME:START:STOP:NUM"`` axes beyond ``MAX_BASIN_STARTS`` starts or this machine's
    memory (its ``(nx, ny, n_states)`` starts and one result each), before any state is made; the starts."""
    nx, ny = _axis_num(x_axis), _axis_num(y_axis)
    if nx is None or ny is None:
        return 0
    starts = nx * ny
    if starts > MAX_BASIN_STARTS:
        raise ParameterError("y", f"got a {nx} x {ny} grid ({starts:,} starts); allowed: at most "
                             f"{MAX_BASIN_STARTS:,} starts (e.g. 2000 x 2000)")
    need = starts * (2 * n_states * 8 + 400)
    memory = available_memory()
    if memory is not None and need > HEADROOM * memory:
        raise ParameterError("y", f"got a {nx} x {ny} grid of {n_states} states: about {_gb(need)} of memory, and "
                             f"this machine has {_gb(memory)} available; allowed: a smaller grid")
    return starts


def check_branch_count(axis_sizes, continuations: int) -> int:
    """Refuse a continuation study of more than ``MAX_BRANCHES`` branches (grid points × continuations) before
    any is made (``ParameterError`` naming ``grid``); the number of branches."""
    branches = int(continuations)
    for size in axis_sizes:
        branches *= int(size)
    if branches > MAX_BRANCHES:
        shape = " x ".join(str(int(v)) for v in axis_sizes) or "1"
        raise ParameterError("grid", f"got {branches:,} branches ({shape} grid points × {continuations} "
                             f"continuation(s)); allowed: at most {MAX_BRANCHES:,} branches")
    return branches


__all__ = ["MAX_BASIN_STARTS", "MAX_BRANCHES", "MAX_TANGENT", "ResourceEstimate", "available_memory",
           "check_basin_size", "check_branch_count", "check_resources", "check_tangent", "estimate_resources",
           "free_disk", "tangent_entries"]
