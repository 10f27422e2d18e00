"""settle = "extend" (rotorrub.analysis.settle): a drifting run is continued until it settles."""

import numpy as np
import pytest

from rotorrub import RotorParameters, SimulationSettings
from rotorrub.analysis.pipeline import compute_point
from rotorrub.model.parameters import ParameterError
from rotorrub.solver.simulate import run_point

# Ω = 6, ê = 0.353, μ = 0 started whirling backward at 3 clearances/unit τ: in contact for about 200
# periods, then a free vibration that has not decayed below the tolerance by period 1000
LATE = dict(speed=6.0, e=0.353, mu=0.0)
X0 = (0.0, 0.0, 0.0, -3.0)


def test_a_late_release_from_contact_is_unsettled_then_period_1_once_extended():
    params = RotorParameters(**LATE)
    history = run_point(params, SimulationSettings(periods=1000, keep=1000, samples_per_period=16, x0=X0))
    in_contact = np.nonzero(history.r.reshape(1000, 16).max(axis=1) > 1.0)[0]
    assert 150 < in_contact[-1] < 400  # released from contact late, well after the start

    plain = compute_point(params, SimulationSettings(x0=X0)).analysis
    assert plain["motion"] == "no_contact" and plain["periodicity"] == "unsettled"
    assert plain["drift"] > 1e-4 and plain["periods_run"] == 1000

    point = compute_point(params, SimulationSettings(x0=X0, settle="extend", max_periods=3000))
    a = point.analysis
    assert a["motion"] == "no_contact" and a["periodicity"] == "period-1"
    assert 1000 < a["periods_run"] <= 3000 and (a["periods_run"] - 1000) % 200 == 0
    assert point.response.settings.periods == a["periods_run"]
    # the times are those of the longer run: the kept window ends at periods_run forcing periods
    assert point.response.t[-1] == pytest.approx(a["periods_run"] * params.forcing_period, rel=1e-12)
    # and the continued window agrees with one long integration to the integration tolerance
    long = run_point(params, SimulationSettings(periods=a["periods_run"], x0=X0))
    assert np.max(np.abs(long.y - point.response.y)) < 1e-5


def test_extension_stops_at_max_periods_and_stays_unsettled():
    a = compute_point(RotorParameters(**LATE), SimulationSettings(x0=X0, settle="extend", max_periods=1200)).analysis
    assert a["periodicity"] == "unsettled" and a["periods_run"] == 1200


def test_a_settled_point_is_not_extended():
    a = compute_point(RotorParameters(speed=6.9, e=0.353, mu=0.1), SimulationSettings(settle="extend")).analysis
    assert a["periodicity"] == "quasi-periodic" and a["periods_run"] == 1000


def test_settle_settings_are_checked():
    with pytest.raises(ParameterError, match="settle: .*allowed: off, extend"):
        SimulationSettings(settle="forever")
    with pytest.raises(ParameterError, match="max_periods: .*only with settle"):
        SimulationSettings(max_periods=5000)
    with pytest.raises(ParameterError, match="max_periods: .*>= 1000"):
        SimulationSettings(settle="extend", max_periods=999)
    assert SimulationSettings(settle="extend").max_periods == 5000
    assert "settle" not in SimulationSettings().to_dict()  # records without settling are unchanged
