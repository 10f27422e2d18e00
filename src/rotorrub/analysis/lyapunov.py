"""Lyapunov spectrum of an operating point by the variational equations (docs/model.md §4).

Along a trajectory ``y' = f(τ, y)`` the tangent matrix obeys ``W' = J(τ, y) W``
with the analytic Jacobian ``J = ∂f/∂y``. Any model (:class:`rotorrub.model.interface.Model`)
with ``n`` states gives ``n`` exponents from its ``tangent_rhs`` on
``n + n² + 1`` states (state, ``W`` column-major, the divergence integral);
what follows is said for the overhung rotor, ``n = 4``. The 21-state system integrated here
is :func:`rotorrub.model.field.rub_tangent_divergence_rhs`: the model's tangent
system (state and ``W`` column-major, 20 states) and, as a 21st state, the
running integral of ``∇·f = tr J`` from the same Jacobian rows; it is
registered there as piecewise smooth, so no step straddles contact or a
friction-band edge. The contact force is continuous at ``r = 1``, so no
saltation matrix is needed (docs/model.md §4). The algorithm (Benettin et al. 1980;
Wolf et al. 1985; Parker & Chua, *Practical numerical algorithms for chaotic
systems*, §3.4):

1. integrate the plain system over the transient (``transient_periods``
   forcing periods from ``x0``), landing every few periods on restart points;
2. align the frame: integrate the tangent system from ``W = I`` over the last
   periods of the transient with a QR at every QR time, logarithms discarded.
   A frame vector leaning by ``ε`` towards an exponent a gap ``g`` away reports
   a log growth off by ``½ ln(1 + ε² e^{−2gτ})``, so the bias it leaves decays
   like ``ε² g e^{−2gT}`` after an alignment of ``T`` (:func:`frame_bias_bound`):
   close exponents need long alignments. A pilot alignment
   (``min(transient, max(10, keep // 2))`` periods) measures the gaps; if they
   ask for more (:func:`alignment_needed`: ``ε² g e^{−2gT} ≤ align_tol``), the
   alignment is redone from the restart point that long before the window
   (at most the whole transient);
3. over the measuring window (``settings.keep`` periods: the kept window of
   :func:`rotorrub.solver.simulate.simulate`) integrate the 21-state system,
   landing on the spin-angle grid ``θ = 2π j / n_qr`` (``n_qr = 1/qr_every``
   QR steps a forcing period), and at each grid time re-orthonormalise
   ``W = Q R`` by modified Gram–Schmidt with one re-orthogonalisation pass,
   accumulating ``S_i(τ_j) = Σ ln R_ii``;
4. the exponents are the least-squares slopes of ``S_i(τ)`` over the window
   (``estimator="fit"``, the default) or ``S_i(τ_end)/L`` (``"endpoint"``).
   The fit is a time average of the local exponent with the parabolic weight
   ``∝ (τ − τ_0)(τ_end − τ)``; it removes the bounded oscillation of
   ``ln |W q|`` that a whirl mode with an elliptic (not circular) orbit in
   state space leaves at the ends of the window, so regular motion converges
   like ``1/L²`` instead of ``1/L``.

``divergence_mean`` is the same average of the divergence
``∇·f = −4ζ − H(r−1) β (1 − 1/r) r μ'(v_rel)``. By Liouville's formula the sum
of the exponents equals it (exactly ``−4ζ`` when friction stays out of its
regularisation band); the QR logarithms and the 21st state are integrated
apart, so their agreement checks the integration. ``error`` is, per exponent,
the largest of: the halves' spread (:func:`window_spread`), the frame's
transient bound after the alignment used (:func:`frame_bias_bound`), and
the gap between the sum and ``divergence_mean``. The tests hold it against
closed forms: the real parts of the eigenvalues of the free linear system
(:func:`linear_exponents`) at several speeds, the zero exponent of a
quasi-periodic point and Liouville's sum (``tests/analysis/test_lyapunov.py``).

Cost (``benchmarks/bench_lyapunov.py``, the paper's run: 800 periods of
transient, 200 measured; a shared machine, so ranges): the alignment, and so
the cost, follows from the gaps: 3–7 times a plain run at Ω = 3.0, ê = 0.494
(700 periods aligned for a gap of 0.004), 3.2–4.5 at the Fig. 6 point (800:
a pair 0.011 apart), 1.7–2.4 at Ω = 4.0 (100: the pilot resolves no gap that
asks for more; the error of the close pair λ2–λ4 is then 5e-3); a fixed
``align_periods=100`` costs 1.3–2.9 times, with the larger error it then reports.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from ..model.field import rub_tangent_divergence_rhs
from ..model.interface import Model
from ..model.overhung import as_model
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..solver.simulate import initial_state, prepare, sample_times

N_TANGENT = 21  # the overhung rotor: 4 states, 16 tangent entries, the divergence integral (n + n² + 1 in general)
ESTIMATORS = ("fit", "endpoint")
ALIGN_TOL = 1e-5  # default bound on the frame's transient bias, per unit τ
FRAME_LEAN2 = 4.0  # ε² of a frame started at W = I: leaning at most 63° off its Oseledets directions

# the 21-state field (model/field.py; registered there as piecewise smooth); old name kept
tangent_divergence_rhs = rub_tangent_divergence_rhs


def n_tangent(n_states: int) -> int:
    """Entries of the tangent state ``(y, W, D)``: ``n + n² + 1``."""
    return n_states + n_states * n_states + 1


@njit(cache=True)
def orthonormalise(y, logs, j):
    """Replace ``W`` (column-major in ``y[n:n+n²]``) by ``Q`` of ``W = QR``; ``logs[j, i] = ln R_ii``.

    ``n`` is the number of columns of ``logs``. Modified Gram–Schmidt with a
    second pass (“twice is enough”), columns in order.
    """
    n = logs.shape[1]
    for c in range(n):
        b = n + n * c
        for _ in range(2):
            for k in range(c):
                a = n + n * k
                dot = 0.0
                for i in range(n):
                    dot += y[a + i] * y[b + i]
                for i in range(n):
                    y[b + i] -= dot * y[a + i]
        nrm = 0.0
        for i in range(n):
            nrm += y[b + i] * y[b + i]
        nrm = math.sqrt(nrm)
        if nrm == 0.0 or not math.isfinite(nrm):
            logs[j, c] = -np.inf if nrm == 0.0 else np.nan
            return False
        logs[j, c] = math.log(nrm)
        for i in range(n):
            y[b + i] /= nrm
    return True


# Cached: the 21-state field has a fixed identity (it is registered as piecewise, see
# rotorrub.solver.registry.cacheable), so a new process finds this specialisation again
# (uncached, every process compiled it anew: about 1 s).
@njit(cache=True)
def tangent_run(rhs, y0, t_grid, p, rtol, atol, h0, max_steps, logs, div, stats):
    """Integrate the tangent system (``n + n² + 1`` states, ``n = logs.shape[1]``) through ``t_grid`` with a QR at every grid time.

    ``y0`` starts at ``t_grid[0]`` with ``W`` orthonormal; ``logs[j]``
    (``len(t_grid) − 1`` rows) receives ``ln R_ii`` and ``div[j]`` the
    divergence integral over ``[t_grid[j], t_grid[j+1]]``. ``y0`` is updated
    in place to the final state. Returns ``(status, h_next, steps_left)``.
    """
    y = y0
    size = y0.shape[0]
    last = size - 1
    out = np.empty((1, size))
    target = np.empty(1)
    h = h0
    budget = max_steps
    for j in range(t_grid.shape[0] - 1):
        target[0] = t_grid[j + 1]
        before = stats[0] + stats[1]
        y[last] = 0.0
        status, _, h = integrate(rhs, t_grid[j], y, target, p, rtol, atol, h, budget, out, stats)
        budget -= stats[0] + stats[1] - before
        if status != STATUS_OK:
            return status, h, budget
        for i in range(size):
            y[i] = out[0, i]
        div[j] = y[last]
        if not orthonormalise(y, logs, j):
            return 1, h, budget  # STATUS_NONFINITE
    return STATUS_OK, h, budget


@dataclass
class LyapunovResult:
    """The Lyapunov spectrum of one operating point.

    ``exponents`` (2n,) largest first, per unit τ (``n`` degrees of freedom,
    ``2n = n_states``); ``error`` their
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


