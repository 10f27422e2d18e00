"""Computing a segment of a study: its points, as the arrays the store holds.

Each point is computed by :func:`rotorrub.analysis.pipeline.compute_point`
(the one point pipeline) with the analyses the study asks for
(:func:`study_analyses`); :func:`point_record` turns its result into the
per-start values of :func:`rotorrub.study.store.variables` (``NaN`` and
``PointStatus.FAILED`` with a reason where a run or an analysis failed).
With ``multi-start`` a point is several runs from seeded states
(:func:`multi_start_states`), grouped by attractor (:func:`label_attractors`).
:func:`compute_segment` computes a segment in its order, carrying the state
along a continuation chain, and stacks the records for one slab write.
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.parameters import ParameterError
from ..vocabulary import Motion, PointStatus
from .plan import Segment
from .spec import Study
from .store import variables


def study_analyses(study: Study):
    """The :class:`~rotorrub.analysis.pipeline.PointAnalyses` of ``study``'s ``[analysis]`` table.

    Raises :class:`ParameterError` naming the analysis when this installation cannot run it.
    """
    a = study.analysis
    try:
        from ..analysis.pipeline import PointAnalyses

        if a.lyapunov:
            from ..analysis import lyapunov  # noqa: F401 - fail here, not in every worker
    except ImportError as exc:  # pragma: no cover - depends on the installation
        key = "lyapunov" if "lyapunov" in str(exc) else "motion"
        raise ParameterError(f"analysis.{key}", f"needs a module this installation lacks ({exc}); allowed: false") from None
    return PointAnalyses(motion=a.motion, peaks=max(1, a.peaks), spectrum=a.spectrum, lyapunov=a.lyapunov)


def check_analyses(study: Study) -> None:
    """Fail early (in the calling process) when an analysis the study asks for is not available."""
    study_analyses(study)


def resample_spectrum(frequency: np.ndarray, amplitude: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A spectrum on the common axis ``grid`` (equally spaced), keeping its peaks.

    Each grid bin ``[f − Δ/2, f + Δ/2)`` takes the largest native amplitude
    inside it; a grid bin with no native bin inside (the native bins
    ``2π/(keep·T) = Ω/keep`` are coarser there) takes the linear interpolation
    at ``f``; outside the native range (beyond the Nyquist frequency) ``NaN``.
    """
    frequency = np.asarray(frequency, dtype=np.float64)
    amplitude = np.asarray(amplitude, dtype=np.float64)
    out = np.interp(grid, frequency, amplitude, left=np.nan, right=np.nan)
    if grid.size > 1:
        step = grid[1] - grid[0]
        edges = np.concatenate([grid - 0.5 * step, [grid[-1] + 0.5 * step]])
        cell = np.searchsorted(edges, frequency, side="right") - 1
        inside = (cell >= 0) & (cell < grid.size)
        best = np.full(grid.size, -np.inf)
        np.maximum.at(best, cell[inside], amplitude[inside])
        has = np.isfinite(best)
        out[has] = best[has]
    return out.astype(np.float32)


