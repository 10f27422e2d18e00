"""A model written in Python (examples/jeffcott.py, docs/models.md) through run, sweep, branch and basin.

The model is a Jeffcott rotor (unit mass, natural frequency 1, damping ratio ζ)
rubbing on a stator of its own (mass m_s, stiffness k_s, damping c_s). The
checks are against closed forms, not the code's own output: out of contact
the rotor answers the unbalance with ``r = e Ω² / |1 − Ω² + 2iζΩ|`` and the
stator stays at rest; the free linear system has the eigenvalues of two
uncoupled isotropic oscillators, so the Lyapunov spectrum is ``−ζ`` four times
and ``−c_s/(2 m_s)`` four times, and the Campbell frequencies are
``sqrt(1 − ζ²)`` and ``sqrt(k_s/m_s − (c_s/2m_s)²)`` at every speed.
"""

from __future__ import annotations

import json
import math
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub import simulate
from rotorrub.model import ParameterError, SimulationSettings, load_model

ROOT = Path(__file__).resolve().parents[2]
MODEL_FILE = ROOT / "examples" / "jeffcott.toml"
SHORT = SimulationSettings(periods=300, keep=50, samples_per_period=32)


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL_FILE)


def rotorrub(*args, cwd=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def linear_radius(m, speed):
    v = m.parameters()
    return v["e"] * speed**2 / abs(1.0 - speed**2 + 2j * v["zeta"] * speed)


def test_jacobian_matches_central_differences_in_and_out_of_contact(model):
    p = model.pack()
    for y in (np.array([1.2, 0.3, 0.05, -0.02, 0.1, 0.5, 0.0, 0.1]),   # in contact, slipping
              np.array([0.3, -0.2, 0.0, 0.0, 0.4, 0.1, 0.0, 0.0])):   # free
        jac = np.zeros((8, 8))
        model.jacobian(0.3, y, p, jac)
        num = np.zeros((8, 8))
        for k in range(8):
            h = 1e-6
            fp, fm = np.zeros(8), np.zeros(8)
            yp, ym = y.copy(), y.copy()
            yp[k] += h
            ym[k] -= h
            model.rhs(0.3, yp, p, fp)
            model.rhs(0.3, ym, p, fm)
            num[:, k] = (fp - fm) / (2 * h)
        assert np.max(np.abs(jac - num)) < 1e-6


def test_no_contact_run_is_the_linear_unbalance_response(model):
    m = model.replace(speed=2.5, e=0.3)
    res = simulate(model=m, periods=400, keep=50)
    assert res.ok and res.model is m
    assert res.r_max == pytest.approx(linear_radius(m, 2.5), rel=1e-6)
    assert np.max(np.abs(res.y[:, 2:4])) < 1e-6  # the stator is not touched
    assert res.contact_fraction == 0.0


def test_lyapunov_spectrum_of_the_free_system_is_its_eigenvalues_real_parts(model):
    from rotorrub.analysis.lyapunov import lyapunov_spectrum

    m = model.replace(speed=2.5, e=0.3)
    v = m.parameters()
    res = lyapunov_spectrum(m, SimulationSettings(periods=400, keep=100))
    assert res.ok and res.exponents.shape == (8,)
    exact = np.array([-v["zeta"]] * 4 + [-v["stator_damping"] / (2 * v["stator_mass"])] * 4)
    assert np.all(np.abs(res.exponents - exact) <= np.maximum(res.error, 1e-4) + 1e-4)
    assert res.sum == pytest.approx(res.divergence_mean, abs=1e-6)  # Liouville: tr J = −4ζ − 2 c_s/m_s
    assert res.divergence_mean == pytest.approx(4 * exact[0] + 4 * exact[-1], abs=1e-9)


def test_campbell_of_the_linear_part_is_two_isotropic_oscillators(model):
    from rotorrub.analysis.campbell import model_frequencies

    v = model.parameters()
    rotor = math.sqrt(1.0 - v["zeta"] ** 2)
    sigma = v["stator_damping"] / (2 * v["stator_mass"])
    stator = math.sqrt(v["stator_stiffness"] / v["stator_mass"] - sigma**2)
    for speed in (0.0, 1.0, 3.0):
        freqs = [row["frequency"] for row in model_frequencies(model, speed)]
        assert freqs == pytest.approx([rotor, rotor, stator, stator], rel=1e-12)


def test_chaotic_rub_has_a_positive_exponent_beyond_its_error(model):
    from rotorrub.analysis import PointAnalyses, compute_point

    point = compute_point(model.replace(speed=1.2, e=0.5), SimulationSettings(periods=400, keep=100),
                          analyses=PointAnalyses(lyapunov=True))
    lam = point.lyapunov
    assert point.ok and lam.ok
    assert lam.exponents[0] > 5 * lam.error[0]
    assert point.analysis["periodicity"] == "chaotic"
    contact = point.analysis["contacts"][0]
    assert contact["name"] == "stator" and contact["motion"] == "bouncing" and contact["force_max"] > 0.0


def test_file_model_pickles_as_its_file_and_values(model):
    m = model.replace(speed=1.7)
    back = pickle.loads(pickle.dumps(m))
    assert back == m and back.parameters() == m.parameters()
    a = simulate(model=m, settings=SHORT)
    b = simulate(model=back, settings=SHORT)
    assert np.array_equal(a.y, b.y)


def test_run_cli_reports_each_contact(tmp_path):
    out = rotorrub("run", "--model", str(MODEL_FILE), "--speed", "1.2", "--value", "e=0.5", "--periods", "300",
                   "--keep", "50", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    (contact,) = report["contacts"]
    assert set(contact) == {"name", "r_min", "r_max", "contact_share", "whirl", "motion", "peaks", "force_max",
                            "penetration_max", "penetration_clearances", "max_penetration", "outside_validity"}
    assert contact["penetration_max"] == pytest.approx(contact["r_max"] - 1.0, rel=1e-12)  # clearance 1
    assert 0.0 < contact["contact_share"] < 1.0 and contact["r_max"] > 1.0 > contact["r_min"]
    assert contact["whirl"] in ("forward", "backward")
    assert contact["peaks"][0]["frequency"] == pytest.approx(1.2, abs=2e-3)  # the unbalance, forward
    assert report["model"]["name"] == "jeffcott-on-stator" and len(report["poincare"][0]) == 8
    png = tmp_path / "point.png"
    text = rotorrub("run", "--model", str(MODEL_FILE), "--periods", "100", "--keep", "20", "--plot", str(png))
    assert text.returncode == 0 and "contact stator" in text.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, key", [
    (["--value", "nope=1"], "nope"),
    (["--value", "speed=-1"], "speed"),
    (["--e", "0.3"], "e"),
    (["--x0", "1,2,3"], "x0"),
])
def test_run_cli_refuses_bad_model_input_with_the_field_named(args, key):
    out = rotorrub("run", "--model", str(MODEL_FILE), *args)
    assert out.returncode == 2 and out.stderr.startswith(f"Error: {key}:"), out.stderr
    assert "Traceback" not in out.stderr


