"""Switching points of piecewise-smooth fields: locate the first one in a step, and end the step just past it.

A step taken with the branch of region ``mode`` whose stages (or end state)
left the region is examined by :func:`cross` (HNW I, §II.6, "discontinuous
equations"; the overview is in :mod:`rotorrub.solver.integrator`):

* the step's dense output (:func:`dense_output`: DOP853's of order 7, three
  more evaluations; DOPRI5's of order 4, free) is searched for the first zero
  of the region's ``switching(t, y, p, mode)`` function (``≥ 0`` inside,
  ``< 0`` outside) by :func:`locate_switch`: bracketing between the step's
  nodes, then the Illinois method, to a few ulps of ``t``;
* the step is redone to end just past that point (an ordinary
  error-controlled step by :func:`rotorrub.solver.step.attempt`, not an
  interpolation: taking the interpolated state instead loses 5–10× in
  accuracy), and the integration goes on with the new region's branch and
  the step size last used in that region;
* a crossing right at the start of the step switches the mode in place.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.extending import overload

from .compat import WITHOUT_REFCOUNTS
from .kernels import _KERNEL_JIT, _kernels, dop853_dense_stages, eval_field
from .registry import MODE_TRUE
from .step import METHOD_DOPRI5, PROBE_FRACTION, STAT_EVALS, STAT_EVENTS, STAT_REJECTED, STAT_STEPS, attempt, combination, shrunk
from .tableau import C, D, DP5_C, DP5_P, N_STAGES

N_MODE_MEMORY = 8  # modes 0..7 remember their step sizes

# what :func:`cross` did with the step
NO_CROSSING = 0  # the dense output stays in the region: the step stands as it is
SWITCHED_IN_PLACE = 1  # the region is left right at the start: the mode changes, no step
REDO_REJECTED = 2  # the redone step failed its error test (hardly ever): try again shorter
CROSSED = 3  # the step ends just past the switching point, in the new region

# nodes of a step in increasing order, where a crossing is bracketed first
_SCAN = np.unique(np.append(C[1:N_STAGES], 1.0))
_SCAN5 = np.unique(DP5_C[1:])
_DP5_PT = np.ascontiguousarray(DP5_P.T)  # (4, 7): row j weights the stages in the x^(j+1) coefficient


@njit(cache=True, error_model="numpy", inline="always")
def slot(mode):
    """Index of ``mode`` in the per-mode step-size memories (``-1``: none)."""
    return mode if 0 <= mode < N_MODE_MEMORY else -1


@njit(cache=True, error_model="numpy", **WITHOUT_REFCOUNTS)
def cross(rhs, method, first_out, t, h_try, t_new, h, h_next, min_step, y, ynew, K, Q, F, ys, ytmp, p, mode,
          h_mode, h5_mode, rtol, atol, count_events, stats):
    """Examine an accepted step (``method``, length ``h_try``, to ``t_new``) whose stages left region ``mode`` at ``first_out``.

    ``h`` is the step size before it, ``h_next`` the controller's proposal
    after it. On a crossing the state ``y``, its derivative ``K[0]`` and the
    per-mode memories ``h_mode``/``h5_mode`` are updated. Returns
    ``(outcome, t, h, mode, tries, tried5)``: one of ``NO_CROSSING`` (nothing
    changed), ``SWITCHED_IN_PLACE``, ``REDO_REJECTED``, ``CROSSED``; the time,
    next step size and mode to go on with; the step attempts the redo cost;
    whether it tried DOPRI5.
    """
    dense_output(rhs, method, t, h_try, y, ynew, K, Q, ys, F, p, mode, stats)
    x = locate_switch(rhs, method, first_out, t, h_try, y, F, p, mode, ytmp)
    outcome = NO_CROSSING
    tries = 0
    tried5 = False
    if x > 0.0:
        if count_events:
            stats[STAT_EVENTS] += 1
        interpolate(method, F, y, x, ytmp)
        new_mode = eval_field(rhs, t + x * h_try, ytmp, p, MODE_TRUE, ys)
        stats[STAT_EVALS] += 1
        h_event = x * h_try
        outcome = CROSSED
        if x < 1.0 and h_event < min_step:
            # the region is left right at the start: switch without a step
            outcome = SWITCHED_IN_PLACE
            mode = new_mode
            eval_field(rhs, t, y, p, mode, K[0])
            stats[STAT_EVALS] += 1
            stats[STAT_REJECTED] += 1
            h = h_next
        elif x < 1.0:
            # the first attempt is discarded (counted as rejected), the redo is the step
            stats[STAT_REJECTED] += 1
            s = slot(mode)
            tried5 = s >= 0 and (h_event <= h5_mode[s] or h_event <= PROBE_FRACTION * h)
            reach = h5_mode[s] if s >= 0 else 0.0
            _, err, _, reach, tries = attempt(
                rhs, tried5, True, t, h_event, t + h_event, y, K, Q, ys, ynew, p, mode, rtol, atol, reach, stats
            )
            if tried5:
                h5_mode[s] = reach
            t_new = t + h_event
            if not err <= 1.0:
                outcome = REDO_REJECTED
                h = shrunk(h_event, err)
        if outcome == CROSSED:
            # the crossing ends the step: go on with the new region's branch and step size
            s = slot(mode)
            if s >= 0:
                h_mode[s] = h_next
            mode = new_mode
            s = slot(mode)
            if s >= 0 and h_mode[s] > 0.0:
                h_next = min(h_next, h_mode[s])
            h = h_next
            t = t_new
            for i in range(y.shape[0]):
                y[i] = ynew[i]
            eval_field(rhs, t, y, p, mode, K[0])
            stats[STAT_EVALS] += 1
            stats[STAT_STEPS] += 1
    return outcome, t, h, mode, tries, tried5


@njit(cache=True, error_model="numpy", **WITHOUT_REFCOUNTS)
def dense_output(rhs, method, t, h, y, ynew, K, Q, ys, F, p, mode, stats):
    """The coefficients ``F`` of the last step's continuous extension (see :func:`interpolate`).

    DOPRI5 (Shampine's free extension of order 4): ``F[j] = h Σ_s P[s, j] k_s``.
    DOP853 (``dop853.f``'s ``CONTD8``, order 7): stages 13–15 (``K[12] =
    f(t+h, y_new)`` given; three evaluations), then ``F[0:3]`` from the step's
    ends and ``F[3:7] = h D K``.
    """
    n = y.shape[0]
    if method == METHOD_DOPRI5:
        for i in range(n):
            for j in range(4):
                F[j, i] = h * combination(_DP5_PT[j], Q, i)
    else:
        dop853_dense_stages(rhs, t, h, t + h, y, K, ys, ynew, p, mode)
        stats[STAT_EVALS] += 3
        for i in range(n):
            dy = ynew[i] - y[i]
            F[0, i] = dy
            F[1, i] = h * K[0, i] - dy
            F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
            for r in range(4):
                F[3 + r, i] = h * combination(D[r], K, i)


@njit(cache=True, error_model="numpy", inline="always")
def interpolate(method, F, y, x, out):
    """The dense output of the last step at ``t + x·h`` (``0 ≤ x ≤ 1``) into ``out``."""
    if method == METHOD_DOPRI5:
        for i in range(y.shape[0]):
            out[i] = y[i] + x * (F[0, i] + x * (F[1, i] + x * (F[2, i] + x * F[3, i])))
    else:
        x1 = 1.0 - x
        for i in range(y.shape[0]):
            acc = F[6, i] * x
            acc = (acc + F[5, i]) * x1
            acc = (acc + F[4, i]) * x
            acc = (acc + F[3, i]) * x1
            acc = (acc + F[2, i]) * x
            acc = (acc + F[1, i]) * x1
            acc = (acc + F[0, i]) * x
            out[i] = y[i] + acc


def locate_switch(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
    """The first switching point in the last step, from its dense output ``F``: ``x`` in ``(0, 1]`` just past it.

    Starts at the node ``first_out`` where a stage state was found outside
    region ``mode``: brackets the crossing between the first node (from there
    on) where the dense output has ``switching < 0`` and the last node before
    it (or the start) where it is ``≥ 0``, then narrows the bracket by the
    Illinois method to 4 ulp of ``t``. Returns ``-1.0`` if the dense output
    stays inside the region (always for a generic field).
    """
    return _locators(rhs)(rhs, method, first_out, t, h, y, F, p, mode, ytmp)


@overload(locate_switch, jit_options=_KERNEL_JIT)
def _ol_locate_switch(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
    return _locators(rhs)


_LOCATORS: dict = {}


def _locators(rhs):
    """:func:`locate_switch`'s kernel for ``rhs``: a closure over its switching function, built once per field."""
    switching = _kernels(rhs).switching
    if switching not in _LOCATORS:
        _LOCATORS[switching] = _locator(switching)
    return _LOCATORS[switching]


def _locator(switching):
    def locate(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
        # the first node, from first_out on, where the dense output is outside the region ...
        scan = _SCAN5 if method == METHOD_DOPRI5 else _SCAN
        m = scan.shape[0]
        j = 0
        while j < m - 1 and scan[j] < first_out:
            j += 1
        b = -1.0
        gb = 0.0
        while j < m:
            interpolate(method, F, y, scan[j], ytmp)
            g = switching(t + scan[j] * h, ytmp, p, mode)
            if g < 0.0:
                b = scan[j]
                gb = g
                break
            j += 1
        if b < 0.0:
            return -1.0
        # ... then back to the last node (or the start) inside it
        a = 0.0
        ga = 0.0
        j -= 1
        while j >= -1:
            if j >= 0:
                interpolate(method, F, y, scan[j], ytmp)
                g = switching(t + scan[j] * h, ytmp, p, mode)
            else:
                g = max(0.0, switching(t, y, p, mode))
            if g >= 0.0:
                a = scan[j] if j >= 0 else 0.0
                ga = g
                break
            b = scan[j]
            gb = g
            j -= 1
        # Illinois (regula falsi that halves a value kept twice in a row), down to 4 ulp of t
        width = 4.0 * (np.nextafter(abs(t) + abs(h), np.inf) - (abs(t) + abs(h))) / abs(h)
        side = 0
        for _ in range(200):
            if b - a <= width:
                break
            x = b - gb * (b - a) / (gb - ga)
            if not (a < x < b):
                x = 0.5 * (a + b)
            interpolate(method, F, y, x, ytmp)
            g = switching(t + x * h, ytmp, p, mode)
            if g < 0.0:
                b = x
                gb = g
                if side == -1:
                    ga *= 0.5
                side = -1
            else:
                a = x
                ga = g
                if side == 1:
                    gb *= 0.5
                side = 1
        return b

    return locate


__all__ = ["CROSSED", "NO_CROSSING", "REDO_REJECTED", "SWITCHED_IN_PLACE", "cross", "interpolate", "locate_switch"]