def empty_record(study: Study, x0, reason: str = "") -> dict[str, Any]:
    """The values of a start that produced nothing: ``NaN``, zero counts, ``FAILED`` with ``reason``."""
    keep = study.settings.keep
    a = study.analysis
    n = study.n_states
    r: dict[str, Any] = {
        "poincare": np.full((keep, n), np.nan),
        "r_max": np.nan,
        "r_min": np.nan,
        "contact_fraction": np.nan,
        "initial_state": np.asarray(x0, dtype=np.float64),
        "final_state": np.full(n, np.nan),
        "steps": 0,
        "rejected": 0,
        "status": int(PointStatus.FAILED),
        "reason": reason,
    }
    if a.motion:
        r.update(motion=int(Motion.NOT_ANALYSED), periodicity="", whirl_speed=np.nan, drift=np.nan)
        if a.peaks:
            r.update(peak_frequency=np.full(a.peaks, np.nan), peak_amplitude=np.full(a.peaks, np.nan))
    if study.settings.settle != "off":
        r["periods_run"] = 0
    if a.spectrum:
        r["spectrum"] = np.full(len(a.frequency), np.nan, dtype=np.float32)
    if a.lyapunov:
        r.update(lyapunov=np.full(n, np.nan), lyapunov_error=np.full(n, np.nan),
                 lyapunov_divergence=np.nan, lyapunov_status="")
    if study.model is not None:
        k = len(study.model.contacts)
        r.update(contact_r_max=np.full(k, np.nan), contact_r_min=np.full(k, np.nan), contact_share=np.full(k, np.nan),
                 contact_force_max=np.full(k, np.nan), contact_penetration_max=np.full(k, np.nan),
                 contact_outside_validity=np.full(k, -1, dtype=np.int8))
        n_probes = len(getattr(study.model, "probe_names", ()))
        if n_probes:
            r.update(probe_r_max=np.full(n_probes, np.nan), probe_r_min=np.full(n_probes, np.nan))
        n_bearings = len(getattr(study.model, "bearing_elements", ()))
        if n_bearings:
            r["bearing_load_max"] = np.full(n_bearings, np.nan)
        if a.motion:
            r.update(contact_motion=np.full(k, int(Motion.NOT_ANALYSED), dtype=np.int8),
                     contact_whirl_speed=np.full(k, np.nan))
    return r


def point_record(study: Study, params, x0, analyses=None) -> dict[str, Any]:
    """One run from ``x0`` and its analyses, as the per-start values of the store."""
    from ..analysis.pipeline import compute_point

    analyses = study_analyses(study) if analyses is None else analyses
    point = compute_point(params, study.settings, x0, analyses, record_errors=True)
    out = empty_record(study, x0, point.reason)
    res = point.response
    if res is None:
        return out
    out["steps"], out["rejected"] = res.steps, res.rejected
    if "periods_run" in out:
        out["periods_run"] = res.settings.periods
    if not res.ok:
        return out
    out.update(poincare=np.array(res.poincare, dtype=np.float64), r_max=res.r_max, r_min=res.r_min,
               contact_fraction=res.contact_fraction, final_state=res.final_state, status=int(point.status))
    a = study.analysis
    lyap = point.lyapunov
    if lyap is not None:
        out["lyapunov_status"] = str(lyap.status)
        if lyap.ok:
            out["lyapunov"] = np.asarray(lyap.exponents, dtype=np.float64)
            out["lyapunov_error"] = np.broadcast_to(np.asarray(lyap.error, dtype=np.float64),
                                                    (study.n_states,)).copy()
            out["lyapunov_divergence"] = float(lyap.divergence_mean)
    info = point.analysis
    if info is not None:
        out["motion"] = int(Motion.from_label(info.get("motion")))
        out["periodicity"] = info.get("periodicity") or ""
        ws = info.get("whirl_speed")
        out["whirl_speed"] = np.nan if ws is None else float(ws)
        drift = info.get("drift")
        out["drift"] = np.nan if drift is None else float(drift)
        for k, p in enumerate((info.get("peaks") or [])[: a.peaks]):
            out["peak_frequency"][k] = p["frequency"]
            out["peak_amplitude"][k] = p["amplitude"]
    if study.model is not None:
        _contact_record(out, res, a.motion)
    if a.spectrum and point.ok:  # the last stage: a spectrum is stored only when every stage succeeded
        out["spectrum"] = resample_spectrum(point.spectrum.frequency, point.spectrum.amplitude, a.frequency)
    return out


