"""Kernels of the N-DOF rotor (model/ndof_field.py): Jacobian, tangent system, branches, switching, forcing.

Independent checks: central differences of the field for the Jacobian, ``J W``
and ``tr J`` for the tangent system, the steady unbalance response of the
linear model against the complex solve of ``(K − Ω²M + iΩ(C + ΩG)) X = F``
(all modes: an exact change of coordinates), and a stator of its own against
its static deflection under a steady push.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.model import ndof_field as nf
from rotorrub.model.ndof import ContactSpec, UnbalanceSpec, build
from rotorrub.model.parameters import ParameterError
from rotorrub.solver.driver import integrate

from rotorrub.model.ndof import NDofRotor  # noqa: E402
from rotorrub.solver.simulate import prepare  # noqa: E402

prepare(NDofRotor)  # its piecewise fields, registered before the first integration below


def _random_rotor(rng, n=6, modes=4, **kw):
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.normal(size=(n, n))
    K = B @ B.T + n * np.eye(n)
    K[0, 1] += 0.3  # cross-coupled, not symmetric
    C = 0.05 * np.eye(n) + 0.01 * (B + B.T)
    S = rng.normal(size=(n, n))
    G = 0.1 * (S - S.T)
    contacts = [
        ContactSpec(dofs=(0, 1), clearance=1e-3, stiffness=50.0, damping=0.3, hunt_crossley=2.0, mu=0.2,
                    radius=0.02, v_min=1e-3),
        ContactSpec(dofs=(2, 3), clearance=2e-3, stiffness=3e3, law="hertz", exponent=1.5, mu=0.3, friction="tanh",
                    radius=0.01, v_min=1e-3, offset=(1e-4, -2e-4), stator_mass=0.5, stator_stiffness=80.0,
                    stator_damping=0.2),
    ]
    unbalances = [UnbalanceSpec(dofs=(0, 1), value=1e-3, phase=0.3), UnbalanceSpec(dofs=(4, 5), value=2e-3, phase=-1.0)]
    return build(M, C, G, K, contacts, unbalances, modes=modes, speed=5.0, speed_rate=0.3, **kw), (M, C, G, K)


@pytest.fixture(scope="module")
def rotor():
    return _random_rotor(np.random.default_rng(1))[0]


def _f(model, p, t, y, mode=-1):
    out = np.zeros(model.n_states)
    if mode < 0:
        model.rhs(t, y, p, out)
    else:
        nf.ndof_branch_rhs(t, y, p, mode, out)
    return out


def test_jacobian_tangent_and_branches(rotor):
    rng = np.random.default_rng(2)
    p = rotor.pack()
    ns = rotor.n_states
    assert ns == 2 * 4 + 4  # 4 modes and one stator
    checked = 0
    for _ in range(100):
        y = rng.normal(size=ns) * 1.5
        t = rng.uniform(0.0, 5.0)
        J = np.zeros((ns, ns))
        rotor.jacobian(t, y, p, J)
        mode = nf.ndof_branch_rhs(t, y, p, -1, np.zeros(ns))
        h = 1e-7
        Jfd = np.column_stack([(_f(rotor, p, t, y + h * e, mode) - _f(rotor, p, t, y - h * e, mode)) / (2 * h)
                               for e in np.eye(ns)])
        np.testing.assert_allclose(J, Jfd, atol=1e-5 * max(1.0, np.abs(J).max()))
        W = rng.normal(size=(ns, ns))
        z = np.concatenate([y, W.ravel(order="F"), [0.0]])
        dz = np.zeros_like(z)
        rotor.tangent_rhs(t, z, p, dz)
        np.testing.assert_array_equal(dz[:ns], _f(rotor, p, t, y))
        np.testing.assert_allclose(dz[ns:-1].reshape(ns, ns, order="F"), J @ W, rtol=1e-10, atol=1e-10)
        assert dz[-1] == pytest.approx(np.trace(J), rel=1e-10, abs=1e-12)
        np.testing.assert_array_equal(_f(rotor, p, t, y, mode), _f(rotor, p, t, y))
        assert nf.ndof_switching(t, y, p, mode) >= 0.0
        checked += mode > 0
    assert checked > 10  # contact states were among them


def test_switching_changes_sign_with_the_region():
    """One contact, ramp law: crossing r = δ flips the sign of the free region's switching function."""
    M = K = np.eye(2)
    model = build(M, 0.02 * M, np.zeros((2, 2)), K, [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=2.0, mu=0.1,
                                                                     radius=1.0, v_min=0.01)], speed=2.0)
    p = model.pack()
    inside = np.array([0.9, 0.0, 0.0, 0.0])
    outside = np.array([1.1, 0.0, 0.0, 0.0])
    assert nf.ndof_switching(0.0, inside, p, 0) > 0 > nf.ndof_switching(0.0, outside, p, 0)
    mode = nf.ndof_branch_rhs(0.0, outside, p, -1, np.zeros(4))
    assert mode == 3  # slip+: the surface speed R θ' = 2 > v_min
    assert nf.ndof_switching(0.0, outside, p, mode) > 0 > nf.ndof_switching(0.0, inside, p, mode)


