"""Planning a study: the work still to do, as segments and chains, produced lazily.

A **segment** is a run of consecutive grid points along the task axis
(:attr:`~rotorrub.study.spec.Study.line_dim`) of one grid line, inside one
stored chunk (``batch`` points). Independent points (``rest``,
``multi-start``) have no order: their segments are the pending runs of each
chunk. With a continuation strategy the segments of one line form a
**chain**, computed in order, each starting from the state its predecessor
ended in; a chain resumes at its first pending point from the final state of
the last successful point before it.

:func:`plan` never materialises the grid: it walks the lines of the ``done``
mask one at a time (vectorised within a line) and hands out segments as
iterators, so a grid of 10⁷ points is planned in the time it takes to read
its mask, and the driver pulls segments as it submits them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator

import numpy as np

from ..vocabulary import PointStatus
from .spec import Study


@dataclass(frozen=True)
class Segment:
    """Consecutive grid points ``start … stop−1`` along the task axis of one grid line.

    ``line`` is the grid index of the line (its entry on the task axis is
    ignored). ``direction`` is the order the points are computed in: ``+1``
    ascending index, ``−1`` descending (continuation chains), ``0`` for
    independent points (computed ascending). ``x0`` is the state the first
    point of a chain segment starts from.
    """

    line: tuple[int, ...]
    axis: int | None
    start: int
    stop: int
    direction: int = 0
    x0: tuple[float, ...] | None = None
    chain: int | None = None

    @property
    def size(self) -> int:
        return self.stop - self.start

    def positions(self) -> range:
        """Positions along the task axis in computing order."""
        if self.direction < 0:
            return range(self.stop - 1, self.start - 1, -1)
        return range(self.start, self.stop)

    def index(self, position: int) -> tuple[int, ...]:
        if self.axis is None:
            return ()
        idx = list(self.line)
        idx[self.axis] = position
        return tuple(idx)

    @property
    def slab(self) -> tuple:
        if self.axis is None:
            return ()
        s: list[Any] = list(self.line)
        s[self.axis] = slice(self.start, self.stop)
        return tuple(s)


@dataclass
class StudyPlan:
    """What remains of a study: independent segments (an iterator) and one iterator per chain.

    ``independent_points`` is the number of points the independent segments
    hold (for the guided task sizes of :func:`guided_size`); ``pending`` whether
    anything is left at all.
    """

    independent: Iterator[Segment]
    chains: list[Iterator[Segment]]
    independent_points: int
    pending: bool


def lines(study: Study) -> Iterator[tuple[int, ...]]:
    """Grid indices of every line along the task axis (task-axis entry 0), lazily."""
    shape = list(study.shape)
    shape[study.line_dim] = 1
    for idx in np.ndindex(*shape):
        yield tuple(int(i) for i in idx)


def line_slab(line: tuple[int, ...], ld: int) -> tuple:
    s: list[Any] = list(line)
    s[ld] = slice(None)
    return tuple(s)


def pending_runs(done_line: np.ndarray, batch: int) -> tuple[np.ndarray, np.ndarray]:
    """``(starts, stops)`` of the maximal runs of pending points of one line, cut at chunk boundaries."""
    todo = np.flatnonzero(~np.asarray(done_line, dtype=bool))
    if todo.size == 0:
        return todo, todo
    cut = np.flatnonzero((np.diff(todo) != 1) | (todo[1:] // batch != todo[:-1] // batch)) + 1
    starts = todo[np.r_[0, cut]]
    stops = todo[np.r_[cut - 1, todo.size - 1]] + 1
    return starts, stops


def chain_direction(study: Study) -> int:
    """Order along the task axis of a continuation: ``+1`` ascending index, ``−1`` descending."""
    axis = study.grid[study.line_dim]
    return study.initial.continuation * (axis.monotonic or 1)


def plan(study: Study, done: np.ndarray, store=None) -> StudyPlan:
    """The segments still to compute (module docstring).

    ``done`` is the stored mask (grid shape). Along a continuation, every run
    of pending points of a line (in computing order) is a chain of its own,
    started from the final state of the last successful point before it (read
    from ``store``), or from ``x0`` when there is none: a killed run leaves one
    such run per line, a repaired store may leave several; done points are kept.
    """
    done = np.asarray(done, dtype=bool)
    pending = bool(not done.all())
    if study.line_dim is None:
        single = iter([] if not pending else [Segment((), None, 0, 1, 0)])
        return StudyPlan(single, [], int(pending), pending)
    if not study.initial.continuation:
        return StudyPlan(_independent(study, done), [], int(np.count_nonzero(~done)), pending)
    chains: list[Iterator[Segment]] = []
    length = study.shape[study.line_dim]
    d = chain_direction(study)
    for line in lines(study):
        mask = done[line_slab(line, study.line_dim)]
        if mask.all():
            continue
        starts, stops = pending_runs(mask, length)  # maximal runs, ascending
        runs = list(zip(starts.tolist(), stops.tolist()))
        for lo, hi in (runs if d > 0 else reversed(runs)):
            chains.append(_chain(study, line, lo, hi, d, store, len(chains)))
    return StudyPlan(iter(()), chains, 0, pending)


def _independent(study: Study, done: np.ndarray) -> Iterator[Segment]:
    ld, batch = study.line_dim, study.batch
    for line in lines(study):
        starts, stops = pending_runs(done[line_slab(line, ld)], batch)
        for a, b in zip(starts.tolist(), stops.tolist()):
            yield Segment(line, ld, a, b, 0)


def _chain(study: Study, line: tuple[int, ...], lo: int, hi: int, d: int, store, number: int) -> Iterator[Segment]:
    """The chain over the pending run ``lo … hi−1`` of one line, in computing order ``d``."""
    ld, batch, length = study.line_dim, study.batch, study.shape[study.line_dim]
    before = range(0, lo) if d > 0 else range(length - 1, hi - 1, -1)  # computing order
    carry = tuple(study.initial.x0)
    if len(before) and store is not None:
        carry = _resume_carry(study, store, line, before, carry)
    return _chain_segments(line, ld, batch, lo, hi, d, carry, number)


def _chain_segments(line, ld, batch, lo, hi, d, carry, number) -> Iterator[Segment]:
    """Pieces of ``[lo, hi)`` cut at chunk boundaries, the first carrying ``carry``."""
    chunks = range(lo - lo % batch, hi, batch)
    first = True
    for a in (chunks if d > 0 else reversed(chunks)):
        yield Segment(line, ld, max(a, lo), min(a + batch, hi), d, carry if first else None, number)
        first = False


def _resume_carry(study: Study, store, line, positions, x0) -> tuple:
    """Final state of the last successful point among ``positions`` (computing order), else ``x0``."""
    slab = line_slab(line, study.line_dim)
    status = store.read("status", slab)
    final = store.read("final_state", slab)
    for pos in reversed(positions):
        if status[pos] == PointStatus.OK:
            return tuple(float(v) for v in final[pos])
    return x0


def guided_size(remaining: int, slots: int, largest: int) -> int:
    """Points in the next independent task: ``⌈remaining / (2·slots)⌉`` within ``[1, largest]``.

    Guided self-scheduling: full chunks while there is plenty of work, smaller
    and smaller tasks as it runs out, so that the workers finish together. Task
    sizes never change a result (independent points); tasks smaller than a
    chunk are written into it by the one writer, chunk by chunk.
    """
    return max(1, min(largest, -(-remaining // (2 * max(1, slots)))))


__all__ = ["Segment", "StudyPlan", "chain_direction", "guided_size", "lines", "pending_runs", "plan"]
