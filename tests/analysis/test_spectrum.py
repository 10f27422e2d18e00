"""Spectra: sign convention, normalisation, sub-bin peak location (rotorrub.analysis.spectrum)."""

from types import SimpleNamespace

import numpy as np
import pytest

from rotorrub import simulate
from rotorrub.analysis.spectrum import coordinate_spectrum, dtft_magnitude, find_peaks, full_spectrum, signal_spectrum

SPEED = 6.9
PERIODS, PER_PERIOD = 200, 64  # the paper's kept window, bins 2π/(200 T) = 0.0345 wide


def _grid(speed=SPEED, periods=PERIODS, per_period=PER_PERIOD):
    period = 2 * np.pi / speed
    return np.arange(1, periods * per_period + 1) * period / per_period


def _fake_response(t, z):
    """A Response stand-in whose disc centre moves as ``Z = φy − iφx = z`` (MODEL.md §3)."""
    y = np.zeros((t.size, 4))
    y[:, 0] = -z.imag
    y[:, 1] = z.real
    return SimpleNamespace(t=t, y=y)


@pytest.mark.parametrize("offset", [0.0, 0.1, 0.25, 0.37, 0.5, 0.77])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_complex_tone_off_bin_located_to_1e_3(offset, sign):
    t = _grid()
    df = 2 * np.pi / (t[-1] - t[0] + t[1] - t[0])
    f = sign * (1.1 + offset * df)  # a backward or forward component between bins
    z = 0.7 * np.exp(1j * (f * t + 0.3)) + 0.2 * np.exp(1j * SPEED * t)
    peaks = find_peaks(signal_spectrum(t, z), n=4)
    assert abs(peaks[0]["frequency"] - f) < 1e-3
    assert abs(peaks[0]["frequency"] - f) < 1e-5  # far better than the requirement for a clean tone
    assert peaks[0]["amplitude"] == pytest.approx(0.7, rel=1e-4)
    assert peaks[1]["frequency"] == pytest.approx(SPEED, abs=1e-6)
    assert peaks[1]["amplitude"] == pytest.approx(0.2, rel=1e-4)


def test_forward_whirl_is_positive_backward_negative():
    t = _grid()
    forward = _fake_response(t, 0.5 * np.exp(1j * SPEED * t))  # with the spin: unbalance response
    backward = _fake_response(t, 0.5 * np.exp(-1j * 1.1 * t))
    assert find_peaks(full_spectrum(forward), 1)[0]["frequency"] == pytest.approx(SPEED, abs=1e-9)
    assert find_peaks(full_spectrum(backward), 1)[0]["frequency"] == pytest.approx(-1.1, abs=1e-6)
    # the forward orbit, written out: X = φy = cos, Y = −φx = sin (counter-clockwise, with θ)
    y = forward.y
    assert np.allclose(y[:, 1], 0.5 * np.cos(SPEED * t)) and np.allclose(-y[:, 0], 0.5 * np.sin(SPEED * t))


def test_single_tone_gives_a_single_peak():
    """Window leakage of an off-bin tone is not reported as components."""
    t = _grid()
    z = np.exp(1j * 1.1037 * t)
    peaks = find_peaks(signal_spectrum(t, z), n=8)
    assert len(peaks) == 1


def test_coordinate_spectrum_one_sided_amplitude():
    t = _grid()
    df = 2 * np.pi / (t[-1] - t[0] + t[1] - t[0])
    f = 1.1 + 0.3 * df
    x = 0.4 * np.cos(f * t + 1.0) + 0.1 * np.cos(SPEED * t)
    resp = SimpleNamespace(t=t, y=np.column_stack([x, np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)]))
    spec = coordinate_spectrum(resp, "phi_x")
    assert spec.one_sided and np.all(spec.frequency >= 0)
    peaks = find_peaks(spec, 2)
    assert peaks[0]["frequency"] == pytest.approx(f, abs=1e-4)
    assert peaks[0]["amplitude"] == pytest.approx(0.4, rel=1e-3)
    assert peaks[1]["frequency"] == pytest.approx(SPEED, abs=1e-5)
    assert peaks[1]["amplitude"] == pytest.approx(0.1, rel=1e-3)


def test_bin_value_of_on_bin_tone_and_parseval_like_normalisation():
    t = _grid()
    spec = signal_spectrum(t, 0.3 * np.exp(1j * SPEED * t), window="boxcar")
    k = int(np.argmax(spec.amplitude))
    assert spec.frequency[k] == pytest.approx(SPEED, abs=1e-9)
    assert spec.amplitude[k] == pytest.approx(0.3, rel=1e-12)
    assert spec.resolution == pytest.approx(SPEED / PERIODS, rel=1e-12)


def test_unbalance_response_peak_matches_closed_form():
    """No contact at Ω = 3.0: one peak at +Ω, |Z| = m e Ω² / |1 − (1 − Jp)Ω² + 2iζΩ| (MODEL.md §4)."""
    res = simulate(speed=3.0, e=0.494)  # 800 periods of transient: the free vibration has decayed
    m, e, jp, zeta, om = 0.9285, 0.494, 0.143, 0.01, 3.0
    expected = m * e * om**2 / abs(1 - (1 - jp) * om**2 + 2j * zeta * om)
    peaks = find_peaks(full_spectrum(res), 8)
    assert peaks[0]["frequency"] == pytest.approx(3.0, abs=1e-6)
    assert peaks[0]["amplitude"] == pytest.approx(expected, abs=1e-4)
    assert all(p["amplitude"] < 1e-3 * peaks[0]["amplitude"] for p in peaks[1:])


def test_bad_arguments():
    t = _grid(periods=2)
    with pytest.raises(ValueError, match="window"):
        signal_spectrum(t, np.exp(1j * t), window="kaiser")
    with pytest.raises(ValueError, match="coordinate"):
        coordinate_spectrum(_fake_response(t, np.exp(1j * t)), "phi_z")
    with pytest.raises(ValueError, match="n:"):
        find_peaks(signal_spectrum(t, np.exp(1j * t)), n=0)


@pytest.mark.parametrize("n", [1, 63, 64, 65, 12800, 12831])
def test_dtft_magnitude_equals_the_direct_sum(n):
    """The blocked DTFT of the peak refinement against the plain sum of w·s·e^{−iωτ} (NumPy, one exp per sample)."""
    rng = np.random.default_rng(n)
    z = rng.normal(size=n) + 1j * rng.normal(size=n)
    dt = 2.0 * np.pi / 6.9 / 64
    tau = np.arange(n) * dt
    for omega in (0.0, -1.0402, 6.9, 37.3, *rng.uniform(-60.0, 60.0, 5)):
        direct = abs(np.sum(z * np.exp(-1j * omega * tau)))
        assert abs(dtft_magnitude(z, dt, omega) - direct) <= 1e-13 * np.abs(z).sum()
