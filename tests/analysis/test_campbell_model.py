"""Campbell diagrams of any model (analysis/campbell.py): 1× critical speeds against closed forms, log decrement,
real eigenvalues reported, the SI view, and campbell --model's text and figure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.analysis.campbell import (critical_speeds, log_decrement, model_campbell, model_campbell_si,
                                        model_frequencies, model_real_modes)
from rotorrub.model.ndof import from_table

JT, JP, KT = 0.05, 0.02, 2.0e4  # a disc's tilt: transverse and polar inertia [kg m²], stiffness [N m/rad]


def _disc(tmp_path, C=None, G=True, K=KT, M=JT):
    """``M q'' + (C + Ω G) q' + K q = 0`` with ``G = Jp [[0, 1], [−1, 0]]`` (forward = the spin's sense,
    docs/ndof.md §4)."""
    np.savez(tmp_path / "disc.npz", M=M * np.eye(2), C=np.zeros((2, 2)) if C is None else C * np.eye(2),
             G=JP * np.array([[0.0, 1.0], [-1.0, 0.0]]) if G else np.zeros((2, 2)), K=K * np.eye(2))
    table = {"model": {"kind": "matrices", "file": "disc.npz", "speed": "1000 rpm"},
             "contact": [{"dofs": [0, 1], "clearance": "1 mm", "stiffness": "1e5 N/m", "mu": 0.0}]}
    return from_table(table, tmp_path)


def test_forward_and_backward_critical_speeds_of_a_gyroscopic_disc(tmp_path):
    model = _disc(tmp_path)
    T = model.scales.time_s
    # ω = Ω on the frequency equation −Jt ω² ± Jp Ω ω + k = 0
    forward = math.sqrt(KT / (JT - JP)) * T
    backward = math.sqrt(KT / (JT + JP)) * T
    grid = np.linspace(0.0, 3.0 * forward, 13)  # coarse: the grid brackets, Brent finds
    crit = critical_speeds(model, grid)
    assert [c["whirl"] for c in crit] == ["backward", "forward"]
    assert crit[0]["speed"] == pytest.approx(backward, rel=1e-10)
    assert crit[1]["speed"] == pytest.approx(forward, rel=1e-10)
    assert crit[1]["frequency"] == pytest.approx(forward, rel=1e-10)
    # the frequencies themselves: the forward root (Jp Ω + sqrt(Jp² Ω² + 4 Jt k)) / (2 Jt), in model units
    s = 2.0 * forward
    w = (JP * s / T + math.sqrt((JP * s / T) ** 2 + 4.0 * JT * KT)) / (2.0 * JT) * T
    modes = model_frequencies(model, s)
    assert modes[1]["whirl"] == "forward" and modes[1]["frequency"] == pytest.approx(w, rel=1e-12)


def test_no_critical_in_a_range_below_it(tmp_path):
    model = _disc(tmp_path)
    below = math.sqrt(KT / (JT + JP)) * model.scales.time_s
    assert critical_speeds(model, np.linspace(0.0, 0.9 * below, 5)) == []


def test_log_decrement_of_a_damped_mode(tmp_path):
    zeta = 0.05
    c = 2.0 * zeta * math.sqrt(KT * JT)
    model = _disc(tmp_path, C=c, G=False)
    mode = model_frequencies(model, 0.0)[0]
    assert mode["damping_ratio"] == pytest.approx(zeta, rel=1e-12)
    assert mode["log_decrement"] == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=1e-12)
    assert log_decrement(zeta) == pytest.approx(mode["log_decrement"], rel=1e-12)


def test_real_eigenvalues_are_reported_not_dropped(tmp_path):
    zeta = 2.0  # overdamped: λ = ω1 (−ζ ± sqrt(ζ² − 1)), each twice
    wn = math.sqrt(KT / JT)
    model = _disc(tmp_path, C=2.0 * zeta * math.sqrt(KT * JT), G=False)
    T = model.scales.time_s
    assert model_frequencies(model, 0.0) == []
    real = model_real_modes(model, 0.0)
    assert [r["kind"] for r in real] == ["overdamped"] * 4
    expect = sorted([wn * (-zeta + math.sqrt(zeta**2 - 1))] * 2 + [wn * (-zeta - math.sqrt(zeta**2 - 1))] * 2,
                    reverse=True)
    np.testing.assert_allclose([r["rate"] / T for r in real], expect, rtol=1e-9)
    result = model_campbell(model, [0.0, 0.1])
    assert len(result["real"]) == 2 and len(result["real"][1]) == 4


def test_si_view_in_rpm_and_hz(tmp_path):
    model = _disc(tmp_path)
    T = model.scales.time_s
    forward = math.sqrt(KT / (JT - JP))  # rad/s
    result = model_campbell(model, np.linspace(0.0, 2.0 * forward * T, 9))
    si = model_campbell_si(result, model.scales)
    assert si["critical_speeds"][-1]["speed_rpm"] == pytest.approx(forward * 60 / (2 * math.pi), rel=1e-10)
    assert si["critical_speeds"][-1]["frequency_hz"] == pytest.approx(forward / (2 * math.pi), rel=1e-10)
    assert si["frequency_hz"][0][0] == pytest.approx(result["modes"][0][0]["frequency"] / (2 * math.pi * T))


def test_campbell_cli_on_a_model_in_rpm_with_a_figure(tmp_path):
    import subprocess
    import sys

    _disc(tmp_path)
    (tmp_path / "disc.toml").write_text('[model]\nkind = "matrices"\nfile = "disc.npz"\nspeed = "1000 rpm"\n'
                                        '[[contact]]\ndofs = [0, 1]\nclearance = "1 mm"\nstiffness = "1e5 N/m"\n'
                                        'mu = 0.0\n')
    forward_rpm = math.sqrt(KT / (JT - JP)) * 60 / (2 * math.pi)
    fig = tmp_path / "campbell.png"
    out = subprocess.run([sys.executable, "-m", "rotorrub", "campbell", "--model", str(tmp_path / "disc.toml"),
                          "--speeds", "0:12000:500 rpm", "--plot", str(fig)], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert "speed in rpm" in out.stdout and "δ" in out.stdout
    line = next(s for s in out.stdout.splitlines() if "mode 2 forward" in s)
    assert float(line.split()[0]) == pytest.approx(forward_rpm, abs=0.05)
    assert fig.stat().st_size > 1000
    nd = subprocess.run([sys.executable, "-m", "rotorrub", "campbell", "--model", str(tmp_path / "disc.toml"),
                         "--speeds", "0:1:0.5", "--units", "nd"], capture_output=True, text=True, timeout=300)
    assert nd.returncode == 0 and "model units" in nd.stdout


def test_campbell_cli_lists_real_eigenvalues(tmp_path):
    import json
    import subprocess
    import sys

    _disc(tmp_path, C=2.0 * 2.0 * math.sqrt(KT * JT), G=False)  # ζ = 2: no oscillating mode at all
    (tmp_path / "disc.toml").write_text('[model]\nkind = "matrices"\nfile = "disc.npz"\nspeed = "1000 rpm"\n'
                                        '[[contact]]\ndofs = [0, 1]\nclearance = "1 mm"\nstiffness = "1e5 N/m"\n'
                                        'mu = 0.0\n')
    args = [sys.executable, "-m", "rotorrub", "campbell", "--model", str(tmp_path / "disc.toml"), "--speeds",
            "0,1000 rpm"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("overdamped") == 8 and "1/s" in out.stdout
    data = json.loads(subprocess.run([*args, "--json"], capture_output=True, text=True, timeout=300).stdout)
    assert data["modes"] == [[], []] and len(data["real"][0]) == 4 and data["critical_speeds"] == []
    wn = math.sqrt(KT / JT)
    assert data["si"]["real_per_s"][0][0] == pytest.approx(wn * (-2.0 + math.sqrt(3.0)), rel=1e-9)
