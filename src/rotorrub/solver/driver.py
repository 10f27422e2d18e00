"""The driver: :func:`integrate` steps a field from sample time to sample time.

It lands exactly on every requested sample (a step that would cross the next
sample is shortened to end on it, and the time is set to the sample's value),
chooses each step's pair and length (:mod:`rotorrub.solver.step`), hands the
steps of a piecewise-smooth field that leave their region to
:func:`rotorrub.solver.events.cross`, and stops with a
:class:`~rotorrub.vocabulary.SolverStatus` when the state becomes non-finite,
the step size underflows, or the step budget is spent. The overview, with the
reasons for each rule, is the docstring of :mod:`rotorrub.solver.integrator`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..vocabulary import SolverStatus
from .compat import WITHOUT_REFCOUNTS
from .events import CROSSED, N_MODE_MEMORY, REDO_REJECTED, SWITCHED_IN_PLACE, cross, slot
from .kernels import eval_field
from .registry import MODE_TRUE, is_piecewise
from .step import (
    METHOD_DOP853,
    PROBE_FRACTION,
    REPROBE,
    STAT_EVALS,
    STAT_EVENTS,
    STAT_STEPS,
    attempt,
    proposal,
    shrunk,
)
from .tableau import DP5_N_STAGES, ERROR_ORDER, N_DENSE_STAGES, N_STAGES

STATUS_OK = SolverStatus.OK
STATUS_NONFINITE = SolverStatus.NONFINITE
STATUS_STEP_UNDERFLOW = SolverStatus.STEP_UNDERFLOW
STATUS_MAX_STEPS = SolverStatus.MAX_STEPS

MAX_SWITCHES_IN_PLACE = 4  # zero-length mode switches in a row before a step with the field itself


@njit(cache=True, error_model="numpy")
def integrate(rhs, t0, y0, t_samples, p, rtol, atol, h0, max_steps, out, stats):
    """Integrate ``y' = rhs(t, y, p)`` from ``(t0, y0)``, landing on every ``t_samples[j]``.

    Parameters
    ----------
    rhs : Numba function ``rhs(t, y, p, dydt)`` writing ``dydt``; if it is
        registered as piecewise smooth (:mod:`rotorrub.solver.registry`), it
        is stepped region by region.
    t0, y0 : initial time and state (``y0`` is not modified).
    t_samples : increasing sample times, all ``>= t0``; ``out[j]`` receives the
        state at exactly ``t_samples[j]``.
    h0 : first step size; ``<= 0`` lets :func:`initial_step` choose.
    max_steps : budget of step attempts (accepted + rejected) for this call.
    out : ``(len(t_samples), len(y0))`` buffer.
    stats : int64 array of at least 3 counters, incremented in place
        (``STAT_STEPS``, ``STAT_REJECTED``, ``STAT_EVALS``; ``STAT_EVENTS``,
        switching events located, if it has a fourth).

    Returns
    -------
    (status, t_reached, h_next) : a :class:`~rotorrub.vocabulary.SolverStatus`,
    the last time reached, and the step size the controller proposes next (to
    continue a run).
    """
    n = y0.shape[0]
    K = np.empty((N_DENSE_STAGES, n))
    Q = np.empty((DP5_N_STAGES + 1, n))
    F = np.empty((7, n))
    work = np.empty((5, n))
    h_mode = np.zeros(N_MODE_MEMORY)  # DOP853's last proposal in each mode (0: none yet)
    h5_mode = np.zeros(N_MODE_MEMORY)  # DOPRI5's reach (see step.reach5) in each mode (0: not known)
    return march(rhs, t0, y0.copy(), t_samples, p, rtol, atol, h0, max_steps, out, stats,
                 K, Q, F, work[0], work[1], work[2], work[3:], h_mode, h5_mode)


@njit(cache=True, error_model="numpy", **WITHOUT_REFCOUNTS)
def march(rhs, t0, y, t_samples, p, rtol, atol, h0, max_steps, out, stats, K, Q, F, ynew, ys, ytmp, work, h_mode,
          h5_mode):
    """The stepping loop of :func:`integrate`, on buffers it allocated (``y`` holds ``y0`` and is overwritten).

    Compiled without reference counting (:data:`rotorrub.solver.compat.WITHOUT_REFCOUNTS`):
    it allocates nothing, and the arrays are its caller's.
    """
    n = y.shape[0]
    ns = t_samples.shape[0]
    piecewise = is_piecewise(rhs)
    count_events = stats.shape[0] > STAT_EVENTS
    k0 = K[0]

    t = t0
    mode = eval_field(rhs, t, y, p, MODE_TRUE, k0)  # the field itself: also the branch of y's region
    stats[STAT_EVALS] += 1
    h = h0
    if h <= 0.0:
        h = initial_step(rhs, t0, y, k0, p, rtol, atol, work)
        stats[STAT_EVALS] += 1
    attempts = 0
    rejected_last = False  # the last DOP853 attempt was rejected
    nonfinite_last = False  # ... and its state was not finite
    in_place = 0  # consecutive mode switches without a step
    since5 = REPROBE  # forced DOP853 steps since DOPRI5 was last tried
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

        # after repeated switches in place, one step with the field itself (no progress otherwise)
        step_mode = mode if in_place < MAX_SWITCHES_IN_PLACE else MODE_TRUE
        s = slot(step_mode)
        # a forced short step: DOPRI5 within its reach, or as a probe now and then
        try5 = clipped and s >= 0 and (h_try <= h5_mode[s] or (since5 >= REPROBE and h_try <= PROBE_FRACTION * h))
        reach = h5_mode[s] if try5 else 0.0
        t_new = target if clipped else t + h_try
        method, err, first_out, reach, tries = attempt(
            rhs, try5, attempts < max_steps, t, h_try, t_new, y, K, Q, ys, ynew, p, step_mode, rtol, atol, reach, stats
        )
        attempts += tries - 1
        if try5:
            h5_mode[s] = reach
            since5 = 0
        if method == METHOD_DOP853:
            if clipped:
                since5 += 1
            nonfinite_last = not math.isfinite(err)
        if not err <= 1.0:
            if method == METHOD_DOP853:  # (a failed DOPRI5 try without a retry: the budget is spent)
                rejected_last = True
                h = shrunk(h_try, err)
                if piecewise and step_mode != MODE_TRUE and first_out <= 1.0 and math.isfinite(err):
                    # the stages left the region, where the branch need not be smooth:
                    # retry with a step that ends about where they left
                    h = min(h, first_out * h_try)
            continue

        # accepted by error control; DOP853's controller proposes the next step
        h_next = h
        fsal = Q[DP5_N_STAGES]
        if method == METHOD_DOP853:
            h_next = proposal(h, h_try, err, rejected_last, clipped)
            rejected_last = False
            fsal = K[N_STAGES]

        if piecewise and step_mode != MODE_TRUE and first_out <= 1.0:
            # the step left its region: end it just past the switching point
            outcome, t, h, mode, tries, tried5 = cross(
                rhs, method, first_out, t, h_try, t_new, h, h_next, min_step, y, ynew, K, Q, F, ys, ytmp, p,
                step_mode, h_mode, h5_mode, rtol, atol, count_events, stats,
            )
            attempts += tries
            if tried5:
                since5 = 0
            if outcome == SWITCHED_IN_PLACE:
                in_place += 1
                continue
            if outcome == REDO_REJECTED:
                rejected_last = True
                continue
            if outcome == CROSSED:
                in_place = 0
                continue

        if step_mode == MODE_TRUE:
            mode = eval_field(rhs, t_new, ynew, p, MODE_TRUE, fsal)  # the region of the new state
            stats[STAT_EVALS] += 1
        in_place = 0
        h = h_next
        t = t_new
        for i in range(n):
            y[i] = ynew[i]
            k0[i] = fsal[i]
        stats[STAT_STEPS] += 1
    return STATUS_OK, t, h


@njit(cache=True, error_model="numpy")
def initial_step(rhs, t0, y0, f0, p, rtol, atol, work):
    """Hairer's starting step size estimate (HNW I, §II.4) for an order-8 method.

    The field is evaluated through :func:`~rotorrub.solver.kernels.eval_field`
    (branch ``MODE_TRUE`` of a piecewise field equals the field itself, see
    :func:`~rotorrub.solver.registry.register_piecewise`), so that ``rhs`` is
    never compiled on its own for the integrator: its branches already are.
    """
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
    eval_field(rhs, t0 + h0, ytmp, p, MODE_TRUE, f1)  # the field itself (no standalone compile of rhs)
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


__all__ = ["MAX_SWITCHES_IN_PLACE", "STATUS_MAX_STEPS", "STATUS_NONFINITE", "STATUS_OK", "STATUS_STEP_UNDERFLOW",
           "initial_step", "integrate", "march"]
