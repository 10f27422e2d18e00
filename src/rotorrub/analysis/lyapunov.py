"""Lyapunov spectrum of an operating point by the variational equations (MODEL.md §4).

Along a trajectory ``y' = f(τ, y)`` the tangent matrix obeys ``W' = J(τ, y) W``
with the analytic Jacobian ``J = ∂f/∂y`` (:func:`rotorrub.model.field.rub_tangent_rhs`,
20 states). The contact force is continuous at ``r = 1``, so no saltation
matrix is needed (MODEL.md §4). The algorithm (Benettin et al. 1980;
Wolf et al. 1985; Parker & Chua, *Practical numerical algorithms for chaotic
systems*, §3.4):

1. integrate the plain system for ``transient_periods`` forcing periods from
   ``x0`` (the last ``align_periods`` of them with the tangent system, whose
   logarithms are discarded, so that the orthonormal frame is aligned with the
   Oseledets directions before measuring);
2. over the measuring window (``settings.keep`` periods: the kept window of
   :func:`rotorrub.solver.simulate.simulate`) integrate the 21-state system (state,
   ``W`` column-major, and the running integral of the divergence), landing
   on the spin-angle grid ``θ = 2π j / n_qr`` (``n_qr = 1/qr_every`` QR steps a
   forcing period; the step size proposed at the end of one call starts the
   next), and at each grid time re-orthonormalise ``W = Q R`` by modified
   Gram–Schmidt with one re-orthogonalisation pass, accumulating
   ``S_i(τ_j) = Σ ln R_ii``;
3. the exponents are the least-squares slopes of ``S_i(τ)`` over the window
   (``estimator="fit"``, the default) or ``S_i(τ_end)/L`` (``"endpoint"``).
   The fit is a time average of the local exponent with the parabolic weight
   ``∝ (τ − τ_0)(τ_end − τ)``; it removes the bounded oscillation of
   ``ln |W q|`` that a whirl mode with an elliptic (not circular) orbit in
   state space leaves at the ends of the window, so regular motion converges
   like ``1/L²`` instead of ``1/L``.

``divergence_mean`` is the same average of the divergence
``∇·f = −4ζ − H(r−1) β (1 − 1/r) r μ'(v_rel)`` (:func:`rotorrub.model.field.divergence`),
integrated along the trajectory as a 21st state. By Liouville's formula the sum
of the exponents equals it (exactly ``−4ζ`` when friction stays out of its
regularisation band); the two are computed independently, which makes their
agreement a check of the Jacobian. ``error`` is half the difference between
the estimates over the two halves of the window (at least the spread of the
sum about ``divergence_mean``).

For the free linear system the exponents are the real parts of the
eigenvalues of its state matrix (``tests/test_lyapunov.py``).

The 21-state field is registered as piecewise smooth with the integrator
(:func:`rotorrub.solver.integrator.register_piecewise`, with the model's switching
function), so that, like the model's own fields, it is stepped region by
region and no step straddles contact or a friction-band edge. Cost: a spectrum
of the paper's run (800 periods of transient, 200 measured) takes about 1.3
times a plain run of the same point, which lands on 64 samples a period in its
kept window (``benchmarks/bench_lyapunov.py``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from ..model.friction import RAMP, friction_coefficient
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate, register_piecewise
from ..model.field import MODE_BAND, MODE_FREE, divergence, rub_rhs, rub_switching, rub_tangent_branch_rhs, rub_tangent_rhs
from ..model.field import contact_damping_divergence
from ..model.parameters import P_BETA, P_LAW, P_MU, P_R, P_RATE, P_SPEED, P_VMIN, P_ZETA
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings, parse_state
from ..solver.simulate import sample_times

N_TANGENT = 21  # 4 states, 16 tangent entries, the divergence integral
ESTIMATORS = ("fit", "endpoint")


@njit(cache=True)
def tangent_divergence_rhs(t, y, p, dydt):
    """The 21-state field: :func:`~rotorrub.model.field.rub_tangent_rhs` and ``D' = ∇·f``."""
    rub_tangent_rhs(t, y[:20], p, dydt[:20])
    dydt[20] = divergence(t, y, p)


