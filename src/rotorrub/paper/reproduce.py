"""Reproduce the paper: every figure, its quantitative claims, one HTML report.

:func:`reproduce` runs the studies shipped in ``rotorrub/paper/studies/`` (each a
plain study file a user can copy, edit and run with ``rotorrub sweep``), the
four operating points of Figs. 6 and 9, draws every figure of docs/model.md §5 as
PNG and SVG, checks the claims (:mod:`rotorrub.paper.claims`) into ``claims.json``,
and writes ``report.html``.

The paper does not say how it started its runs. Every study runs from rest;
the backward-whirl claims are also checked on a continued run-down and run-up
of the speed (``run_down.toml``, ``run_up.toml``) and the claims table shows
both where they differ (docs/model.md §5, last paragraph).

``quick=True`` runs the same studies on coarse grids with shorter runs (the
test suite's smoke run); its numbers are not the paper's resolution.
"""

from __future__ import annotations

import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from .figure_jobs import planned_figure
from .report import safe_filename

STUDY_DIR = Path(__file__).parent / "studies"

#: (study file stem, the figure it feeds)
PAPER_STUDIES = (
    ("fig3a", "Fig. 3a"),
    ("fig3b", "Fig. 3b"),
    ("fig4a", "Fig. 4a"),
    ("fig4b", "Fig. 4b"),
    ("fig5", "Fig. 5"),
    ("fig8", "Fig. 8"),
    ("run_down", "claims: continuation down"),
    ("run_up", "claims: continuation up"),
)

#: the operating points of Figs. 6 and 9 (μ = 0.1) and the motion the paper shows there
PAPER_POINTS = (
    ("fig6a", "Fig. 6a/b", 0.353, 3.39, "bouncing"),
    ("fig6c", "Fig. 6c/d", 0.353, 6.9, "full_rub_backward"),
    ("fig9a", "Fig. 9a/b", 0.494, 3.39, "bouncing"),
    ("fig9c", "Fig. 9c/d", 0.494, 4.0, "full_rub_backward"),
)
#: seeded random starts tried when the run from rest lands on another attractor than the paper's
SEARCH_STARTS, SEARCH_STARTS_QUICK, SEARCH_SEED = 64, 8, 2024

_QUICK_SETTINGS = {"periods": 300, "keep": 50, "samples_per_period": 32, "max_periods": 1200}
_QUICK_SPEEDS = {"start": 1.0, "stop": 8.0, "step": 0.5}
_QUICK_GRIDS = {
    "fig3a": {"mu": [0.0, 0.1, 0.2, 0.3]},
    "fig3b": {"mu": [0.0, 0.1, 0.2, 0.3]},
    "fig4a": {"mu": [0.0, 0.1, 0.2], "speed": _QUICK_SPEEDS},
    "fig4b": {"mu": [0.0, 0.1, 0.2], "speed": _QUICK_SPEEDS},
    "fig5": {"speed": _QUICK_SPEEDS},
    "fig8": {"speed": _QUICK_SPEEDS},
    "run_down": {"speed": {"start": 8.0, "stop": 1.0, "step": -0.5}},
    "run_up": {"speed": _QUICK_SPEEDS},
}


def study_path(name: str) -> Path:
    """The shipped study file ``rotorrub/paper/studies/<name>.toml``."""
    return STUDY_DIR / f"{name}.toml"


def paper_study(name: str, quick: bool = False):
    """The validated study behind a figure; ``quick`` coarsens its grid and shortens its runs."""
    from ..study.spec import parse_study, tomllib  # tomllib, or tomli before Python 3.11

    text = study_path(name).read_text(encoding="utf-8")
    data = tomllib.loads(text)
    if quick:
        data["grid"].update(_QUICK_GRIDS[name])
        data["settings"].update(_QUICK_SETTINGS)
        data["study"]["name"] = f"{name}-quick"
        text = (f"# rotorrub reproduce --quick: the grid and settings of {name}.toml replaced by\n"
                f"# grid {json.dumps(_QUICK_GRIDS[name])}, settings {json.dumps(_QUICK_SETTINGS)}\n") + text
    return parse_study(data, text=text, name=data["study"]["name"])


@dataclass
class Reproduction:
    """What :func:`reproduce` made: where, the figure files, the claims, timings."""

    out: Path
    figures: dict[str, list[Path]] = field(default_factory=dict)
    claims: list[dict] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    report: Path | None = None


