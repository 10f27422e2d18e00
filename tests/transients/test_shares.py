"""Attractor shares along a parameter (rotorrub.transients.shares, docs/shares.md)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map, wilson_interval
from rotorrub.transients.shares import (Disturbance, attractor_shares, feature_distance, match_attractors,
                                        parse_along)
from rotorrub.vocabulary import Motion

PAPER = RotorParameters(speed=3.39, e=0.353, mu=0.1)


# ---------------------------------------------------------------- the disturbance set


def test_box_draws_are_numpys_pcg64_uniforms_scaled_into_the_box():
    d = Disturbance.parse("box:phi_x=-2:2,dphi_y=0.5:1.5")
    x = d.draw(1000, seed=7)
    u = np.random.default_rng(7).random((1000, 2))  # the documented generator, independently
    assert np.array_equal(x[:, 0], -2 + 4 * u[:, 0]) and np.array_equal(x[:, 3], 0.5 + u[:, 1])
    assert np.all(x[:, [1, 2]] == 0.0)
    assert np.array_equal(d.draw(1000, seed=7), x) and not np.array_equal(d.draw(1000, seed=8), x)
    assert Disturbance.parse(d.text()) == d


def test_ball_draws_are_uniform_in_the_ball():
    d = Disturbance.parse("ball:2:phi_x,phi_y,dphi_x")
    x = d.draw(20000, seed=3)
    r = np.linalg.norm(x[:, :3], axis=1)
    assert r.max() <= 2.0 and np.all(x[:, 3] == 0.0)
    # uniform in a 3-ball: P(r < R/2) = 1/8; the mean of each coordinate is 0
    assert np.mean(r < 1.0) == pytest.approx(1 / 8, abs=0.01)
    assert np.all(np.abs(x[:, :3].mean(axis=0)) < 0.03)


@pytest.mark.parametrize("text", ["box:phi_z=0:1", "cube:phi_x=0:1", "box:phi_x=1:0", "ball:-1:phi_x",
                                  "ball:2", "box:phi_x=a:b", "box:phi_x=0:1,phi_x=0:2", "box:phi_x=0:inf"])
def test_bad_disturbance_names_the_field(text):
    with pytest.raises(ParameterError, match="disturbance"):
        Disturbance.parse(text)


def test_parse_along_includes_the_stop_and_refuses_bad_ranges():
    name, v = parse_along("speed=2:8:0.5")
    assert name == "speed" and v.size == 13 and v[0] == 2.0 and v[-1] == 8.0
    assert parse_along("mu=0.1,0.05")[1].tolist() == [0.1, 0.05]
    assert parse_along("e=0.5:0.3:-0.1")[1] == pytest.approx([0.5, 0.4, 0.3])
    for bad in ("psi=1:2:0.5", "speed=2:1:0.5", "speed=1:2:0", "speed:1:2:1", "speed_rate=0:1:1", "speed=1,nan"):
        with pytest.raises(ParameterError, match="along"):
            parse_along(bad)


def test_wilson_interval_matches_the_closed_form():
    # 5 of 10 at z = 1.96: centre (0.5 + 0.19208)/1.38416 = 0.5, half-width 0.26340
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.23659, abs=1e-5) and hi == pytest.approx(0.76341, abs=1e-5)


# ---------------------------------------------------------------- matching


def _f(motion, whirl, r_min, r_max, freq, speed=3.0):
    return {"motion": int(motion), "whirl": whirl, "r_min": r_min, "r_max": r_max, "frequency": freq,
            "speed": speed}


def test_matching_pairs_by_features_not_by_order_and_refuses_other_classes():
    old = [_f(Motion.NO_CONTACT, 1, 0.44, 0.44, 3.0), _f(Motion.FULL_RUB_BACKWARD, -1, 2.2, 3.25, -1.16)]
    new = [_f(Motion.FULL_RUB_BACKWARD, -1, 2.5, 3.47, -1.15), _f(Motion.BOUNCING, 1, 0.35, 1.15, -0.8),
           _f(Motion.NO_CONTACT, 1, 0.43, 0.43, 3.39, 3.39)]
    assert match_attractors(old, new, 0.5) == {0: 1, 2: 0}  # the bouncing one is new
    assert feature_distance(old[1], _f(Motion.FULL_RUB_BACKWARD, 1, 2.2, 3.25, 1.16)) == math.inf  # whirl differs
    assert match_attractors(old, new, 0.01) == {}  # too far apart: every attractor new, every old track ends
    # a synchronous line follows the spin: Ω 2 → 3 moves f by 50 % but keeps its order f/Ω = 1
    assert feature_distance(_f(Motion.NO_CONTACT, 1, 0.54, 0.54, 2.0, 2.0),
                            _f(Motion.NO_CONTACT, 1, 0.44, 0.44, 3.0, 3.0)) == pytest.approx(0.1)


def test_matching_is_one_to_one_the_nearest_first():
    old = [_f(Motion.BOUNCING, 1, 0.3, 1.1, 1.0)]
    new = [_f(Motion.BOUNCING, 1, 0.3, 1.3, 1.0), _f(Motion.BOUNCING, 1, 0.3, 1.12, 1.0)]
    assert match_attractors(old, new, 0.5) == {1: 0}


# ---------------------------------------------------------------- the shares


@pytest.fixture(scope="module")
def grid_map():
    sl = BasinSlice(BasinAxis("phi_x", -2, 2, 15), BasinAxis("phi_y", -2, 2, 15))
    return basin_map(PAPER, sl, workers=0)


def test_shares_equal_the_basin_maps_over_the_same_box_within_their_intervals(grid_map):
    """Issue 26: at Ω = 3.39, ê = 0.353, μ = 0.1, 200 random draws from the box |φx|, |φy| ≤ 2 against the
    basin map's 15 × 15 grid of the same box (an independent sample of the same set, another code path)."""
    sh = attractor_shares(PAPER, "speed", [3.39], n=200, disturbance="box:phi_x=-2:2,phi_y=-2:2", seed=1,
                          workers=0)
    share, low, high = sh.shares()
    by_class = {Motion(t["motion"]): k for k, t in enumerate(sh.tracks)}
    grid = {Motion.from_label(a["motion"]): a for a in grid_map.shares()}
    assert set(by_class) == set(grid) == {Motion.NO_CONTACT, Motion.FULL_RUB_BACKWARD, Motion.BOUNCING}
    for motion, k in by_class.items():
        g = grid[motion]
        assert low[0, k] <= g["share"] <= high[0, k], motion
        assert g["share_low"] <= share[0, k] <= g["share_high"], motion
    assert share[0].sum() == pytest.approx(1.0)