def test_two_contacts_combine_their_modes(rotor):
    p = rotor.pack()
    y = np.zeros(rotor.n_states)
    assert nf.ndof_branch_rhs(0.0, y, p, -1, np.zeros(rotor.n_states)) == 0
    # push the second contact's dofs far out: its digit (4^1) is nonzero, the first contact's may be too
    far = np.linalg.lstsq(rotor.shapes[1], np.array([20.0, 0.0]), rcond=None)[0]
    y[:rotor.n_modes] = far
    mode = nf.ndof_branch_rhs(0.0, y, p, -1, np.zeros(rotor.n_states))
    assert mode // 4 == 2  # tanh law: one band region


def test_linear_unbalance_response_matches_complex_solve():
    """No contact: the steady orbit of the unbalance equals the harmonic solution of the full matrices."""
    rng = np.random.default_rng(5)
    n = 6
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.normal(size=(n, n))
    K = 40.0 * (B @ B.T + n * np.eye(n))
    C = 8.0 * np.eye(n)  # well damped: the transient is gone after 200 periods
    S = rng.normal(size=(n, n))
    G = 0.2 * (S - S.T)
    speed = 9.0
    u = UnbalanceSpec(dofs=(2, 3), value=0.01, phase=0.7)
    model = build(M, C, G, K, [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=1.0)], [u], speed=speed)
    Fc = np.zeros(n, dtype=complex)  # F = Re(Fc e^{iΩt}), Ω² me (cos(Ωt+φ), sin(Ωt+φ))
    Fc[2] = u.value * speed**2 * np.exp(1j * u.phase)
    Fc[3] = -1j * u.value * speed**2 * np.exp(1j * u.phase)
    X = np.linalg.solve(K - speed**2 * M + 1j * speed * (C + speed * G), Fc)
    Tw = model.forcing_period
    t = np.linspace(200 * Tw, 201 * Tw, 17)
    out = np.zeros((t.size, model.n_states))
    status, _, _ = integrate(model.rhs, 0.0, model.x0(), t, model.pack(), 1e-11, 1e-13, 0.0, 10**8, out,
                             np.zeros(3, dtype=np.int64))
    assert status == 0
    x = model.displacement(out, range(n))
    expected = np.real(X[None, :] * np.exp(1j * speed * model.scales.time_s * t[:, None]))
    assert np.max(np.abs(x)) < model.scales.length_m  # no contact
    np.testing.assert_allclose(x, expected, atol=1e-7 * np.abs(X).max())


def test_stator_of_its_own_deflects_by_the_load_over_its_stiffness():
    """A rotor pushed steadily into a sprung stator: the stator deflects by N/ks, the rotor by N/k_contact more."""
    M = np.eye(2)
    K = np.eye(2)
    ks, kc, delta = 3.0, 5.0, 1.0
    g = 10.0  # a steady force along x of 10 (as a gravity vector), so x → beyond the clearance
    model = build(M, 2.0 * M, np.zeros((2, 2)), K,
                  [ContactSpec(dofs=(0, 1), clearance=delta, stiffness=kc, stator_mass=1.0, stator_stiffness=ks,
                               stator_damping=2.0)], speed=1.0, gravity_force=np.array([g, 0.0]))
    out = np.zeros((1, model.n_states))
    status, _, _ = integrate(model.rhs, 0.0, model.x0(), np.array([200.0]), model.pack(), 1e-10, 1e-12, 0.0, 10**7,
                             out, np.zeros(3, dtype=np.int64))
    assert status == 0
    # x = g − N (rotor spring 1), N = kc (x − s − δ), s = N/ks
    N = (g - delta) / (1.0 + 1.0 / kc + 1.0 / ks)
    x, s = out[0, 0], out[0, 4]
    assert s == pytest.approx(N / ks, rel=1e-8)
    assert x == pytest.approx(g - N, rel=1e-8)


def test_refusals():
    M = np.eye(2)
    c = ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=1.0)
    with pytest.raises(ParameterError, match=r"^model\.M: singular"):
        build(np.diag([1.0, 0.0]), M, 0 * M, M, [c])
    with pytest.raises(ParameterError, match=r"^model\.modes:"):
        build(M, M, 0 * M, M, [c], modes=3)
    with pytest.raises(ParameterError, match=r"^contact\[0\]\.dofs:"):
        build(M, M, 0 * M, M, [ContactSpec(dofs=(0, 2), clearance=1.0, stiffness=1.0)])
    with pytest.raises(ParameterError, match=r"^unbalance\[0\]\.dofs:"):
        build(M, M, 0 * M, M, [c], [UnbalanceSpec(dofs=(5, 1), value=1.0)])
    model = build(M, M, 0 * M, M, [c])
    with pytest.raises(ParameterError, match=r"^speed: required"):
        model.pack()
    with pytest.raises(ParameterError, match=r"^contact\[3\]\.mu:"):
        model.replace(**{"contact[3].mu": 0.1})
    assert model.replace(speed="60 rpm").speed == pytest.approx(2 * math.pi)


