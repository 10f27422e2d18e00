"""What a rotordynamicist reads off one simulated operating point, as a JSON-ready dict.

:func:`analyse` combines the analyses of the kept window (MODEL.md §4–5):

* ``motion`` — ``no_contact``, ``bouncing``, ``full_rub_forward`` or
  ``full_rub_backward`` (:func:`rotorrub.analysis.motion.classify_motion`), with
  ``whirl_speed``, ``rolling_share``, ``backward_kind`` (rolling/sliding);
* ``periodicity`` — ``period-1``, ``period-N``, ``quasi-periodic`` or
  ``chaotic`` (:func:`rotorrub.analysis.motion.classify_periodicity`);
* ``peaks`` — the strongest components of the full spectrum of the whirl,
  ``[{"frequency", "amplitude"}, ...]`` strongest first, frequency signed
  (``+`` forward, ``−`` backward; :mod:`rotorrub.analysis.spectrum`);
* ``lyapunov`` — the four exponents, largest first, when a
  :class:`~rotorrub.analysis.lyapunov.LyapunovResult` is given (``None`` otherwise),
  with ``lyapunov_error`` and ``divergence_mean``;
* ``campbell`` — the reference frequencies at the point's speed: linear and
  stiffened natural frequencies and the rolling backward-whirl predictor
  (:mod:`rotorrub.analysis.campbell`), to read the peaks against.

:func:`analyse_point` runs a point (and optionally its Lyapunov spectrum) and
analyses it: the one library call behind ``rotorrub run --json [--lyapunov]``.
"""

from __future__ import annotations

import math
from typing import Any

from .campbell import natural_frequencies, rolling_whirl
from .lyapunov import LyapunovResult, lyapunov_spectrum
from .motion import classify_motion, periodicity_details
from ..model.parameters import RotorParameters, SimulationSettings
from ..solver.simulate import Response, run_point
from .spectrum import find_peaks, full_spectrum


def _f(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def reference_frequencies(params: RotorParameters) -> dict[str, Any]:
    """Campbell frequencies (positive magnitudes) and the rolling predictor at ``params.speed``."""
    fw, bw = natural_frequencies(params.speed, params.Jp, 1.0)
    sfw, sbw = natural_frequencies(params.speed, params.Jp, 1.0 + params.beta)
    roll = rolling_whirl(params, params.speed)
    return {
        "linear": {"forward": float(fw), "backward": float(bw)},
        "stiffened": {"forward": float(sfw), "backward": float(sbw)},
        "rolling": {"radius": _f(roll["radius"]), "frequency": _f(roll["frequency"]), "exists": roll["exists"]},
    }


def analyse(response: Response, lyapunov: LyapunovResult | None = None, n_peaks: int = 8) -> dict[str, Any]:
    """The analyses of one response (module docstring), JSON-ready (floats, lists, ``None``)."""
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
        "spectrum_resolution": None,
        "campbell": reference_frequencies(response.params),
    }
    if response.ok:
        spec = full_spectrum(response)
        out["spectrum_resolution"] = float(spec.resolution)
        out["peaks"] = [
            {"frequency": float(p["frequency"]), "amplitude": float(p["amplitude"])}
            for p in find_peaks(spec, n=n_peaks)
        ]
    if lyapunov is not None:
        out["lyapunov_status"] = lyapunov.status
        if lyapunov.ok:
            out["lyapunov"] = [_f(v) for v in lyapunov.exponents]
            out["lyapunov_error"] = [_f(v) for v in lyapunov.error]
            out["divergence_mean"] = _f(lyapunov.divergence_mean)
    return out


def analyse_point(
    params: RotorParameters,
    settings: SimulationSettings | None = None,
    lyapunov: bool = False,
    x0=None,
    n_peaks: int = 8,
) -> tuple[Response, LyapunovResult | None, dict[str, Any]]:
    """Run one point, optionally its Lyapunov spectrum over the same window, and analyse it.

    Returns ``(response, lyapunov_result_or_None, analysis_dict)``.
    """
    settings = SimulationSettings() if settings is None else settings
    response = run_point(params, settings, x0)
    lyap = lyapunov_spectrum(params, settings, x0=x0) if lyapunov else None
    return response, lyap, analyse(response, lyap, n_peaks=n_peaks)


__all__ = ["analyse", "analyse_point", "reference_frequencies"]