def _contact_record(out: dict[str, Any], res, motion: bool) -> None:
    """The per-contact values of a ``[model]`` study's point (model units)."""
    from ..analysis.motion import classify_motion
    from ..analysis.validity import contact_extremes

    extremes = contact_extremes(res.model, res.contacts())
    for k, obs in enumerate(res.contacts()):
        clearance = res.model.contacts[k].clearance
        r = obs.r
        out["contact_r_max"][k], out["contact_r_min"][k] = float(r.max()), float(r.min())
        out["contact_share"][k] = float(np.mean(r > clearance))
        out["contact_force_max"][k] = extremes[k]["force"]
        out["contact_penetration_max"][k] = extremes[k]["penetration"]
        out["contact_outside_validity"][k] = int(extremes[k]["outside"])
        if motion:
            m = classify_motion(res, contact=k)
            out["contact_motion"][k] = int(Motion.from_label(m["motion"]))
            out["contact_whirl_speed"][k] = np.nan if m["whirl_speed"] is None else float(m["whirl_speed"])
    for k, probe in enumerate(res.model.probe(res.t, res.y)):
        out["probe_r_max"][k], out["probe_r_min"][k] = float(probe.r.max()), float(probe.r.min())
    for k, (_, fx, fy) in enumerate(getattr(res.model, "bearing_loads", lambda t, y: [])(res.t, res.y)):
        out["bearing_load_max"][k] = float(np.hypot(fx, fy).max())


def multi_start_states(study: Study, flat_index: int) -> np.ndarray:
    """The ``starts`` initial states of the point ``flat_index`` (seeded by study seed and index).

    Displacements uniform in the disc ``r ≤ radius``, velocities uniform in the
    disc ``|v| ≤ velocity``; with ``include_rest`` the first start is ``x0``.
    A ``[model]`` study: each entry of the first half of the state (the
    displacements, by the convention of docs/models.md) uniform in
    ``[−radius, radius]``, of the second half in ``[−velocity, velocity]``.
    """
    init = study.initial
    rng = np.random.default_rng(np.random.SeedSequence([study.seed, int(flat_index)]))
    if study.model is not None:
        n = study.n_states
        half = n // 2
        bound = np.array([init.radius] * half + [init.velocity] * (n - half))
        states = (2.0 * rng.random((init.starts, n)) - 1.0) * bound
        if init.include_rest:
            states[0] = init.x0
        return states
    u = rng.random((init.starts, 4))
    rad = init.radius * np.sqrt(u[:, 0])
    ang = 2.0 * np.pi * u[:, 1]
    vel = init.velocity * np.sqrt(u[:, 2])
    vang = 2.0 * np.pi * u[:, 3]
    states = np.column_stack([rad * np.cos(ang), rad * np.sin(ang), vel * np.cos(vang), vel * np.sin(vang)])
    if init.include_rest:
        states[0] = init.x0
    return states


def label_attractors(starts: list[dict[str, Any]], tol: float) -> tuple[np.ndarray, int]:
    """Group the starts of one point by the attractor they landed on.

    Two successful starts found the same attractor when their motion class
    agrees and their ``r_max`` and ``r_min`` agree within ``tol·max(1, r)``;
    labels ``0, 1, …`` in order of first appearance, ``−1`` for failed starts.
    """
    labels = np.full(len(starts), -1, dtype=np.int16)
    reps: list[dict[str, Any]] = []
    for s, res in enumerate(starts):
        if res["status"] != PointStatus.OK:
            continue
        for k, rep in enumerate(reps):
            if (res.get("motion", 0) == rep.get("motion", 0)
                    and abs(res["r_max"] - rep["r_max"]) <= tol * max(1.0, abs(rep["r_max"]))
                    and abs(res["r_min"] - rep["r_min"]) <= tol * max(1.0, abs(rep["r_min"]))):
                labels[s] = k
                break
        else:
            labels[s] = len(reps)
            reps.append(res)
    return labels, len(reps)


@dataclass
class SegmentResult:
    """A computed segment: arrays in ascending grid order, the chain's carried state, counts."""

    data: dict[str, np.ndarray]
    carry: tuple[float, ...] | None
    points: int
    failed: int
    elapsed_s: float
    pid: int = field(default_factory=os.getpid)


