"""One operating point, computed once: simulate, then the requested analyses.

:func:`compute_point` is the one function that computes a point. ``rotorrub run``
(through :func:`rotorrub.analysis.point.run_operating_point`), the sweep
workers (:func:`rotorrub.study.segment.compute_segment`) and the reproduction of
the paper (:mod:`rotorrub.paper.reproduce`) all call it. It runs the point
(:func:`rotorrub.solver.simulate.run_point`) and, if the run succeeded, in this
order (docs/model.md §4–5):

1. ``lyapunov`` — the four exponents by the variational equations over the
   same window (:func:`rotorrub.analysis.lyapunov.lyapunov_spectrum`);
2. ``motion`` — :func:`analyse`: motion and periodicity classes (the
   periodicity uses the exponents to call a motion chaotic) and the
   ``peaks`` strongest components of the full spectrum;
3. ``spectrum`` — the full spectrum itself (:func:`rotorrub.analysis.spectrum.full_spectrum`),
   computed once and shared with the peaks.

The result (:class:`PointResult`) carries its :class:`~rotorrub.vocabulary.PointStatus`
and, apart, the reason of a failure. With ``record_errors=True`` (the sweeps)
an exception in a stage becomes a failed result whose reason names the stage,
keeping what the earlier stages computed; otherwise it propagates.

:func:`analyse` combines the analyses of the kept window into a JSON-ready dict:

* ``motion`` — ``no_contact``, ``bouncing``, ``full_rub_forward`` or
  ``full_rub_backward`` (:func:`rotorrub.analysis.motion.classify_motion`), with
  ``whirl_speed``, ``rolling_share``, ``backward_kind`` (rolling/sliding);
* ``periodicity`` — ``period-1``, ``period-N``, ``quasi-periodic``,
  ``chaotic`` or ``unsettled`` (:func:`rotorrub.analysis.motion.classify_periodicity`),
  with ``drift`` and ``drift_contraction`` (the evidence of settling) and
  ``periods_run`` (more than ``settings.periods`` when ``settle = "extend"``
  continued a drifting run, :mod:`rotorrub.analysis.settle`);
* ``peaks`` — the strongest components of the full spectrum of the whirl,
  ``[{"frequency", "amplitude"}, ...]`` strongest first, frequency signed
  (``+`` forward, ``−`` backward; :mod:`rotorrub.analysis.spectrum`);
* ``lyapunov`` — the four exponents, largest first, when a
  :class:`~rotorrub.analysis.lyapunov.LyapunovResult` is given (``None`` otherwise),
  with ``lyapunov_error`` and ``divergence_mean``;
* ``campbell`` — the reference frequencies at the point's speed: linear and
  stiffened natural frequencies and the zero-mean-slip backward-whirl predictor (key ``rolling``)
  (:mod:`rotorrub.analysis.campbell`), to read the peaks against; for another
  model, the linear part's modes (:func:`~rotorrub.analysis.campbell.model_frequencies`);
* ``contacts`` — per contact of the model: ``name``, ``r_min``, ``r_max``,
  ``contact_share``, ``whirl`` (``forward``/``backward``, the sign of the mean
  whirl speed), ``motion``, ``peaks`` of the whirl ``x + iy`` there and
  ``force_max``; in SI (m, Hz signed, N) when the model has
  :attr:`~rotorrub.model.interface.Model.scales`, else in model units
  (frequencies in rad per unit time). The overhung rotor's one contact
  repeats the top-level motion and peaks. Beside them ``penetration_max``
  (``max r − clearance``, ≥ 0), ``penetration_clearances`` (the same in
  clearances), ``max_penetration`` (the contact's limit) and
  ``outside_validity`` (:mod:`rotorrub.analysis.validity`);
* ``validity`` — ``{"status": "inside" | "outside", "reason", "rule"}``: one
  rule for every model, the reason naming each contact beyond its
  ``max_penetration`` (docs/models.md, "Validity");
* ``probes`` — per ``[[probe]]`` of an N-DOF model: ``name``, ``r_min``,
  ``r_max`` and ``peaks`` of the whirl there (SI as the contacts);
* ``bearings`` — per bearing or seal of a ROSS model: ``name``, ``load_max``,
  ``load_mean`` [N] of ``|K_b u + C_b u̇|`` at its dofs.

``motion``, ``periodicity`` and ``peaks`` at the top level are those of the
first contact (periodicity is of the whole state).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import math

import numpy as np

from .campbell import model_frequencies, natural_frequencies, rolling_whirl
from .motion import classify_motion, periodicity_details
from .spectrum import find_peaks, full_spectrum
from .validity import bearing_reports, contact_extremes, probe_reports, verdict
from ..model.interface import Model
from ..model.overhung import OverhungRotor, as_model
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..solver.simulate import Response, run_point
from ..vocabulary import PointStatus, SolverStatus, finite_or_none

#: what a point without a successful run reports in place of :func:`analyse`
NOT_ANALYSED = {"motion": None, "periodicity": None, "peaks": [], "lyapunov": None, "contacts": [], "validity": None,
                "probes": [], "bearings": []}


def reference_frequencies(params: RotorParameters) -> dict[str, Any]:
    """Campbell frequencies (positive magnitudes) and the zero-mean-slip predictor at ``params.speed`` (key ``rolling``)."""
    fw, bw = natural_frequencies(params.speed, params.Jp, 1.0)
    sfw, sbw = natural_frequencies(params.speed, params.Jp, 1.0 + params.beta)
    roll = rolling_whirl(params, params.speed)
    return {
        "linear": {"forward": float(fw), "backward": float(bw)},
        "stiffened": {"forward": float(sfw), "backward": float(sbw)},
        "rolling": {"radius": finite_or_none(roll["radius"]), "frequency": finite_or_none(roll["frequency"]),
                    "exists": roll["exists"]},
    }


def _peaks(spec, n_peaks: int) -> list[dict]:
    return [{"frequency": float(p["frequency"]), "amplitude": float(p["amplitude"])}
            for p in find_peaks(spec, n=n_peaks)]


def contact_reports(response: Response, motion0: dict, peaks0: list, n_peaks: int = 8) -> list[dict]:
    """The ``contacts`` list of :func:`analyse` (module docstring); contact 0 reuses ``motion0`` and ``peaks0``."""
    model = response.model
    sc = model.scales
    length = sc.length_m if sc is not None else 1.0
    hz = 1.0 / (2.0 * math.pi * sc.time_s) if sc is not None else 1.0
    force = sc.force_N if sc is not None else 1.0
    obs = response.contacts() if response.ok else [None] * len(model.contacts)
    extremes = contact_extremes(model, obs) if response.ok else [None] * len(model.contacts)
    out = []
    for k, spec in enumerate(model.contacts):
        entry = {"name": spec.name, "r_min": None, "r_max": None, "contact_share": None, "whirl": None,
                 "motion": None, "peaks": [], "force_max": None, "penetration_max": None,
                 "penetration_clearances": None, "max_penetration": None, "outside_validity": None}
        if response.ok:
            motion = motion0 if k == 0 else classify_motion(response, contact=k)
            peaks = peaks0 if k == 0 else _peaks(full_spectrum(response, contact=k), n_peaks)
            ws = motion["whirl_speed"]
            entry.update(
                r_min=finite_or_none(motion["r_min"] * length), r_max=finite_or_none(motion["r_max"] * length),
                contact_share=motion["contact_fraction"], motion=motion["motion"],
                whirl=None if ws is None or ws == 0.0 else ("forward" if ws > 0.0 else "backward"),
                peaks=[{"frequency": pk["frequency"] * hz, "amplitude": pk["amplitude"] * length} for pk in peaks],
                force_max=finite_or_none(extremes[k]["force"] * force),
                penetration_max=finite_or_none(extremes[k]["penetration"] * length),
                penetration_clearances=finite_or_none(extremes[k]["clearances"]),
                max_penetration=finite_or_none(extremes[k]["limit"] * length),
                outside_validity=extremes[k]["outside"],
            )
        out.append(entry)
    return out


def model_reference_frequencies(model: Model) -> dict[str, Any]:
    """The linear part's modes at the model's speed (:func:`~rotorrub.analysis.campbell.model_frequencies`)."""
    return {"modes": model_frequencies(model, model.speed)}


def analyse(response: Response, lyapunov=None, n_peaks: int = 8, spectrum=None) -> dict[str, Any]:
    """The analyses of one response (module docstring), JSON-ready (floats, lists, ``None``).

    ``spectrum``: the full spectrum of ``response`` if already computed (else it is computed here).
    """
    motion = classify_motion(response)
    per = periodicity_details(response, lyapunov)
    out: dict[str, Any] = {
        "motion": motion["motion"],
        "periodicity": per["periodicity"],
        "period": per["period"],
        "peaks": [],
        "lyapunov": None,
        "lyapunov_error": None,
        "divergence_mean": None,
        "lyapunov_status": None,
        "whirl_speed": motion["whirl_speed"],
        "rolling_share": motion["rolling_share"],
        "backward_kind": motion["backward_kind"],
        "mean_slip": motion["mean_slip"],
        "contact_fraction": motion["contact_fraction"],
        "poincare_return_distance": per["return_distance"],
        "drift": per["drift"],
        "drift_contraction": per["drift_contraction"],
        "periods_run": response.settings.periods,
        "spectrum_resolution": None,
        "campbell": (reference_frequencies(response.params) if isinstance(response.model, OverhungRotor)
                     else model_reference_frequencies(response.model)),
    }
    if response.ok:
        spec = full_spectrum(response) if spectrum is None else spectrum
        out["spectrum_resolution"] = float(spec.resolution)
        out["peaks"] = _peaks(spec, n_peaks)
    out["contacts"] = contact_reports(response, motion, out["peaks"], n_peaks)
    out["validity"] = verdict(response.model, contact_extremes(response.model, response.contacts())) \
        if response.ok else None
    out["probes"] = probe_reports(response, n_peaks) if response.ok else []
    out["bearings"] = bearing_reports(response) if response.ok else []
    if lyapunov is not None:
        out["lyapunov_status"] = lyapunov.status
        if lyapunov.ok:
            out["lyapunov"] = [finite_or_none(v) for v in lyapunov.exponents]
            out["lyapunov_error"] = [finite_or_none(v) for v in lyapunov.error]
            out["divergence_mean"] = finite_or_none(lyapunov.divergence_mean)
    return out


@dataclass(frozen=True)
class PointAnalyses:
    """Which analyses :func:`compute_point` runs after a successful simulation.

    ``motion``: :func:`analyse` (motion, periodicity, ``peaks`` strongest
    spectral peaks, ``peaks >= 1``); ``spectrum``: keep the full spectrum;
    ``lyapunov``: the Lyapunov spectrum over the same window.
    """

    motion: bool = True
    peaks: int = 8
    spectrum: bool = False
    lyapunov: bool = False

    def __post_init__(self):
        if isinstance(self.peaks, bool) or not isinstance(self.peaks, int) or self.peaks < 1:
            raise ParameterError("peaks", f"got {self.peaks!r}; allowed: an integer >= 1")


@dataclass
class PointResult:
    """One computed point: the run, what was analysed, and how it ended.

    ``status`` is :attr:`PointStatus.OK` when the run and every requested
    analysis succeeded, else :attr:`PointStatus.FAILED` with ``reason`` (the
    solver's message, or ``"<stage> failed: <error>"``); ``solver_status`` is
    how the integration ended (``None`` when it could not start). ``response``
    is ``None`` when the run raised; ``analysis`` the dict of :func:`analyse`
    (``None`` when not asked or not reached), ``lyapunov`` the
    :class:`~rotorrub.analysis.lyapunov.LyapunovResult`, ``spectrum`` the
    full spectrum.
    """

    params: RotorParameters | None
    settings: SimulationSettings
    response: Response | None
    status: PointStatus
    reason: str = ""
    solver_status: SolverStatus | None = None
    lyapunov: Any = None
    analysis: dict[str, Any] | None = None
    spectrum: Any = None
    model: Model | None = None

    @property
    def ok(self) -> bool:
        return self.status is PointStatus.OK

    def to_dict(self) -> dict[str, Any]:
        """The JSON report of ``rotorrub run --json``: the run's fields and the analyses."""
        report = self.response.to_dict()
        report.update(self.analysis if self.analysis is not None else NOT_ANALYSED)
        return report


def compute_point(
    params: RotorParameters | Model,
    settings: SimulationSettings,
    x0=None,
    analyses: PointAnalyses = PointAnalyses(),
    *,
    record_errors: bool = False,
) -> PointResult:
    """Simulate one point from ``x0`` (default ``settings.x0``) and run ``analyses`` (module docstring).

    ``params``: a :class:`~rotorrub.model.interface.Model` or the overhung rotor's :class:`RotorParameters`.
    """
    model = as_model(params)
    params = model.params if isinstance(model, OverhungRotor) else None
    result = PointResult(params, settings, None, PointStatus.FAILED, model=model)
    stage = "run"
    try:
        response = run_point(model, settings, x0)
        if settings.settle == "extend" and response.ok:  # continued while still drifting (analysis/settle.py)
            from .settle import settle

            response = settle(response, lambda s, y: run_point(model, s, y))
            settings = response.settings
        result.response = response
        result.solver_status = SolverStatus.from_text(response.status)
        if not response.ok:
            result.reason = _solver_reason(response, result.solver_status)
            return result
        if analyses.lyapunov:
            from .lyapunov import lyapunov_spectrum

            stage = "lyapunov"
            result.lyapunov = lyapunov_spectrum(model, settings, x0=x0)
        if analyses.motion:
            stage = "analysis"
            spectrum = full_spectrum(response)
            result.analysis = analyse(response, result.lyapunov, n_peaks=analyses.peaks, spectrum=spectrum)
            result.spectrum = spectrum  # kept only once the stage has succeeded
        if analyses.spectrum and result.spectrum is None:
            stage = "spectrum"
            result.spectrum = full_spectrum(response)
    except Exception as exc:
        if not record_errors:
            raise
        error = f"{type(exc).__name__}: {exc}"
        result.reason = error if stage == "run" else f"{stage} failed: {error}"
        return result
    result.status = PointStatus.OK
    return result


def _solver_reason(response: Response, status: SolverStatus | None) -> str:
    """Why a run failed, without the ``"failed: "`` of its status text."""
    if status is not None:
        return status.message
    text = str(response.status)
    return text[len("failed: "):] if text.startswith("failed: ") else text


def analyse_point(
    params: RotorParameters,
    settings: SimulationSettings | None = None,
    lyapunov: bool = False,
    x0=None,
    n_peaks: int = 8,
) -> tuple[Response, Any, dict[str, Any]]:
    """Run one point, optionally its Lyapunov spectrum over the same window, and analyse it.

    Returns ``(response, lyapunov_result_or_None, analysis_dict)``: :func:`compute_point` as a
    tuple (a failed run has no Lyapunov spectrum and an analysis of ``None`` values).
    """
    settings = SimulationSettings() if settings is None else settings
    point = compute_point(params, settings, x0, PointAnalyses(peaks=n_peaks, lyapunov=lyapunov))
    analysis = point.analysis if point.analysis is not None else analyse(point.response, None, n_peaks=n_peaks)
    return point.response, point.lyapunov, analysis


__all__ = ["NOT_ANALYSED", "PointAnalyses", "PointResult", "analyse", "analyse_point", "compute_point",
           "contact_reports", "model_reference_frequencies", "reference_frequencies"]
