"""One step attempt: the Dormand–Prince 5(4) pair where it is tried, else (or then) DOP853; error norms; step sizes.

A step of length ``h`` from ``(t, y)`` to ``t_new`` is attempted by
:func:`attempt`: with DOPRI5 first when the driver asks for it (a forced short
step, see :mod:`rotorrub.solver.driver`, "Forced short steps"), and with DOP853
if DOPRI5 was not tried or its error test failed. Both pairs' stages are the
same routine (:mod:`rotorrub.solver.kernels`) with their tableaux; both
errors the same norm (:func:`error_norm`). The step-size rules are here too:
DOP853's controller (:func:`proposal`, :func:`shrunk`) and DOPRI5's reach
(:func:`reach5`); :mod:`rotorrub.solver.integrator` says why these choices.

Stage storage: DOP853's stages live in ``K`` (16 × n: stages 0–11, FSAL 12,
dense output 13–15); DOPRI5's in ``Q`` (7 × n: stage 0 a copy of ``K[0]``,
row 6 the FSAL stage).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernels import dop853_stages, dopri5_stages
from .tableau import DP5_E, DP5_ERROR_ORDER, E3, E5, ERROR_ORDER, N_STAGES

STAT_STEPS, STAT_REJECTED, STAT_EVALS, STAT_EVENTS = 0, 1, 2, 3

METHOD_DOP853 = 8
METHOD_DOPRI5 = 5

SAFETY = 0.9
FAC_MIN = 0.2
FAC_MAX = 10.0
PROBE_FRACTION = 0.25  # DOPRI5 is probed on forced steps shorter than this fraction of DOP853's
REPROBE = 8  # forced DOP853 steps between probes of DOPRI5
_EXPONENT5 = -1.0 / (DP5_ERROR_ORDER + 1)
assert ERROR_ORDER + 1 == 8, "_inv_root8 takes DOP853's controller exponent as -1/8"

# the error weights of each pair, one per stage row they combine
_E5 = np.ascontiguousarray(E5[:N_STAGES])  # DOP853, 5th order: stages 0..11 (the FSAL weight is 0)
_E3 = np.ascontiguousarray(E3[:N_STAGES])  # DOP853, 3rd order
_DP5_E = np.ascontiguousarray(DP5_E)  # DOPRI5: stages 0..6, FSAL included


@njit(cache=True, error_model="numpy", inline="always")
def attempt(rhs, try5, retry, t, h, t_new, y, K, Q, ys, ynew, p, mode, rtol, atol, reach, stats):
    """Attempt a step of length ``h`` from ``(t, y)`` (``K[0] = f(t, y)``) ending at ``t_new``; the new state into ``ynew``.

    If ``try5``, DOPRI5 takes it first (stages in ``Q``); if its error test
    fails and ``retry``, DOP853 takes it (stages in ``K``); without ``try5``,
    DOP853 alone. ``reach`` is DOPRI5's reach in this mode, updated by its
    try (:func:`reach5`). Counts the evaluations and the attempts that fail
    their error test in ``stats``. Returns ``(method, err, first_out, reach,
    tries)``: the pair of the last try and its error (accepted when
    ``err <= 1``), the first node where a stage left region ``mode``
    (:mod:`rotorrub.solver.kernels`), and the number of tries (1 or 2). Inlined into its
    callers (the stepping loop and the redo of :func:`rotorrub.solver.events.cross`).
    """
    method = METHOD_DOP853
    tries = 0
    first_out = 2.0
    err = math.inf
    if try5:
        for i in range(y.shape[0]):
            Q[0, i] = K[0, i]
        first_out = dopri5_stages(rhs, t, h, t_new, y, Q, ys, ynew, p, mode)
        stats[STAT_EVALS] += 6
        err = error_norm(METHOD_DOPRI5, h, y, ynew, K, Q, rtol, atol)
        reach = reach5(reach, h, err)
        tries = 1
        method = METHOD_DOPRI5
        if not err <= 1.0:
            stats[STAT_REJECTED] += 1
            if retry:
                method = METHOD_DOP853
    if method == METHOD_DOP853:
        first_out = dop853_stages(rhs, t, h, t_new, y, K, ys, ynew, p, mode)
        stats[STAT_EVALS] += 12
        err = error_norm(METHOD_DOP853, h, y, ynew, K, Q, rtol, atol)
        tries += 1
        if not err <= 1.0:
            stats[STAT_REJECTED] += 1
    return method, err, first_out, reach, tries


@njit(cache=True, error_model="numpy", inline="always")
def combination(w, S, i):
    """``Σ_s w[s] S[s, i]`` over the rows of ``S`` that ``w`` weights, in stage order, from ``0.0``."""
    acc = 0.0
    for s in range(w.shape[0]):
        acc += w[s] * S[s, i]
    return acc


@njit(cache=True, error_model="numpy")
def error_norm(method, h, y, ynew, K, Q, rtol, atol):
    """The error measure of the last attempt (accept when ``<= 1``); ``inf`` if anything is non-finite.

    Components are scaled by ``atol + rtol·max(|y|, |y_new|)``. DOPRI5: the
    RMS of ``h Σ E_s k_s``. DOP853 (Hairer's measure, HNW I, §II.10):
    ``|h| e5² / sqrt(n (e5² + 0.01 e3²))`` with ``e5``, ``e3`` the sums of
    squares of the scaled 5th- and 3rd-order estimates.
    """
    n = y.shape[0]
    e_main = 0.0  # DOP853: 5th-order estimate; DOPRI5: its estimate
    e_low = 0.0  # DOP853: 3rd-order estimate
    finite = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        if method == METHOD_DOPRI5:
            q = combination(_DP5_E, Q, i) / sc
            e_main += q * q
        else:
            q5 = combination(_E5, K, i) / sc
            q3 = combination(_E3, K, i) / sc
            e_main += q5 * q5
            e_low += q3 * q3
        finite += ynew[i] - ynew[i]  # NaN if any component is inf or NaN
    err = 0.0
    if not (finite == 0.0 and math.isfinite(e_main) and math.isfinite(e_low)):
        err = math.inf
    elif method == METHOD_DOPRI5:
        err = abs(h) * math.sqrt(e_main / n)
    elif e_main != 0.0 or e_low != 0.0:
        err = abs(h) * e_main / math.sqrt((e_main + 0.01 * e_low) * n)
    return err


@njit(cache=True, error_model="numpy", inline="always")
def inv_root8(err):
    """``err^(−1/8)``, DOP853's controller factor (exponent ``−1/(ERROR_ORDER + 1)``), as three square roots."""
    return 1.0 / math.sqrt(math.sqrt(math.sqrt(err)))


@njit(cache=True, error_model="numpy", inline="always")
def shrunk(h, err):
    """The next length after a rejected step of length ``h`` with error ``err > 1`` (``inf``/NaN: ``h/5``)."""
    if not math.isfinite(err):
        return h * FAC_MIN
    return h * max(FAC_MIN, SAFETY * inv_root8(err))


@njit(cache=True, error_model="numpy", inline="always")
def proposal(h, h_try, err, rejected_last, clipped):
    """DOP853's next step after accepting one of length ``h_try`` with error ``err`` (``h``: the length before).

    ``h_try·min(10, 0.9 err^(−1/8))``, not grown right after a rejection; a
    step shortened to land on a sample (``clipped``) says nothing against ``h``.
    """
    fac = FAC_MAX if err == 0.0 else min(FAC_MAX, SAFETY * inv_root8(err))
    if rejected_last:
        fac = min(1.0, fac)
    h_next = h_try * fac
    if clipped and h_next < h and fac >= 1.0:
        h_next = h
    return h_next


@njit(cache=True, error_model="numpy", inline="always")
def reach5(reach, h, err):
    """DOPRI5's reach after a step of length ``h`` with error ``err``: the longest step it is expected to take.

    ``h·err^(−1/5)``, the length where the predicted error is 1 (no safety
    factor: the length of these steps is forced, not chosen), between ``h/5``
    and ``10 h``. A successful step only raises the previous ``reach`` (a short
    step says little about long ones); a failed one sets it below ``h``.
    """
    if not math.isfinite(err):
        return h * FAC_MIN
    grown = h * FAC_MAX if err == 0.0 else h * min(FAC_MAX, max(FAC_MIN, err**_EXPONENT5))
    return max(reach, grown) if err <= 1.0 else grown


__all__ = [
    "METHOD_DOP853", "METHOD_DOPRI5", "PROBE_FRACTION", "REPROBE", "STAT_EVALS", "STAT_EVENTS", "STAT_REJECTED", "STAT_STEPS",
    "attempt", "error_norm", "proposal", "reach5", "shrunk",
]
