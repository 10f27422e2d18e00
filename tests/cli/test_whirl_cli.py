"""`rotorrub whirl`: the dry-whip families and the existence scan from the command line (docs/dry-whip.md)."""

import json
import math
from pathlib import Path

import pytest

from rotorrub.cli import main
from rotorrub.cli.whirl import parse_scan
from rotorrub.model.machine import load_machine, machine_parameters
from rotorrub.model.parameters import ParameterError

ROOT = Path(__file__).resolve().parents[2]
MATRICES = str(ROOT / "examples" / "overhung-as-matrices.toml")
MACHINE = str(ROOT / "examples" / "machine.toml")


def run_main(capsys, *args):
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def closed_form(speed, R, beta, jp, zeta):
    b = beta + jp * R * speed**2
    r = (b + math.sqrt(b * b + 4 * (1 + beta) * (R * speed) ** 2)) / (2 * (1 + beta))
    return r, -R * speed / r, 2 * zeta * (R * speed / r) / (beta * (1 - 1 / r))


def test_builtin_families_json(capsys):
    code, out, err = run_main(capsys, "whirl", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--json")
    assert code == 0, err
    d = json.loads(out)
    (f,) = d["families"]
    r, w, mu = closed_form(6.9, 1.0, 1.32, 0.143, 0.01)
    assert f["radius"] == pytest.approx(r, rel=1e-12) and f["frequency"] == pytest.approx(w, rel=1e-12)
    assert f["mu_needed"] == pytest.approx(mu, rel=1e-9) and f["mu"] == 0.1 and f["rolls"] is True
    assert d["scales"] is None and "frequency_hz" not in f


def test_builtin_text(capsys):
    code, out, _ = run_main(capsys, "whirl", "--speed", "6.9", "--mu", "0.01")
    assert code == 0
    assert "mu 0.01" in out and "family" in out
    assert out.splitlines()[2].split()[-2] == "no"  # μ_needed 0.0186 > μ = 0.01: cannot roll


def test_machine_in_si(capsys):
    """With a machine: '7632 rpm', and the force ks c (r − 1) in N, r c in µm, the whirl in Hz."""
    code, out, err = run_main(capsys, "whirl", "--machine", MACHINE, "--speed", "7632 rpm", "--json")
    assert code == 0, err
    d = json.loads(out)
    p = machine_parameters(load_machine(MACHINE), speed="7632 rpm")
    r, w, mu = closed_form(p.speed, p.R, p.beta, p.Jp, p.zeta)
    (f,) = d["families"]
    wn = p.speed / (7632 * math.pi / 30)  # Ω̂ = Ω/ωn
    assert f["normal_force_N"] == pytest.approx(9.08e5 * 0.2e-3 * (r - 1), rel=1e-9)
    assert f["radius_um"] == pytest.approx(200.0 * r, rel=1e-9)
    assert f["frequency_hz"] == pytest.approx(w / wn / (2 * math.pi), rel=1e-9)
    assert d["speed_rpm"] == pytest.approx(7632, rel=1e-12)
    code, out, _ = run_main(capsys, "whirl", "--machine", MACHINE, "--speed", "7632 rpm")
    assert code == 0 and "7632.0 rpm" in out and "200 µm" in out


def test_model_speed_with_units(capsys):
    code, out, err = run_main(capsys, "whirl", "--model", MATRICES, "--speed", "6.9 rad/s", "--value", "mu=0.3",
                              "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["speed"] == pytest.approx(6.9) and d["mu"] == 0.3
    r, w, _ = closed_form(6.9, 1.0, 1.32, 0.143, 0.01)
    assert d["families"][0]["radius_um"] == pytest.approx(r * 1e6, rel=1e-10)


def test_scan_from_the_command_line(capsys):
    code, out, err = run_main(capsys, "whirl", "--model", MATRICES, "--scan", "6.9:6.9:1 rad/s", "--from-rest")
    assert code == 0, err
    lines = out.splitlines()
    assert any(line.split()[:2] == ["65.9", "family"] and "backward_" in line for line in lines)
    assert "backward whirl exists and persists at: 65.8901 rpm  (mu 0.1)" in out
    assert "from family 1: 65.8901 rpm (slipping)" in out
    code, out, err = run_main(capsys, "whirl", "--speed", "6.9", "--e", "0.353", "--scan", "6.9:6.9:1", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["summary"]["backward_speeds"] == [6.9] and d["rows"][0]["settled"]


def test_parse_scan():
    assert parse_scan("600:1000:200 rpm") == ["600 rpm", "800 rpm", "1000 rpm"]
    assert parse_scan("0.4:0.8:0.2") == [0.4, 0.6, 0.8]
    assert parse_scan("1:1.25:0.1") == [1.0, 1.1, 1.2]
    for bad in ("1:2", "3:1:1", "1:2:0", "0:2:1", "a:b:c", "1:2:1:3"):
        with pytest.raises(ParameterError, match="scan"):
            parse_scan(bad)


@pytest.mark.parametrize("args,field", [
    (["--scan", "3:1:1"], "scan"),
    (["--speed", "6.9", "--families", "x", "--scan", "6.9:6.9:1"], "families"),
    (["--speed", "6.9", "--families", "1"], "families"),
    (["--speed", "6.9", "--units", "si"], "units"),
    (["--model", MATRICES, "--e", "0.3"], "e"),
    (["--value", "mu=0.3"], "value"),
    (["--speed", "-1"], "speed"),
    (["--machine", MACHINE, "--speed", "50 Hz"], "speed"),
    (["--speed", "800 rpm"], "speed"),
    (["--speed", "6.9", "--scan", "600:800:200 rpm"], "scan"),
    (["--machine", MACHINE, "--speed", "7632 rpm", "--scan", "3:4:1"], "scan"),
    (["--speed", "6.9", "--contact", "1"], "contact"),
    (["--speed", "6.9", "--e", "abc"], "e"),
])
def test_bad_input_is_one_line_exit_2(capsys, args, field):
    code, out, err = run_main(capsys, "whirl", *args)
    assert code == 2 and out == ""
    assert err.startswith(f"Error: {field}") and len(err.strip().splitlines()) == 1 and "Traceback" not in err