@njit(cache=True)
def branch_divergence(t, y, p, mode):
    """``∇·f`` of the smooth branch ``mode`` of the field (equals :func:`~rotorrub.model.field.divergence` in its region).

    ``−4ζ − β g r μ'(v_rel)`` with ``g = 1 − 1/r`` and ``μ'`` of the branch:
    ``μ0/v_min`` on the ramp band, 0 on the sliding branches, the law's own
    derivative for ``tanh``; ``−4ζ`` on the free branch. ``mode < 0``: the
    state's own region, i.e. :func:`~rotorrub.model.field.divergence`.
    """
    if mode < 0:
        return divergence(t, y, p)
    base = -4.0 * p[P_ZETA]
    damping = contact_damping_divergence(t, y, p, mode)  # 0 without contact damping
    if damping != 0.0:
        base += damping
    if mode == MODE_FREE or p[P_MU] == 0.0:
        return base
    law = int(p[P_LAW])
    if law == RAMP and mode != MODE_BAND:
        return base
    x, yy, u, w = y[0], y[1], y[2], y[3]
    r = math.sqrt(x * x + yy * yy)
    if law == RAMP:
        dmu = p[P_MU] / p[P_VMIN]
    else:
        thd = p[P_SPEED] + p[P_RATE] * t
        v = p[P_R] * thd + (x * w - yy * u) / r
        _, dmu = friction_coefficient(v, p[P_MU], law, p[P_VMIN])
    return base - p[P_BETA] * (r - 1.0) * dmu  # β (1 − 1/r) r = β (r − 1)


@njit(cache=True)
def tangent_divergence_branch_rhs(t, y, p, mode, dydt):
    """Branch ``mode`` of the 21-state field; returns the state's own region (MODE_* of :mod:`rotorrub.model.field`)."""
    region = rub_tangent_branch_rhs(t, y[:20], p, mode, dydt[:20])
    dydt[20] = branch_divergence(t, y, p, mode)
    return region


# stepped region by region, like the model's own fields (rotorrub.solver.integrator, "Piecewise-smooth fields")
register_piecewise(tangent_divergence_rhs, tangent_divergence_branch_rhs, rub_switching)


@njit(cache=True)
def orthonormalise(y, logs, j):
    """Replace ``W`` (column-major in ``y[4:20]``) by ``Q`` of ``W = QR``; ``logs[j, i] = ln R_ii``.

    Modified Gram–Schmidt with a second pass (“twice is enough”), columns in order.
    """
    for c in range(4):
        b = 4 + 4 * c
        for _ in range(2):
            for k in range(c):
                a = 4 + 4 * k
                dot = 0.0
                for i in range(4):
                    dot += y[a + i] * y[b + i]
                for i in range(4):
                    y[b + i] -= dot * y[a + i]
        nrm = 0.0
        for i in range(4):
            nrm += y[b + i] * y[b + i]
        nrm = math.sqrt(nrm)
        if nrm == 0.0 or not math.isfinite(nrm):
            logs[j, c] = -np.inf if nrm == 0.0 else np.nan
            return False
        logs[j, c] = math.log(nrm)
        for i in range(4):
            y[b + i] /= nrm
    return True