def _estimates(t, logs, estimator):
    """Exponents (QR column order) and those of the window's two halves, from the QR logarithms.

    ``S_i(τ_j) = Σ_{k<j} ln R_ii(τ_k)``; the halves' estimates are NaN on windows
    of fewer than 6 QR intervals. Returns ``(exponents, first, second, S)``.
    """
    s = np.vstack([np.zeros((1, logs.shape[1])), np.cumsum(logs, axis=0)])
    exps = _estimate(t, s, estimator)
    half = t.shape[0] // 2
    if half >= 3:
        first = _estimate(t[: half + 1], s[: half + 1], estimator)
        second = _estimate(t[half:], s[half:], estimator)
    else:
        first = second = np.full(logs.shape[1], np.nan)
    return exps, first, second, s


def window_spread(exponents, first, second) -> np.ndarray:
    """The larger distance of the two halves' estimates from the whole window's.

    An estimate that converges like ``1/L^p`` is ``2^p`` times further off on a
    half, so the spread bounds the whole window's error by ``2^p − 1 ≥ 1``;
    when the halves scatter about the truth it is at least their half-difference.
    """
    return np.maximum(np.abs(exponents - first), np.abs(exponents - second))


def frame_bias_bound(exponents, aligned_for: float) -> np.ndarray:
    """Bound on the bias the Gram–Schmidt frame's transient leaves in each exponent.

    A frame vector that leans by ``ε`` towards the direction of exponent ``λ_j``
    while measuring ``λ_i`` grows like ``e^{λ_i τ} (1 + ε² e^{−2 g τ})^{1/2}``
    with the gap ``g = |λ_i − λ_j|``, so the log it reports departs from
    ``λ_i τ`` by ``½ ln(1 + ε² e^{−2gτ})``: its slope, the bias of the
    exponent, is at most ``ε² g e^{−2 g T}`` after an alignment of ``T``.
    ``ε² ≤`` :data:`FRAME_LEAN2` (4: a frame started at ``W = I`` leans at most
    63° off the Oseledets directions) is an assumption; on the free linear
    points of the tests (8 speeds × 5 run lengths × 2 estimators) the true
    error stays below 0.6 of the error reported with it. The bound is the
    largest such term over ``j ≠ i``; nearly equal exponents (``g → 0``, e.g.
    a whirl mode's pair) contribute ``ε²`` times their small difference.
    """
    lam = np.asarray(exponents, dtype=float)
    g = np.abs(lam[:, None] - lam[None, :])
    terms = FRAME_LEAN2 * g * np.exp(-2.0 * g * max(float(aligned_for), 0.0))
    np.fill_diagonal(terms, 0.0)
    return terms.max(axis=1)


