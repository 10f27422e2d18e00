"""Run-up of any model (``rotorrub runup --model``) through the first critical, against the linear unbalance response.

The fast model is a 2-dof matrices rotor with the first criticals of ROSS's ``rotor_example_with_damping()`` at
node 12 (measured once with ROSS 2.3 through rotorrub's N-DOF model: damped natural frequencies 28.8629 and
29.9155 Hz at 1750 rpm, damping ratios 0.0061045 and 0.0052543, linear unbalance peaks 4984 and 9805 µm for
5e-4 kg·m at 1732 and 1795 rpm): ``M = diag(m_x, m_y)``, ``K = diag(m ω²)``, ``C = diag(2ζ m ω)``, ``G = 0``,
with ``m = u / (2ζ A_peak)``. The unbalance is 2.5e-6 kg·m, so that the orbit stays inside the 79.5 µm clearance:
the rotor is linear and the run-up must follow ``|H(Ω) F|``, computed here from M, C, G, K alone.
"""

import math

import numpy as np
import pytest

from rotorrub.model.files import load_model
from rotorrub.model.parameters import ParameterError, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.transients.model_ramp import critical_speeds, model_ramp, ramp_speeds, si_report

FX, FY, ZX, ZY = 28.862927, 29.915469, 0.0061045, 0.0052543
MX, MY = 5e-4 / (2 * ZX * 4.984182e-3), 5e-4 / (2 * ZY * 9.805416e-3)
U = 2.5e-6  # kg m
RPM = 2 * math.pi / 60


def matrices():
    wx, wy = 2 * math.pi * FX, 2 * math.pi * FY
    return (np.diag([MX, MY]), np.diag([2 * ZX * MX * wx, 2 * ZY * MY * wy]), np.zeros((2, 2)),
            np.diag([MX * wx**2, MY * wy**2]))


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("first-critical")
    M, C, G, K = matrices()
    np.savez(d / "first-critical.npz", M=M, C=C, G=G, K=K)
    (d / "first-critical.toml").write_text(f'''[model]
kind = "matrices"
file = "first-critical.npz"
speed = "500 rpm"

[[contact]]
dofs = [0, 1]
clearance = "79.5 um"
stiffness = "1.1e6 N/m"
mu = 0.0
radius = "9.5 mm"

[[unbalance]]
dofs = [0, 1]
value = "{U} kg*m"
phase = "0 deg"
''')
    return d / "first-critical.toml"


@pytest.fixture(scope="module")
def model(model_file):
    return load_model(model_file)


def linear_semi_major(speed_rad_s):
    """The semi-major axis [m] of the steady orbit: ``(K − Ω²M + iΩ(C + ΩG)) X = Ω² u (1, −i)``, from M, C, G, K."""
    M, C, G, K = matrices()
    out = []
    for w in np.atleast_1d(speed_rad_s):
        X = np.linalg.solve(K - w * w * M + 1j * w * (C + w * G), w * w * U * np.array([1.0, -1.0j]))
        forward, backward = (X[0] - 1j * X[1]) / 2, (X[0] + 1j * X[1]) / 2
        out.append(abs(forward) + abs(backward))
    return np.array(out)


def steady_peak(lo_rpm=1600.0, hi_rpm=2000.0):
    rpm = np.linspace(lo_rpm, hi_rpm, 40001)
    a = linear_semi_major(rpm * RPM)
    k = int(np.argmax(a))
    return rpm[k], a[k]


def test_the_speeds_a_user_types_are_converted_with_the_model_scales(model):
    T = model.scales.time_s
    a, b, r = ramp_speeds(model, "500 rpm", "3000 rpm", "100 rpm/s")
    assert a == 500 * 2 * math.pi / 60 * T
    assert b == pytest.approx(3000 * 2 * math.pi / 60 * T, rel=1e-15)
    assert r == pytest.approx(100 * 2 * math.pi / 60 * T * T, rel=1e-15)
    assert ramp_speeds(model, 0.5, "52 rad/s", 1e-3) == (0.5, pytest.approx(52 * T, rel=1e-15), 1e-3)


@pytest.mark.parametrize("args, field", [
    (("500 kg", "3000 rpm", "100 rpm/s"), "from"),
    (("500 rpm", "3000 rpm", "100 rpm"), "rate"),
    (("500 rpm", "500 rpm", "100 rpm/s"), "to"),
    (("500 rpm", "-3 rpm", "100 rpm/s"), "to"),
    (("500 rpm", "3000 rpm", "0 rpm/s"), "rate"),
    (("500 Hz", "3000 rpm", "1 rpm/s"), "from"),
])
def test_bad_speeds_and_rates_name_the_option(model, args, field):
    with pytest.raises(ParameterError) as err:
        ramp_speeds(model, *args)
    assert err.value.field == field


