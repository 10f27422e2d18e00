"""The interface's helpers (rotorrub.model.interface): the tangent system built from rhs and jacobian."""

import numpy as np
from numba import njit

from rotorrub.model import Model, tangent_system, with_workspace

A = np.array([[0.0, 1.0, 0.0], [-2.0, -0.3, 0.5], [0.1, 0.0, -1.0]])


@njit
def linear_rhs(t, y, p, dydt):
    for i in range(3):
        acc = 0.0
        for k in range(3):
            acc += p[3 * i + k] * y[k]
        dydt[i] = acc


@njit
def linear_jacobian(t, y, p, J):
    for i in range(3):
        for k in range(3):
            J[i, k] = p[3 * i + k]


def test_tangent_system_is_the_field_the_product_J_W_and_the_trace():
    tangent = tangent_system(linear_rhs, linear_jacobian, 3)
    rng = np.random.default_rng(1)
    z = rng.normal(size=3 + 9 + 1)
    p = with_workspace(A.ravel(), 3)
    assert p.shape == (9 + 9,)
    dz = np.zeros_like(z)
    tangent(0.0, z, p, dz)
    W = z[3:12].reshape(3, 3).T  # column by column
    assert np.allclose(dz[:3], A @ z[:3], rtol=0, atol=1e-15)
    assert np.allclose(dz[3:12].reshape(3, 3).T, A @ W, rtol=0, atol=1e-15)
    assert dz[12] == np.trace(A)
    assert np.array_equal(p[:9], A.ravel())  # the values are not touched, only the work entries


def test_tangent_system_integrates_to_the_matrix_exponential():
    from scipy.linalg import expm

    from rotorrub.solver.integrator import integrate

    from rotorrub.solver.simulate import prepare

    class Linear(Model):
        state_names = ("a", "b", "c")
        rhs, jacobian = staticmethod(linear_rhs), staticmethod(linear_jacobian)
        tangent_rhs = staticmethod(tangent_system(linear_rhs, linear_jacobian, 3))

    # fixed identities before the first (cached) integration: keys a later process can read back
    tangent = prepare(Linear()).tangent_rhs
    z0 = np.zeros(13)
    z0[3:12:4] = 1.0  # W = I
    out = np.zeros((1, 13))
    status, _, _ = integrate(tangent, 0.0, z0, np.array([2.0]), with_workspace(A.ravel(), 3), 1e-12, 1e-14, 0.0,
                             100000, out, np.zeros(3, dtype=np.int64))
    assert status == 0
    assert np.allclose(out[0, 3:12].reshape(3, 3).T, expm(2.0 * A), rtol=1e-9, atol=1e-11)
    assert abs(out[0, 12] - 2.0 * np.trace(A)) < 1e-10


def test_the_base_class_parses_states_by_its_names():
    class Tiny(Model):
        state_names = ("a", "b")

    m = Tiny()
    assert m.n_states == 2 and list(m.parse_state("1, 2")) == [1.0, 2.0]
    for bad in ("1", "1,x", [1.0, float("nan")]):
        try:
            m.parse_state(bad)
        except ValueError as exc:
            assert str(exc).startswith("x0:") and "a,b" in str(exc)
        else:
            raise AssertionError(bad)