def _study(tmp_path, strategy="rest"):
    text = (f'[model]\nfile = "{MODEL_FILE.as_posix()}"\n[parameters]\ne = 0.3\n'
            "[grid]\nspeed = [0.8, 1.2, 1.6, 2.0, 2.4]\n[settings]\nperiods = 400\nkeep = 40\n"
            f'[initial]\nstrategy = "{strategy}"\n[execution]\nbatch = 1\n')
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


def test_sweep_stores_one_set_of_variables_per_contact_the_same_on_any_worker_count(tmp_path):
    import xarray as xr

    study = _study(tmp_path)
    for workers in ("0", "2"):
        out = rotorrub("sweep", str(study), "--out", str(tmp_path / f"w{workers}.zarr"), "--workers", workers, "-q")
        assert out.returncode == 0, out.stderr
    a = xr.open_zarr(tmp_path / "w0.zarr").load()
    b = xr.open_zarr(tmp_path / "w2.zarr").load()
    assert a.contact_r_max.dims == ("speed", "contact") and list(a.contact.values) == ["stator"]
    assert a.poincare.shape == (5, 40, 8) and list(a.state.values)[:2] == ["x", "y"]
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=a[name].dtype.kind == "f"), name
    # out of contact the store holds the closed form: e Ω²/|1 − Ω² + 2iζΩ| at Ω = 2.4
    m = load_model(MODEL_FILE).replace(e=0.3)
    assert float(a.contact_r_max.sel(speed=2.4)[0]) == pytest.approx(linear_radius(m, 2.4), rel=1e-5)
    # the store knows its study again (resume, info): the [model] table is recorded with an absolute path
    again = rotorrub("sweep", str(study), "--out", str(tmp_path / "w0.zarr"), "--resume", "--workers", "0")
    assert again.returncode == 0 and "already done" in again.stdout, again.stderr
    info = rotorrub("info", str(tmp_path / "w0.zarr"))
    assert info.returncode == 0, info.stderr