def test_the_criticals_are_where_the_damped_natural_frequencies_equal_the_speed(model):
    """G = 0, K constant: ω_d = ω_n sqrt(1 − ζ²) at every speed, so the 1× criticals are the ω_d."""
    T = model.scales.time_s
    found = np.array(critical_speeds(model, 1000 * RPM * T, 2500 * RPM * T)) / T / (2 * math.pi)
    expected = [FX * math.sqrt(1 - ZX**2), FY * math.sqrt(1 - ZY**2)]
    np.testing.assert_allclose(found, expected, rtol=1e-8)


def test_a_quasi_static_sweep_follows_the_linear_unbalance_response(model):
    """Runs at fixed speeds around the criticals: r_max of the settled orbit is the orbit's semi-major axis."""
    T, L = model.scales.time_s, model.scales.length_m
    rpm = np.array([1600.0, 1731.7, 1760.0, 1794.9, 1830.0, 2000.0])
    settings = SimulationSettings(periods=1500, keep=20, samples_per_period=256)
    swept = np.array([run_point(model.replace(speed=s * RPM * T), settings).r_max * L for s in rpm])
    np.testing.assert_allclose(swept, linear_semi_major(rpm * RPM), rtol=2e-4)
    assert swept.max() < 79.5e-6  # no contact: the comparison is with the linear rotor


@pytest.fixture(scope="module")
def runups(model):
    out = {}
    for rate in (2.0, 20.0, 100.0, 400.0):  # rpm/s
        a, b, r = ramp_speeds(model, "1400 rpm", "2400 rpm", f"{rate} rpm/s")
        out[rate] = model_ramp(model, a, b, r, lead_in=400)  # the start's free vibration decays (ζω t ≈ 17)
    return out


def test_the_run_up_peak_lags_the_steady_peak_more_and_is_lower_as_the_rate_grows(runups, model):
    w_peak, a_peak = steady_peak()
    assert w_peak == pytest.approx(1795.0, abs=1.0)  # the second critical dominates at the contact
    T, L = model.scales.time_s, model.scales.length_m
    peaks = []
    for rate, up in runups.items():
        assert up.ok and np.all(up.force_max == 0.0)
        p = up.passages()[0]
        peaks.append((p["peak"]["speed"] / T / RPM, p["peak"]["r_max"] * L, p["lag"] / T / RPM))
    speeds, amps, lags = map(np.array, zip(*peaks))
    assert np.all(speeds > w_peak) and np.all(np.diff(speeds) > 0)
    assert np.all(amps < a_peak) and np.all(np.diff(amps) < 0)
    assert np.all(np.diff(lags) > 0)
    # the slowest ramp (2 rpm/s) peaks within a quarter of the half-power width 2ζΩ (18.9 rpm) past the steady
    # peak, and within 5 % of its amplitude
    assert speeds[0] - w_peak < 0.25 * 2 * ZY * w_peak
    assert amps[0] == pytest.approx(a_peak, rel=5e-2)
    print("steady", w_peak, a_peak * 1e6, "ramps", list(zip(runups, speeds, amps * 1e6, lags)))


def test_away_from_the_criticals_the_ramp_is_on_the_steady_response(runups, model):
    """Before the first critical a slow ramp's r_max is the linear semi-major axis (error first order in the rate)."""
    T, L = model.scales.time_s, model.scales.length_m
    errors = []
    for rate in (2.0, 20.0):
        up = runups[rate]
        sel = up.speed / T / RPM < 1600.0
        steady = linear_semi_major(up.speed[sel] / T)
        errors.append(float(np.max(np.abs(up.r_max[0][sel] * L - steady) / steady)))
    assert errors[0] < 5e-3
    assert errors[1] > errors[0]


def test_a_coast_down_peaks_below_the_critical(model):
    w_peak, a_peak = steady_peak()
    a, b, r = ramp_speeds(model, "2200 rpm", "1400 rpm", "100 rpm/s")
    down = model_ramp(model, a, b, r, lead_in=100)
    T, L = model.scales.time_s, model.scales.length_m
    assert down.rate < 0 and down.direction == "coast-down" and np.all(np.diff(down.speed) < 0)
    p = down.passages()[0]
    assert p["peak"]["speed"] / T / RPM < w_peak and p["peak"]["r_max"] * L < a_peak
    assert p["lag"] < 0 and p["critical"] / T / RPM == pytest.approx(1794.9, abs=0.1)


