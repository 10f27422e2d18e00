"""Adaptive embedded Runge–Kutta integration (DOP853) compiled with Numba.

One generic stepper for any vector field ``rhs(t, y, p, dydt)`` written in the
style of :mod:`rotorrub.model.field` (pure, writes into a caller buffer). It

* advances with the 8th-order Dormand–Prince pair of :mod:`rotorrub.solver.tableau`,
  error-controlled per step in the RMS norm with scale ``atol + rtol·max(|y|, |y_new|)``
  (Hairer's DOP853 error measure, which blends the 5th- and 3rd-order estimates);
* **lands exactly** on every requested sample time: a step that would cross the
  next sample is shortened to end on it, and the time is set to the sample's
  value (Poincaré points are integrated, never interpolated);
* counts accepted and rejected steps and function evaluations;
* never hangs or returns garbage: it stops with a status code when the state
  becomes non-finite, the step size underflows, or the step budget is spent.

Status codes are the ``STATUS_*`` constants, members of
:class:`rotorrub.vocabulary.SolverStatus`; :data:`STATUS_MESSAGES` (from
``SolverStatus.message``) says what each means and what to change.

Forced short steps
------------------
Where the step length is forced far below the one DOP853's controller asks
for — samples 64 to a forcing period, a step redone to end on a switching
point — the integrator takes the Dormand–Prince 5(4) pair instead (6
evaluations a step instead of 12), under that pair's own error control with
the same tolerances: every accepted step meets the tolerance either way. The
pair is used when the forced length is within its predicted reach (the
length at which its last error estimate, scaled by ``h⁵``, reaches 1; kept
per mode), or tried as a probe when the forced length is under a quarter of
DOP853's; a failed try costs its 6 evaluations and DOP853 takes the step.

Piecewise-smooth fields
-----------------------
A field that is continuous but has kinks (its derivative jumps on switching
surfaces, as the rub model's does at contact and at the edges of the friction
band) costs an 8th-order method dearly: a step across a kink has a local error
of order ``h²``, so the controller rejects and shrinks several times at every
crossing. A field registered with :func:`register_piecewise` is integrated
*region by region* instead (HNW I, §II.6, "discontinuous equations"; the
model declares its own piecewise fields, see :mod:`rotorrub.solver.registry`):

* every region ``mode`` of state space has a smooth branch ``branch_rhs(t, y, p,
  mode, dydt)`` that extends past the region's boundary, and the call returns
  the mode of the region the state ``y`` really lies in;
* a step is taken with the branch of the current mode. If a stage or the end
  state lies in another region, the step's dense output (DOP853's of order 7,
  three more evaluations; DOPRI5's of order 4, free) locates the first zero of
  the region's ``switching(t, y, p, mode)`` function (``≥ 0`` inside, ``< 0``
  outside) by bracketing (Illinois) to a few ulps of ``t``; the step is redone
  to end just past that point (an ordinary error-controlled step, not an
  interpolation: taking the interpolated state instead loses 5–10× in
  accuracy) and the integration goes on with the new region's branch, with
  the step size last used in that region;
* a rejected step whose stages left the region is retried with a length that
  ends about where they left (the branch's extension far beyond its region
  need not be smooth).

No step ever straddles a kink, so steps keep the size the smooth branches
allow. The generic path (any unregistered ``rhs``) has none of this; ``rhs``
with any state size works on both paths.

Where the code is
-----------------
This module is the solver's public face (the names other code imports). The
code is in one module per concept: :mod:`.tableau` (the coefficients, as
data), :mod:`.kernels` (the stages of any tableau and one evaluation, the only
code that calls the field), :mod:`.step` (one step attempt: DOPRI5 and/or
DOP853, the error norm, the step-size rules), :mod:`.events` (switching
points: dense output, location, the redone step), :mod:`.driver`
(:func:`integrate`), :mod:`.registry` (piecewise fields, cache identities)
and :mod:`.compat` (Numba's private API, in one place).

Cost
----
The kernels that call the field are compiled per field as closures over it
(see :mod:`.kernels`), so a field declared ``inline="always"`` is inlined
into them; every kernel is written so that Numba prunes its reference
counting (``error_model="numpy"``: no exception paths), and the stepping loop
and the event code, which pass seven work arrays around, are compiled
without reference counting at all (:data:`.compat.WITHOUT_REFCOUNTS`; so a
field must not allocate). All buffers are allocated once, by
:func:`integrate`, before the stepping loop (:func:`.driver.march`). The
FSAL evaluation of a step is made before its error test (rejections are
few). Compiled code is cached, also across processes (see :func:`cacheable`).
"""

from __future__ import annotations

from ..vocabulary import SolverStatus
from .driver import STATUS_MAX_STEPS, STATUS_NONFINITE, STATUS_OK, STATUS_STEP_UNDERFLOW, initial_step, integrate
from .events import N_MODE_MEMORY, interpolate, locate_switch
from .kernels import dop853_dense_stages, dop853_stages, dopri5_stages, eval_field
from .registry import MODE_TRUE, cacheable, is_piecewise, piecewise_field, register_piecewise
from .step import METHOD_DOP853, METHOD_DOPRI5, STAT_EVALS, STAT_EVENTS, STAT_REJECTED, STAT_STEPS

STATUS_MESSAGES = {status: status.message for status in SolverStatus}

__all__ = [
    "MODE_TRUE", "METHOD_DOP853", "METHOD_DOPRI5", "N_MODE_MEMORY",
    "STATUS_MAX_STEPS", "STATUS_MESSAGES", "STATUS_NONFINITE", "STATUS_OK", "STATUS_STEP_UNDERFLOW",
    "STAT_EVALS", "STAT_EVENTS", "STAT_REJECTED", "STAT_STEPS",
    "cacheable", "eval_field", "initial_step", "integrate", "interpolate", "is_piecewise", "locate_switch",
    "piecewise_field", "register_piecewise", "dop853_stages", "dop853_dense_stages", "dopri5_stages",
]