def _describe_grid(study) -> str:
    parts = []
    for axis in study.grid:
        spec = axis.spec
        if isinstance(spec, dict):
            step = spec.get("step")
            parts.append(f"{axis.name} {spec['start']:g}…{spec['stop']:g}" + (f" step {step:g}" if step else f" ({spec['num']} values)"))
        else:
            parts.append(f"{axis.name} ∈ {{{', '.join(f'{v:g}' if isinstance(v, float) else str(v) for v in axis.values)}}}")
    return "; ".join(parts)


def reproduce(
    out: str | Path,
    *,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
    vector: bool | None = None,
) -> Reproduction:
    """Regenerate every figure of the paper into ``out`` with claims.json and report.html.

    ``vector``: also write each figure as SVG (default: yes, except with
    ``quick``, whose coarse smoke-run figures are PNG only).

    Results of the studies are kept as Zarr stores under ``out/data``; running
    again into the same folder resumes them (nothing computed is redone).
    """
    from ..study.backends import FORKSERVER_PRELOAD, default_workers, shared_workers
    from .figure_jobs import DRAWING_MODULES

    FORKSERVER_PRELOAD.extend(m for m in DRAWING_MODULES if m not in FORKSERVER_PRELOAD)  # figure processes too
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError("out", f"{str(out)!r} exists and is not a folder; allowed: a folder (created if missing)")
    (out / "data").mkdir(parents=True, exist_ok=True)
    say = log or (lambda _msg: None)
    result = Reproduction(out=out)
    t_start = time.perf_counter()

    datasets: dict[str, Any] = {}
    study_rows = []
    # one set of worker processes for all the studies, started now (they load their kernels meanwhile)
    studies = {name: paper_study(name, quick) for name, _ in PAPER_STUDIES}
    prestart = None if scheduler is not None else (default_workers() if workers is None else workers,
                                                   studies[STUDY_ORDER[0]])
    with shared_workers(prestart):  # the studies' worker processes, kept for the basin maps
        _run_studies(out, studies, workers, scheduler, progress, say, datasets, study_rows, result)
        report_figures, branch_set, points = _after_studies(out, quick, workers, scheduler, say, datasets,
                                                            study_rows, result, vector)
    return _finish(out, quick, workers, scheduler, say, datasets, study_rows, result, report_figures, branch_set,
                   points, t_start)


def _after_studies(out, quick, workers, scheduler, say, datasets, study_rows, result, vector):
    """The branches, the Figs. 6/9 points, the transients and every figure; ``(report figures, branch set, points)``."""
    from ..study.backends import default_workers
    from .branches import branch_figures, paper_branch_set  # issue 10: the continued branches (paper/branches.py)
    from .figure_jobs import FigureRenderer

    t_figures = time.perf_counter()
    vector = not quick if vector is None else bool(vector)
    cores = default_workers() if workers is None else workers
    with FigureRenderer(out, cores if cores > 1 else 0) as renderer:
        # each figure is drawn on other processes as soon as its data are there, while this one goes on:
        # the studies' on one process while the branches are continued, then on every core
        planned = _study_figures(out, datasets)
        renderer.submit([_vector(job, vector) for _, job in planned], processes=1)
        result.timings["figures"] = time.perf_counter() - t_figures

        t0 = time.perf_counter()
        branch_set, branch_row = paper_branch_set(out / "data", say)
        result.timings["branches"] = time.perf_counter() - t0
        study_rows.append(branch_row)
        overlays = branch_figures(out, datasets, branch_set)
        renderer.submit([_vector(job, vector) for _, job in overlays])

        say("Figs. 6 and 9: four operating points with Lyapunov spectra")
        t0 = time.perf_counter()
        points, responses = _paper_points(quick)
        result.timings["points"] = time.perf_counter() - t0

        t0 = time.perf_counter()
        at_points = _point_figures(out, datasets, points, responses)  # drawn while the transients run
        renderer.submit([_vector(job, vector) for _, job in at_points])
        result.timings["figures"] += time.perf_counter() - t0

        say("Ω = 3.39 basin maps and μ = 0.1 run-up / coast-down pairs (both ê): the paper's unstated starts")
        t0 = time.perf_counter()
        transients = _transients(quick, workers, scheduler)
        result.timings["transients"] = time.perf_counter() - t0

        say("figures")
        t0 = time.perf_counter()
        later = _transient_figures(out, datasets, transients)
        renderer.submit([_vector(job, vector) for _, job in later])
        report_figures = _attach_rendered(planned + at_points + overlays + later, renderer.results(), result.figures)
        result.timings["figures"] += time.perf_counter() - t0
    return report_figures, branch_set, points


