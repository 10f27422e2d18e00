"""Tableau identities of the two Dormand–Prince pairs (rotorrub.solver.tableau).

Row sums of ``A`` equal the nodes ``C``, weights sum to one, error weights to
zero, and the order conditions — one per rooted tree, ``Σ b_i Φ_i(τ) = 1/γ(τ)``
(HNW I, §II.2) — hold for every tree up to the method's order (all 200 trees
of order ≤ 8 for DOP853) and fail for some tree of the next order.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations_with_replacement

import numpy as np
import pytest

from rotorrub.solver import tableau as T

TOL = 1e-13


@lru_cache(maxsize=None)
def trees(order: int) -> tuple:
    """All rooted trees with ``order`` nodes, each a sorted tuple of its subtrees."""
    if order == 1:
        return ((),)
    found = set()
    for parts in _partitions(order - 1):
        for children in _choices(parts):
            found.add(tuple(sorted(children)))
    return tuple(sorted(found))


def _partitions(n, largest=None):
    largest = n if largest is None else largest
    if n == 0:
        yield ()
        return
    for k in range(min(n, largest), 0, -1):
        for rest in _partitions(n - k, k):
            yield (k,) + rest


def _choices(parts):
    """Multisets of subtrees, one of order ``k`` for each ``k`` in ``parts``."""
    if not parts:
        yield ()
        return
    k = parts[0]
    count = parts.count(k)
    rest = parts[count:]
    for group in combinations_with_replacement(trees(k), count):
        for tail in _choices(rest):
            yield group + tail


def size(tree) -> int:
    return 1 + sum(size(c) for c in tree)


def density(tree) -> int:
    """γ(τ): the tree's order times the densities of its subtrees."""
    g = size(tree)
    for c in tree:
        g *= density(c)
    return g


def weights(A, tree) -> np.ndarray:
    """Φ_i(τ) per stage: the product over subtrees of ``A Φ(subtree)`` (ones for a leaf)."""
    phi = np.ones(A.shape[0])
    for c in tree:
        phi = phi * (A @ weights(A, c))
    return phi


def order_residuals(A, b, order):
    """``Σ b_i Φ_i(τ) − 1/γ(τ)`` for every tree of exactly ``order`` nodes."""
    return np.array([b @ weights(A, t) - 1.0 / density(t) for t in trees(order)])


def test_tree_counts():
    assert [len(trees(k)) for k in range(1, 9)] == [1, 1, 2, 4, 9, 20, 48, 115]


# ---------------------------------------------------------------- DOP853

A853 = T.A[: T.N_STAGES, : T.N_STAGES]


def test_dop853_shapes_and_row_sums():
    assert T.A.shape == (T.N_DENSE_STAGES, T.N_DENSE_STAGES) and T.C.shape == (T.N_DENSE_STAGES,)
    assert np.all(np.triu(T.A) == 0.0)  # explicit
    np.testing.assert_allclose(T.A.sum(axis=1), T.C, rtol=0, atol=TOL)
    assert T.C[0] == 0.0 and T.C[T.N_STAGES - 1] == 1.0 and T.C[T.N_STAGES] == 1.0


def test_dop853_weights():
    assert T.B.sum() == pytest.approx(1.0, abs=TOL)
    np.testing.assert_array_equal(T.A[T.N_STAGES, : T.N_STAGES], T.B)  # the FSAL stage sits at y_new
    assert T.E5.sum() == pytest.approx(0.0, abs=TOL) and T.E3.sum() == pytest.approx(0.0, abs=TOL)
    assert T.E5[T.N_STAGES] == 0.0 and T.E3[T.N_STAGES] == 0.0  # the FSAL stage carries no error weight


@pytest.mark.parametrize("order", range(1, 9))
def test_dop853_order_conditions(order):
    assert np.max(np.abs(order_residuals(A853, T.B, order))) < 1e-12


def test_dop853_is_not_order_nine():
    assert np.max(np.abs(order_residuals(A853, T.B, 9))) > 1e-6


def test_dop853_embedded_estimates_have_orders_five_and_three():
    """``B − E5`` is a 5th-order and ``B − E3`` a 3rd-order weight vector of the same stages."""
    for e, order in ((T.E5, 5), (T.E3, 3)):
        b_low = T.B - e[: T.N_STAGES]
        for k in range(1, order + 1):
            assert np.max(np.abs(order_residuals(A853, b_low, k))) < 1e-12
        assert np.max(np.abs(order_residuals(A853, b_low, order + 1))) > 1e-6


def test_dop853_dense_output_matches_the_step_ends():
    """The continuous extension's coefficients: F[3:] = h D K vanish on a constant field, and D has 4 rows."""
    assert T.D.shape == (4, T.N_DENSE_STAGES)
    # for f ≡ 1 (all K equal) the solution is linear in x, so the higher coefficients vanish
    np.testing.assert_allclose(T.D.sum(axis=1), 0.0, atol=1e-12)


