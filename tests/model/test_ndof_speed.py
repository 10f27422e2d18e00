"""Bearings that follow the speed (model/ndof_speed.py, docs/ndof.md §2), without ROSS.

A three-node rotor (x, y per node) with one bearing whose coefficients depend on the speed, given as a
hand-made :class:`~rotorrub.model.ross_cache.RossTables` (what a ROSS rotor file becomes). Against
projections computed here from the matrices themselves: ``replace(speed=…)`` re-projects ``K(Ω), C(Ω)`` on
the file speed's basis (exactly at a table speed, the projection of the linear interpolation between two),
``linear_state_matrix`` has the full model's eigenvalues when every dof is kept, ``bearings = "frozen"``
keeps the file speed's matrices, and along a run-up the kernels' field and Jacobian are those of the
model at the instantaneous speed (the table in the packed record).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.model import ndof_field as nf
from rotorrub.model.modal import state_matrix
from rotorrub.model.ndof import ContactSpec, build
from rotorrub.model.ross_cache import ElementTable, RossTables

SPEEDS = np.array([0.0, 50.0, 100.0, 150.0, 200.0])  # rad/s
FILE = 100.0


def _bearing(s):
    """The bearing at node 0 (dofs 0, 1) at speed s [rad/s]: stiffer and less damped as it spins faster."""
    k = 2e5 * (1.0 + s / 100.0 + (s / 150.0) ** 2)
    c = 300.0 / (1.0 + s / 80.0)
    K = np.array([[k, 0.2 * k], [-0.2 * k, 1.4 * k]])
    C = np.array([[c, 0.0], [0.0, 1.2 * c]])
    return K, C


def _static():
    m = np.array([2.0, 2.0, 5.0, 5.0, 1.5, 1.5])
    M = np.diag(m)
    K = np.zeros((6, 6))
    for a, b, k in ((0, 2, 4e5), (2, 4, 3e5)):
        for d in (0, 1):
            i, j = a + d, b + d
            K[i, i] += k
            K[j, j] += k
            K[i, j] -= k
            K[j, i] -= k
    K[4, 4] += 1e5
    K[5, 5] += 1e5
    G = np.zeros((6, 6))
    G[2, 3], G[3, 2] = 0.3, -0.3
    C = 1e-4 * K
    return M, G, K, C


def _full(s):
    M, G, K0, C0 = _static()
    Ke, Ce = _bearing(s)
    K, C = K0.copy(), C0.copy()
    K[:2, :2] += Ke
    C[:2, :2] += Ce
    Kb = K0.copy()
    Kb[:2, :2] += np.diag(np.diag(Ke))
    return M, C, G, K, Kb


def _tables():
    M, G, K0, C0 = _static()
    Ks, Cs = zip(*(_bearing(s) for s in SPEEDS))
    elm = ElementTable("bearing at node 0", np.array([0, 1]), np.array(Ks), np.array(Cs), np.zeros((SPEEDS.size, 2, 2)))
    return RossTables(digest="test", ross_version="none", speeds=SPEEDS, M=M, G=G, K0=K0, C0=C0, elements=(elm,),
                      number_dof=2, n_nodes=3, axial_torsional=(), radii=np.full((3, 2), 0.01))


def _model(modes=None, bearings="follow"):
    M, C, G, K, Kb = _full(FILE)
    contact = ContactSpec(dofs=(4, 5), clearance=1e-4, stiffness=1e6)
    return build(M, C, G, K, [contact], modes=modes, speed=FILE, K_basis=Kb, warn_stiff=False,
                 speed_tables=_tables(), bearings=bearings)


def _projected(model, K, C):
    phi, T = model.basis.shapes, model.scales.time_s
    return T**2 * (phi.T @ K @ phi), T * (phi.T @ C @ phi)


@pytest.mark.parametrize("modes", [None, 3])
def test_replace_reprojects_at_a_table_speed_and_between_two(modes):
    model = _model(modes)
    T = model.scales.time_s
    _, C150, _, K150, _ = _full(150.0)
    at = model.replace(speed=150.0 * T)
    K, C = _projected(model, K150, C150)
    np.testing.assert_allclose(at.K, K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(at.C, C, rtol=1e-12, atol=1e-12 * np.abs(C).max())
    # between 100 and 150 rad/s: the projection of the coefficients' linear interpolation
    _, C100, _, K100, _ = _full(100.0)
    mid = model.replace(speed=120.0 * T)
    K, C = _projected(model, 0.6 * K100 + 0.4 * K150, 0.6 * C100 + 0.4 * C150)
    np.testing.assert_allclose(mid.K, K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(mid.C, C, rtol=1e-12, atol=1e-12 * np.abs(C).max())
    # the file's speed gives back the matrices the model was built with, to the bit
    np.testing.assert_array_equal(model.replace(speed=FILE * T).K, model.K)
    # and the bearing really changes: at 150 rad/s the first mode's stiffness is more than 10 % above the file's
    assert at.K[0, 0] > 1.1 * model.K[0, 0]


def test_linear_state_matrix_has_the_full_models_eigenvalues_at_each_speed():
    model = _model()
    T = model.scales.time_s
    for s in (0.0, 50.0, 150.0, 200.0):
        M, C, G, K, _ = _full(s)
        full = np.sort_complex(np.linalg.eigvals(state_matrix(M, C + s * G, K)))
        ours = np.sort_complex(np.linalg.eigvals(model.linear_state_matrix(s * T)) / T)
        np.testing.assert_allclose(ours, full, rtol=1e-8)


def test_frozen_keeps_the_file_speeds_matrices_and_says_so():
    model = _model(bearings="frozen")
    T = model.scales.time_s
    at = model.replace(speed=150.0 * T)
    np.testing.assert_array_equal(at.K, model.K)
    np.testing.assert_array_equal(at.linear_state_matrix(150.0 * T), model.linear_state_matrix(150.0 * T))
    assert "frozen at" in model.summary_notes()[0]
    assert model.describe()["bearings"]["mode"] == "frozen"
    follow = _model()
    line = follow.summary_notes()[0]
    assert "bearing at node 0" in line and "follow the speed" in line
    row = follow.modal_report()["bearings"]["varying"][0]
    assert row["element"] == "bearing at node 0"
    k = [_bearing(s)[0][0, 0] for s in SPEEDS]
    assert row["kxx_N_m"] == [min(k), max(k)]


def test_a_run_up_interpolates_the_table_in_the_kernels():
    model = _model(3)
    T = model.scales.time_s
    v0, rate = 40.0 * T, 30.0 * T * T  # from 40 rad/s at 30 rad/s²
    ramp = model.replace(speed=v0, speed_rate=rate)
    p = ramp.pack()
    assert int(p[nf.H_NTAB]) == SPEEDS.size
    rng = np.random.default_rng(3)
    y = 0.01 * rng.standard_normal(ramp.n_states)  # well inside the clearance: no contact force
    for t in (0.0, 1.0 / T, 2.5 / T, 3.0 / T):  # 40, 70, 115, 130 rad/s
        speed = v0 + rate * t
        const = model.replace(speed=speed)
        m = model.n_modes
        K, C = const.K, const.C
        want = np.concatenate([y[m:], -K @ y[:m] - (C + speed * const.G) @ y[m:]])
        got = np.empty(ramp.n_states)
        nf.ndof_rhs(t, y, p, got)
        got_q = got.copy()
        # the unbalance is zero, so only the linear part acts
        np.testing.assert_allclose(got_q, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        jac = np.empty((ramp.n_states, ramp.n_states))
        nf.ndof_jacobian(t, y, p, jac)
        np.testing.assert_allclose(jac, const.linear_state_matrix(speed), rtol=1e-12, atol=1e-14)
    # a constant speed packs no table: its K, C are the speed's
    assert int(model.replace(speed=v0).pack()[nf.H_NTAB]) == 0


def test_a_matrices_model_has_no_speed_table():
    M, C, G, K, Kb = _full(FILE)
    model = build(M, C, G, K, [ContactSpec(dofs=(4, 5), clearance=1e-4, stiffness=1e6)], speed=FILE, K_basis=Kb,
                  warn_stiff=False)
    assert model.speed_table is None
    T = model.scales.time_s
    np.testing.assert_array_equal(model.replace(speed=150 * T).K, model.K)
    assert "bearings" not in model.describe()
    assert math.isfinite(model.modal_report()["max_error"])