def _finish(out, quick, workers, scheduler, say, datasets, study_rows, result, report_figures, branch_set, points,
            t_start):
    """claims.json and report.html; the finished :class:`Reproduction`."""
    from .claims_branches import branch_claims

    result.claims = evaluate_claims(datasets, points) + branch_claims(branch_set, datasets)
    (out / "claims.json").write_text(json.dumps({"version": __version__, "quick": quick, "claims": result.claims},
                                                indent=2, allow_nan=False, default=_json_default), encoding="utf-8")
    result.timings["total"] = time.perf_counter() - t_start

    from .report import write_report

    meta = {
        "rotorrub version": __version__,
        "mode": "quick (coarse grids, short runs: a smoke run, not the paper's resolution)" if quick else "full grids",
        "machine": f"{os.cpu_count()} cores, {platform.machine()}, Python {platform.python_version()}",
        "execution": f"Dask scheduler {scheduler}" if scheduler else f"local processes ({workers or 'all'} workers)",
        "total time": f"{result.timings['total']:.1f} s (studies {result.timings['studies']:.1f} s, "
                      f"branches {result.timings['branches']:.1f} s, points {result.timings['points']:.1f} s, "
                      f"transients {result.timings['transients']:.1f} s, figures {result.timings['figures']:.1f} s "
                      "not counting those drawn while the others ran)",
        "claims": ", ".join(f"{v}: {n}" for v, n in _verdict_counts(result.claims).items()),
    }
    params = RotorParameters(speed=1.0).to_dict()
    params.pop("speed")
    result.report = write_report(
        out / "report.html",
        title="rotorrub — reproduction of the paper's figures and claims",
        intro=("The overhung rotor with rotor–stator rub and friction of docs/model.md, computed by rotorrub. "
               "Every study below is a file in <code>rotorrub/paper/studies/</code>; the data are in <code>data/</code> "
               "as Zarr stores. Where the paper's printed equations are wrong, docs/model.md §3 is followed; "
               "where the paper does not say how a run starts, each study says (from rest, or continued along the speed)."),
        figures=report_figures,
        claims=result.claims,
        meta=meta,
        parameters=params,
        studies=study_rows,
    )
    say(f"report: {result.report}")
    return result



#: studies run at once (threads of this process, sharing the worker processes): one's start and end
#: (its store made, verified and read) overlap the others' computing
CONCURRENT_STUDIES = 3

#: studies whose points another study already ran: Fig. 4a's μ = 0 and 0.1 rows are Fig. 5's runs
#: (same parameters, settings and start; Fig. 5 adds the Lyapunov and full spectra), Fig. 4b's are Fig. 8's.
#: They are copied from its store, bit for bit what running them stores (rotorrub.study.reuse).
REUSE = {"fig4a": "fig5", "fig4b": "fig8"}

#: the order the studies are started in: the longest (Lyapunov) first, those that reuse their points last
STUDY_ORDER = ("fig5", "fig8", "run_up", "run_down", "fig3a", "fig3b", "fig4a", "fig4b")


