"""Backward whirl as a periodic orbit of the rotating frame, against independent computations."""

import numpy as np
import pytest

from rotorrub.analysis.lyapunov import lyapunov_spectrum
from rotorrub.analysis.motion import classify_motion
from rotorrub.continuation import continue_branch
from rotorrub.continuation.frame import to_fixed
from rotorrub.continuation.orbits import continue_from_hopf
from rotorrub.model.parameters import RotorParameters, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.vocabulary import Motion

PARAMS = RotorParameters(speed=6.9, e=0.353, mu=0.1)  # the paper's Fig. 6c point: full annular backward whirl


@pytest.fixture(scope="module")
def bw_branch():
    return continue_branch(PARAMS, start="orbit", vary="speed", to=1.0, max_points=400)


def test_the_run_from_rest_lands_on_a_periodic_orbit_of_the_rotating_frame(bw_branch):
    start = bw_branch.points[0]
    assert bw_branch.kind == "periodic_orbit" and start.value == 6.9
    assert start.motion is Motion.FULL_RUB_BACKWARD and start.stable
    # one multiplier is the trivial 1 of an autonomous field
    assert abs(start.multipliers[-1] - 1.0) < 1e-6
    assert max(abs(m) for m in start.multipliers[:-1]) < 1.0
    # the fixed-frame whirl: Ω − 2π/T backward, as the FFT of the fixed-frame run shows (≈ −1.04)
    assert start.whirl_speed == pytest.approx(6.9 - 2 * np.pi / start.period, rel=1e-12)
    assert start.frequencies[0] == pytest.approx(start.whirl_speed, rel=1e-9)


def test_floquet_exponents_equal_the_lyapunov_spectrum_of_the_same_attractor(bw_branch):
    start = bw_branch.points[0]
    lyap = lyapunov_spectrum(PARAMS, SimulationSettings())
    assert lyap.ok
    tol = np.maximum(3 * lyap.error, 2e-3)
    assert np.all(np.abs(np.array(start.exponents) - lyap.exponents) <= tol), (start.exponents, lyap.exponents, lyap.error)


@pytest.mark.parametrize("index", [0, 40, 120])
def test_a_branch_point_has_the_radii_of_a_long_simulation_started_on_it(bw_branch, index):
    p = bw_branch.points[index]
    params = PARAMS.replace(speed=p.value)
    y0 = to_fixed(0.0, np.array(p.state), p.value)
    res = run_point(params, SimulationSettings(periods=300, keep=250, rtol=1e-10, atol=1e-12, x0=tuple(y0)))
    assert res.ok
    assert abs(res.r_min - p.r_min) < 2e-6 * p.r_min and abs(res.r_max - p.r_max) < 2e-6 * p.r_max
    assert classify_motion(res)["motion"] == p.motion.label


STUDY = """
[study]
name = "bw_lower_end"
description = "continue-down sweep from rest at 8, where does it leave full annular rub"

[parameters]
e = 0.353
mu = 0.1

[grid]
speed = { start = 8.0, stop = 1.2, step = -0.05 }

[initial]
strategy = "continue-down"
along = "speed"

[analysis]
motion = true
spectrum = false
"""


def test_lower_end_of_the_stable_backward_whirl_agrees_with_a_continued_down_sweep(bw_branch, tmp_path):
    """The branch leaves full annular rub by grazing (r_min → 1); the study's continue-down sweep leaves it there too."""
    from rotorrub.study import load_study, run_study

    grazing = bw_branch.special_of("grazing")
    assert grazing, bw_branch.special
    lower = grazing[0].value
    full = [p for p in bw_branch.points if p.motion is Motion.FULL_RUB_BACKWARD and p.stable]
    assert min(p.value for p in full) == pytest.approx(lower, abs=0.02)
    path = tmp_path / "down.toml"
    path.write_text(STUDY)
    ds = run_study(load_study(path), tmp_path / "down.zarr", workers=1, progress=False).load()
    backward = int(Motion.FULL_RUB_BACKWARD)
    motion, speed = ds["motion"].values, ds["speed"].values
    assert motion[0] == backward  # from rest at Ω = 8 the run lands on the backward whirl
    left = next(float(s) for s, m in zip(speed, motion) if m != backward)
    assert np.all(motion[speed > left + 1e-9] == backward)
    step = 0.05
    assert left < lower <= left + step + 1e-9