def test_the_si_report_and_the_spectrogram_line_at_1x(runups, model):
    up = runups[100.0]
    si = si_report(up)
    assert si["speed_from_rpm"] == pytest.approx(1400.0, rel=1e-12) and si["rate_rpm_s"] == pytest.approx(100.0)
    assert len(si["speed_rpm"]) == up.speed.size == len(si["contacts"][0]["r_max_um"])
    np.testing.assert_allclose(si["criticals_rpm"], [1731.74, 1794.90], atol=0.01)
    from rotorrub.transients.ramp_run import _spectrogram_lines

    lines = _spectrogram_lines(up)[0]
    rpm, hz = np.array(lines["speed_rpm"]), np.array(lines["peak_hz"])
    far = rpm < 1650  # before the criticals the unbalance line is the strongest: f = rpm / 60
    bin_hz = 2 * (3 * 2400 / 60) / 800
    assert far.sum() >= 3 and np.all(np.abs(hz[far] - rpm[far] / 60) < bin_hz)


def test_the_store_round_trip_and_its_checksums(runups, tmp_path):
    from rotorrub.transients.ramp_store import load_ramp, save_model_ramp, verify_ramp

    up = runups[400.0]
    path = save_model_ramp(up, tmp_path / "up.zarr", {"digest": "x"})
    back = load_ramp(path)
    for name in ("t", "y", "speed", "r_max", "r_min", "force_max", "motion"):
        assert np.array_equal(getattr(back, name), getattr(up, name)), name
    assert np.array_equal(back.whirl(0), up.whirl(0))
    assert back.passages() == up.passages() and back.criticals == up.criticals
    assert si_report(back) == si_report(up)
    import xarray as xr

    assert np.allclose(xr.open_zarr(path)["speed_rpm"].values, si_report(up)["speed_rpm"], rtol=1e-14)
    chunk = next(p for p in (path / "r_max").rglob("*") if p.is_file() and not p.name.startswith(".")
                 and p.name != "zarr.json")
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk.write_bytes(bytes(data))
    assert not verify_ramp(path).ok
    with pytest.raises(ParameterError, match="damaged"):
        load_ramp(path)


def test_a_python_model_without_a_speed_rate_is_refused_naming_it():
    from pathlib import Path

    jeffcott = load_model(Path(__file__).resolve().parents[2] / "examples" / "jeffcott.toml")
    with pytest.raises(ParameterError, match="speed_rate") as err:
        model_ramp(jeffcott, 0.5, 2.0, 0.002, lead_in=0)
    assert err.value.field == "model"


def test_bearings_that_follow_the_speed_follow_it_along_the_ramp():
    """The three-node rotor of tests/model/test_ndof_speed.py (a bearing stiffer and less damped as it spins, its
    K(Ω), C(Ω) table in the record): a slow ramp 40 → 110 rad/s (below its onset of instability, ≈ 115 rad/s) is
    on the steady unbalance response of the model whose bearings follow the speed, not on the frozen one's."""
    from tests.model.test_ndof_speed import FILE, _full, _tables

    from rotorrub.model.ndof import ContactSpec, build
    from rotorrub.model.ndof_specs import UnbalanceSpec

    def rotor(bearings):
        M, C, G, K, Kb = _full(FILE)
        return build(M, C, G, K, [ContactSpec(dofs=(4, 5), clearance=1e-4, stiffness=1e6)],
                     [UnbalanceSpec((4, 5), 1e-7)], speed=FILE, K_basis=Kb, warn_stiff=False,
                     speed_tables=_tables(), bearings=bearings)

    def semi_major(model, speeds):
        out = []
        for s in speeds:
            X = model.replace(speed=s).unbalance_response((4, 5))
            out.append(abs((X[0] - 1j * X[1]) / 2) + abs((X[0] + 1j * X[1]) / 2))
        return np.array(out)

    follow, frozen = rotor("follow"), rotor("frozen")
    T, L = follow.scales.time_s, follow.scales.length_m
    up = model_ramp(follow, 40 * T, 110 * T, 2 * T * T, lead_in=400)
    assert up.ok and np.all(up.force_max == 0.0)
    r = up.r_max[0] * L
    err_follow = np.max(np.abs(r - semi_major(follow, up.speed)) / semi_major(follow, up.speed))
    err_frozen = np.max(np.abs(r - semi_major(frozen, up.speed)) / semi_major(frozen, up.speed))
    assert err_follow < 1.5e-2 < 5e-2 < err_frozen  # measured: 0.8 % and 7.8 %