def alignment_needed(exponents, spread, align_tol: float) -> float:
    """Alignment time ``T`` (in τ) after which :func:`frame_bias_bound` is at most ``align_tol``.

    ``ε² g e^{−2gT} ≤ tol`` ⇔ ``T ≥ ln(ε² g/tol)/(2g)`` (``ε²`` = :data:`FRAME_LEAN2`), over the gaps ``g`` between
    neighbouring exponents that the estimate resolves (``g`` above ``tol`` and
    above the sum of the two estimates' spreads). An unresolved gap is
    below the estimate's own uncertainty and contributes at most itself.
    ``spread`` is the pilot's half-difference between its halves' estimates.
    """
    order = np.argsort(-np.asarray(exponents, dtype=float), kind="stable")
    lam = np.asarray(exponents, dtype=float)[order]
    noise = np.asarray(spread, dtype=float)[order]
    need = 0.0
    for i in range(lam.shape[0] - 1):
        gap = lam[i] - lam[i + 1]
        floor = noise[i] + noise[i + 1]
        if not (math.isfinite(gap) and math.isfinite(floor)) or gap <= max(align_tol, floor):
            continue
        need = max(need, math.log(FRAME_LEAN2 * gap / align_tol) / (2.0 * gap))
    return need


def _qr_grid(params, first_period, last_period, n_qr):
    """QR times from the start of period ``first_period`` to the start of ``last_period``, ``n_qr`` a period."""
    return sample_times(params, first_period * n_qr, (last_period - first_period) * n_qr + 1, n_qr)


def _fresh_frame(x):
    """The tangent start: state ``x``, ``W = I`` (column-major), divergence integral 0."""
    n = x.shape[0]
    y = np.zeros(n_tangent(n))
    y[:n] = x
    for c in range(n):
        y[n + (n + 1) * c] = 1.0
    return y