def _run_studies(out, studies, workers, scheduler, progress, say, datasets, study_rows, result) -> None:
    """Run ``studies`` (:data:`PAPER_STUDIES` by name) into ``out/data``; their datasets and report rows into the arguments.

    On local processes :data:`CONCURRENT_STUDIES` run at once; each study's
    stored numbers do not depend on it (a point depends only on its study).
    """
    from concurrent.futures import ThreadPoolExecutor

    from ..study.execute import execute
    from ..study.store import open_results

    def one(name: str) -> tuple[Any, float, int]:
        store = out / "data" / f"{safe_filename(studies[name].name)}.zarr"
        t0 = time.perf_counter()
        reuse = []
        if name in REUSE:  # the donor was started earlier (STUDY_ORDER): its verified dataset
            try:
                reuse = [running[REUSE[name]].result()[0]]
            except Exception:  # noqa: BLE001 - its failure is reported with it; this study computes its points
                reuse = []
        stats = execute(studies[name], store, workers=workers, scheduler=scheduler, resume=store.exists(),
                        progress=progress, reuse=reuse)
        return open_results(store, dask=False).load(), time.perf_counter() - t0, stats.points_reused

    for name, figure in PAPER_STUDIES:
        study = studies[name]
        say(f"{figure}: {study.size} points ({_describe_grid(study)}), {study.initial.strategy}")
    at_once = CONCURRENT_STUDIES if scheduler is None and workers != 0 else 1
    t_all = time.perf_counter()
    running: dict[str, Any] = {}
    with ThreadPoolExecutor(max_workers=at_once) as threads:
        for name in STUDY_ORDER:
            running[name] = threads.submit(one, name)
        for name, figure in PAPER_STUDIES:
            datasets[name], elapsed, reused = running[name].result()
            result.timings[name] = elapsed
            study = studies[name]
            s = study.settings
            study_rows.append({
                "name": f"{study.name} ({study_path(name).name})",
                "figure": figure,
                "grid": _describe_grid(study),
                "points": study.size,
                "strategy": study.initial.strategy,
                "settings": f"{s.periods} periods, last {s.keep} kept, {s.samples_per_period}/period, "
                            f"rtol {s.rtol:g}, atol {s.atol:g}" + (", Lyapunov" if study.analysis.lyapunov else ""),
                "elapsed": f"{elapsed:.1f} s" + (f" ({reused} points from {REUSE[name]}: the same runs)" if reused else ""),
            })
    result.timings["studies"] = time.perf_counter() - t_all


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def _verdict_counts(claims: list[dict]) -> dict[str, int]:
    from .claims import verdict_counts

    return verdict_counts(claims)


def search_start(rng: np.random.Generator) -> tuple[float, float, float, float]:
    """One seeded random initial state: |φx|, |φy| ≤ 1.5 and |φx'|, |φy'| ≤ 3."""
    return tuple(float(v) for v in np.r_[rng.uniform(-1.5, 1.5, 2), rng.uniform(-3.0, 3.0, 2)])


def _paper_points(quick: bool):
    """The Fig. 6/9 points from rest; where rest lands elsewhere, seeded starts look for the paper's attractor."""
    from ..analysis.motion import classify_motion
    from ..analysis.pipeline import PointAnalyses, compute_point

    # the paper's FFT window (200 periods) in both modes: its bins are what the FFT claims are read against
    from .claims import PAPER_WINDOW

    quick_settings = {**_QUICK_SETTINGS, "periods": 1000, "keep": PAPER_WINDOW, "max_periods": 2000}
    settings = (SimulationSettings(**quick_settings, settle="extend") if quick
                else SimulationSettings(keep=PAPER_WINDOW, settle="extend", max_periods=5000))

    def analysed(params, x0):
        point = compute_point(params, settings.replace(x0=x0), analyses=PointAnalyses(lyapunov=True))
        return point.response, point.to_dict()

    points, responses = {}, {}
    for i, (key, _, e, speed, expect) in enumerate(PAPER_POINTS):
        params = RotorParameters(speed=speed, e=e, mu=0.1)
        response, report = analysed(params, (0.0, 0.0, 0.0, 0.0))
        shown = response
        if report.get("motion") != expect:
            rng = np.random.default_rng([SEARCH_SEED, i])
            tried = SEARCH_STARTS_QUICK if quick else SEARCH_STARTS
            search = {"tried": tried, "found": None}
            for k in range(tried):
                x0 = search_start(rng)
                cand = compute_point(params, settings.replace(x0=x0), analyses=PointAnalyses(motion=False)).response
                if cand.ok:
                    if classify_motion(cand)["motion"] == expect:
                        shown, found = analysed(params, x0)
                        search.update(found=found, x0=list(x0), start=k)
                        break
            report["search"] = search
        points[key] = report
        responses[key] = shown
    return points, responses


#: the basin grid (n × n starts over (φx, φy) ∈ [−2, 2]²) and the ramp rate of the reproduction, full and quick
BASIN_N, BASIN_N_QUICK = 41, 15
RAMP_RATE, RAMP_RATE_QUICK = 2e-3, 1e-2


