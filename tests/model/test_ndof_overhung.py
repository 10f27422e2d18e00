"""The overhung rotor written as a "matrices" N-DOF model gives the built-in's response (issue 15; docs/ndof.md §4).

``examples/overhung-as-matrices.toml`` is docs/model.md's rotor in the disc-centre
plane ``(X, Y) = (φy, −φx)``: M = I, C = 2ζI, G = Jp[[0, 1], [−1, 0]], K = I,
clearance 1, stiffness β, R̂ = 1, unbalance m ê. Its field equals the built-in's
term by term (checked at random states); integrated at Ω = 6.9, ê = 0.353,
μ = 0.1, its trajectory gives the built-in's r range, motion, whirl and
peaks (the same analyses on both), and its own tangent system gives the
built-in's Lyapunov spectrum within the built-in's stated error.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub.analysis.lyapunov import lyapunov_spectrum
from rotorrub.analysis.pipeline import analyse
from rotorrub.model.field import rub_rhs
from rotorrub.model.ndof import from_table
from rotorrub.model.parameters import RotorParameters, SimulationSettings
from rotorrub.solver.driver import integrate
from rotorrub.solver.simulate import Response, sample_times, simulate

from rotorrub.model.ndof import NDofRotor  # noqa: E402
from rotorrub.solver.simulate import prepare  # noqa: E402

prepare(NDofRotor)  # its piecewise fields, registered before the first integration below

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "overhung-as-matrices.toml"
POINT = RotorParameters(speed=6.9, e=0.353, mu=0.1)
SETTINGS = SimulationSettings(periods=600, keep=200)


def _to_builtin(y: np.ndarray) -> np.ndarray:
    """(X, Y, X', Y') → (φx, φy, φx', φy') with X = φy, Y = −φx."""
    return np.stack([-y[:, 1], y[:, 0], -y[:, 3], y[:, 2]], axis=1)


@pytest.fixture(scope="module")
def model():
    return from_table(tomllib.loads(EXAMPLE.read_text(encoding="utf-8")), EXAMPLE.parent)


def test_example_is_the_point(model):
    assert model.speed == pytest.approx(POINT.speed, rel=1e-15)
    assert model.scales.length_m == 1.0 and model.scales.time_s == pytest.approx(1.0, rel=1e-14)
    assert model.n_states == 4


def test_field_equals_builtin_term_by_term(model):
    rng = np.random.default_rng(3)
    p_b, p_n = POINT.pack(), model.pack()
    for _ in range(200):
        yb = rng.normal(size=4) * 1.5
        t = rng.uniform(0.0, 50.0)
        fb = np.zeros(4)
        rub_rhs(t, yb, p_b, fb)
        yn = np.array([yb[1], -yb[0], yb[3], -yb[2]])
        fn = np.zeros(4)
        model.rhs(t, yn, p_n, fn)
        np.testing.assert_allclose([-fn[1], fn[0], -fn[3], fn[2]], fb, rtol=1e-12, atol=1e-12)


@pytest.fixture(scope="module")
def both(model):
    reference = simulate(POINT, SETTINGS)
    spp = SETTINGS.samples_per_period
    first = (SETTINGS.periods - SETTINGS.keep) * spp + 1
    t = sample_times(POINT, first, SETTINGS.keep * spp, spp)
    out = np.zeros((t.size, 4))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(model.rhs, 0.0, model.x0(), t, model.pack(), SETTINGS.rtol, SETTINGS.atol, 0.0,
                             SETTINGS.max_steps, out, stats)
    assert status == 0
    mine = Response(params=POINT, settings=SETTINGS, t=t, y=_to_builtin(out), status="ok", steps=int(stats[0]),
                    rejected=int(stats[1]), evaluations=int(stats[2]), elapsed_s=0.0)
    return reference, mine, out


def test_r_range_motion_and_peaks(both, model):
    reference, mine, raw = both
    a, b = analyse(reference), analyse(mine)
    assert mine.r_min == pytest.approx(reference.r_min, rel=1e-6)
    assert mine.r_max == pytest.approx(reference.r_max, rel=1e-6)
    assert b["motion"] == a["motion"] and b["periodicity"] == a["periodicity"]
    assert b["contact_fraction"] == pytest.approx(a["contact_fraction"], abs=2.0 / raw.shape[0])
    fa = [p["frequency"] for p in a["peaks"][:4]]
    fb = [p["frequency"] for p in b["peaks"][:4]]
    assert fb == pytest.approx(fa, abs=1e-9)
    # the model's own observables: r about the stator, whirl sense from the angular momentum
    obs = model.observe(mine.t, raw)[0]
    np.testing.assert_allclose(obs.r, mine.r, rtol=1e-14)
    assert np.all(obs.normal_force[obs.r <= 1.0] == 0.0)
    np.testing.assert_allclose(obs.normal_force[obs.r > 1.0], POINT.beta * (obs.r[obs.r > 1.0] - 1.0), rtol=1e-12)
    whirl = np.mean(obs.x * obs.vy - obs.y * obs.vx)
    assert np.sign(whirl) == np.sign(a["whirl_speed"])


def _ndof_lyapunov(model, periods_transient: int, periods: int):
    """Lyapunov exponents of ``model`` by its tangent system, one QR a period (endpoint estimate), and ⟨∇·f⟩."""
    n = model.n_states
    p = model.pack()
    T = model.forcing_period
    y = np.concatenate([model.x0(), np.eye(n).ravel(order="F"), [0.0]])
    stats = np.zeros(3, dtype=np.int64)
    out = np.zeros((1, y.size))
    logs = np.zeros(n)
    div = 0.0
    for k in range(periods_transient + periods):
        y[-1] = 0.0
        status, _, _ = integrate(model.tangent_rhs, k * T, y, np.array([(k + 1) * T]), p, 1e-8, 1e-10, 0.0,
                                 10**8, out, stats)
        assert status == 0
        y = out[0].copy()
        W = y[n:n + n * n].reshape(n, n, order="F")
        Q, R = np.linalg.qr(W)
        sign = np.sign(np.diag(R))
        y[n:n + n * n] = (Q * sign).ravel(order="F")
        if k >= periods_transient:
            logs += np.log(np.abs(np.diag(R)))
            div += y[-1]
    return np.sort(logs / (periods * T))[::-1], div / (periods * T)


def test_lyapunov_spectrum_within_error(model):
    ref = lyapunov_spectrum(POINT, SimulationSettings(periods=400, keep=200), estimator="endpoint")
    assert ref.ok
    mine, div = _ndof_lyapunov(model, 200, 200)
    assert div == pytest.approx(ref.divergence_mean, rel=1e-6)
    assert mine.sum() == pytest.approx(div, abs=1e-6)
    # within the built-in's error bars (its frame is aligned differently: a margin of 1e-5)
    tol = ref.error + 1e-5
    assert np.all(np.abs(mine - ref.exponents) <= tol), (mine, ref.exponents, ref.error)


def test_through_simulation_and_lyapunov_of_the_interface(model):
    """The same point through rotorrub's own run_point and lyapunov_spectrum, which take any Model."""
    from rotorrub.solver.simulate import run_point

    res = run_point(model, SETTINGS)
    ref = simulate(POINT, SETTINGS)
    assert res.ok
    assert res.r_min == pytest.approx(ref.r_min, rel=1e-6)
    assert res.r_max == pytest.approx(ref.r_max, rel=1e-6)
    a, b = analyse(res), analyse(ref)
    assert a["motion"] == b["motion"]
    assert a["contacts"][0]["whirl"] == "backward"
    settings = SimulationSettings(periods=400, keep=200)
    mine = lyapunov_spectrum(model, settings, estimator="endpoint")
    builtin = lyapunov_spectrum(POINT, settings, estimator="endpoint")
    assert mine.ok and builtin.ok
    assert np.all(np.abs(mine.exponents - builtin.exponents) <= np.maximum(mine.error, builtin.error))


def test_command_line_run_json():
    import json
    import subprocess

    result = subprocess.run([sys.executable, "-m", "rotorrub", "run", "--model", str(EXAMPLE), "--periods", "600",
                             "--keep", "200", "--json"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    ref = simulate(POINT, SETTINGS)
    (contact,) = out["contacts"]
    assert contact["r_min"] == pytest.approx(ref.r_min, rel=1e-6)  # clearance 1 m: r in m is r̂
    assert contact["r_max"] == pytest.approx(ref.r_max, rel=1e-6)
    assert contact["whirl"] == "backward"


def test_command_line_refuses_a_bad_model_file(tmp_path):
    import shutil
    import subprocess

    shutil.copy(EXAMPLE.with_suffix(".npz"), tmp_path / EXAMPLE.with_suffix(".npz").name)
    text = EXAMPLE.read_text(encoding="utf-8").replace('clearance = "1 m"', 'clearance = "1 kg"')
    bad = tmp_path / "bad.toml"
    bad.write_text(text, encoding="utf-8")
    result = subprocess.run([sys.executable, "-m", "rotorrub", "run", "--model", str(bad)], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 2
    assert "contact[0].clearance" in result.stderr and "Traceback" not in result.stderr