def test_the_same_starts_give_the_basin_maps_classification_start_by_start(grid_map):
    """The basin map's own grid states run through attractor_shares: each start gets the same motion class and
    the same attractor (r_min, r_max within the label tolerance) as in the basin map."""
    sh = attractor_shares(PAPER, "speed", [3.39], starts=grid_map.states.reshape(-1, 4), workers=0)
    assert sh.labels.min() >= 0
    motion = np.array([t["motion"] for t in sh.tracks])[sh.labels[0]]
    assert np.array_equal(motion, grid_map.motion.ravel())
    r_max = np.array([t["features"][0]["r_max"] for t in sh.tracks])[sh.labels[0]]
    grid_r = np.array([a.r_max for a in grid_map.attractors])[grid_map.labels.ravel()]
    assert np.allclose(r_max, grid_r, rtol=0.01, atol=0.01)
    counts = {Motion(t["motion"]): int(sh.counts[0, k]) for k, t in enumerate(sh.tracks)}
    assert counts == {Motion.from_label(a["motion"]): a["count"] for a in grid_map.shares()}


@pytest.fixture(scope="module")
def along_speed():
    return attractor_shares(PAPER, "speed", [3.0, 3.39], n=60, seed=2, workers=0)


def test_early_stopping_changes_no_label(along_speed):
    full = attractor_shares(PAPER, "speed", [3.0, 3.39], n=60, seed=2, workers=0, early_stop=False)
    assert np.array_equal(full.labels, along_speed.labels)
    assert along_speed.periods.mean() < 0.5 * full.periods.mean()


def test_the_no_contact_attractor_is_one_track_on_the_linear_closed_form(along_speed):
    """The no-contact attractor continues from Ω = 3 to 3.39 as one label, its radius the linear synchronous
    amplitude |A| = m ê Ω² / |1 − (1 − Ĵp)Ω² + 2iζΩ| (docs/model.md §4) and its frequency +Ω."""
    tracks = [t for t in along_speed.tracks if t["motion"] == Motion.NO_CONTACT]
    assert len(tracks) == 1 and tracks[0]["index"] == [0, 1]
    p = PAPER
    for w, f in zip([3.0, 3.39], tracks[0]["features"]):
        a = p.m * p.e * w * w / abs(complex(1 - (1 - p.Jp) * w * w, 2 * p.zeta * w))
        assert f["r_max"] == pytest.approx(a, rel=1e-3) and f["r_min"] == pytest.approx(a, rel=1e-3)
        assert f["frequency"] == pytest.approx(w, abs=0.02) and f["whirl"] == 1
    backward = [t for t in along_speed.tracks if t["motion"] == Motion.FULL_RUB_BACKWARD]
    assert len(backward) == 1 and backward[0]["index"] == [0, 1]
    assert all(f["whirl"] == -1 and f["frequency"] < 0 for f in backward[0]["features"])


