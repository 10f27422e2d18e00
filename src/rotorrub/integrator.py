"""Adaptive embedded Runge–Kutta integration (DOP853) compiled with Numba.

One generic stepper for any vector field ``rhs(t, y, p, dydt)`` written in the
style of :mod:`rotorrub.model` (pure, writes into a caller buffer). It

* advances with the 8th-order Dormand–Prince pair of :mod:`rotorrub.tableau`,
  error-controlled per step in the RMS norm with scale ``atol + rtol·max(|y|, |y_new|)``;
* **lands exactly** on every requested sample time: a step that would cross the
  next sample is shortened to end on it, and the time is set to the sample's
  value (Poincaré points are integrated, never interpolated);
* counts accepted and rejected steps and function evaluations;
* never hangs or returns garbage: it stops with a status code when the state
  becomes non-finite, the step size underflows, or the step budget is spent.

Status codes are the ``STATUS_*`` constants; :data:`STATUS_MESSAGES` says
what each means and what to change.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .tableau import A, B, C, E3, E5, ERROR_ORDER, N_STAGES

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_STEP_UNDERFLOW = 2
STATUS_MAX_STEPS = 3

STATUS_MESSAGES = {
    STATUS_OK: "ok",
    STATUS_NONFINITE: "non-finite state (the solution blew up; check the parameters)",
    STATUS_STEP_UNDERFLOW: "step size underflow (the problem is too stiff or discontinuous for these tolerances; try looser rtol/atol)",
    STATUS_MAX_STEPS: "step budget exceeded (try increasing max_steps or loosening rtol/atol)",
}

# stats layout (accumulated, so several calls can share one array)
STAT_STEPS, STAT_REJECTED, STAT_EVALS = 0, 1, 2

_SAFETY = 0.9
_FAC_MIN = 0.2
_FAC_MAX = 10.0
_EXPONENT = -1.0 / (ERROR_ORDER + 1)


@njit(cache=True, inline="always")
def _rms_scaled(v, y, ynew, rtol, atol):
    acc = 0.0
    for i in range(v.shape[0]):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        q = v[i] / sc
        acc += q * q
    return acc


@njit(cache=True)
def initial_step(rhs, t0, y0, f0, p, rtol, atol, work):
    """Hairer's starting step size estimate (HNW I, §II.4) for an order-8 method."""
    n = y0.shape[0]
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + rtol * abs(y0[i])
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    ytmp = work[0]
    f1 = work[1]
    for i in range(n):
        ytmp[i] = y0[i] + h0 * f0[i]
    rhs(t0 + h0, ytmp, p, f1)
    d2 = 0.0
    for i in range(n):
        sc = atol + rtol * abs(y0[i])
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if max(d1, d2) <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (ERROR_ORDER + 1))
    return min(100.0 * h0, h1)


@njit(cache=True)
def integrate(rhs, t0, y0, t_samples, p, rtol, atol, h0, max_steps, out, stats):
    """Integrate ``y' = rhs(t, y, p)`` from ``(t0, y0)``, landing on every ``t_samples[j]``.

    Parameters
    ----------
    rhs : Numba function ``rhs(t, y, p, dydt)`` writing ``dydt``.
    t0, y0 : initial time and state (``y0`` is not modified).
    t_samples : increasing sample times, all ``>= t0``; ``out[j]`` receives the
        state at exactly ``t_samples[j]``.
    h0 : first step size; ``<= 0`` lets :func:`initial_step` choose.
    max_steps : budget of step attempts (accepted + rejected) for this call.
    out : ``(len(t_samples), len(y0))`` buffer.
    stats : int64 array of at least 3 counters, incremented in place
        (``STAT_STEPS``, ``STAT_REJECTED``, ``STAT_EVALS``).

    Returns
    -------
    (status, t_reached, h_next) : a ``STATUS_*`` code, the last time reached,
    and the step size the controller proposes next (to continue a run).
    """
    n = y0.shape[0]
    ns = t_samples.shape[0]
    K = np.empty((N_STAGES + 1, n))
    y = y0.copy()
    ynew = np.empty(n)
    ystage = np.empty(n)
    err5 = np.empty(n)
    err3 = np.empty(n)
    work = np.empty((2, n))

    t = t0
    rhs(t, y, p, K[0])
    stats[STAT_EVALS] += 1
    h = h0
    if h <= 0.0:
        h = initial_step(rhs, t0, y, K[0], p, rtol, atol, work)
        stats[STAT_EVALS] += 1
    attempts = 0
    rejected_last = False
    nonfinite_last = False
    j = 0
    while j < ns:
        target = t_samples[j]
        if t >= target:
            for i in range(n):
                out[j, i] = y[i]
            j += 1
            continue
        if attempts >= max_steps:
            return STATUS_MAX_STEPS, t, h
        min_step = 10.0 * (np.nextafter(t, np.inf) - t)
        remaining = target - t
        clipped = h >= remaining
        h_try = remaining if clipped else h
        if h_try < min_step and not clipped:
            return (STATUS_NONFINITE if nonfinite_last else STATUS_STEP_UNDERFLOW), t, h
        attempts += 1

        # stages 1..11
        for s in range(1, N_STAGES):
            for i in range(n):
                acc = 0.0
                for k in range(s):
                    acc += A[s, k] * K[k, i]
                ystage[i] = y[i] + h_try * acc
            rhs(t + C[s] * h_try, ystage, p, K[s])
        for i in range(n):
            acc = 0.0
            for k in range(N_STAGES):
                acc += B[k] * K[k, i]
            ynew[i] = y[i] + h_try * acc
        t_new = target if clipped else t + h_try
        rhs(t_new, ynew, p, K[N_STAGES])
        stats[STAT_EVALS] += N_STAGES

        for i in range(n):
            a5 = 0.0
            a3 = 0.0
            for k in range(N_STAGES + 1):
                a5 += E5[k] * K[k, i]
                a3 += E3[k] * K[k, i]
            err5[i] = a5
            err3[i] = a3
        e5 = _rms_scaled(err5, y, ynew, rtol, atol)
        e3 = _rms_scaled(err3, y, ynew, rtol, atol)
        if e5 == 0.0 and e3 == 0.0:
            err = 0.0
        else:
            err = h_try * e5 / math.sqrt((e5 + 0.01 * e3) * n)

        if not math.isfinite(err):
            stats[STAT_REJECTED] += 1
            nonfinite_last = True
            rejected_last = True
            h = h_try * _FAC_MIN
            continue
        nonfinite_last = False
        if err <= 1.0:
            fac = _FAC_MAX if err == 0.0 else min(_FAC_MAX, _SAFETY * err**_EXPONENT)
            if rejected_last:
                fac = min(1.0, fac)
            h_next = h_try * fac
            if clipped and h_next < h and fac >= 1.0:
                h_next = h  # a step shortened to land on a sample says nothing against h
            h = h_next
            t = t_new
            for i in range(n):
                y[i] = ynew[i]
                K[0, i] = K[N_STAGES, i]
            stats[STAT_STEPS] += 1
            rejected_last = False
        else:
            stats[STAT_REJECTED] += 1
            h = h_try * max(_FAC_MIN, _SAFETY * err**_EXPONENT)
            rejected_last = True
    return STATUS_OK, t, h
