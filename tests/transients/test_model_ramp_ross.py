"""``runup --model`` through the first critical of ROSS's ``rotor_example_with_damping()`` (node 12; needs ROSS).

The unbalance of examples/ross-rub-node12.toml scaled by 0.005 (2.5e-6 kg·m) keeps the orbit inside the 79.5 µm
clearance, so the run-up is compared with the linear response of the full 204-dof model, ``|H(Ω) F|`` solved
from its ``M, C, G, K`` (ROSS's matrices, not the reduced model that the run-up integrates).
"""

import math
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ross

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ross-rub-node12.toml"
RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def model():
    import importlib.util

    if importlib.util.find_spec("ross") is None:  # not imported here: the model's loader imports it safely
        pytest.skip("needs ROSS (the ross extra)")
    from rotorrub.model.files import load_model

    return load_model(EXAMPLE).replace(unbalance=0.005)


def full_semi_major(model, rpm):
    """The semi-major axis [m] at node 12 of the full model's steady orbit (5e-4 kg·m × 0.005 at node 12, phase 0)."""
    M, C, G, K = model.full
    ix, iy = model.contact_dofs[0]
    out = []
    for w in np.asarray(rpm) * RPM:
        F = np.zeros(M.shape[0], dtype=complex)
        F[ix], F[iy] = w * w * 2.5e-6, -1j * w * w * 2.5e-6
        X = np.linalg.solve(K - w * w * M + 1j * w * (C + w * G), F)
        out.append(abs((X[ix] - 1j * X[iy]) / 2) + abs((X[ix] + 1j * X[iy]) / 2))
    return np.array(out)


def test_the_run_up_of_the_ross_rotor_lags_its_first_critical_more_as_the_rate_grows(model):
    from rotorrub.transients.model_ramp import model_ramp, ramp_speeds

    rpm = np.linspace(1700.0, 1850.0, 1501)
    steady = full_semi_major(model, rpm)
    k = int(np.argmax(steady))
    w_peak, a_peak = rpm[k], steady[k]
    assert 79.5e-6 > a_peak > 40e-6  # linear: no contact at the steady peak
    T, L = model.scales.time_s, model.scales.length_m
    peaks = []
    for rate in ("20 rpm/s", "100 rpm/s"):
        up = model_ramp(model, *ramp_speeds(model, "1400 rpm", "2200 rpm", rate), lead_in=400)
        assert up.ok and np.all(up.force_max == 0.0)
        # the criticals: the full model's two linear peaks (1732, 1795 rpm) within 1 rpm
        np.testing.assert_allclose(np.array(up.criticals) / T / RPM, [1732.0, 1795.0], atol=1.0)
        p = up.passages()[0]
        peaks.append((p["peak"]["speed"] / T / RPM, p["peak"]["r_max"] * L))
    (s1, a1), (s2, a2) = peaks
    print("ROSS steady", w_peak, a_peak * 1e6, "run-ups", peaks)
    assert w_peak < s1 < s2 and a_peak > a1 > a2
    # the quasi-static sweep: runs at fixed speeds settle on the full model's steady orbit (9 modes kept; measured
    # 8.439, 49.023, 4.328 µm against 8.442, 49.036, 4.327)
    from rotorrub.model.parameters import SimulationSettings
    from rotorrub.solver.simulate import run_point

    fixed = np.array([1700.0, 1795.0, 1900.0])
    settings = SimulationSettings(periods=1500, keep=10, samples_per_period=128)
    swept = np.array([run_point(model.replace(speed=f"{s} rpm"), settings).r_max * L for s in fixed])
    print("ROSS fixed speeds", fixed, swept * 1e6, full_semi_major(model, fixed) * 1e6)
    np.testing.assert_allclose(swept, full_semi_major(model, fixed), rtol=2e-3)
