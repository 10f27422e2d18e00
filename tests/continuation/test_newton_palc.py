"""Newton and pseudo-arclength continuation on problems with known answers."""

import math

import numpy as np

from rotorrub.continuation.newton import newton
from rotorrub.continuation.palc import ContinuationProblem, ContinuationSettings, continue_problem


def test_newton_converges_quadratically_to_a_known_root():
    res = newton(lambda x: np.array([x[0] ** 2 - 2.0]), lambda x: np.array([[2.0 * x[0]]]), [1.0], tol=1e-14)
    assert res.converged and res.reason == "converged"
    assert abs(res.x[0] - math.sqrt(2.0)) < 1e-15
    assert res.iterations <= 7


def test_newton_failures_are_results_with_a_reason():
    singular = newton(lambda x: np.array([x[0] ** 2 + 1.0]), lambda x: np.array([[2.0 * x[0]]]), [0.0])
    assert not singular.converged and "singular" in singular.reason
    nonfinite = newton(lambda x: np.array([np.nan]), lambda x: np.eye(1), [0.0])
    assert not nonfinite.converged and "non-finite" in nonfinite.reason
    none = newton(lambda x: np.array([x[0] ** 2 + 1.0]), lambda x: np.array([[2.0 * x[0]]]), [0.3], max_iter=5)
    assert not none.converged and "no convergence in 5 iterations" in none.reason


def _cubic():
    """x³ − x − λ = 0: an S-shaped branch with folds at x = ±1/√3, λ = ∓2/(3√3)."""
    return ContinuationProblem(
        residual=lambda x, lam, mode: np.array([x[0] ** 3 - x[0] - lam]),
        jacobian=lambda x, lam, mode: (np.array([[3.0 * x[0] ** 2 - 1.0]]), np.array([-1.0])),
        parameter="lam",
        tests=lambda info, tangent: {"fold": float(tangent[-1])},
    )


def test_palc_passes_both_folds_of_an_s_curve_and_locates_them():
    x0 = -1.5
    run = continue_problem(_cubic(), [x0], x0**3 - x0, +1, ContinuationSettings(ds=0.05, ds_max=0.1, max_points=400),
                           stop_at=2.0)
    assert run.status == "ok" and run.reason == "reached lam = 2"
    folds = [e.point for e in run.events if e.type == "fold"]
    assert len(folds) == 2
    exact = 2.0 / (3.0 * math.sqrt(3.0))
    assert abs(folds[0].lam - exact) < 1e-9 and abs(folds[0].x[0] + 1 / math.sqrt(3)) < 1e-4
    assert abs(folds[1].lam + exact) < 1e-9 and abs(folds[1].x[0] - 1 / math.sqrt(3)) < 1e-4
    # the unstable middle was traced: points with |x| < 1/√3
    assert any(abs(p.x[0]) < 0.3 for p in run.points)
    assert run.points[-1].lam == 2.0
    xs = np.array([p.x[0] for p in run.points])
    np.testing.assert_allclose(xs**3 - xs, [p.lam for p in run.points], atol=1e-9)


def test_palc_goes_round_a_circle_and_reports_the_step_limit():
    circle = ContinuationProblem(
        residual=lambda x, lam, mode: np.array([x[0] ** 2 + lam**2 - 1.0]),
        jacobian=lambda x, lam, mode: (np.array([[2.0 * x[0]]]), np.array([2.0 * lam])),
        parameter="lam",
        tests=lambda info, tangent: {"fold": float(tangent[-1])},
    )
    run = continue_problem(circle, [1.0], 0.0, +1, ContinuationSettings(ds=0.1, ds_max=0.1, max_points=70))
    assert run.status == "stopped" and run.reason.startswith("reached max_points = 70")
    folds = sorted(e.point.lam for e in run.events if e.type == "fold")
    assert len(folds) >= 2 and abs(folds[0] + 1.0) < 1e-9 and abs(folds[-1] - 1.0) < 1e-9


def _line_failing(where) -> ContinuationProblem:
    """x − λ = 0, whose points cannot be evaluated (``describe`` not ok) where ``where(λ)``."""
    return ContinuationProblem(
        residual=lambda x, lam, mode: np.array([x[0] - lam]),
        jacobian=lambda x, lam, mode: (np.array([[1.0]]), np.array([-1.0])),
        parameter="lam",
        describe=lambda x, lam, mode: {"ok": not where(lam)},
        valid=lambda info: (bool(info.get("ok")), "the evaluation failed"),
    )


def test_an_end_point_that_cannot_be_evaluated_stops_the_branch_with_its_reason():
    """Reaching the end value with a point that fails is not 'reached': the branch ends where it was evaluated."""
    settings = ContinuationSettings(ds=0.3, ds_max=0.3, max_points=100)
    # the step beyond λ = 1 can be evaluated, the end point at λ = 1 cannot
    run = continue_problem(_line_failing(lambda lam: abs(lam - 1.0) < 1e-3), [0.0], 0.0, +1, settings, stop_at=1.0)
    assert run.status == "stopped" and "at lam = 1: the evaluation failed" in run.reason
    assert all(p.info["ok"] for p in run.points) and run.points[-1].lam < 1.0
    assert f"ends at lam = {run.points[-1].lam:.6g}" in run.reason
    fine = continue_problem(_line_failing(lambda lam: False), [0.0], 0.0, +1, settings, stop_at=1.0)
    assert fine.status == "ok" and fine.points[-1].lam == 1.0
    # a step that cannot be evaluated stops the branch there, with the reason
    early = continue_problem(_line_failing(lambda lam: lam > 0.5), [0.0], 0.0, +1, settings, stop_at=1.0)
    assert early.status == "stopped" and "the evaluation failed" in early.reason
    assert all(p.info["ok"] for p in early.points) and early.points[-1].lam <= 0.5


def test_a_start_that_cannot_be_evaluated_fails():
    run = continue_problem(_line_failing(lambda lam: True), [0.0], 0.0, +1, ContinuationSettings(), stop_at=1.0)
    assert run.status == "failed" and run.points == [] and "at the start lam = 0" in run.reason