def _transients(quick: bool, workers, scheduler) -> dict:
    """The basin maps at Ω = 3.39 and the run-up / coast-down pairs at μ = 0.1, for ê = 0.353 and 0.494."""
    from ..transients.paper import paper_basins, paper_ramps

    settings = SimulationSettings(periods=300, keep=50, samples_per_period=32) if quick else SimulationSettings()
    basins = paper_basins(n=BASIN_N_QUICK if quick else BASIN_N, workers=workers, scheduler=scheduler,
                          settings=settings)
    ramps = paper_ramps(rate=RAMP_RATE_QUICK if quick else RAMP_RATE,
                        settings=SimulationSettings(samples_per_period=32) if quick else None)
    return {"basins": basins, "ramps": ramps}


def _attach_rendered(planned: list, rendered: dict, files: dict[str, list[Path]]) -> list:
    """The report figures of the planned ``(ReportFigure, FigureJob)`` pairs, with the files ``rendered`` made."""
    figs = []
    for fig, job in planned:
        done = rendered[job.key]
        files[job.key] = [done.png] + ([done.svg] if done.svg is not None else [])
        fig.vector = done.svg
        fig.web_png = done.web_png
        figs.append(fig)
    return figs


def _vector(job, vector: bool):
    job.vector = vector
    return job


def _transient_figures(out: Path, datasets, transients) -> list:
    """Report figures of the basin maps, the ramps and the R̂ sensitivity (with what they say about the starts)."""
    from ..plots.basin import basin_figure
    from ..plots.runup import hysteresis_figure
    from ..plots.sensitivity import R_HAT_VALUES, r_hat_figure

    figs = []

    def add(key, title, caption, build, /, *args, **kwargs):
        figs.append(planned_figure(out, key, title, caption, build, *args, **kwargs))

    for e, bm in transients["basins"].items():
        shares = "; ".join(f"{a['motion']}, {a['periodicity']} {100 * a['share']:.1f} % "
                           f"[{100 * a['share_low']:.1f}, {100 * a['share_high']:.1f}]" for a in bm.shares())
        n = bm.labels.shape[0]
        add(f"basin_e{e}", f"Basins of attraction at Ω = 3.39, ê = {e}, μ = 0.1 (the Fig. {'6a' if e == 0.353 else '9a'} point)",
            f"{n} × {n} starts over (φx, φy) ∈ [−2, 2]², velocities 0, each labelled by the attractor it reaches "
            f"(share and 95 % interval): {shares}. The paper does not say where its runs start: the attractor it shows "
            "is the one of this map its start lay in; from rest (the centre) a run reaches the attractor of the centre cell.",
            basin_figure, bm)
    for e, (up, down) in transients["ramps"].items():
        steady = datasets["fig5" if e == 0.353 else "fig8"].sel(mu=0.1)
        add(f"runup_e{e}", f"Run-up and coast-down at μ = 0.1, ê = {e}, |dΩ̂/dτ| = {abs(up.rate):g}",
            "r_max per revolution while the speed ramps from 1 to 8 and back, over the steady diagram from rest (grey). "
            "Where the two traces part, the attractor reached depends on the history: a run-up and a run-down are two "
            "of the paper's possible unstated starts.", hysteresis_figure, up, down, steady=steady)
    params = RotorParameters(speed=1.0, mu=0.1)
    add("r_hat_sensitivity", "Backward whirl against R̂ (the slip speed's contact radius; the paper's R̂ = 1)",
        f"The zero-mean-slip backward whirl (closed form, docs/model.md §4) for R̂ ∈ {{{', '.join(f'{v:g}' for v in R_HAT_VALUES)}}}: "
        "radius, frequency and where the friction it needs is below μ0. The paper's R̂ = 1 is a contact radius equal to "
        "the clearance; a real disc has R̂ ~ 10², where the whirl's radius is hundreds of clearances (far beyond the "
        "model's small rotations and linear stator) and its frequency the stiffened backward one. The radius, frequency "
        "and so the FFT claims depend on R̂; the unforced predictor exists over the whole range, while the forced branch "
        "at R̂ = 1 ends where it grazes (Ω ≈ 1.45, the continuation figures).", r_hat_figure, params)
    return figs


