"""Pseudo-arclength continuation (PALC) of ``F(x, λ) = 0`` with event location (docs/continuation.md §3).

A problem is data (:class:`ContinuationProblem`): the residual ``F``, its
Jacobian ``(F_x, F_λ)``, the parameter's name and bounds, what to compute at a
point (``describe``) and the test functions of the events to detect; the
algorithm here knows nothing of rotors. From a point ``u_k = (x_k, λ_k)`` with
unit tangent ``t_k`` (the null vector of ``[F_x F_λ]``, oriented so that
``t_k · t_{k−1} > 0``) a step of length ``ds``

* predicts ``u = u_k + ds t_k`` and corrects it by Newton on
  ``F(u) = 0, t_k · (u − u_k) = ds`` (the pseudo-arclength condition, Keller 1977),
  so that folds in λ are passed and the branch's other side is traced;
* adapts ``ds``: halved on a failed corrector (down to ``ds_min``, where the
  branch ends with the reason), grown ×1.5 after an easy one (up to ``ds_max``).

Events. A test function that changes sign between two points (the λ component
of the tangent for a fold, the eigenvalue tests of the problem for Hopf,
period-doubling, Neimark–Sacker, ``r_min − 1`` for grazing) is located by
bisection on the arclength ``s`` between them, each trial point corrected onto
the branch, until ``|Δs| ≤ locate_tol``. A piecewise-smooth field (one that has
``region``/``switching``) is continued one smooth branch (``mode``) at a time:
when a point lands in another region, the boundary (a zero of the continuous
``switching``) is located the same way, stored as a special point, and the
continuation goes on from it with the new region's branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .newton import newton


@dataclass(frozen=True)
class ContinuationSettings:
    """Step bounds, tolerances and limits of a continuation run."""

    ds: float = 0.02
    ds_min: float = 1e-7
    ds_max: float = 0.25
    max_points: int = 200
    tol: float = 1e-10
    max_iter: int = 10
    easy_iterations: int = 3
    locate_tol: float = 1e-10
    max_locate: int = 80


@dataclass
class ContinuationProblem:
    """``F(x, λ; mode) = 0`` as data.

    ``residual(x, lam, mode) -> F`` (n,), ``jacobian(x, lam, mode) -> (F_x (n, n), F_λ (n,))``;
    ``describe(x, lam, mode) -> dict`` computes what a point carries (stability,
    radii, ...) once; ``tests(info, tangent) -> dict[name, float]`` are the
    event test functions; ``confirm(name, info) -> bool`` rejects a false zero
    (a neutral saddle for the Hopf test); ``region(x, lam)`` and
    ``switching(x, lam, mode)`` (≥ 0 inside region ``mode``) make it piecewise;
    ``boundary_type(old, new) -> str`` names a region change; ``on_accept(x, lam)``
    is called at each accepted point (a moving phase condition);
    ``corrector_jacobian`` (default ``jacobian``) may be a cheaper approximation
    used only inside the corrector (the converged point does not depend on it;
    tangents always use ``jacobian``).
    """

    residual: Callable
    jacobian: Callable
    parameter: str
    bounds: tuple[float, float] = (-math.inf, math.inf)
    describe: Callable = lambda x, lam, mode: {}
    tests: Callable = lambda info, tangent: {}
    confirm: Callable = lambda name, info: True
    region: Callable | None = None
    switching: Callable | None = None
    boundary_type: Callable = lambda old, new: "boundary"
    on_accept: Callable | None = None
    valid: Callable = lambda info: (True, "")
    corrector_jacobian: Callable | None = None
    corrector_step_tol: float = 1e-9


@dataclass
class RawPoint:
    """One corrected point: ``x``, ``lam``, unit tangent, branch mode, corrector iterations, ``info``."""

    x: np.ndarray
    lam: float
    tangent: np.ndarray
    mode: int
    iterations: int
    info: dict[str, Any]


@dataclass
class RawEvent:
    """A located special point (``type``) with its point."""

    type: str
    point: RawPoint


@dataclass
class ContinuationRun:
    points: list[RawPoint] = field(default_factory=list)
    events: list[RawEvent] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""


def _tangent(problem, x, lam, mode, previous):
    """Unit null vector of ``[F_x F_λ]`` with ``previous · t = 1`` before normalising."""
    fx, fl = problem.jacobian(x, lam, mode)
    n = len(x)
    a = np.zeros((n + 1, n + 1))
    a[:n, :n] = fx
    a[:n, n] = fl
    a[n] = previous
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    t = np.linalg.solve(a, rhs)
    return t / np.linalg.norm(t)


def _correct(problem, settings, u0, t0, ds, mode):
    """Newton on ``F(u) = 0, t0·(u − u0) = ds`` from the predictor ``u0 + ds t0``."""
    n = len(u0) - 1

    def res(u):
        f = problem.residual(u[:n], u[n], mode)
        return np.append(f, t0 @ (u - u0) - ds)

    jacobian = problem.corrector_jacobian or problem.jacobian

    def jac(u):
        fx, fl = jacobian(u[:n], u[n], mode)
        a = np.empty((n + 1, n + 1))
        a[:n, :n] = fx
        a[:n, n] = fl
        a[n] = t0
        return a

    return newton(res, jac, u0 + ds * t0, tol=settings.tol, step_tol=problem.corrector_step_tol, max_iter=settings.max_iter,
                  max_step=max(abs(ds), 1e-12) * 2.0, broyden=problem.corrector_jacobian is not None)


def _point(problem, u, t_prev, mode, iterations):
    n = len(u) - 1
    x, lam = u[:n].copy(), float(u[n])
    tangent = _tangent(problem, x, lam, mode, t_prev)
    return RawPoint(x, lam, tangent, mode, iterations, problem.describe(x, lam, mode))


def _u(point):
    return np.append(point.x, point.lam)


def _bisect(problem, settings, start: RawPoint, ds: float, value: Callable[[RawPoint], float]):
    """The point between ``start`` (s = 0) and ``s = ds`` along ``start.tangent`` where ``value`` changes sign."""
    u0, t0 = _u(start), start.tangent
    f0 = value(start)
    lo, hi = 0.0, ds
    best = None
    for _ in range(settings.max_locate):
        mid = 0.5 * (lo + hi)
        res = _correct(problem, settings, u0, t0, mid, start.mode)
        if not res.converged:
            break
        p = _point(problem, res.x, t0, start.mode, res.iterations)
        best = p
        if np.sign(value(p)) == np.sign(f0):
            lo = mid
        else:
            hi = mid
        if abs(hi - lo) <= settings.locate_tol:
            break
    return best


def continue_problem(problem: ContinuationProblem, x0, lam0: float, direction: float,
                     settings: ContinuationSettings | None = None, mode: int = 0,
                     stop_at: float | None = None, seed=None) -> ContinuationRun:
    """Trace the branch through the solution ``(x0, lam0)`` (already corrected) in the λ direction ``direction``.

    ``stop_at`` ends the branch with a point located exactly at ``λ = stop_at``;
    ``seed`` (a vector of ``(x, λ)``) orients the first tangent instead of the λ direction.
    """
    settings = settings or ContinuationSettings()
    run = ContinuationRun()
    x0 = np.asarray(x0, dtype=float)
    n = len(x0)
    if seed is None:
        seed = np.zeros(n + 1)
        seed[n] = 1.0 if direction >= 0 else -1.0
    seed = np.asarray(seed, dtype=float)
    try:
        tangent = _tangent(problem, x0, float(lam0), mode, seed)
    except np.linalg.LinAlgError:
        run.status, run.reason = "failed", "singular Jacobian at the start (a bifurcation point; start elsewhere)"
        return run
    current = RawPoint(x0.copy(), float(lam0), tangent, mode, 0, problem.describe(x0, float(lam0), mode))
    ok, why = problem.valid(current.info)
    if not ok:
        run.status, run.reason = "failed", f"at the start {problem.parameter} = {float(lam0):.6g}: {why}"
        return run
    if problem.on_accept is not None:
        problem.on_accept(current.x, current.lam)
    run.points.append(current)
    tests_prev = problem.tests(current.info, current.tangent)
    ds = settings.ds
    lo, hi = problem.bounds
    while len(run.points) < settings.max_points:
        res = _correct(problem, settings, _u(current), current.tangent, ds, current.mode)
        if not res.converged:
            if ds * 0.5 < settings.ds_min:
                run.status, run.reason = "stopped", f"corrector failed at the minimum step ({res.reason})"
                return run
            ds *= 0.5
            continue
        try:
            new = _point(problem, res.x, current.tangent, current.mode, res.iterations)
        except np.linalg.LinAlgError:
            ds *= 0.5
            if ds < settings.ds_min:
                run.status, run.reason = "stopped", "singular extended Jacobian at the minimum step"
                return run
            continue
        # a change of region: locate the boundary, continue on the new branch from it
        if problem.region is not None:
            region = problem.region(new.x, new.lam)
            if region != current.mode:
                edge = _bisect(problem, settings, current, ds, lambda p: problem.switching(p.x, p.lam, current.mode))
                if edge is None:
                    run.status, run.reason = "stopped", "could not locate a region boundary"
                    return run
                region_after = _region_after(problem, edge, ds)
                run.events.append(RawEvent(problem.boundary_type(current.mode, region_after), edge))
                try:
                    tangent = _tangent(problem, edge.x, edge.lam, region_after, edge.tangent)
                except np.linalg.LinAlgError:
                    run.status, run.reason = "stopped", "singular Jacobian at a region boundary"
                    return run
                current = RawPoint(edge.x, edge.lam, tangent, region_after, edge.iterations,
                                   problem.describe(edge.x, edge.lam, region_after))
                ok, why = problem.valid(current.info)
                if not ok:  # never a point on the branch that could not be evaluated
                    run.status, run.reason = "stopped", f"at the region boundary {problem.parameter} = {edge.lam:.6g}: {why}"
                    return run
                run.points.append(current)
                tests_prev = problem.tests(current.info, current.tangent)
                continue
        ok, why = problem.valid(new.info)
        if not ok:
            run.status, run.reason = "stopped", why
            return run
        # the end value of the parameter (or the problem's bounds) crossed: end exactly there
        crossed = False
        for limit in ([stop_at] if stop_at is not None else []) + [lo, hi]:
            if math.isfinite(limit) and (current.lam - limit) * (new.lam - limit) < 0:
                crossed = True
                end = _bisect(problem, settings, current, ds, lambda p, v=limit: p.lam - v)
                if end is None:  # no point could be put on the end value: a shorter step, else say so
                    if ds * 0.5 >= settings.ds_min:
                        break
                    run.status, run.reason = "stopped", (
                        f"the last step crossed {problem.parameter} = {limit:g} but the corrector found no point "
                        f"there, even at the minimum step; the branch ends at {problem.parameter} = {current.lam:.6g}")
                    return run
                end = _at_value(problem, settings, end, limit)
                ok, why = problem.valid(end.info)
                if not ok:  # the end value reached, but its point could not be evaluated: say so
                    run.status, run.reason = "stopped", (f"at {problem.parameter} = {limit:g}: {why}; the branch "
                                                         f"ends at {problem.parameter} = {current.lam:.6g}")
                    return run
                _record_events(problem, settings, run, current, end, ds, tests_prev)
                run.points.append(end)
                run.status, run.reason = "ok", f"reached {problem.parameter} = {limit:g}"
                return run
        if crossed:
            ds *= 0.5
            continue
        tests_new = _record_events(problem, settings, run, current, new, ds, tests_prev)
        if problem.on_accept is not None:
            problem.on_accept(new.x, new.lam)
        run.points.append(new)
        tests_prev = tests_new
        current = new
        if res.iterations <= settings.easy_iterations:
            ds = min(ds * 1.5, settings.ds_max)
    target = f" before {problem.parameter} = {stop_at:g}" if stop_at is not None else ""
    run.status, run.reason = "stopped", (f"reached max_points = {settings.max_points}{target}; the branch may go on "
                                         "(raise max_points)")
    return run


def _at_value(problem, settings, point: RawPoint, lam: float) -> RawPoint:
    """``point`` moved onto ``λ = lam`` exactly (Newton in ``x`` at fixed λ; ``point`` itself if that fails)."""
    res = newton(lambda x: problem.residual(x, lam, point.mode), lambda x: problem.jacobian(x, lam, point.mode)[0],
                 point.x, tol=settings.tol, step_tol=1e-9, max_iter=settings.max_iter)
    if not res.converged:
        return point
    try:
        return _point(problem, np.append(res.x, lam), point.tangent, point.mode, res.iterations)
    except np.linalg.LinAlgError:
        return point


def _region_after(problem, edge: RawPoint, ds: float) -> int:
    """The region just beyond a located boundary point, along its tangent."""
    step = max(abs(ds) * 1e-6, 1e-9)
    u = _u(edge) + step * edge.tangent
    n = len(edge.x)
    return problem.region(u[:n], u[n])


def _repeated(run, name, point, tol: float = 1e-8) -> bool:
    """Whether an event of this type was already located at this point (a branch zigzagging on one spot)."""
    for ev in run.events:
        if ev.type == name and abs(ev.point.lam - point.lam) <= tol * (1.0 + abs(point.lam)) \
                and np.max(np.abs(ev.point.x - point.x)) <= 1e-6 * (1.0 + np.max(np.abs(point.x))):
            return True
    return False


def _record_events(problem, settings, run, a: RawPoint, b: RawPoint, ds, tests_a):
    """Locate every test function that changes sign between ``a`` and ``b``; return the tests at ``b``."""
    tests_b = problem.tests(b.info, b.tangent)
    for name, value_a in tests_a.items():
        value_b = tests_b.get(name)
        if value_b is None or not (np.isfinite(value_a) and np.isfinite(value_b)):
            continue
        if np.sign(value_a) != np.sign(value_b) and value_a != 0.0:
            found = _bisect(problem, settings, a, ds, lambda p, k=name: problem.tests(p.info, p.tangent)[k])
            if found is not None and problem.confirm(name, found.info) and not _repeated(run, name, found):
                run.events.append(RawEvent(name, found))
    return tests_b


__all__ = ["ContinuationSettings", "ContinuationProblem", "ContinuationRun", "RawPoint", "RawEvent", "continue_problem"]