def test_orbit_start_on_a_synchronous_attractor_is_reported_not_raised():
    b = continue_branch(RotorParameters(speed=3.0, e=0.494, mu=0.1), start="orbit", vary="speed", to=4.0)
    assert b.status == "failed" and "synchronous" in b.reason and not b.points


def test_the_orbit_branch_born_at_a_hopf_point():
    """Near the Hopf point the orbit's nontrivial multipliers are 1 (the critical mode) and exp(T λ) of the others."""
    sync = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=0.0), vary="mu", to=0.2, max_points=300)
    hopf = sync.special_of("hopf")[0]
    orbits = continue_from_hopf(sync, hopf, to=0.2, max_points=60)
    assert orbits.status == "ok" and orbits.kind == "periodic_orbit"
    first = orbits.points[0]
    again = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=hopf.value), vary="mu", to=0.2, max_points=3)
    eig = np.array(again.points[0].eigenvalues)
    critical = np.argmin(np.abs(eig.real))
    omega = abs(eig[critical].imag)
    assert abs(first.value - hopf.value) < 1e-3
    assert first.period == pytest.approx(2 * np.pi / omega, rel=1e-2)
    others = [lam for lam in eig if abs(lam.imag) != omega or abs(lam.real) > 1e-6]
    expected = sorted(np.abs(np.exp(np.array(others) * first.period)))
    got = sorted(np.abs(np.array(first.multipliers[:-1])))
    np.testing.assert_allclose(got, sorted([1.0] + expected), atol=1e-2)
    # a supercritical Hopf: small stable orbits on the unstable side of the equilibrium, which then graze
    assert first.stable and orbits.special_of("grazing")
    sim = run_point(RotorParameters(speed=1.2, e=0.494, mu=orbits.points[3].value),
                    SimulationSettings(periods=400, keep=300, rtol=1e-10, atol=1e-12,
                                       x0=tuple(to_fixed(0.0, np.array(orbits.points[3].state), 1.2))))
    assert abs(sim.r_max - orbits.points[3].r_max) < 1e-5 and abs(sim.r_min - orbits.points[3].r_min) < 1e-5


@pytest.mark.parametrize(
    "before, after, event",
    [
        ((-0.9, 0.5, 0.3), (-1.1, 0.5, 0.3), "period_doubling"),
        ((0.9 * np.exp(0.7j), 0.9 * np.exp(-0.7j), 0.3), (1.1 * np.exp(0.7j), 1.1 * np.exp(-0.7j), 0.3), "neimark_sacker"),
    ],
)
def test_floquet_test_functions_change_sign_at_their_bifurcation_only(before, after, event):
    from rotorrub.continuation.orbits import Shooting, orbit_problem
    from rotorrub.continuation.problem import ParameterLens

    lens = ParameterLens(PARAMS, "speed")
    problem = orbit_problem(lens, Shooting(lens))
    tangent = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])

    def info(rho):
        rho = np.array(rho, dtype=complex)
        return {"ok": True, "nontrivial": rho, "r_min": 2.0}

    a, b = problem.tests(info(before), tangent), problem.tests(info(after), tangent)
    changed = {name for name in a if np.sign(a[name]) != np.sign(b[name])}
    assert changed == {event}
    on_circle = np.array(after, dtype=complex) / np.abs(after)  # the multipliers moved onto the unit circle
    assert problem.confirm(event, info(on_circle))
    assert not problem.confirm(event, info((0.5, 0.4, 0.3)))
