"""Campbell diagrams and the rolling backward-whirl predictor against closed forms (MODEL.md §4)."""

import matplotlib
import numpy as np
import pytest

from rotorrub import RotorParameters, simulate
from rotorrub.analysis.campbell import annular_stiffness, campbell, natural_frequencies, rolling_radius, rolling_whirl
from rotorrub.analysis.spectrum import find_peaks, full_spectrum

JP, BETA = 0.143, 1.32


def test_model_md_values():
    fw, bw = natural_frequencies(6.9, JP)
    assert fw == pytest.approx(1.6084, abs=1e-4) and bw == pytest.approx(0.6217, abs=1e-4)
    fw, bw = natural_frequencies(6.9, JP, 1 + BETA)
    assert fw == pytest.approx(2.0944, abs=1e-4) and bw == pytest.approx(1.1077, abs=1e-4)
    _, bw = natural_frequencies(4.0, JP, 1 + BETA)
    assert bw == pytest.approx(1.2638, abs=1e-4)


@pytest.mark.parametrize("k", [1.0, 1 + BETA, 1.7])
def test_roots_of_the_frequency_equation(k):
    speeds = np.linspace(0.0, 8.0, 33)
    fw, bw = natural_frequencies(speeds, JP, k)
    assert fw.shape == bw.shape == speeds.shape
    # forward root of ω² − JpΩω − k = 0, backward root of ω² + JpΩω − k = 0, both positive
    assert np.allclose(fw**2 - JP * speeds * fw - k, 0.0, atol=1e-12)
    assert np.allclose(bw**2 + JP * speeds * bw - k, 0.0, atol=1e-12)
    assert np.all(bw > 0) and np.all(fw >= bw)
    assert fw[0] == pytest.approx(np.sqrt(k)) and bw[0] == pytest.approx(np.sqrt(k))
    # the gyroscopic split: ω_FW − ω_BW = Jp Ω, ω_FW ω_BW = k
    assert np.allclose(fw - bw, JP * speeds) and np.allclose(fw * bw, k)


def test_campbell_dict_and_annular_contact():
    d = campbell([4.0, 6.9], radius=6.0)
    assert set(d) == {"speeds", "linear", "stiffened", "annular"}
    assert d["speeds"] == [4.0, 6.9]
    assert d["stiffened"]["backward"] == pytest.approx([1.2637729, 1.1077103], abs=1e-6)
    k = 1 + BETA * (1 - 1 / 6.0)
    assert d["annular"]["stiffness"] == pytest.approx(k)
    assert d["annular"]["backward"] == pytest.approx(list(natural_frequencies(np.array([4.0, 6.9]), JP, k)[1]))
    assert annular_stiffness(1.0, BETA) == 1.0 and annular_stiffness(0.5, BETA) == 1.0
    assert annular_stiffness(1e12, BETA) == pytest.approx(1 + BETA)
    with pytest.raises(ValueError, match="speeds"):
        campbell([-1.0])
    with pytest.raises(ValueError, match="radius"):
        campbell([1.0], radius=0.5)


@pytest.mark.parametrize("speed", [3.39, 4.0, 6.9])
def test_rolling_whirl_solves_its_two_conditions(speed):
    p = RotorParameters(speed=speed)
    roll = rolling_whirl(p)
    r, w = roll["radius"], roll["frequency"]
    assert r > 1.0 and w > 0.0
    # rolling: v_rel = R Ω − r ω = 0; natural frequency of the BW mode with k(r) = 1 + β(1 − 1/r)
    assert p.R * speed - r * w == pytest.approx(0.0, abs=1e-12)
    assert w**2 + JP * speed * w - (1 + BETA * (1 - 1 / r)) == pytest.approx(0.0, abs=1e-12)
    assert roll["friction_needed"] == pytest.approx(2 * p.zeta * w / (BETA * (1 - 1 / r)))
    assert roll["exists"]
    # with the slip the ramp law needs to give that friction, (r, ω) move by O(v_min)
    ref = rolling_whirl(p, refine=True)
    assert ref["slip"] == pytest.approx(p.v_min * ref["friction_needed"] / p.mu, rel=1e-9)
    assert p.R * speed - ref["radius"] * ref["frequency"] == pytest.approx(ref["slip"], abs=1e-10)
    assert abs(ref["radius"] - r) < 0.01 and abs(ref["frequency"] - w) < 1e-3
    assert rolling_radius(speed, JP, BETA) == pytest.approx(r)


def test_no_rolling_whirl_without_friction():
    roll = rolling_whirl(RotorParameters(speed=6.9, mu=0.0), refine=True)
    assert not roll["exists"] and roll["radius"] is None
    assert not rolling_whirl(RotorParameters(speed=6.9, mu=0.0))["exists"]


def test_rolling_predictor_against_the_simulated_backward_whirl():
    """Fig. 6 point (ê = 0.353, μ = 0.1, Ω = 6.9): full annular rub, r ≈ 5.8–6.6, BW peak ≈ −1.04."""
    res = simulate(speed=6.9, e=0.353, mu=0.1)
    roll = rolling_whirl(res.params)
    assert res.r_min < roll["radius"] < res.r_max + 0.05
    peak = find_peaks(full_spectrum(res), 1)[0]
    assert peak["frequency"] < 0
    assert abs(-peak["frequency"] - roll["frequency"]) < 0.01  # a third of a bin (0.0345)
    # and below the stiffened BW frequency, which is the limit r → ∞ of k(r)
    assert -peak["frequency"] < natural_frequencies(6.9, JP, 1 + BETA)[1]


def test_campbell_rolling_rows():
    d = campbell([0.0, 4.0, 6.9], rolling=True)
    assert d["rolling"]["radius"][0] is None
    assert d["rolling"]["frequency"][2] == pytest.approx(rolling_whirl(RotorParameters(speed=6.9))["frequency"])


def test_plot_campbell_draws_without_touching_global_state(tmp_path):
    backend = matplotlib.get_backend()
    rc = dict(matplotlib.rcParams)
    from rotorrub.plots.campbell import plot_campbell, save_campbell

    d = campbell(np.arange(0.0, 8.01, 0.5), rolling=True)
    fig = plot_campbell(d, simulated=[{"speed": 6.9, "frequency": -1.04}, {"speed": 6.9, "frequency": 6.9}])
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert any("linear FW" in s for s in labels) and any("stiffened BW" in s for s in labels)
    assert any("1×" in s for s in labels) and any("zero-mean-slip" in s for s in labels)
    path = tmp_path / "campbell.png"
    save_campbell(d, path, simulated=[(6.9, -1.04)])
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert matplotlib.get_backend() == backend
    assert dict(matplotlib.rcParams) == rc
