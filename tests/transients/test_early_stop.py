"""The early-stop tests of a start: the linear no-contact certificate and the Poincaré capture test."""

import math

import numpy as np
import pytest

from rotorrub.model.parameters import RotorParameters, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.transients.early_stop import (
    Attractor,
    References,
    largest_gap,
    linear_modes,
    no_contact_certain,
    settle,
    settled_on,
)
from rotorrub.transients.runup import synchronous_state
from rotorrub.vocabulary import Motion


def test_linear_modes_match_the_closed_forms_of_model_md():
    p = RotorParameters(speed=3.0, e=0.494)
    a, zg, s1, s2 = linear_modes(p)
    assert abs(a) == pytest.approx(0.6149, abs=1e-4)  # MODEL.md §4
    assert zg == 0
    b = complex(2 * p.zeta, -p.Jp * p.speed)
    for s in (s1, s2):
        assert abs(s * s + b * s + 1) < 1e-12
        assert s.real < 0
    # undamped: the roots are ±i times the forward / backward natural frequencies (MODEL.md §4)
    _, _, u1, u2 = linear_modes(RotorParameters(speed=6.9, zeta=0.0))
    assert sorted([abs(u1.imag), abs(u2.imag)]) == pytest.approx([0.6217, 1.6084], abs=1e-4)


def test_the_synchronous_state_is_certain_and_stays_put():
    p = RotorParameters(speed=3.0, e=0.494)
    x0 = synchronous_state(p)
    assert no_contact_certain(p, 0.0, x0)
    res = run_point(p, SimulationSettings(periods=50, keep=50, samples_per_period=16), x0)
    assert np.max(np.abs(res.r - abs(linear_modes(p)[0]))) < 1e-6


def test_certified_starts_never_touch_the_stator():
    """Soundness: every certified start, integrated sample by sample over 400 periods, stays below r = 1."""
    p = RotorParameters(speed=3.39, e=0.353, mu=0.1)
    settings = SimulationSettings(periods=400, keep=400, samples_per_period=32)
    rng = np.random.default_rng(7)
    certified = 0
    centre = np.array(synchronous_state(p))
    for _ in range(400):
        x0 = centre + rng.uniform(-0.4, 0.4, 4)
        if not no_contact_certain(p, 0.0, x0):
            continue
        certified += 1
        if certified > 12:
            break
        res = run_point(p, settings, x0)
        assert res.ok and res.r.max() < 1.0
    assert certified > 5
    # and a start that does touch is never certified
    assert not no_contact_certain(p, 0.0, (1.5, 0.0, 0.0, 0.0))


def test_no_certificate_without_damping_or_with_a_ramp():
    assert not no_contact_certain(RotorParameters(speed=3.0, zeta=0.0), 0.0, (0, 0, 0, 0))
    assert not no_contact_certain(RotorParameters(speed=3.0, speed_rate=1e-3), 0.0, (0, 0, 0, 0))


def test_settled_on_finds_the_attractor_a_window_lies_on():
    circle = np.stack([np.cos(np.linspace(0, 2 * np.pi, 50, endpoint=False)),
                       np.sin(np.linspace(0, 2 * np.pi, 50, endpoint=False)), np.zeros(50), np.zeros(50)], axis=1)
    point = np.array([[3.0, 0.0, 0.0, 0.0]])
    refs = References.build([Attractor(0, Motion.NO_CONTACT, "period-1", 3, 3, point),
                             Attractor(1, Motion.BOUNCING, "quasi-periodic", 1, 1, circle)], tol=0.01)
    # the gap of the circle's points widens its tolerance: 2·h / scale
    assert refs.tols[1] == pytest.approx(2 * largest_gap(circle) / 1.0)
    assert refs.tols[0] == 0.01
    angle = np.linspace(0.03, 6.0, 20)
    on_circle = np.stack([np.cos(angle), np.sin(angle), np.zeros(20), np.zeros(20)], axis=1)
    assert settled_on(on_circle, refs.points, refs.offsets, refs.scales, refs.tols) == 1
    near_point = point + 0.01
    assert settled_on(near_point, refs.points, refs.offsets, refs.scales, refs.tols) == 0
    assert settled_on(np.vstack([on_circle, near_point]), refs.points, refs.offsets, refs.scales, refs.tols) == -1


def test_largest_gap_of_a_regular_polygon():
    n = 12
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = np.stack([np.cos(a), np.sin(a), 0 * a, 0 * a], axis=1)
    assert largest_gap(pts) == pytest.approx(2 * math.sin(math.pi / n))
    assert largest_gap(pts[:1]) == 0.0


def test_settle_without_references_runs_to_the_end_like_a_full_run():
    p = RotorParameters(speed=3.39, e=0.353, mu=0.1)
    s = SimulationSettings(periods=300, keep=100)
    res = settle(p, s, (0.0, 1.5, 0.0, 0.0), References.build([]))
    full = run_point(p, s, (0.0, 1.5, 0.0, 0.0))
    assert not res.early_stopped and res.periods == 300 and res.response.ok
    # block integration restarts the step controller: not the same bits, the same attractor
    assert res.response.r_max == pytest.approx(full.r_max, rel=1e-3)
    assert res.response.r_min == pytest.approx(full.r_min, rel=1e-3)
