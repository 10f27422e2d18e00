"""Dry-whip seeds (analysis/dry_whip.py, docs/dry-whip.md) against closed forms and independent computations.

The built-in rotor's rolling backward whirl solves ``(1 + β) r² − (β + Jp R Ω²) r − R² Ω² = 0``
(the real part of ``D_d(ω) r + β (r − 1) = 0`` with ``D_d = 1 − ω² + Jp Ω ω + 2iζω``,
``ω = −RΩ/r``); the friction it needs is ``μ = 2ζ|ω| / (β (1 − 1/r))``. The formulas are written
out here, not taken from the code under test.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from rotorrub import SimulationSettings
from rotorrub.analysis import analyse
from rotorrub.analysis import dry_whip as dw
from rotorrub.model import OverhungRotor, load_model
from rotorrub.model.ndof import ContactSpec, build
from rotorrub.model.parameters import ParameterError
from rotorrub.solver.simulate import run_point

ROOT = Path(__file__).resolve().parents[2]
JP, BETA, ZETA = 0.143, 1.32, 0.01


def closed_form(speed, R=1.0, beta=BETA, jp=JP, zeta=ZETA):
    b = beta + jp * R * speed**2
    r = (b + math.sqrt(b * b + 4 * (1 + beta) * (R * speed) ** 2)) / (2 * (1 + beta))
    w = R * speed / r
    return r, -w, 2 * zeta * w / (beta * (1 - 1 / r))


@pytest.mark.parametrize("speed,R", [(6.9, 1.0), (4.0, 1.0), (2.0, 3.0), (6.9, 120.0)])
def test_builtin_family_is_the_closed_form(speed, R):
    model = OverhungRotor.from_values(speed=speed, e=0.353, mu=0.1, R=R)
    found = dw.families(model)
    assert len(found) == 1  # one positive root of the quadratic
    r, w, mu = closed_form(speed, R)
    f = found[0]
    assert f.radius == pytest.approx(r, rel=1e-12)
    assert f.frequency == pytest.approx(w, rel=1e-12)
    assert f.mu_needed == pytest.approx(mu, rel=1e-9)
    assert f.normal_force == pytest.approx(BETA * (r - 1), rel=1e-12)
    assert f.tangential_force == pytest.approx(mu * BETA * (r - 1), rel=1e-9)
    assert f.rolls == (mu <= 0.1)
    assert f.slip == pytest.approx(0.01 * mu / 0.1, rel=1e-9)  # ramp: v = v_min μ_needed/μ, inside the band
    assert f.ellipticity < 1e-12 and f.contact_start == pytest.approx(r, rel=1e-12)


def test_direct_stiffness_of_the_builtin():
    model = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.1)
    ports = dw.contact_ports(model)
    for w in (-1.3, -0.4, 0.7, 2.2):
        assert dw.direct_stiffness(ports, w) == pytest.approx(1 - w * w + JP * 6.9 * w + 2j * ZETA * w, rel=1e-12)


def test_seed_puts_the_disc_on_its_circle_rolling():
    model = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.1)
    f = dw.families(model)[0]
    y0 = dw.dry_whip_state(model)
    obs = model.observe(np.zeros(1), y0[None, :])[0]
    # z = r e^{iωt} at t = 0: (x, y) = (r, 0), (vx, vy) = (0, ω r); the slip R Ω + r ω = 0
    assert (obs.x[0], obs.y[0], obs.vx[0], obs.vy[0]) == pytest.approx((f.radius, 0, 0, f.frequency * f.radius),
                                                                      abs=1e-12)
    assert obs.slip_speed[0] == pytest.approx(0.0, abs=1e-12)
    assert obs.normal_force[0] == pytest.approx(f.normal_force, rel=1e-12)


def test_circular_parts_by_projection_on_an_anisotropic_rotor():
    """z(t) of a circular force, projected on e^{iωt} and e^{−iωt} by quadrature, is (h_d f, h_c f̄)."""
    kx, ky, c = 1.0, 2.5, 0.05
    M, C, G, K = np.eye(2), c * np.eye(2), 0.3 * np.array([[0.0, 1.0], [-1.0, 0.0]]), np.diag([kx, ky])
    model = build(M, C, G, K, [ContactSpec((0, 1), clearance=1.0, stiffness=2.0, mu=0.2, radius=1.0)], speed=3.0)
    ports = dw.contact_ports(model)
    w, f = -1.3, 0.7 - 0.2j
    H = dw.receptance(ports, w)
    hd, hc = dw.circular_parts(H)
    t = np.linspace(0.0, 2 * np.pi / abs(w), 4097)[:-1]
    d = np.real((H @ np.array([f, -1j * f]))[:, None] * np.exp(1j * w * t))  # (x(t), y(t))
    z = d[0] + 1j * d[1]
    assert np.mean(z * np.exp(-1j * w * t)) == pytest.approx(hd * f, rel=1e-12)
    assert np.mean(z * np.exp(1j * w * t)) == pytest.approx(hc * np.conj(f), rel=1e-12)
    # and H itself against the second-order form in physical coordinates (model units: the basis is scaled)
    L, T = model.scales.length_m, model.scales.time_s
    Hs = np.linalg.inv(K - (w / T) ** 2 * M + 1j * (w / T) * (C + 3.0 * G))  # m per N at ω/T rad/s
    assert H * L / model.scales.force_N == pytest.approx(Hs, rel=1e-10)


def test_isotropy_tells_axisymmetric_from_anisotropic():
    builtin = dw.contact_ports(OverhungRotor.from_values(speed=6.9))
    assert dw.contact_isotropy(builtin) < 1e-12
    aniso = build(np.eye(2), 0.05 * np.eye(2), np.zeros((2, 2)), np.diag([1.0, 2.5]),
                  [ContactSpec((0, 1), clearance=1.0, stiffness=2.0, mu=0.2, radius=1.0)], speed=3.0)
    w = -0.9  # |h_c/h_d| = |Hxx − Hyy| / |Hxx + Hyy| with Hxx = 1/(1 − ω² + 0.05iω), Hyy = 1/(2.5 − ω² + 0.05iω)
    hx, hy = 1 / (1 - w * w + 0.05j * w), 1 / (2.5 - w * w + 0.05j * w)
    ports = dw.contact_ports(aniso)
    assert dw.contact_isotropy(ports, [w]) == pytest.approx(abs(hx - hy) / abs(hx + hy), rel=1e-10)
    assert dw.contact_isotropy(ports) >= dw.contact_isotropy(ports, [w]) * 0.9


def test_speed_as_a_quantity():
    nd = load_model(ROOT / "examples" / "overhung-as-matrices.toml")
    assert dw.families(nd, "6.9 rad/s")[0].radius == pytest.approx(dw.families(nd, 6.9)[0].radius, rel=1e-15)
    with pytest.raises(ParameterError, match="speed"):
        dw.families(OverhungRotor.from_values(speed=6.9), "800 rpm")


def test_own_stator_in_series():
    """A Jeffcott rotor on a stator of its own: d = rotor − stator, so h_d = h_rotor + h_stator (isotropic)."""
    ms, ks, cs, kc = 0.5, 5.0, 0.05, 20.0
    spec = ContactSpec((0, 1), clearance=1.0, stiffness=kc, mu=0.3, radius=1.0, stator_mass=ms, stator_stiffness=ks,
                       stator_damping=cs)
    model = build(np.eye(2), 0.04 * np.eye(2), np.zeros((2, 2)), np.eye(2), [spec], speed=1.5)
    assert model.scales.length_m == 1.0 and model.scales.time_s == pytest.approx(1.0)
    ports = dw.contact_ports(model)
    for w in (-0.8, -2.0, 1.1):
        h = 1 / (1 - w * w + 0.04j * w) + 1 / (ks - ms * w * w + 1j * cs * w)
        assert dw.circular_parts(dw.receptance(ports, w))[0] == pytest.approx(h, rel=1e-10)
    for f in dw.families(model):  # each family solves the series condition
        w = f.frequency
        D = 1 / (1 / (1 - w * w + 0.04j * w) + 1 / (ks - ms * w * w + 1j * cs * w))
        assert w == pytest.approx(-1.5 / f.radius, rel=1e-12)
        assert D.real * f.radius + kc * (f.radius - 1) == pytest.approx(0.0, abs=1e-9 * kc * f.radius)
        assert f.mu_needed == pytest.approx(-D.imag * f.radius / (kc * (f.radius - 1)), rel=1e-8)


def test_hertz_contact_law():
    spec = ContactSpec((0, 1), clearance=1.0, stiffness=1.32, law="hertz", exponent=1.5, mu=0.1, radius=1.0)
    model = build(np.eye(2), 0.02 * np.eye(2), JP * np.array([[0.0, 1.0], [-1.0, 0.0]]), np.eye(2), [spec], speed=6.9)
    (f,) = dw.families(model)
    w = 6.9 / f.radius
    assert (1 - w * w - JP * 6.9 * w) * f.radius + 1.32 * (f.radius - 1) ** 1.5 == pytest.approx(0.0, abs=1e-10)
    assert f.normal_force == pytest.approx(1.32 * (f.radius - 1) ** 1.5, rel=1e-12)


def test_the_matrices_model_gives_the_builtins_seed():
    """examples/overhung-as-matrices.toml is the built-in written as matrices: the same family and contact state."""
    builtin = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.1)
    nd = load_model(ROOT / "examples" / "overhung-as-matrices.toml")
    a, b = dw.families(builtin)[0], dw.families(nd)[0]
    for key in ("frequency", "radius", "normal_force", "mu_needed", "slip"):
        assert getattr(b, key) == pytest.approx(getattr(a, key), rel=1e-10, abs=1e-12)
    oa = builtin.observe(np.zeros(1), dw.dry_whip_state(builtin)[None, :])[0]
    ob = nd.observe(np.zeros(1), dw.dry_whip_state(nd)[None, :])[0]
    for key in ("x", "y", "vx", "vy", "normal_force", "slip_speed"):
        assert getattr(ob, key)[0] == pytest.approx(getattr(oa, key)[0], rel=1e-10, abs=1e-10)


def test_a_run_from_the_seed_ends_on_the_known_backward_whirl():
    """README: Ω = 6.9, ê = 0.353, μ = 0.1 — a full annular backward rub, r 5.83–6.64, whirl peak −1.04."""
    model = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.1)
    res = run_point(model, SimulationSettings(), dw.dry_whip_state(model))
    a = analyse(res)
    assert a["motion"] == "full_rub_backward"
    assert res.r_min == pytest.approx(5.83, abs=0.01) and res.r_max == pytest.approx(6.64, abs=0.01)
    bin_width = 6.9 / 200
    assert a["peaks"][0]["frequency"] == pytest.approx(-1.04, abs=bin_width)


def test_no_roots_without_a_radius_and_bad_choices():
    spec = ContactSpec((0, 1), clearance=1.0, stiffness=1.0, mu=0.0, radius=0.0)
    model = build(np.eye(2), 0.02 * np.eye(2), np.zeros((2, 2)), np.eye(2), [spec], speed=2.0)
    with pytest.raises(ParameterError, match="radius"):
        dw.families(model)
    builtin = OverhungRotor.from_values(speed=6.9)
    with pytest.raises(ParameterError, match="family: got 2; allowed: 1 … 1"):
        dw.dry_whip_state(builtin, family=2)
    with pytest.raises(ParameterError, match="speed"):
        dw.families(builtin, speed=-1.0)
    with pytest.raises(ParameterError, match="contact"):
        dw.contact_ports(builtin, contact=1)
    with pytest.raises(ParameterError, match="no backward whirl"):
        dw.select([], None)
    assert dw.parse_seed("dry-whip") is None and dw.parse_seed("dry-whip:3") == 3
    for bad in ("dry-whip:0", "dry-whip:x", "whip"):
        with pytest.raises(ParameterError, match="x0"):
            dw.parse_seed(bad)


def test_the_report_in_si_from_scales():
    nd = load_model(ROOT / "examples" / "overhung-as-matrices.toml")
    rep = dw.dry_whip_report(nd)
    (row,) = rep["families"]
    r, w, mu = closed_form(6.9)
    # the model is the built-in read as SI (clearance 1 m, ωn 1 rad/s, β 1.32 N/m)
    assert row["radius_um"] == pytest.approx(r * 1e6, rel=1e-10)
    assert row["frequency_hz"] == pytest.approx(w / (2 * math.pi), rel=1e-10)
    assert row["normal_force_N"] == pytest.approx(1.32 * (r - 1), rel=1e-10)
    assert rep["speed_rpm"] == pytest.approx(6.9 * 60 / (2 * math.pi), rel=1e-12)
    assert row["mu_needed"] == pytest.approx(mu, rel=1e-8) and rep["mu"] == 0.1