def test_study_refuses_values_the_model_does_not_have(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(f'[model]\nfile = "{MODEL_FILE.as_posix()}"\n[grid]\nbeta = [1.0, 2.0]\n')
    out = rotorrub("sweep", str(path), "--out", str(tmp_path / "bad.zarr"))
    assert out.returncode == 2 and out.stderr.startswith("Error: grid.beta:"), out.stderr


def test_branch_of_the_stroboscopic_map_follows_the_linear_response(model):
    from rotorrub.continuation.stroboscopic import model_branch

    m = model.replace(speed=2.5, e=0.3)
    branch = model_branch(m, vary="speed", to=1.8, max_points=40, simulation=SHORT)
    assert branch.status == "ok" and branch.points[-1].value == pytest.approx(1.8)
    for point in branch.points:
        assert point.r_max == pytest.approx(linear_radius(m, point.value), rel=1e-3)  # 64 samples a period
        assert point.stable and point.motion.label == "no_contact"
        # Floquet exponents of the free system: −ζ and −c_s/(2 m_s), each four times
        assert sorted(point.exponents) == pytest.approx([-0.05] * 4 + [-0.02] * 4, abs=1e-6)


def test_branch_cli_with_a_model(tmp_path):
    out = rotorrub("branch", "--model", str(MODEL_FILE), "--speed", "2.5", "--value", "e=0.3", "--to", "2.2",
                   "--max-points", "20", "--periods", "300", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["status"] == "ok" and report["points"][-1]["speed"] == pytest.approx(2.2)


def test_basin_separates_the_free_orbit_from_the_rub(model):
    from rotorrub.transients.model_basin import model_basin

    m = model.replace(speed=1.8, e=0.3)
    settings = SimulationSettings(periods=400, keep=50)
    basin = model_basin(m, "x:-4:4:3", "vy:-4:4:3", settings=settings, attractor_tol=0.2, workers=0)
    motions = {a["motion"] for a in basin["attractors"]}
    assert {"no_contact", "bouncing"} <= motions
    labels = np.array(basin["labels"])
    free = [a["label"] for a in basin["attractors"] if a["motion"] == "no_contact"][0]
    assert labels[1, 1] == free  # from rest: the no-contact orbit, r = e Ω²/|1 − Ω² + 2iζΩ|
    assert basin["attractors"][free]["r_max"] == pytest.approx(linear_radius(m, 1.8), rel=1e-4)
    again = model_basin(m, "x:-4:4:3", "vy:-4:4:3", settings=settings, attractor_tol=0.2, workers=2)
    assert again["labels"] == basin["labels"]


def test_basin_cli_with_a_model_names_bad_states():
    out = rotorrub("basin", "--model", str(MODEL_FILE), "--x", "phi_x:-1:1:2", "--y", "y:-1:1:2")
    assert out.returncode == 2 and out.stderr.startswith("Error: x:"), out.stderr


def test_campbell_cli_with_a_model():
    out = rotorrub("campbell", "--model", str(MODEL_FILE), "--speeds", "0,2", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["speeds"] == [0.0, 2.0] and len(report["modes"][1]) == 4
    assert report["modes"][0][0]["frequency"] == pytest.approx(math.sqrt(1 - 0.02**2), rel=1e-12)
    bad = rotorrub("campbell", "--model", str(MODEL_FILE), "--radius", "2")
    assert bad.returncode == 2 and bad.stderr.startswith("Error: model:")


def test_the_example_model_passes_its_load_checks(model):
    """examples/jeffcott.py at load (issue 24): Numba kernels, finite field at rest, its Jacobian exact to central
    differences at rest and at two states around it (in contact: r ~ 2 with these seeded states)."""
    from rotorrub.model.user import JACOBIAN_TOL, jacobian_error, vet_model

    vet_model(model, check_jacobian="refuse")
    error, state = jacobian_error(model)
    assert error < 1e-3 * JACOBIAN_TOL
    assert jacobian_error(model.replace(mu=1.0, v_min=0.001))[0] < 1e-3 * JACOBIAN_TOL
