"""Newton's method for ``F(x) = 0`` with a dense Jacobian, returning a result instead of raising.

``x_{k+1} = x_k − J(x_k)⁻¹ F(x_k)``, stopped when ``‖F(x)‖∞ ≤ tol`` and the last
correction ``‖Δx‖∞ ≤ step_tol (1 + ‖x‖∞)``; a non-finite residual, a singular
Jacobian or ``max_iter`` iterations end it with ``converged = False`` and the
reason, so that a branch records the failure at its point and goes on (or stops)
with a message rather than a traceback (docs/continuation.md §3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class NewtonResult:
    """The last iterate and how Newton ended (``reason`` is ``"converged"`` or what went wrong)."""

    x: np.ndarray
    converged: bool
    iterations: int
    residual: float
    reason: str


def newton(
    residual: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    x0,
    tol: float = 1e-10,
    step_tol: float = 1e-10,
    max_iter: int = 20,
    max_step: float | None = None,
    broyden: bool = False,
) -> NewtonResult:
    """Solve ``residual(x) = 0`` from ``x0``; ``jacobian(x)`` is ``∂residual/∂x`` (square).

    ``max_step`` caps ``‖Δx‖∞`` (a damped step in the same direction), which
    keeps a corrector from jumping to another branch. ``broyden``: evaluate
    ``jacobian`` once, at ``x0``, and update it by Broyden's rank-one formula
    ``J ← J + (Δf − J Δx) Δxᵀ / (Δxᵀ Δx)`` (superlinear; for a Jacobian that
    is dear to evaluate, such as a monodromy matrix).
    """
    x = np.array(x0, dtype=float)
    f = np.asarray(residual(x), dtype=float)
    norm = float(np.max(np.abs(f))) if f.size else 0.0
    step = np.inf
    for it in range(max_iter + 1):
        if not np.isfinite(norm):
            return NewtonResult(x, False, it, norm, "non-finite residual (the iterate left the region where the model is defined)")
        if norm <= tol and step <= step_tol * (1.0 + float(np.max(np.abs(x)))):
            return NewtonResult(x, True, it, norm, "converged")
        if it == max_iter:
            break
        if not broyden or it == 0:
            jac = np.array(jacobian(x), dtype=float)
        try:
            dx = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            return NewtonResult(x, False, it, norm, "singular Jacobian (a bifurcation point or a degenerate start)")
        if not np.all(np.isfinite(dx)):
            return NewtonResult(x, False, it, norm, "singular Jacobian (a bifurcation point or a degenerate start)")
        size = float(np.max(np.abs(dx))) if dx.size else 0.0
        if max_step is not None and size > max_step:
            dx *= max_step / size
            size = max_step
        x = x + dx
        step = size
        f_old = f
        f = np.asarray(residual(x), dtype=float)
        norm = float(np.max(np.abs(f))) if f.size else 0.0
        if broyden and np.isfinite(norm):
            jac += np.outer(f - f_old - jac @ dx, dx) / float(dx @ dx)
        if norm <= tol and step <= tol:
            # the residual is at the tolerance and the step was tiny: no need for another solve
            return NewtonResult(x, True, it + 1, norm, "converged")
    return NewtonResult(
        x, False, max_iter, norm,
        f"no convergence in {max_iter} iterations (residual {norm:.3g}; try a smaller step or a closer start)",
    )


__all__ = ["NewtonResult", "newton"]
