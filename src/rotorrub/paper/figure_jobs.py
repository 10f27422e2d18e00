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
    vector: bool = True  # also the SVG


@dataclass(frozen=True)
class Rendered:
    """What :func:`render` wrote: the PNG, the SVG (``None`` if not asked for), and the PNG as the report embeds it."""

    png: Path
    svg: Path | None
    web_png: bytes


def save_figure(fig, out: Path, key: str, dpi: int = DPI, vector: bool = True) -> tuple[Path, Path | None]:
    """Save ``fig`` as ``out/<key>.png`` and (``vector``) ``out/<key>.svg`` with the PNG's layout; the paths."""
    png, svg = Path(out) / f"{key}.png", Path(out) / f"{key}.svg"
    fig.savefig(png, dpi=dpi)
    if not vector:
        return png, None
    fig.set_layout_engine("none")  # keep the positions the PNG's draw computed
    fig.savefig(svg)
    return png, svg


def render(job: FigureJob, out: Path) -> Rendered:
    """Draw ``job`` into ``out``; returns the files and the report's PNG."""
    from .report import web_png

    png, svg = save_figure(job.build(*job.args, **job.kwargs), out, job.key, job.dpi, job.vector)
    return Rendered(png, svg, web_png(png))


class FigureRenderer:
    """Figures drawn on worker processes while the caller goes on: :meth:`submit` jobs, then :meth:`results`.

    Up to ``processes`` processes (0: each job is drawn in this process when
    submitted), each a pool of one so that a job goes to the process with the
    least work pending. :meth:`warm` starts processes ahead (their imports
    take a second or two). Use it as a context manager: the processes end with
    the block.
    """

    def __init__(self, out: Path, processes: int):
        self.out = Path(out)
        self.processes = int(processes)
        self._pools: list = []
        self._futures: dict[str, Any] = {}
        self._where: dict[str, tuple[int, int]] = {}  # key -> (pool, weight)

    def __enter__(self) -> "FigureRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def warm(self, processes: int | None = None) -> None:
        """Start ``processes`` (default: all) processes now, importing what drawing needs."""
        for pool in self._grow(self.processes if processes is None else min(processes, self.processes)):
            pool.submit(_warm_drawing)

    def submit(self, jobs: list[FigureJob], processes: int | None = None) -> None:
        """Start drawing ``jobs`` on the first ``processes`` processes (default: all), the costliest first."""
        n = self.processes if processes is None else min(processes, self.processes)
        for job in sorted(jobs, key=lambda j: -_weight(j)):
            if n <= 0:
                self._futures[job.key] = _Done(render(job, self.out))
                continue
            self._grow(n)
            pending = [0] * n
            for key, (i, weight) in self._where.items():
                if i < n and not self._futures[key].done():
                    pending[i] += weight
            i = pending.index(min(pending))
            self._futures[job.key] = self._pools[i].submit(render, job, self.out)
            self._where[job.key] = (i, _weight(job))

    def results(self) -> dict[str, Rendered]:
        """``{key: Rendered}`` of every job submitted, in the order submitted; a figure that failed raises here."""
        return {key: fut.result() for key, fut in self._futures.items()}

    def close(self) -> None:
        while self._pools:
            self._pools.pop().shutdown(wait=True, cancel_futures=True)

    def _grow(self, n: int) -> list:
        """Start processes until there are ``n``; the new ones."""
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        new = []
        while len(self._pools) < n:
            self._pools.append(ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context(method)))
            new.append(self._pools[-1])
        return new


#: what drawing a figure imports (the reproduction has the fork server import it once for all its processes)
DRAWING_MODULES = ("matplotlib.figure", "rotorrub.paper.figure_jobs", "rotorrub.plots.branch", "rotorrub.plots.point",
                   "rotorrub.plots.study", "rotorrub.paper.report")


def _warm_drawing() -> None:
    """Import what drawing a figure needs (in a new process, ahead of its first job)."""
    import importlib

    for module in DRAWING_MODULES:
        importlib.import_module(module)


class _Done:
    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value


def render_all(jobs: list[FigureJob], out: Path, workers: int | None = None) -> dict[str, Rendered]:
    """Every job drawn into ``out``, on ``workers`` processes (default: every core; 0 or 1: in this process).

    Returns ``{key: Rendered}`` in the jobs' order. A figure that fails raises its error here.
    """
    n = min(len(jobs), _workers(workers))
    with FigureRenderer(out, n if n > 1 else 0) as renderer:
        renderer.submit(jobs)
        done = renderer.results()
    return {job.key: done[job.key] for job in jobs}


def _workers(workers: int | None) -> int:
    """``workers``, or every core for ``None``."""
    from ..study.backends import default_workers

    return default_workers() if workers is None else int(workers)


def _weight(job: FigureJob) -> int:
    """A rough cost rank: orbit figures (four panels of long records) first."""
    return 2 if getattr(job.build, "__name__", "") == "point_figure" else 1


def planned_figure(out: Path, key: str, title: str, caption: str, build, /, *args, interactive=None, **kwargs):
    """A report figure ``out/<key>.png`` (and ``.svg``) and the job that draws it with ``build(*args, **kwargs)``."""
    from .report import ReportFigure

    fig = ReportFigure(key=key, title=title, caption=caption, png=out / f"{key}.png", vector=out / f"{key}.svg",
                       interactive=interactive)
    return fig, FigureJob(key, build, args, kwargs)


__all__ = ["DPI", "DRAWING_MODULES", "FigureJob", "FigureRenderer", "planned_figure", "Rendered", "render", "render_all", "save_figure"]
