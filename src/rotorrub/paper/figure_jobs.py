"""Drawing the reproduction's figures on every core: one job per figure, PNG + SVG + the report's web PNG.

A :class:`FigureJob` names a figure function of :mod:`rotorrub.plots` and
its arguments (plain data: datasets, responses, branch sets); :func:`render`
draws it once, saves ``<key>.png`` and ``<key>.svg`` and returns the PNG as
the report embeds it (:func:`rotorrub.paper.report.web_png`).
:func:`render_all` runs the jobs on worker processes (matplotlib draws in
one thread per process, so the figures of the reproduction, ~0.6 s each,
are otherwise its longest serial part). The files do not depend on which
process drew them: each figure is drawn from the same data by the same code.

The SVG is saved after the PNG with the layout the PNG's draw computed
(constrained layout frozen), so the second save does not lay the figure out
again: the same positions, about 40 % less time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

#: the PNGs' resolution
DPI = 120


@dataclass
class FigureJob:
    """One figure: ``build(*args, **kwargs)`` returns a matplotlib Figure saved as ``<key>.png`` and ``.svg``."""

    key: str
    build: Callable[..., Any]
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    dpi: int = DPI


@dataclass(frozen=True)
class Rendered:
    """What :func:`render` wrote: the two files, and the PNG as the report embeds it."""

    png: Path
    svg: Path
    web_png: bytes


def save_figure(fig, out: Path, key: str, dpi: int = DPI) -> tuple[Path, Path]:
    """Save ``fig`` as ``out/<key>.png`` and ``out/<key>.svg`` (the SVG with the PNG's layout); the two paths."""
    png, svg = Path(out) / f"{key}.png", Path(out) / f"{key}.svg"
    fig.savefig(png, dpi=dpi)
    fig.set_layout_engine("none")  # keep the positions the PNG's draw computed
    fig.savefig(svg)
    return png, svg


def render(job: FigureJob, out: Path) -> Rendered:
    """Draw ``job`` into ``out``; returns the files and the report's PNG."""
    from .report import web_png

    png, svg = save_figure(job.build(*job.args, **job.kwargs), out, job.key, job.dpi)
    return Rendered(png, svg, web_png(png))


def render_all(jobs: list[FigureJob], out: Path, workers: int | None = None) -> dict[str, Rendered]:
    """Every job drawn into ``out``, on ``workers`` processes (default: every core; 0 or 1: in this process).

    Returns ``{key: Rendered}``. A figure that fails raises its error here,
    after the others have been drawn.
    """
    from ..study.backends import default_workers

    out = Path(out)
    n = default_workers() if workers is None else int(workers)
    n = min(n, len(jobs))
    if n <= 1:
        return {job.key: render(job, out) for job in jobs}
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    # the costliest first, so that no worker is left with a long figure at the end
    order = sorted(jobs, key=lambda j: -_weight(j))
    with ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context(method)) as pool:
        futures = {job.key: pool.submit(render, job, out) for job in order}
        return {key: futures[key].result() for key in (job.key for job in jobs)}


def _weight(job: FigureJob) -> int:
    """A rough cost rank: orbit figures (four panels of long records) first."""
    return 2 if getattr(job.build, "__name__", "") == "point_figure" else 1


__all__ = ["DPI", "FigureJob", "Rendered", "render", "render_all", "save_figure"]
