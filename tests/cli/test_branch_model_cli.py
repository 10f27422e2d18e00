"""`branch --model` with --from and --plot, and `run --x0 dry-whip` (docs/continuation.md §5, docs/dry-whip.md)."""

import json
from pathlib import Path

import numpy as np
import pytest

from rotorrub.cli import main

ROOT = Path(__file__).resolve().parents[2]
MATRICES = str(ROOT / "examples" / "overhung-as-matrices.toml")


def run_main(capsys, *args):
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.mark.parametrize("args, field", [
    (("--from", "synchronous"), "from"),
    (("--from", "hopf"), "from"),
    (("--from", "dry-whip", "--to", "7", "--plot", "x.png"), "plot"),
    (("--from", "dry-whip"), "to"),
    (("--from", "dry-whip", "--to", "7", "--vary", "mu"), "vary"),
    (("--from", "dry-whip", "--x0", "0,0,0,0", "--to", "7"), "x0"),
    (("--from", "dry-whip:9", "--to", "7"), "from"),
])
def test_model_branch_refuses_what_it_does_not_support(capsys, tmp_path, args, field):
    code, out, err = run_main(capsys, "branch", "--model", MATRICES, *[str(tmp_path / a) if a.endswith(".png") else a
                                                                       for a in args])
    assert code == 2, (out, err)
    assert f"{field}:" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_model_branch_plot(capsys, tmp_path):
    png = tmp_path / "b.png"
    code, out, err = run_main(capsys, "branch", "--model", MATRICES, "--speed", "0.5", "--to", "0.6",
                              "--max-points", "20", "--plot", str(png))
    assert code in (0, None), err
    assert png.stat().st_size > 10_000 and f"figure           {png}" in out


def test_run_model_from_the_dry_whip_seed_lands_on_the_backward_whirl(capsys):
    """The matrices form of the overhung rotor at Ω = 6.9: the built-in's known backward whirl (r 5.83–6.64)."""
    code, out, err = run_main(capsys, "run", "--model", MATRICES, "--x0", "dry-whip", "--json")
    contact = json.loads(out)["contacts"][0]
    assert contact["motion"] == "full_rub_backward"
    assert contact["r_min"] == pytest.approx(5.828, abs=2e-3) and contact["r_max"] == pytest.approx(6.637, abs=2e-3)
    code, out, err = run_main(capsys, "run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--x0", "dry-whip",
                              "--json")
    builtin = json.loads(out)
    assert builtin["motion"] == "full_rub_backward"
    assert builtin["r_min"] == pytest.approx(5.828, abs=2e-3) and builtin["r_max"] == pytest.approx(6.637, abs=2e-3)


def test_run_x0_dry_whip_family_out_of_range(capsys):
    code, out, err = run_main(capsys, "run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--x0", "dry-whip:5")
    assert code == 2 and err.startswith("Error: x0:")


def test_anisotropic_model_runs_the_existence_scan(capsys, tmp_path):
    """K = diag(1, 1.6): the whirl is an ellipse, quasi-periodic in every frame; one line says so and the scan runs."""
    np.savez(tmp_path / "aniso.npz", M=np.eye(2), C=0.02 * np.eye(2), G=0.143 * np.array([[0.0, 1.0], [-1.0, 0.0]]),
             K=np.diag([1.0, 1.6]))
    text = Path(MATRICES).read_text().replace("overhung-as-matrices.npz", "aniso.npz")
    (tmp_path / "aniso.toml").write_text(text)
    code, out, err = run_main(capsys, "branch", "--model", str(tmp_path / "aniso.toml"), "--from", "dry-whip",
                              "--speed", "6.9", "--to", "7.1", "--max-points", "2", "--json")
    assert code in (0, None), err
    report = json.loads(out)
    assert report["kind"] == "existence_scan" and report["isotropy"] > 0.01
    assert "anisotropic" in report["reason"] and "quasi-periodic in every frame" in report["reason"]
    assert [r["speed"] for r in report["rows"] if r["start"] == "family 1"] == pytest.approx([6.9, 7.1])
    assert report["summary"]["backward_speeds"] == pytest.approx([6.9, 7.1])


def test_axisymmetric_model_says_it_has_no_rotating_frame(capsys):
    code, out, err = run_main(capsys, "branch", "--model", MATRICES, "--from", "dry-whip", "--speed", "6.9",
                              "--to", "7", "--max-points", "2")
    assert code in (0, None), err
    first = out.splitlines()[0]
    assert "axisymmetric" in first and "existence scan instead over 2 speeds" in first
    rpm = [f"{w * 60 / (2 * np.pi):.6g}" for w in (6.9, 7.0)]  # the model's speed is in rad/s (SI scales)
    assert f"backward whirl exists and persists at: {rpm[0]}, {rpm[1]} rpm" in out


def test_builtin_branch_from_dry_whip(capsys):
    code, out, err = run_main(capsys, "branch", "--from", "dry-whip", "--speed", "6.9", "--e", "0.353", "--mu", "0.1",
                              "--to", "6.8", "--json")
    assert code in (0, None), err
    report = json.loads(out)
    assert report["kind"] == "periodic_orbit" and report["status"] == "ok"
    first = report["points"][0]
    assert first["motion"] == "full_rub_backward" and first["stable"]
    assert [iv["solution"] for iv in report["stable_intervals"]] == ["full-annular backward whirl"]
    code, out, err = run_main(capsys, "branch", "--from", "dry-whip:2", "--speed", "6.9", "--e", "0.353", "--to", "6.8")
    assert code == 2 and err.startswith("Error: from:")
