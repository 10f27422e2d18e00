"""Basin maps at the paper's Fig. 6 point (Ω = 3.39, ê = 0.353, μ = 0.1), where three attractors coexist."""

import math

import numpy as np
import pytest

from rotorrub.analysis.motion import classify_motion
from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.solver.simulate import simulate
from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map, parse_fixed, wilson_interval
from rotorrub.vocabulary import Motion

POINT = RotorParameters(speed=3.39, e=0.353, mu=0.1)
SLICE = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, 11), BasinAxis("phi_y", -2.0, 2.0, 11))


@pytest.fixture(scope="module")
def early():
    return basin_map(POINT, SLICE, workers=0)


@pytest.fixture(scope="module")
def full():
    return basin_map(POINT, SLICE, workers=0, early_stop=False)


def test_the_map_finds_the_no_contact_and_the_bouncing_attractors(early):
    motions = [a["motion"] for a in early.shares()]
    assert "no_contact" in motions and "bouncing" in motions
    assert early.failed == 0
    shares = early.shares()
    assert sum(a["share"] for a in shares) == pytest.approx(1.0, abs=1e-12)
    assert sum(a["count"] for a in shares) == 121
    for a in shares:
        assert a["share_low"] <= a["share"] <= a["share_high"]
    # the no-contact attractor is the synchronous closed form (MODEL.md §4)
    nc = next(a for a in shares if a["motion"] == "no_contact")
    w = POINT.speed
    closed = POINT.m * POINT.e * w * w / abs(1 - (1 - POINT.Jp) * w * w + 2j * POINT.zeta * w)
    assert nc["r_max"] == pytest.approx(closed, rel=1e-4)


def test_a_start_from_each_basin_run_1000_periods_lands_on_its_attractor(early):
    tol = early.attractor_tol
    for a in early.attractors:
        i, j = map(int, np.argwhere(early.labels == a.label)[-1])  # the last start of the basin in grid order
        res = simulate(POINT, x0=tuple(early.states[i, j]), periods=1000, keep=200)
        assert res.ok
        assert Motion.from_label(classify_motion(res)["motion"]) == a.motion
        assert abs(res.r_max - a.r_max) <= tol * max(1.0, a.r_max)
        assert abs(res.r_min - a.r_min) <= tol * max(1.0, a.r_min)


def test_early_stopping_changes_no_label_and_saves_periods(early, full):
    np.testing.assert_array_equal(early.labels, full.labels)
    assert early.early_stopped_share > 0.5
    assert np.mean(early.periods) < 0.5 * np.mean(full.periods)
    assert not full.early_stopped.any() and np.all(full.periods == 1000)


def test_the_labels_are_the_same_for_any_number_of_workers():
    small = BasinSlice(BasinAxis("r0", 0.0, 2.0, 4), BasinAxis("phase", 0.0, 3.0, 3), {"dphi_y": 0.2})
    a = basin_map(POINT, small, workers=0, chunk=5)
    b = basin_map(POINT, small, workers=2, chunk=2)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.periods, b.periods)
    np.testing.assert_array_equal(a.r_max, b.r_max)
    assert b.timing["backend"] == "processes" and b.timing["workers"] == 2


def test_the_dataset_carries_the_map_and_the_shares(early, tmp_path):
    import xarray as xr

    early.save(tmp_path / "basin.zarr")
    ds = xr.open_zarr(tmp_path / "basin.zarr", consolidated=False)
    assert ds["label"].dims == ("phi_x", "phi_y") and ds["label"].shape == (11, 11)
    np.testing.assert_array_equal(ds["label"].values, early.labels)
    assert float(ds["share"].sum()) == pytest.approx(1.0)
    assert ds.attrs["kind"] == "basin"


def test_wilson_interval_closed_forms():
    z = 1.96
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(z * z / (10 + z * z))
    lo, hi = wilson_interval(10, 10)
    assert hi == 1.0 and lo == pytest.approx(10 / (10 + z * z))
    lo, hi = wilson_interval(50, 100)
    assert (lo + hi) / 2 == pytest.approx(0.5)
    assert hi - lo == pytest.approx(2 * z * math.sqrt(0.25 / 100 + z * z / 40000) / (1 + z * z / 100))
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_polar_slices_place_the_displacement_on_a_circle():
    sl = BasinSlice(BasinAxis("r0", 0.5, 1.5, 3), BasinAxis("phase", 0.0, math.pi, 5), {"dphi_x": 0.3})
    st = sl.states()
    assert st.shape == (3, 5, 4)
    np.testing.assert_allclose(np.hypot(st[..., 0], st[..., 1]), np.repeat([[0.5], [1.0], [1.5]], 5, axis=1))
    np.testing.assert_allclose(st[2, 2, :2], [0.0, 1.5], atol=1e-15)
    assert np.all(st[..., 2] == 0.3) and np.all(st[..., 3] == 0.0)


@pytest.mark.parametrize("text, field", [("psi:0:1:3", "x"), ("phi_x:0:1", "x"), ("phi_x:a:1:3", "x"),
                                         ("phi_x:0:1:0", "x"), ("r0:-1:1:3", "x")])
def test_bad_axes_name_the_option(text, field):
    with pytest.raises(ParameterError) as err:
        BasinAxis.parse(text, "x")
    assert err.value.field == field


def test_bad_slices_are_refused():
    x, y = BasinAxis("phi_x", -1, 1, 3), BasinAxis("phi_y", -1, 1, 3)
    with pytest.raises(ParameterError, match="twice"):
        BasinSlice(x, BasinAxis("phi_x", 0, 1, 2))
    with pytest.raises(ParameterError, match="polar"):
        BasinSlice(x, y, {"r0": 1.0})
    with pytest.raises(ParameterError) as err:
        BasinSlice(x, y, {"phi_x": 1.0})
    assert err.value.field == "phi_x"
    with pytest.raises(ParameterError) as err:
        parse_fixed(["dphi_x:1"])
    assert err.value.field == "fix"
    with pytest.raises(ParameterError) as err:
        basin_map(POINT.replace(speed_rate=1e-3), BasinSlice(x, y))
    assert err.value.field == "speed_rate"


def test_failed_starts_are_recorded_with_their_reason_not_labelled():
    import json

    from rotorrub.model.parameters import SimulationSettings

    sl = BasinSlice(BasinAxis("phi_x", -2, 2, 3), BasinAxis("phi_y", -2, 2, 2))
    bm = basin_map(POINT, sl, SimulationSettings(periods=300, keep=100, max_steps=3000), workers=0)
    assert bm.failed == 6 and np.all(bm.labels == -1)
    assert all("step budget" in r for r in bm.reason.ravel())
    report = bm.to_dict()
    assert report["attractors"] == [] and report["failed"] == 6
    json.dumps(report, allow_nan=False)