def lyapunov_spectrum(
    params: RotorParameters | Model,
    settings: SimulationSettings | None = None,
    x0=None,
    transient_periods: int | None = None,
    qr_every=1,
    align_periods: int | None = None,
    estimator: str = "fit",
    align_tol: float = ALIGN_TOL,
) -> LyapunovResult:
    """All Lyapunov exponents of the point ``params`` (module docstring for the method).

    ``params``: a :class:`~rotorrub.model.interface.Model` (``n_states`` exponents
    from its ``tangent_rhs`` on ``tangent_pack()``), or the
    :class:`RotorParameters` of the overhung rotor (four).

    ``settings`` gives the tolerances, the measuring window (``keep`` periods)
    and, unless ``transient_periods`` is given, the transient
    (``periods − keep``, so the window is the kept window of a plain run).
    ``x0`` overrides ``settings.x0``. ``qr_every`` is the QR interval in forcing
    periods (``1/n``). ``align_periods``: the discarded tangent transient at
    the end of the transient; ``None`` (the default) aligns until the frame's
    bias bound (:func:`frame_bias_bound`) is below ``align_tol`` for the gaps
    a pilot alignment of ``min(transient, max(10, keep // 2))`` periods measures,
    or over the whole transient if that is not enough; an integer fixes it.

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
    adaptive = align_periods is None
    pilot = min(transient_periods, max(10, keep // 2)) if adaptive else _count("align_periods", align_periods, 0)
    if pilot > transient_periods:
        raise ParameterError(
            "align_periods", f"got {align_periods}; allowed: an integer <= transient_periods ({transient_periods})"
        )
    align_tol = _positive("align_tol", align_tol)
    model = prepare(as_model(params))
    n = model.n_states
    x = initial_state(model, settings, None if x0 is None else model.parse_state(x0))
    p = model.pack()
    pt = model.tangent_pack()
    plain_rhs, tangent_rhs = model.rhs, model.tangent_rhs
    params = model
    caveat = model.tangent_caveat()
    if caveat is not None:  # e.g. linear contact damping: a jump at contact onset, no saltation matrix applied
        return LyapunovResult(
            periods=keep, transient_periods=transient_periods, align_periods=pilot, qr_per_period=n_qr,
            estimator=estimator, steps=0, rejected=0, evaluations=0,
            exponents=np.full(n, np.nan), error=np.full(n, np.nan), divergence_mean=float("nan"),
            status=f"failed: {caveat}",
            elapsed_s=0.0,
        )
    stats = np.zeros(3, dtype=np.int64)
    budget = settings.max_steps
    rtol, atol = settings.rtol, settings.atol
    start = time.perf_counter()
    aligned = pilot

    def result(**outcome):
        """A LyapunovResult with this run's settings and counters, plus ``outcome``."""
        return LyapunovResult(
            periods=keep,
            transient_periods=transient_periods,
            align_periods=aligned,
            qr_per_period=n_qr,
            estimator=estimator,
            steps=int(stats[0]),
            rejected=int(stats[1]),
            evaluations=int(stats[2]),
            **outcome,
        )

    def failed(code, where):
        return result(
            exponents=np.full(n, np.nan),
            error=np.full(n, np.nan),
            divergence_mean=float("nan"),
            status=f"failed: {STATUS_MESSAGES.get(code, 'unknown')} ({where})",
            elapsed_s=time.perf_counter() - start,
        )

    # 1. plain transient up to the pilot's start, landing on restart points every `spacing` periods
    plain = transient_periods - pilot
    spacing = max(1, pilot // 10) if adaptive else max(plain, 1)
    restart_periods = [k for k in range(0, plain, spacing)] + [plain]
    restart_states = np.empty((len(restart_periods), n))
    restart_states[0] = x
    h = 0.0
    if plain > 0:
        t_end = sample_times(params, 0, plain + 1, 1)[restart_periods[1:]]
        out = np.empty((t_end.shape[0], n))
        status, _, h = integrate(plain_rhs, 0.0, x, t_end, p, rtol, atol, 0.0, budget, out, stats)
        if status != STATUS_OK:
            return failed(status, "transient")
        budget -= int(stats[0] + stats[1])
        restart_states[1:] = out

    # 2a. tangent alignment (logs discarded): the pilot, then, if its gaps ask for more, again from earlier
    y = _fresh_frame(restart_states[-1])
    if pilot > 0:
        grid = _qr_grid(params, plain, transient_periods, n_qr)
        logs = np.empty((grid.shape[0] - 1, n))
        div = np.empty(grid.shape[0] - 1)
        status, h, budget = tangent_run(tangent_rhs, y, grid, pt, rtol, atol, h, budget, logs, div, stats)
        if status != STATUS_OK:
            return failed(status, "alignment")
        if adaptive and plain > 0:
            exps, first, second, _ = _estimates(grid, logs, estimator)
            t_window = float(grid[-1])
            need = alignment_needed(exps, 0.5 * np.abs(first - second), align_tol)
            if t_window - float(grid[0]) < need:
                times = sample_times(params, 0, plain + 1, 1)[restart_periods]
                k = int(np.searchsorted(times, t_window - need, side="right")) - 1
                k = max(k, 0)
                aligned = transient_periods - restart_periods[k]
                y = _fresh_frame(restart_states[k])
                grid = _qr_grid(params, restart_periods[k], transient_periods, n_qr)
                logs = np.empty((grid.shape[0] - 1, n))
                div = np.empty(grid.shape[0] - 1)
                status, h, budget = tangent_run(
                    tangent_rhs, y, grid, pt, rtol, atol, h, budget, logs, div, stats
                )
                if status != STATUS_OK:
                    return failed(status, "alignment")
    t_align = float(_qr_grid(params, transient_periods - aligned, transient_periods, 1)[0])

    # 2b. measuring window
    grid = _qr_grid(params, transient_periods, transient_periods + keep, n_qr)
    logs = np.empty((grid.shape[0] - 1, n))
    div = np.empty(grid.shape[0] - 1)
    status, h, budget = tangent_run(tangent_rhs, y, grid, pt, rtol, atol, h, budget, logs, div, stats)
    if status != STATUS_OK:
        return failed(status, "measuring window")
    elapsed = time.perf_counter() - start

    # 3. estimates and their error: the halves' spread, the frame's transient, Liouville's sum
    exps, first, second, s = _estimates(grid, logs, estimator)
    spread = window_spread(exps, first, second)
    d = np.concatenate([[0.0], np.cumsum(div)])
    dmean = float(_estimate(grid, d[:, None], estimator)[0])
    order = np.argsort(-exps, kind="stable")
    exps, spread = exps[order], spread[order]
    bias = frame_bias_bound(exps, float(grid[0]) - t_align)
    err = np.maximum(np.maximum(spread, bias), abs(float(exps.sum()) - dmean))
    return result(
        exponents=exps,
        error=err,
        divergence_mean=dmean,
        status="ok",
        elapsed_s=elapsed,
        history_t=grid,
        history=s[:, order],
    )


def _positive(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number > 0") from None
    if isinstance(value, bool) or not math.isfinite(v) or v <= 0.0:
        raise ParameterError(name, f"got {value!r}; allowed: a finite number > 0")
    return v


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
    state ``(φx, φy, φx', φy')`` (docs/model.md §2 without contact and forcing).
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



def _warm_kernels() -> None:
    """The 21-state tangent system and its QR steps (the ``lyapunov`` family): typed on a run of one sample."""
    from ..solver.warmup import tiny_record

    logs, div, stats = np.empty((1, 4)), np.empty(1), np.zeros(3, dtype=np.int64)
    y = np.zeros(N_TANGENT)
    y[4:20:5] = 1.0
    tangent_run(rub_tangent_divergence_rhs, y, np.zeros(2), tiny_record(), 1e-8, 1e-10, 0.0, 10, logs, div, stats)


def _declare_kernels() -> None:
    from ..solver.warmup import register_family

    register_family("lyapunov", "the 21-state tangent system and its QR steps: --lyapunov, Lyapunov sweeps",
                    "rotorrub.analysis.lyapunov:_warm_kernels", weight=30.0)


_declare_kernels()  # the kernel family of this room (rotorrub.solver.warmup)

__all__ = ["LyapunovResult", "lyapunov_spectrum", "linear_exponents", "n_tangent", "orthonormalise", "tangent_run",
           "qr_steps_per_period", "frame_bias_bound", "alignment_needed", "tangent_divergence_rhs"]