# Not cached: Numba keys a cached specialisation taking a function (``rhs``) on that
# function's per-process identity, so every process would miss and append to the
# index, and pickling the stale keys of earlier processes can fail ("underlying
# object has vanished").
@njit(cache=False)
def tangent_run(rhs, y0, t_grid, p, rtol, atol, h0, max_steps, logs, div, stats):
    """Integrate the 21-state system through ``t_grid`` with a QR at every grid time.

    ``y0`` (21,) starts at ``t_grid[0]`` with ``W`` orthonormal; ``logs[j]``
    (``len(t_grid) − 1`` rows) receives ``ln R_ii`` and ``div[j]`` the
    divergence integral over ``[t_grid[j], t_grid[j+1]]``. ``y0`` is updated
    in place to the final state. Returns ``(status, h_next, steps_left)``.
    """
    y = y0
    out = np.empty((1, N_TANGENT))
    target = np.empty(1)
    h = h0
    budget = max_steps
    for j in range(t_grid.shape[0] - 1):
        target[0] = t_grid[j + 1]
        before = stats[0] + stats[1]
        y[20] = 0.0
        status, _, h = integrate(rhs, t_grid[j], y, target, p, rtol, atol, h, budget, out, stats)
        budget -= stats[0] + stats[1] - before
        if status != STATUS_OK:
            return status, h, budget
        for i in range(N_TANGENT):
            y[i] = out[0, i]
        div[j] = y[20]
        if not orthonormalise(y, logs, j):
            return 1, h, budget  # STATUS_NONFINITE
    return STATUS_OK, h, budget


@dataclass
class LyapunovResult:
    """The Lyapunov spectrum of one operating point.

    ``exponents`` (4,) largest first, per unit τ; ``error`` (4,) their
    estimated uncertainty; ``divergence_mean`` the same time average of
    ``∇·f`` (equal to ``exponents.sum()`` by Liouville); ``status`` ``"ok"`` or
    ``"failed: <reason>"``; ``elapsed_s`` wall time; ``periods`` the measuring
    window in forcing periods; ``history`` ``(τ_j, S_j)`` the cumulative
    logarithms on the QR grid (for convergence plots).
    """

    exponents: np.ndarray
    error: np.ndarray
    divergence_mean: float
    status: str
    elapsed_s: float
    periods: int = 0
    transient_periods: int = 0
    align_periods: int = 0
    qr_per_period: int = 1
    estimator: str = "fit"
    steps: int = 0
    rejected: int = 0
    evaluations: int = 0
    history_t: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    history: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def largest(self) -> float:
        return float(self.exponents[0])

    @property
    def sum(self) -> float:
        return float(np.sum(self.exponents))

    def to_dict(self) -> dict[str, Any]:
        """JSON form: lists of floats (``None`` where not finite)."""
        return {
            "exponents": _floats(self.exponents),
            "error": _floats(self.error),
            "divergence_mean": _float(self.divergence_mean),
            "status": self.status,
            "elapsed_s": self.elapsed_s,
            "periods": self.periods,
            "transient_periods": self.transient_periods,
            "align_periods": self.align_periods,
            "qr_per_period": self.qr_per_period,
            "estimator": self.estimator,
            "stats": {"steps": self.steps, "rejected": self.rejected, "evaluations": self.evaluations},
        }