def test_stiff_full_model_warns():
    M = np.eye(3)
    K = np.diag([1.0, 1e4, 1e6])
    with pytest.warns(RuntimeWarning, match="stiff"):
        build(M, 0.01 * M, 0 * M, K, [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=1.0)])


def test_truncation_report_compares_with_the_full_eigenvalues():
    rng = np.random.default_rng(7)
    model, (M, C, G, K) = _random_rotor(rng, n=8, modes=3)
    rep = model.modal_report()
    assert rep["modes"] == 3 and rep["truncated"]["count"] == 5
    w_all = np.sqrt(np.linalg.eigvals(np.linalg.solve(M, 0.5 * (K + K.T))).real)
    np.testing.assert_allclose(rep["kept_hz"], np.sort(w_all)[:3] / (2 * math.pi), rtol=1e-10)
    assert rep["truncated"]["lowest_hz"] == pytest.approx(np.sort(w_all)[3] / (2 * math.pi), rel=1e-10)
    assert len(rep["eigenvalues"]) == 3 and rep["max_error"] >= 0.0
    full = build(M, C, G, K, [ContactSpec(dofs=(0, 1), clearance=1e-3, stiffness=1.0)], speed=5.0, warn_stiff=False)
    assert full.modal_report()["max_error"] < 1e-9  # every mode kept: the same eigenvalues


def test_hertz_contact_static_deflection():
    """Pushed into a rigid stator with a Hertz contact: g − x = k (x − δ)^1.5 at rest (solved by bisection)."""
    from scipy.optimize import brentq

    M = np.eye(2)
    k, delta, g = 4.0, 1.0, 3.0
    model = build(M, 2.0 * M, np.zeros((2, 2)), M,
                  [ContactSpec(dofs=(0, 1), clearance=delta, stiffness=k, law="hertz", exponent=1.5)],
                  speed=1.0, gravity_force=np.array([0.0, -g]))
    out = np.zeros((1, model.n_states))
    status, _, _ = integrate(model.rhs, 0.0, model.x0(), np.array([300.0]), model.pack(), 1e-11, 1e-13, 0.0, 10**7,
                             out, np.zeros(3, dtype=np.int64))
    assert status == 0
    depth = brentq(lambda s: (g - s) - k * (s - delta) ** 1.5, delta, g)
    assert -out[0, 1] == pytest.approx(depth, rel=1e-9)
    obs = model.observe(np.array([300.0]), out)[0]
    assert obs.normal_force[0] == pytest.approx(k * (depth - delta) ** 1.5, rel=1e-8)


def test_damped_contact_only_pushes():
    """Hunt–Crossley and linear contact damping: the normal force never pulls (N >= 0), samples in and out of contact."""
    M = np.eye(2)
    model = build(M, 0.02 * M, 0.1 * np.array([[0.0, 1.0], [-1.0, 0.0]]), M,
                  [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=3.0, damping=0.5, hunt_crossley=2.0, mu=0.1,
                               radius=1.0, v_min=0.01)],
                  [UnbalanceSpec(dofs=(0, 1), value=0.4)], speed=1.3)
    t = np.linspace(0.0, 200.0, 20001)[1:]
    out = np.zeros((t.size, model.n_states))
    stats = np.zeros(4, dtype=np.int64)
    status, _, _ = integrate(model.rhs, 0.0, model.x0(), t, model.pack(), 1e-9, 1e-11, 0.0, 10**8, out, stats)
    assert status == 0 and stats[3] > 0  # switching events located
    obs = model.observe(t, out)[0]
    assert np.all(obs.normal_force >= 0.0)
    inside = obs.r > 1.0
    assert inside.any() and (~inside).any()
    assert np.all(obs.normal_force[~inside] == 0.0)


def test_linear_contact_damping_refuses_the_tangent_map_hunt_crossley_does_not():
    """A jump at contact onset (linear contact damping) has no tangent map without a saltation matrix: refused, not wrong."""
    from rotorrub.analysis.lyapunov import lyapunov_spectrum
    from rotorrub.continuation.stroboscopic import model_branch
    from rotorrub.model.parameters import SimulationSettings

    M = np.eye(2)
    G = 0.1 * np.array([[0.0, 1.0], [-1.0, 0.0]])

    def rotor(**damping):
        return build(M, 0.02 * M, G, M, [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=3.0, mu=0.1, radius=1.0,
                                                     v_min=0.01, **damping)],
                     [UnbalanceSpec(dofs=(0, 1), value=0.4)], speed=1.3)

    linear = rotor(damping=0.5)
    assert "saltation" in linear.tangent_caveat() and linear.contacts[0].name in linear.tangent_caveat()
    res = lyapunov_spectrum(linear, SimulationSettings(periods=30, keep=10))
    assert res.status.startswith("failed: linear contact damping") and np.all(np.isnan(res.exponents))
    # a model branch takes its monodromy by central differences of the map instead (issue 23; branchm)
    assert "central differences" in model_branch(linear, to=1.25, max_points=5).reason
    smooth = rotor(hunt_crossley=2.0)
    assert smooth.tangent_caveat() is None
    assert lyapunov_spectrum(smooth, SimulationSettings(periods=30, keep=10)).status == "ok"
