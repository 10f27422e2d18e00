"""Synchronous whirl: equilibria of the rotating-frame field, their stability and their branches (docs/continuation.md §2).

An equilibrium ``s* = (qx, qy, 0, 0)`` of :mod:`.frame` is a synchronous
whirl in the fixed frame (``Z = W e^{iΩτ}``, a circle of radius ``r = |W|``
traversed at the spin speed). Its stability is that of the rotating-frame
Jacobian ``J(s*)``: asymptotically stable when every eigenvalue has a negative
real part. Without contact the equilibrium is

    W = m e Ω² / (1 − (1 − Jp) Ω² + 2iζΩ)                       (docs/model.md §4)

and with contact (``r > 1``, slip ``v_rel = (R + r)Ω > 0``, so ``μs = μ0`` off the
band) its radius solves the scalar equation

    r² [(k0 + β g)² + (2ζΩ + β μ0 g)²] = (m e Ω²)²,   g = 1 − 1/r,  k0 = 1 − (1 − Jp)Ω²

(docs/continuation.md §2.2). Events on a branch: ``fold`` (the λ component of
the tangent changes sign), ``hopf`` (a complex pair of eigenvalues crosses the
imaginary axis: the test ``∏_{i<j} (λ_i + λ_j)`` changes sign and the pair is
complex), ``contact`` (the branch reaches r = 1, where the Jacobian jumps) and
``friction_band`` (``|v_rel| = v_min``).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import P_BETA, P_E, P_JP, P_M, P_MU, P_SPEED, P_ZETA
from .frame import rotating_branch_jacobian, rotating_branch_rhs, rotating_switching
from .newton import NewtonResult, newton
from .palc import ContinuationProblem
from .problem import ParameterLens, boundary_type

R_LIMIT = 1e3  # a branch is stopped when its radius passes this (it went to infinity)


def field(s, p, mode) -> np.ndarray:
    out = np.empty(4)
    rotating_branch_rhs(0.0, np.asarray(s, dtype=float), p, mode, out)
    return out


def jacobian(s, p, mode) -> np.ndarray:
    jac = np.empty((4, 4))
    rotating_branch_jacobian(np.asarray(s, dtype=float), p, mode, jac)
    return jac


def region(s, p) -> int:
    out = np.empty(4)
    return int(rotating_branch_rhs(0.0, np.asarray(s, dtype=float), p, -1, out))


def synchronous_free(p) -> complex:
    """``W`` of the no-contact synchronous response (docs/model.md §4)."""
    om = p[P_SPEED]
    return p[P_M] * p[P_E] * om * om / complex(1.0 - (1.0 - p[P_JP]) * om * om, 2.0 * p[P_ZETA] * om)


def synchronous_residual(r: float, p) -> float:
    """``r |k0 + βg + i(2ζΩ + βμ0 g)| − m e Ω²``: zero on the synchronous full-annular-rub branch (slip regime)."""
    om = p[P_SPEED]
    g = 1.0 - 1.0 / r
    k0 = 1.0 - (1.0 - p[P_JP]) * om * om
    return r * math.hypot(k0 + p[P_BETA] * g, 2.0 * p[P_ZETA] * om + p[P_BETA] * p[P_MU] * g) - p[P_M] * p[P_E] * om * om


def state_of(w: complex) -> np.ndarray:
    """The rotating-frame state of ``W = qy − i qx`` at rest in the frame."""
    return np.array([-w.imag, w.real, 0.0, 0.0])


def synchronous_guess(p) -> np.ndarray:
    """A start for Newton: the no-contact response if it stays inside the clearance, else the smallest
    root ``r > 1`` of :func:`synchronous_residual` (the contact branch nearest to contact) turned into ``W``."""
    w = synchronous_free(p)
    if abs(w) <= 1.0:
        return state_of(w)
    grid = 1.0 + np.geomspace(1e-9, 1e3, 4000)
    values = np.array([synchronous_residual(r, p) for r in grid])
    change = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    if len(change) == 0:
        return state_of(w)
    from scipy.optimize import brentq

    r = brentq(synchronous_residual, grid[change[0]], grid[change[0] + 1], args=(p,), xtol=1e-14)
    om = p[P_SPEED]
    g = 1.0 - 1.0 / r
    k0 = 1.0 - (1.0 - p[P_JP]) * om * om
    w = p[P_M] * p[P_E] * om * om / complex(k0 + p[P_BETA] * g, 2.0 * p[P_ZETA] * om + p[P_BETA] * p[P_MU] * g)
    return state_of(w)


def find_equilibrium(p, guess, tol: float = 1e-12) -> tuple[NewtonResult, int]:
    """Newton from ``guess`` on the branch of the guess's region; the solution must lie in that region
    (a solution of one branch's extension into another region is not an equilibrium of the model)."""
    x = np.asarray(guess, dtype=float)
    mode = region(x, p)
    result = newton(lambda s: field(s, p, mode), lambda s: jacobian(s, p, mode), x, tol=tol, step_tol=1e-12, max_iter=40)
    if result.converged and region(result.x, p) != mode:
        result = NewtonResult(result.x, False, result.iterations, result.residual,
                              "Newton left the region of the start (no equilibrium near it; give another x0)")
    return result, mode


def describe(s, p, mode) -> dict:
    """Eigenvalues, stability and radius of an equilibrium (computed once per point)."""
    eig = np.linalg.eigvals(jacobian(s, p, mode))
    order = np.argsort(-eig.real, kind="stable")
    eig = eig[order]
    r = math.hypot(s[0], s[1])
    return {"eigenvalues": eig, "r": r, "stable": bool(np.all(eig.real < 0.0)), "mode": mode}


def hopf_test(eig) -> float:
    """``∏_{i<j} (λ_i + λ_j)``: real, zero when a pair is ``±iω`` (or a neutral saddle ``±a``)."""
    prod = 1.0 + 0.0j
    for i in range(len(eig)):
        for j in range(i + 1, len(eig)):
            prod *= eig[i] + eig[j]
    return float(prod.real)


def is_hopf(eig, tol: float = 1e-6) -> bool:
    """Whether a complex pair sits on the imaginary axis (not a neutral saddle)."""
    return bool(np.any((np.abs(eig.real) < tol * (1.0 + np.abs(eig.imag))) & (np.abs(eig.imag) > 1e-8)))


def equilibrium_problem(lens: ParameterLens) -> ContinuationProblem:
    """The equilibria of the rotating-frame field as a continuation problem in ``lens.name``."""

    def residual(x, lam, mode):
        return field(x, lens.record(lam), mode)

    def jac(x, lam, mode):
        h = lens.step(lam)
        dl = (field(x, lens.record(lam + h), mode) - field(x, lens.record(lam - h), mode)) / (2.0 * h)
        return jacobian(x, lens.record(lam), mode), dl

    def tests(info, tangent):
        return {"fold": float(tangent[-1]), "hopf": hopf_test(info["eigenvalues"])}

    def confirm(name, info):
        return name != "hopf" or is_hopf(info["eigenvalues"], tol=1e-5)

    def valid(info):
        return (info["r"] < R_LIMIT, f"radius above {R_LIMIT:g} (the branch goes to infinity)")

    return ContinuationProblem(
        residual=residual,
        jacobian=jac,
        parameter=lens.name,
        bounds=lens.bounds,
        describe=lambda x, lam, mode: describe(x, lens.record(lam), mode),
        tests=tests,
        confirm=confirm,
        region=lambda x, lam: region(x, lens.record(lam)),
        switching=lambda x, lam, mode: float(rotating_switching(0.0, np.asarray(x, dtype=float), lens.record(lam), mode)),
        boundary_type=boundary_type,
        valid=valid,
    )


__all__ = [
    "describe", "equilibrium_problem", "find_equilibrium", "hopf_test", "is_hopf", "state_of",
    "synchronous_free", "synchronous_guess", "synchronous_residual",
]