def test_shares_sum_to_one_and_lie_in_their_intervals(along_speed):
    share, low, high = along_speed.shares()
    assert np.allclose(share.sum(axis=1), 1.0)
    assert np.all((low <= share + 1e-15) & (share <= high + 1e-15))
    ds = along_speed.to_dataset()
    assert ds["share"].dims == ("speed", "attractor") and ds.sizes["start"] == 60
    assert np.array_equal(ds["label"].values, along_speed.labels)


def test_the_same_numbers_with_one_and_two_workers(along_speed):
    for workers in (1, 2):
        other = attractor_shares(PAPER, "speed", [3.0, 3.39], n=60, seed=2, workers=workers)
        assert np.array_equal(other.labels, along_speed.labels)
        assert np.array_equal(other.periods, along_speed.periods)
        assert [t["features"] for t in other.tracks] == [t["features"] for t in along_speed.tracks]


@pytest.mark.parametrize("kwargs, field", [
    ({"along": "psi"}, "along"), ({"values": []}, "values"), ({"values": [3.0, -1.0]}, "speed"),
    ({"n": 0}, "n"), ({"seed": -1}, "seed"), ({"match_tol": 0.0}, "match_tol"),
    ({"disturbance": "box:phi_x=1:0"}, "disturbance"), ({"starts": np.zeros((3, 5))}, "starts"),
    ({"workers": -1}, "workers"),
])
def test_bad_arguments_are_refused_before_any_work(kwargs, field):
    args = {"along": "speed", "values": [3.39], **kwargs}
    with pytest.raises(ParameterError, match=field):
        attractor_shares(PAPER, **args)


def test_full_runs_still_decaying_without_contact_count_on_the_one_no_contact_attractor():
    """At Ω = 6 (ζ = 0.01) some full-length runs without contact have not decayed within the 1 % label tolerance
    after 1000 periods; the linear no-contact steady state is unique, so they are no new attractor."""
    p = PAPER.replace(speed=6.0)
    sh = attractor_shares(p, "speed", [6.0], n=21, seed=1, workers=0, early_stop=False)
    no_contact = [k for k, t in enumerate(sh.tracks) if t["motion"] == Motion.NO_CONTACT]
    assert len(no_contact) == 1
    a = p.m * p.e * 36 / abs(complex(1 - (1 - p.Jp) * 36, 2 * p.zeta * 6))
    assert sh.tracks[no_contact[0]]["features"][0]["r_max"] == pytest.approx(a, rel=1e-6)

_features_st = st.builds(_f, st.sampled_from([Motion.NO_CONTACT, Motion.BOUNCING]), st.sampled_from([-1, 1]),
                         st.floats(0, 3), st.floats(0, 3), st.floats(-5, 5), st.floats(0.5, 8))


@settings(max_examples=200, deadline=None)
@given(st.lists(_features_st, max_size=5), st.lists(_features_st, max_size=5), st.floats(0.01, 2.0))
def test_matching_is_one_to_one_within_the_tolerance_and_greedy(old, new, tol):
    m = match_attractors(old, new, tol)
    assert len(set(m.values())) == len(m)  # each old track continues at most once
    for j, i in m.items():
        assert feature_distance(old[i], new[j]) <= tol
    # nothing admissible is left over: an unmatched pair of unmatched attractors is farther than tol
    for i in set(range(len(old))) - set(m.values()):
        for j in set(range(len(new))) - set(m):
            assert feature_distance(old[i], new[j]) > tol


@settings(max_examples=100, deadline=None)
@given(st.floats(-5, 5), st.floats(0, 5), st.floats(0.1, 5), st.integers(0, 2**32), st.integers(1, 50))
def test_draws_stay_in_their_set(lo, width, radius, seed, n):
    box = Disturbance("box", ("phi_x", "dphi_y"), (lo, -width), (lo + width, width))
    x = box.draw(n, seed)
    assert np.all((x[:, 0] >= lo) & (x[:, 0] <= lo + width) & (np.abs(x[:, 3]) <= width))
    ball = Disturbance("ball", ("phi_y", "dphi_x"), radius=radius)
    assert np.all(np.hypot(*ball.draw(n, seed)[:, [1, 2]].T) <= radius * (1 + 1e-12))


def test_the_stacked_figure_has_one_layer_and_one_band_per_attractor(along_speed):
    from rotorrub.plots.shares import shares_figure

    top, bottom = shares_figure(along_speed).axes
    k = len(along_speed.tracks)
    assert len(top.collections) == k and len(top.get_legend().get_texts()) == k
    assert len([c for c in bottom.collections if c.__class__.__name__ == "FillBetweenPolyCollection"
                or c.__class__.__name__ == "PolyCollection"]) == k
    assert top.get_ylim() == (0.0, 1.0) and "Ω̂" in bottom.get_xlabel()