def _study_figures(out: Path, datasets) -> list:
    """Figs. 1–5 and 8: what the studies alone give (drawn while the branches, points and transients run)."""
    from ..plots.interactive import bifurcation_graph
    from ..plots.paper import friction_law_figure, schematic_figure
    from ..plots.study import plot_bifurcation, plot_bifurcation3d, plot_lyapunov, plot_waterfall

    figs: list = []

    def add(key, title, caption, build, /, *args, **kwargs):
        figs.append(planned_figure(out, key, title, caption, build, *args, **kwargs))

    add("fig1", "Fig. 1 — schematic of the overhung rotor", "Pivot bearing, shaft, snubber ring at b with clearance c, disc at a.",
        schematic_figure)
    add("fig2", "Fig. 2 — friction laws", "μ(v_rel): the discontinuous Coulomb law, the ramp of width v_min = 0.01 "
        "(the default, the paper's red line) and the tanh law.", friction_law_figure)
    for name, title, speed, paper_contact in (("fig3a", "Fig. 3a — bifurcation vs μ at Ω = 3.0", 3.0, False),
                                              ("fig3b", "Fig. 3b — bifurcation vs μ at Ω = 3.8", 3.8, True)):
        ds = datasets[name]
        add(name, f"{title} {_contact_heading(ds, paper_contact)}", f"Poincaré r against μ for five eccentricities at Ω = {speed}; every point from rest.",
            plot_bifurcation3d, ds, x="mu", y="e", interactive=bifurcation_graph(ds, x="mu", family="e"))
    for name, e in (("fig4a", 0.353), ("fig4b", 0.494)):
        ds = datasets[name]
        add(name, f"Fig. 4{name[-1]} — bifurcation vs Ω for several μ, ê = {e}",
            f"Poincaré r against the spin speed for μ ∈ {{{', '.join(f'{m:g}' for m in ds['mu'].values)}}}, ê = {e}; from rest. "
            "Hover a point of the interactive graph to read Ω, r and the motion.",
            plot_bifurcation3d, ds, x="speed", y="mu", interactive=bifurcation_graph(ds, x="speed", family="mu"))
    for name, e in (("fig5", 0.353), ("fig8", 0.494)):
        ds = datasets[name]
        n = name[-1]
        add(f"{name}_bifurcation", f"Fig. {n} — bifurcation diagrams, ê = {e}, μ = 0 and 0.1",
            "Poincaré r against Ω, from rest.", plot_bifurcation, ds, x="speed",
            interactive=bifurcation_graph(ds, x="speed", family="mu"))
        add(f"{name}_lyapunov", f"Fig. {n} — Lyapunov spectra, ê = {e}",
            "All four exponents by the variational equations with QR re-orthonormalisation every forcing period.",
            plot_lyapunov, ds, x="speed")
        add(f"{name}_waterfall", f"Fig. {n} — waterfall of full spectra, ê = {e}",
            "Full-spectrum amplitude of Z = X + iY (log colour): + forward, − backward whirl; dashed: ±Ω.",
            plot_waterfall, ds, x="speed")
    return figs


def _contact_heading(ds, paper_contact: bool) -> str:
    """``(contact)`` / ``(no contact)`` as the plotted points show (r_max > 1 at a done point), and what the paper
    says where the two differ: a heading never contradicts the plot under it."""
    r = np.asarray(ds["r_max"].where(ds["done"]).values, dtype=float)
    contact = bool(np.any(r[np.isfinite(r)] > 1.0))
    here = "contact" if contact else "no contact"
    if contact == paper_contact:
        return f"({here})"
    return f"(here {here}; the paper: {'contact' if paper_contact else 'no contact'})"


def _point_figures(out: Path, datasets, points, responses) -> list:
    """Figs. 6, 9 (the four operating points) and 7 (Campbell, with the simulated peaks)."""
    from ..analysis.campbell import campbell
    from ..plots.campbell import plot_campbell
    from ..plots.interactive import campbell_graph
    from ..plots.point import point_figure

    figs: list = []

    def add(key, title, caption, build, /, *args, **kwargs):
        figs.append(planned_figure(out, key, title, caption, build, *args, **kwargs))

    for key, label, e, speed, _ in PAPER_POINTS:
        rest = points[key]
        found = (rest.get("search") or {}).get("found")
        p = found or rest
        start = ("from rest" if found is None else
                 "from x0 = (" + ", ".join(f"{v:.3f}" for v in rest["search"]["x0"]) + f") — from rest the run lands on "
                 f"{rest.get('motion')}, {rest.get('periodicity')}")
        add(key, f"{label} — orbit, Poincaré section and spectrum at Ω = {speed}, ê = {e}, μ = 0.1, started "
            + ("from rest" if found is None else "from a seeded start"),
            f"Started {start}. Motion {p.get('motion')}, {p.get('periodicity')}; strongest peaks "
            + ", ".join(f"{pk['frequency']:+.3f}" for pk in (p.get('peaks') or [])[:3])
            + (f"; Lyapunov {', '.join(f'{v:+.4f}' for v in p['lyapunov'])}" if p.get("lyapunov") else ""),
            point_figure, responses[key])
    speeds = np.round(np.arange(0.0, 8.0 + 1e-9, 0.05), 10)
    result = campbell(speeds, RotorParameters(speed=1.0))
    simulated = _simulated_peaks(datasets, points)
    add("fig7", "Fig. 7 — Campbell diagrams, linear and stiffened",
        "Forward and backward natural frequencies of the free linear system (k = 1) and of the stiffened system in permanent "
        "contact (k = 1 + β), with the strongest backward-whirl peaks of the simulated full-rub responses (μ = 0.1).",
        plot_campbell, result, simulated=simulated, title="Campbell diagram (docs/model.md §4)",
        interactive=campbell_graph(result, simulated))
    return figs