def _float(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _floats(a):
    return [_float(v) for v in np.asarray(a, dtype=float)]


def qr_steps_per_period(qr_every) -> int:
    """``n_qr = 1/qr_every``: ``qr_every`` is in forcing periods and must be ``1/n`` (at least one QR a period)."""
    allowed = "1/n forcing periods for an integer n >= 1 (1, 0.5, 0.25, ...: at least one QR a period)"
    try:
        q = float(qr_every)
    except (TypeError, ValueError):
        raise ParameterError("qr_every", f"got {qr_every!r}; allowed: {allowed}") from None
    if not math.isfinite(q) or q <= 0.0 or q > 1.0:
        raise ParameterError("qr_every", f"got {qr_every!r}; allowed: {allowed}")
    n = round(1.0 / q)
    if abs(n * q - 1.0) > 1e-9:
        raise ParameterError("qr_every", f"got {qr_every!r}; allowed: {allowed}")
    return int(n)


def _slopes(t, s):
    """Least-squares slopes of the columns of ``s`` against ``t`` (with intercept)."""
    tc = t - t.mean()
    return (tc @ (s - s.mean(axis=0))) / (tc @ tc)


def _estimate(t, s, estimator):
    if estimator == "fit":
        return _slopes(t, s)
    return (s[-1] - s[0]) / (t[-1] - t[0])


def lyapunov_spectrum(
    params: RotorParameters,
    settings: SimulationSettings | None = None,
    x0=None,
    transient_periods: int | None = None,
    qr_every=1,
    align_periods: int | None = None,
    estimator: str = "fit",
) -> LyapunovResult:
    """All four Lyapunov exponents of the point ``params`` (module docstring for the method).

    ``settings`` gives the tolerances, the measuring window (``keep`` periods)
    and, unless ``transient_periods`` is given, the transient
    (``periods − keep``, so the window is the kept window of a plain run).
    ``x0`` overrides ``settings.x0``. ``qr_every`` is the QR interval in forcing
    periods (``1/n``). ``align_periods`` (default ``min(transient, max(10, keep // 2))``)
    is the discarded tangent transient at the end of the transient.

        >>> from rotorrub import RotorParameters, SimulationSettings
        >>> res = lyapunov_spectrum(RotorParameters(speed=3.0), SimulationSettings(periods=300, keep=100))
        >>> res.status, bool(res.exponents[0] < 0)   # no contact: a stable periodic orbit
        ('ok', True)
    """
    settings = SimulationSettings() if settings is None else settings
    if estimator not in ESTIMATORS:
        raise ParameterError("estimator", f"got {estimator!r}; allowed: {', '.join(ESTIMATORS)}")
    n_qr = qr_steps_per_period(qr_every)
    keep = settings.keep
    if transient_periods is None:
        transient_periods = settings.periods - keep
    transient_periods = _count("transient_periods", transient_periods, 0)
    if align_periods is None:
        align_periods = min(transient_periods, max(10, keep // 2))
    align_periods = _count("align_periods", align_periods, 0)
    if align_periods > transient_periods:
        raise ParameterError(
            "align_periods", f"got {align_periods}; allowed: an integer <= transient_periods ({transient_periods})"
        )
    x = np.array(parse_state(settings.x0 if x0 is None else x0), dtype=np.float64)
    p = params.pack()
    if params.zeta_s != 0.0:
        # linear contact damping makes the field jump at contact onset; the tangent map then
        # needs the saltation matrix model.field.contact_saltation, which the integrator does not apply
        return LyapunovResult(
            periods=keep, transient_periods=transient_periods, align_periods=align_periods, qr_per_period=n_qr,
            estimator=estimator, steps=0, rejected=0, evaluations=0,
            exponents=np.full(4, np.nan), error=np.full(4, np.nan), divergence_mean=float("nan"),
            status="failed: linear contact damping (zeta_s > 0) needs a saltation matrix at contact onset, "
            "not applied by the integrator yet; use the Hunt-Crossley form (zeta_hc) for Lyapunov spectra",
            elapsed_s=0.0,
        )
    stats = np.zeros(3, dtype=np.int64)
    budget = settings.max_steps
    start = time.perf_counter()

    def result(**outcome):
        """A LyapunovResult with this run's settings and counters, plus ``outcome``."""
        return LyapunovResult(
            periods=keep,
            transient_periods=transient_periods,
            align_periods=align_periods,
            qr_per_period=n_qr,
            estimator=estimator,
            steps=int(stats[0]),
            rejected=int(stats[1]),
            evaluations=int(stats[2]),
            **outcome,
        )

    def failed(code, where):
        return result(
            exponents=np.full(4, np.nan),
            error=np.full(4, np.nan),
            divergence_mean=float("nan"),
            status=f"failed: {STATUS_MESSAGES.get(code, 'unknown')} ({where})",
            elapsed_s=time.perf_counter() - start,
        )

    # 1. plain transient
    plain = transient_periods - align_periods
    t_start = 0.0
    h = 0.0
    if plain > 0:
        t_end = sample_times(params, plain, 1, 1)
        out = np.empty((1, 4))
        status, _, h = integrate(rub_rhs, 0.0, x, t_end, p, settings.rtol, settings.atol, 0.0, budget, out, stats)
        if status != STATUS_OK:
            return failed(status, "transient")
        budget -= int(stats[0] + stats[1])
        x = out[0].copy()
        t_start = float(t_end[0])
    y = np.zeros(N_TANGENT)
    y[:4] = x
    for c in range(4):
        y[4 + 5 * c] = 1.0  # W = I, column-major

    # 2a. tangent alignment (logs discarded)
    if align_periods > 0:
        grid = np.concatenate(([t_start], sample_times(params, plain * n_qr + 1, align_periods * n_qr, n_qr)))
        logs = np.empty((grid.shape[0] - 1, 4))
        div = np.empty(grid.shape[0] - 1)
        status, h, budget = tangent_run(
            tangent_divergence_rhs, y, grid, p, settings.rtol, settings.atol, h, budget, logs, div, stats
        )
        if status != STATUS_OK:
            return failed(status, "alignment")
        t_start = float(grid[-1])

    # 2b. measuring window
    grid = np.concatenate(
        ([t_start], sample_times(params, transient_periods * n_qr + 1, keep * n_qr, n_qr))
    )
    logs = np.empty((grid.shape[0] - 1, 4))
    div = np.empty(grid.shape[0] - 1)
    status, h, budget = tangent_run(
        tangent_divergence_rhs, y, grid, p, settings.rtol, settings.atol, h, budget, logs, div, stats
    )
    if status != STATUS_OK:
        return failed(status, "measuring window")
    elapsed = time.perf_counter() - start

    # 3. estimates
    t = grid
    s = np.vstack([np.zeros((1, 4)), np.cumsum(logs, axis=0)])
    d = np.concatenate([[0.0], np.cumsum(div)])
    exps = _estimate(t, s, estimator)
    dmean = float(_estimate(t, d[:, None], estimator)[0])
    half = t.shape[0] // 2
    if half >= 3:
        e1 = _estimate(t[: half + 1], s[: half + 1], estimator)
        e2 = _estimate(t[half:], s[half:], estimator)
        err = 0.5 * np.abs(e1 - e2)
    else:
        err = np.full(4, np.nan)
    order = np.argsort(-exps, kind="stable")
    exps, err = exps[order], err[order]
    err = np.maximum(err, abs(float(exps.sum()) - dmean))
    return result(
        exponents=exps,
        error=err,
        divergence_mean=dmean,
        status="ok",
        elapsed_s=elapsed,
        history_t=t,
        history=s[:, order],
    )


def _count(name, value, low):
    try:
        v = int(value)
    except (TypeError, ValueError):
        raise ParameterError(name, f"got {value!r}; allowed: an integer >= {low}") from None
    if isinstance(value, bool) or v != value or v < low:
        raise ParameterError(name, f"got {value!r}; allowed: an integer >= {low}")
    return v


def linear_exponents(params: RotorParameters) -> np.ndarray:
    """Exponents of the free linear system: real parts of the eigenvalues of its state matrix, largest first.

    ``A = [[0, I], [−I, −C]]`` with ``C = [[2ζ, Jp Ω], [−Jp Ω, 2ζ]]`` for the
    state ``(φx, φy, φx', φy')`` (MODEL.md §2 without contact and forcing).
    """
    jp = params.Jp * params.speed
    z2 = 2.0 * params.zeta
    a = np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-1.0, 0.0, -z2, -jp],
            [0.0, -1.0, jp, -z2],
        ]
    )
    return np.sort(np.linalg.eigvals(a).real)[::-1]


__all__ = ["LyapunovResult", "lyapunov_spectrum", "linear_exponents", "orthonormalise", "tangent_run",
           "qr_steps_per_period", "tangent_divergence_rhs"]