def single_threaded_blas():
    """A context with BLAS/OpenMP on one thread (``threadpoolctl``), for bit-reproducible analyses.

    A threaded BLAS sums a long dot product in an order that depends on its
    thread count, so the spectral peak refinement would differ in the last bits
    between a process with 2 BLAS threads and a Dask worker with 1. Every point
    is therefore computed with one BLAS thread, whatever the backend (the
    parallelism is across points).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def compute_segment(study: Study, segment: Segment, analyses=None) -> SegmentResult:
    """Compute every point of ``segment`` (in its order) and stack the results for one slab write."""
    with single_threaded_blas():
        return _compute_segment(study, segment, study_analyses(study) if analyses is None else analyses)


def _compute_segment(study: Study, segment: Segment, analyses) -> SegmentResult:
    t0 = time.perf_counter()
    per_point: dict[int, dict[str, Any]] = {}
    carry = None if segment.x0 is None else tuple(segment.x0)
    x0 = tuple(study.initial.x0)
    failed = 0
    for pos in segment.positions():
        index = segment.index(pos)
        params, error = None, None
        try:
            params = study.point_parameters(index)
        except ParameterError as exc:
            error = f"ParameterError: {exc}"
        if study.initial.multi_start:
            flat = int(np.ravel_multi_index(index, study.shape)) if index else 0
            states = multi_start_states(study, flat)
            starts = [_record_or_error(study, params, st, analyses, error) for st in states]
            labels, count = label_attractors(starts, study.initial.attractor_tol)
            point = {k: np.stack([np.asarray(s[k]) for s in starts]) for k in starts[0]}
            point["attractor"] = labels
            point["n_attractors"] = count
            failed += int(np.sum(point["status"] == PointStatus.FAILED))
        else:
            start_state = carry if (segment.direction and carry is not None) else x0
            point = _record_or_error(study, params, start_state, analyses, error)
            if point["status"] == PointStatus.OK:
                if segment.direction:
                    carry = tuple(float(v) for v in point["final_state"])
            else:
                failed += 1
        per_point[pos] = point
    data: dict[str, np.ndarray] = {}
    for name in (v.name for v in variables(study) if v.name != "done"):
        arr = np.stack([np.asarray(per_point[pos][name]) for pos in range(segment.start, segment.stop)])
        data[name] = arr[0] if segment.axis is None else arr
    return SegmentResult(data=data, carry=carry, points=segment.size, failed=failed,
                         elapsed_s=time.perf_counter() - t0)


def _record_or_error(study, params, x0, analyses, error):
    if error is not None:
        return empty_record(study, x0, error)
    return point_record(study, params, x0, analyses)


def warm_up(study: Study | None = None) -> float:
    """Load (or compile) the Numba kernels and the analyses in this process; returns seconds taken."""
    from ..analysis.pipeline import PointAnalyses, compute_point
    from ..model.parameters import RotorParameters, SimulationSettings

    t0 = time.perf_counter()
    settings = SimulationSettings(periods=2, keep=1, samples_per_period=8)
    analyses = study_analyses(study) if study is not None else PointAnalyses(motion=False)
    model = RotorParameters(speed=2.0) if study is None or study.model is None else study.model
    with contextlib.suppress(Exception):
        compute_point(model, settings, analyses=PointAnalyses(motion=analyses.motion, peaks=analyses.peaks))
    if analyses.lyapunov:
        from ..analysis.lyapunov import lyapunov_spectrum

        with contextlib.suppress(Exception):
            lyapunov_spectrum(model, SimulationSettings(periods=4, keep=2, samples_per_period=8))
    return time.perf_counter() - t0


__all__ = ["SegmentResult", "check_analyses", "compute_segment", "empty_record", "label_attractors",
           "multi_start_states", "point_record", "resample_spectrum", "study_analyses", "warm_up"]