def _simulated_peaks(datasets, points) -> list[dict]:
    """Strongest backward peak of every μ = 0.1 backward-whirl point of Figs. 5/8 and Figs. 6/9."""
    from .claims import motion_names

    rows = []
    for name in ("fig5", "fig8"):
        ds = datasets[name].sel(mu=0.1)
        names = motion_names(ds)
        freq = np.asarray(ds["peak_frequency"].values)
        for i, speed in enumerate(np.asarray(ds["speed"].values)):
            if names[i] == "full_rub_backward":
                neg = freq[i][np.isfinite(freq[i]) & (freq[i] < 0)]
                if neg.size:
                    rows.append({"speed": float(speed), "frequency": float(neg[0])})
    return rows


def evaluate_claims(datasets: dict[str, Any], points: dict[str, dict]) -> list[dict]:
    """Every claim of docs/model.md §4–5 against the computed results."""
    from . import claims as C

    params = RotorParameters(speed=1.0)
    rows = C.campbell_claims(params)
    rows.append(C.no_contact_at_3(datasets["fig3a"]))
    rows.append(C.contact_at_3_8(datasets["fig3b"]))
    rows.append(C.fft_peak_claim(points["fig6c"], "fft-6.9", "FFT of the backward whirl at Ω = 6.9 (ê = 0.353, μ = 0.1) "
                                 "peaks at 1.10 and 6.90", 1.10, 6.9))
    rows.append(C.fft_peak_claim(points["fig9c"], "fft-4.0", "FFT of the backward whirl at Ω = 4 (ê = 0.494, μ = 0.1) "
                                 "peaks at 1.22 and 4", 1.22, 4.0))
    rows.append(C.fig6_classification(points["fig6c"], "full_rub_backward", "fig6-6.9",
                                      "Ω = 6.9, ê = 0.353: a quasi-periodic backward whirl in full annular rub, λ ≈ 0"))
    for key, e in (("fig6a", 0.353), ("fig9a", 0.494)):
        rows.append(C.fig6_classification(points[key], "bouncing", f"bouncing-3.39-{e}",
                                          f"Ω = 3.39, ê = {e}: quasi-periodic bouncing (partial contact)"))
    strategies = lambda fig: {"from rest": datasets[fig], "continued down": datasets["run_down"],  # noqa: E731
                              "continued up": datasets["run_up"]}
    rows.append(C.bw_onset_claim(strategies("fig5"), 0.353, "bw-onset-0.353",
                                 "with friction (μ = 0.1), ê = 0.353: backward whirl appears above Ω = 6", "above Ω ≈ 6",
                                 C.check_onset_0353))
    rows.append(C.bw_onset_claim(strategies("fig8"), 0.494, "bw-onset-0.494",
                                 "with friction (μ = 0.1), ê = 0.494: backward whirl from Ω = 3.78, all above 5.24",
                                 "from 3.78; all above 5.24", C.check_onset_0494))
    rows.append(C.no_positive_lyapunov({0.353: datasets["fig5"], 0.494: datasets["fig8"]}))
    rows.append(C.bw_region_growth(datasets["fig4a"], datasets["fig4b"]))
    rows.append(C.no_bw_without_friction({"Fig. 4a": datasets["fig4a"], "Fig. 4b": datasets["fig4b"],
                                          "Fig. 5": datasets["fig5"], "Fig. 8": datasets["fig8"]}))
    return rows
