"""The combined analysis of one point (rotorrub.analysis.pipeline): keys, JSON form, the Fig. 6 classification."""

import json

import numpy as np
import pytest

from rotorrub import RotorParameters, SimulationSettings, simulate
from rotorrub.analysis.pipeline import analyse, analyse_point
from rotorrub.analysis.campbell import natural_frequencies
from rotorrub.analysis.lyapunov import lyapunov_spectrum
from rotorrub.solver.simulate import Response

KEYS = {"motion", "periodicity", "peaks", "lyapunov", "whirl_speed", "rolling_share", "backward_kind",
        "lyapunov_error"}


def test_fig6_backward_whirl_with_lyapunov():
    """ê = 0.353, μ = 0.1, Ω = 6.9 from rest: backward full rub, quasi-periodic, λ1 ≈ 0, BW peak < 0."""
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    settings = SimulationSettings()
    res = simulate(params, settings)
    lyap = lyapunov_spectrum(params, settings)
    a = analyse(res, lyap)
    assert KEYS <= set(a)
    json.dumps(a, allow_nan=False)  # JSON-ready
    assert a["motion"] == "full_rub_backward"
    assert a["periodicity"] == "quasi-periodic"
    assert len(a["lyapunov"]) == 4 and a["lyapunov"] == sorted(a["lyapunov"], reverse=True)
    assert abs(a["lyapunov"][0]) < 1e-3 and a["lyapunov"][1] < 0
    assert sum(a["lyapunov"]) == pytest.approx(a["divergence_mean"], abs=1e-6)
    peaks = a["peaks"]
    assert 2 <= len(peaks) <= 8
    amps = [p["amplitude"] for p in peaks]
    assert amps == sorted(amps, reverse=True)
    stiffened_bw = natural_frequencies(6.9, params.Jp, 1 + params.beta)[1]
    assert peaks[0]["frequency"] < 0 and abs(peaks[0]["frequency"] + stiffened_bw) < 0.1
    assert any(abs(p["frequency"] - 6.9) < 1e-6 for p in peaks[:3])  # the unbalance, forward
    assert a["campbell"]["stiffened"]["backward"] == pytest.approx(1.1077, abs=1e-4)


def test_no_contact_point_without_lyapunov():
    res = simulate(speed=3.0, e=0.353, mu=0.1)
    a = analyse(res)
    json.dumps(a, allow_nan=False)
    assert a["motion"] == "no_contact" and a["periodicity"] == "period-1" and a["period"] == 1
    assert a["lyapunov"] is None and a["lyapunov_error"] is None
    assert a["rolling_share"] is None and a["backward_kind"] is None
    assert a["peaks"][0]["frequency"] == pytest.approx(3.0, abs=1e-6)


def test_analyse_point_runs_both():
    params = RotorParameters(speed=3.0, e=0.494)
    settings = SimulationSettings(periods=300, keep=100)
    res, lyap, a = analyse_point(params, settings, lyapunov=True)
    assert res.ok and lyap.ok
    assert a["lyapunov"] == pytest.approx(list(lyap.exponents))
    assert all(v < 0 for v in a["lyapunov"])  # a stable periodic orbit
    _, none, b = analyse_point(params, settings)
    assert none is None and b["lyapunov"] is None


def test_failed_response_is_reported_not_raised():
    params = RotorParameters(speed=6.9)
    settings = SimulationSettings(periods=2, keep=2)
    bad = Response(params, settings, np.zeros(0), np.zeros((0, 4)), "failed: step budget exceeded", 0, 0, 0, 0.0)
    a = analyse(bad)
    json.dumps(a, allow_nan=False)
    assert a["motion"] is None and a["periodicity"] is None and a["peaks"] == []


# ---------------------------------------------------------------- compute_point: the one point pipeline

from rotorrub.analysis import pipeline  # noqa: E402
from rotorrub.analysis.pipeline import PointAnalyses, compute_point  # noqa: E402
from rotorrub.analysis.point import run_operating_point  # noqa: E402
from rotorrub.model.parameters import ParameterError  # noqa: E402
from rotorrub.solver.simulate import run_point  # noqa: E402
from rotorrub.vocabulary import PointStatus, SolverStatus  # noqa: E402

SHORT = SimulationSettings(periods=200, keep=40, samples_per_period=32)


def test_compute_point_equals_the_analyses_called_one_by_one():
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    point = compute_point(params, SHORT, analyses=PointAnalyses(spectrum=True))
    direct = run_point(params, SHORT)
    np.testing.assert_array_equal(point.response.y, direct.y)
    assert point.ok and point.reason == "" and point.solver_status is SolverStatus.OK
    assert point.analysis == analyse(direct)  # bit for bit: the same floats
    from rotorrub.analysis.spectrum import full_spectrum

    np.testing.assert_array_equal(point.spectrum.amplitude, full_spectrum(direct).amplitude)
    assert point.lyapunov is None


def test_the_run_command_report_is_the_point_report():
    options = {"speed": 3.0, "e": 0.353, "periods": 200, "keep": 40, "samples_per_period": 32}
    report = run_operating_point(options)
    point = compute_point(RotorParameters(speed=3.0, e=0.353), SHORT).to_dict()
    for r in (report, point):
        r.pop("stats")
    assert set(report.pop("kernels")["families"]) == {"trajectory"}  # timings of loading the kernels, run's own
    assert report == point
    assert report["motion"] == "no_contact" and report["lyapunov"] is None


def test_a_failed_integration_carries_its_status_and_reason_apart():
    params = RotorParameters(speed=3.0)
    point = compute_point(params, SHORT.replace(max_steps=10), analyses=PointAnalyses(lyapunov=True))
    assert point.status is PointStatus.FAILED and point.solver_status is SolverStatus.MAX_STEPS
    assert point.reason == SolverStatus.MAX_STEPS.message and "max_steps" in point.reason
    assert point.lyapunov is None and point.analysis is None  # nothing is analysed after a failed run
    report = point.to_dict()
    json.dumps(report, allow_nan=False)
    assert report["motion"] is None and report["peaks"] == [] and report["status"].startswith("failed")


def test_a_failing_stage_is_recorded_with_its_name_or_raised(monkeypatch):
    def broken(_response):
        raise RuntimeError("boom")

    monkeypatch.setattr(pipeline, "full_spectrum", broken)
    params = RotorParameters(speed=3.0)
    point = compute_point(params, SHORT, record_errors=True)
    assert point.status is PointStatus.FAILED and point.reason == "analysis failed: RuntimeError: boom"
    assert point.response.ok and point.analysis is None and point.spectrum is None  # the run is kept
    with pytest.raises(RuntimeError, match="boom"):
        compute_point(params, SHORT)
    only_run = compute_point(params, SHORT, analyses=PointAnalyses(motion=False), record_errors=True)
    assert only_run.ok  # a stage that is not asked for cannot fail


def test_a_run_that_cannot_start_is_recorded():
    params = RotorParameters(speed=0.5, speed_rate=-0.0005)  # the spin would stop before the last period
    point = compute_point(params, SHORT, record_errors=True)
    assert point.response is None and point.solver_status is None
    assert point.reason.startswith("ParameterError: speed_rate")
    with pytest.raises(ParameterError, match="speed_rate"):
        compute_point(params, SHORT)


def test_point_analyses_refuses_no_peaks():
    with pytest.raises(ParameterError, match="peaks"):
        PointAnalyses(peaks=0)