# ---------------------------------------------------------------- DOPRI5


def test_dopri5_shapes_row_sums_and_weights():
    assert T.DP5_A.shape == (7, 7) and T.DP5_C.shape == (7,)
    assert np.all(np.triu(T.DP5_A) == 0.0)
    np.testing.assert_allclose(T.DP5_A.sum(axis=1), T.DP5_C, rtol=0, atol=TOL)
    assert T.DP5_B.sum() == pytest.approx(1.0, abs=TOL)
    np.testing.assert_array_equal(T.DP5_A[6, :6], T.DP5_B)  # FSAL
    assert T.DP5_E.sum() == pytest.approx(0.0, abs=TOL)


@pytest.mark.parametrize("order", range(1, 6))
def test_dopri5_order_conditions(order):
    b = np.append(T.DP5_B, 0.0)
    assert np.max(np.abs(order_residuals(T.DP5_A, b, order))) < 1e-12


def test_dopri5_orders_are_exactly_five_and_four():
    b = np.append(T.DP5_B, 0.0)
    assert np.max(np.abs(order_residuals(T.DP5_A, b, 6))) > 1e-6
    b_hat = b - T.DP5_E  # the embedded 4th-order weights (they use the FSAL stage)
    for k in range(1, 5):
        assert np.max(np.abs(order_residuals(T.DP5_A, b_hat, k))) < 1e-12
    assert np.max(np.abs(order_residuals(T.DP5_A, b_hat, 5))) > 1e-6


def test_dopri5_dense_output():
    """At x = 1 the continuous extension gives the step's weights; at every x it has order 4."""
    np.testing.assert_allclose(T.DP5_P.sum(axis=1), np.append(T.DP5_B, 0.0), atol=TOL)
    for x in (0.2, 0.5, 0.9):
        bx = T.DP5_P @ (x ** np.arange(1, 5))  # weights of y(t + x h) = y + h Σ bx_i k_i
        for k in range(1, 5):  # Σ bx_i Φ_i(τ) = x^|τ| / γ(τ), trees up to order 4
            res = [bx @ weights(T.DP5_A, t) - x ** size(t) / density(t) for t in trees(k)]
            assert np.max(np.abs(res)) < 1e-12


# ---------------------------------------------------------------- the data against SciPy's, bit for bit


def _same_bits(ours, theirs):
    theirs = np.ascontiguousarray(theirs, dtype=np.float64)
    return ours.shape == theirs.shape and ours.tobytes() == theirs.tobytes()


def test_dop853_coefficients_are_scipys_doubles():
    """Every coefficient is the double SciPy's DOP853 uses (signs of zeros included)."""
    from scipy.integrate._ivp import dop853_coefficients as scipy853  # only here: the module is private

    expected_A = np.array(scipy853.A, dtype=np.float64)
    expected_A[T.N_STAGES, : T.N_STAGES] = scipy853.B  # our row 12 is the FSAL stage
    assert _same_bits(T.A, expected_A)
    assert _same_bits(T.B, scipy853.B)
    assert _same_bits(T.C, scipy853.C)
    assert _same_bits(T.E5, scipy853.E5)
    assert _same_bits(T.E3, scipy853.E3)
    assert _same_bits(T.D, scipy853.D)


def test_dopri5_coefficients_are_scipys_doubles():
    from scipy.integrate import RK45

    expected_A = np.zeros((7, 7))
    expected_A[:6, :5] = RK45.A
    expected_A[6, :6] = RK45.B
    assert _same_bits(T.DP5_A, expected_A)
    assert _same_bits(T.DP5_B, RK45.B)
    assert _same_bits(T.DP5_C, np.append(RK45.C, 1.0))
    assert _same_bits(T.DP5_E, RK45.E)
    assert _same_bits(T.DP5_P, RK45.P)


def test_arrays_are_contiguous_float64():
    for name in ("A", "B", "C", "D", "E3", "E5", "DP5_A", "DP5_B", "DP5_C", "DP5_E", "DP5_P"):
        a = getattr(T, name)
        assert a.dtype == np.float64 and a.flags["C_CONTIGUOUS"], name


def test_importing_the_solver_does_not_import_scipy_integrate():
    """The coefficients are data here: no ``scipy.integrate`` (250 ms) on import. (Numba imports the top-level
    ``scipy`` package itself; the module's own imports are checked in test_kernels.py.)"""
    import subprocess
    import sys

    code = "import sys, rotorrub.solver.integrator; print(sorted(m for m in sys.modules if m.startswith('scipy.integrate')))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
