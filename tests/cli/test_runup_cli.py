"""`rotorrub runup` as a user calls it, and `rotorrub run` refusing to summarise a ramp as a steady point."""

import json
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_runup_json_has_one_entry_per_revolution(tmp_path):
    png = tmp_path / "ramp.png"
    out = rotorrub("runup", "--from", "2.5", "--to", "3.0", "--rate", "0.01", "--e", "0.353", "--lead-in", "20",
                   "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    n = len(report["speed"])
    assert n == 21  # floor((3² − 2.5²) / (2·0.01) / 2π)
    assert len(report["r_max"]) == len(report["r_min"]) == len(report["motion"]) == n
    assert all(a < b for a, b in zip(report["speed"], report["speed"][1:]))
    assert set(report["motion"]) <= {"no_contact", "bouncing", "full_rub_forward", "full_rub_backward"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_coast_down_summary():
    out = rotorrub("runup", "--from", "3.0", "--to", "2.5", "--rate", "0.02", "--lead-in", "0")
    assert out.returncode == 0, out.stderr
    assert "coast-down" in out.stdout


@pytest.mark.parametrize("args, field", [
    (["--from", "3", "--to", "2", "--rate", "0"], "rate:"),
    (["--from", "3", "--to", "3", "--rate", "0.1"], "to:"),
    (["--from", "x", "--to", "3", "--rate", "0.1"], "from:"),
    (["--from", "2", "--to", "3", "--rate", "0.1", "--lead-in", "-3"], "lead_in:"),
    (["--from", "2", "--to", "3", "--rate", "0.1", "--mu", "-1"], "mu:"),
])
def test_bad_input_exits_2_naming_the_field(args, field):
    out = rotorrub("runup", *args)
    assert out.returncode == 2, out.stderr
    assert field in out.stderr
    assert "Traceback" not in out.stderr


def test_run_refuses_a_ramp_and_points_to_runup():
    out = rotorrub("run", "--speed", "3", "--speed-rate", "0.01")
    assert out.returncode == 2
    assert "speed_rate:" in out.stderr and "rotorrub runup" in out.stderr
    assert "Traceback" not in out.stderr


# ---------------------------------------------------------------- runup --model (any model; docs/transients.md)

from pathlib import Path  # noqa: E402

from tests.transients.test_model_ramp import U, matrices  # noqa: E402  the 2-dof rotor with the ROSS example's criticals

import numpy as np  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def first_critical(tmp_path_factory):
    d = tmp_path_factory.mktemp("model")
    M, C, G, K = matrices()
    np.savez(d / "m.npz", M=M, C=C, G=G, K=K)
    (d / "m.toml").write_text(f'''[model]
kind = "matrices"
file = "m.npz"

[[contact]]
dofs = [0, 1]
clearance = "79.5 um"
stiffness = "1.1e6 N/m"
mu = 0.0
radius = "9.5 mm"

[[unbalance]]
dofs = [0, 1]
value = "{U} kg*m"
''')
    return str(d / "m.toml")


def test_runup_model_in_rpm_um_and_hz_with_store_and_figure(first_critical, tmp_path):
    png, store = tmp_path / "up.png", tmp_path / "up.zarr"
    out = rotorrub("runup", "--model", first_critical, "--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm/s",
                   "--lead-in", "400", "--json", "--plot", str(png), "--out", str(store))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    si = report["si"]
    assert si["rate_rpm_s"] == pytest.approx(100.0) and si["speed_rpm"][0] == pytest.approx(1400 + 100 * 60 / 1400 / 2, abs=0.05)  # mid first revolution
    np.testing.assert_allclose(si["criticals_rpm"], [1731.74, 1794.90], atol=0.01)
    p = si["contacts"][0]["passage"]
    assert p["critical_rpm"] == pytest.approx(1794.9, abs=0.1) and 40 < p["lag_rpm"] < 70  # 53.9 rpm (measured)
    assert p["peak_um"] < 49.2  # below the steady peak (test_model_ramp: 49.21 µm at 1794.96 rpm)
    assert len(si["spectrogram"][0]["peak_hz"]) == len(si["spectrogram"][0]["speed_rpm"]) > 5
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = rotorrub("plot", str(store), "--kind", "spectrogram", "--out", str(tmp_path / "again.png"))
    assert again.returncode == 0, again.stderr
    text = rotorrub("runup", "--model", first_critical, "--from", "1400 rpm", "--to", "2400 rpm", "--rate",
                    "100 rpm/s", "--lead-in", "400")
    assert text.returncode == 0, text.stderr
    assert "criticals     1731.7, 1794.9 rpm (linear, 1×)" in text.stdout
    assert "largest r 27.88 µm at 1848.8 rpm (+53.9 rpm from the critical at 1794.9 rpm)" in text.stdout
    nd = rotorrub("runup", "--model", first_critical, "--from", "1400 rpm", "--to", "2400 rpm", "--rate",
                  "100 rpm/s", "--units", "nd")
    assert nd.returncode == 0 and "rpm" not in nd.stdout and "(model units)" in nd.stdout


@pytest.mark.parametrize("args, field", [
    (["--from", "1400 kg", "--to", "2400 rpm", "--rate", "100 rpm/s"], "from:"),
    (["--from", "1400 rpm", "--to", "1400 rpm", "--rate", "100 rpm/s"], "to:"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm"], "rate:"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "-5 rpm/s"], "rate:"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm/s", "--e", "0.3"], "e:"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm/s", "--lead-in", "x"], "lead_in:"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm/s", "--value", "mu=-1"], "mu"),
    (["--from", "1400 rpm", "--to", "2400 rpm", "--rate", "100 rpm/s", "--units", "si", "--machine",
      str(EXAMPLES / "machine.toml")], "machine:"),
])
def test_runup_model_bad_input_exits_2_with_one_line_naming_the_option(first_critical, args, field):
    out = rotorrub("runup", "--model", first_critical, *args)
    assert out.returncode == 2, out.stderr
    assert field in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_run_model_with_a_speed_rate_is_the_ramp_over_its_periods(first_critical):
    """``run --model --value speed_rate=...``: 300 revolutions from 1500 rpm at 100 rpm/s end at
    sqrt(Ω0² + 2Ω̇·2π·300) = 2418.7 rpm, with the passage `runup --model` reports."""
    out = rotorrub("run", "--model", first_critical, "--speed", "1500 rpm", "--value", "speed_rate=100 rpm/s",
                   "--periods", "300", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    w0, rate = 1500 * np.pi / 30, 100 * np.pi / 30
    end = np.sqrt(w0**2 + 2 * rate * 2 * np.pi * 300) * 30 / np.pi
    assert report["si"]["speed_to_rpm"] == pytest.approx(end, rel=1e-9)
    assert len(report["speed"]) == 300
    assert report["si"]["contacts"][0]["passage"]["critical_rpm"] == pytest.approx(1794.9, abs=0.1)


def test_run_model_with_a_speed_rate_refuses_the_steady_point_analyses(first_critical):
    out = rotorrub("run", "--model", first_critical, "--speed", "1500 rpm", "--value", "speed_rate=100 rpm/s",
                   "--periods", "30", "--lyapunov")
    assert out.returncode == 2 and out.stderr.startswith("Error: lyapunov:") and "Traceback" not in out.stderr
