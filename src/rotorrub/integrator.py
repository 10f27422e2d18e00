"""Adaptive embedded Runge–Kutta integration (DOP853) compiled with Numba.

One generic stepper for any vector field ``rhs(t, y, p, dydt)`` written in the
style of :mod:`rotorrub.model` (pure, writes into a caller buffer). It

* advances with the 8th-order Dormand–Prince pair of :mod:`rotorrub.tableau`,
  error-controlled per step in the RMS norm with scale ``atol + rtol·max(|y|, |y_new|)``
  (Hairer's DOP853 error measure, which blends the 5th- and 3rd-order estimates);
* **lands exactly** on every requested sample time: a step that would cross the
  next sample is shortened to end on it, and the time is set to the sample's
  value (Poincaré points are integrated, never interpolated);
* counts accepted and rejected steps and function evaluations;
* never hangs or returns garbage: it stops with a status code when the state
  becomes non-finite, the step size underflows, or the step budget is spent.

Status codes are the ``STATUS_*`` constants; :data:`STATUS_MESSAGES` says
what each means and what to change.

Piecewise-smooth fields
-----------------------
A field that is continuous but has kinks (its derivative jumps on switching
surfaces, as the rub model's does at contact and at the edges of the friction
band) costs an 8th-order method dearly: a step across a kink has a local error
of order ``h²``, so the controller rejects and shrinks several times at every
crossing. A field registered with :func:`register_piecewise` is integrated
*region by region* instead (HNW I, §II.6, "discontinuous equations"):

* every region ``mode`` of state space has a smooth branch ``branch_rhs(t, y, p,
  mode, dydt)`` that extends past the region's boundary, and the call returns
  the mode of the region the state ``y`` really lies in;
* a step is taken with the branch of the current mode. If a stage or the end
  state lies in another region, the step's dense output (order 7) locates the
  first zero of the region's ``switching(t, y, p, mode)`` function (``≥ 0``
  inside, ``< 0`` outside) by bracketing (Illinois) to a few ulps of ``t``,
  the step is redone to end just past that point, and the integration goes on
  with the new region's branch.

No step ever straddles a kink, so steps keep the size the smooth branches
allow. The step that is redone is an ordinary error-controlled step ending at
the switching time; sample times are landed on as before. The generic path
(any unregistered ``rhs``) is unchanged; ``rhs`` with any state size works on
both paths.

Cost
----
The stages are written out with the tableau's non-zero coefficients (no
loops over the tableau), the FSAL evaluation is skipped for rejected steps,
and all buffers are allocated once before the stepping loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import overload

from .tableau import A, B, C, D, E3, E5, ERROR_ORDER, N_DENSE_STAGES, N_STAGES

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

# stats layout (accumulated, so several calls can share one array). A fourth
# counter, written only when ``stats`` has room for it, counts switching events.
STAT_STEPS, STAT_REJECTED, STAT_EVALS, STAT_EVENTS = 0, 1, 2, 3

MODE_TRUE = -1  # branch_rhs mode meaning "the field itself" (the state's own branch)

_SAFETY = 0.9
_FAC_MIN = 0.2
_FAC_MAX = 10.0
_EXPONENT = -1.0 / (ERROR_ORDER + 1)
_MAX_SWITCHES_IN_PLACE = 4  # zero-length mode switches in a row before a step with the field itself
_N_MODE_MEMORY = 8  # modes 0..7 remember the step size last proposed in them

# nodes of the step in increasing order, where a located crossing is bracketed first
_SCAN = np.unique(np.append(C[1:12], 1.0))


# ------------------------------------------------------------ piecewise registry

_PIECEWISE: dict = {}


def register_piecewise(rhs, branch_rhs, switching):
    """Declare ``rhs`` piecewise smooth: :func:`integrate` then steps it region by region.

    ``branch_rhs(t, y, p, mode, dydt) -> int`` writes the smooth branch of region
    ``mode`` (``mode = MODE_TRUE``: the state's own) and returns the mode of the
    region ``y`` lies in; ``switching(t, y, p, mode) -> float`` is continuous,
    ``≥ 0`` in region ``mode`` and ``< 0`` outside. ``branch_rhs(.., MODE_TRUE, ..)``
    must equal ``rhs``. All three are Numba dispatchers. Register before the
    first call of :func:`integrate` with ``rhs`` (compiled code is cached per
    ``rhs``).
    """
    _PIECEWISE[rhs] = (branch_rhs, switching)
    _KERNELS.pop(rhs, None)


def _key(rhs):
    """The dispatcher behind ``rhs`` (a dispatcher or its Numba type)."""
    return getattr(rhs, "dispatcher", rhs)


def is_piecewise(rhs):
    """Whether ``rhs`` was registered with :func:`register_piecewise` (a constant in compiled code)."""
    return _key(rhs) in _PIECEWISE


def switching_value(rhs, t, y, p, mode):
    """The registered switching function (``1.0`` for a generic ``rhs``)."""
    entry = _PIECEWISE.get(_key(rhs))
    return 1.0 if entry is None else entry[1](t, y, p, mode)


@overload(is_piecewise, inline="always")
def _ol_is_piecewise(rhs):
    flag = _key(rhs) in _PIECEWISE
    return lambda rhs: flag


@overload(switching_value, inline="always")
def _ol_switching_value(rhs, t, y, p, mode):
    entry = _PIECEWISE.get(_key(rhs))
    if entry is None:
        return lambda rhs, t, y, p, mode: 1.0
    fn = entry[1]
    return lambda rhs, t, y, p, mode: fn(t, y, p, mode)


# ------------------------------------------------------------ stage kernels, generated from the tableau
#
# The kernels that evaluate the field are written out from the non-zero
# coefficients of :mod:`rotorrub.tableau` (coefficients as exact float
# literals, one statement per stage) and compiled for each ``rhs`` as the
# implementation of an ``@overload``: the field is then called directly, as a
# global of the kernel, with nothing between the stage arithmetic and the call
# (an inlined helper around the call would add reference counting of the
# argument arrays at every evaluation, about 17 ns, a third of an evaluation of
# the rub model). They are compiled into :func:`integrate` and cached with it.


def _combination(coefs, prefix="k"):
    """``c0 * k0[i] + c3 * k3[i] + …`` over the non-zero ``coefs`` (exact float literals)."""
    return " + ".join(f"{float(c)!r} * {prefix}{k}[i]" for k, c in enumerate(coefs) if c != 0.0)


def _kernel_source(piecewise: bool) -> str:
    """Python source of ``stages``, ``dense`` and ``field_eval`` for one kind of field."""

    def call(time, state, out, node=None):
        if not piecewise:
            return f"    rhs({time}, {state}, p, {out})"
        if node is None:
            return f"    field({time}, {state}, p, mode, {out})"
        return f"    if field({time}, {state}, p, mode, {out}) != mode:\n        first_out = min(first_out, {node!r})"

    unpack = "    " + "; ".join(f"k{s} = K[{s}]" for s in range(N_DENSE_STAGES))
    lines = [
        "def stages(rhs, t, h, y, K, ys, ynew, p, mode):",
        "    n = y.shape[0]",
        unpack,
        "    first_out = 2.0",
    ]
    for s in range(1, N_STAGES):
        lines += [
            "    for i in range(n):",
            f"        ys[i] = y[i] + h * ({_combination(A[s, :s])})",
            call(f"t + {float(C[s])!r} * h", "ys", f"k{s}", float(C[s])),
        ]
    lines += [
        "    for i in range(n):",
        f"        ynew[i] = y[i] + h * ({_combination(B)})",
        "    return first_out",
        "",
        "",
        "def dense(rhs, t, h, y, ynew, K, ys, F, p, mode):",
        "    n = y.shape[0]",
        unpack,
    ]
    for s in range(N_STAGES + 1, N_DENSE_STAGES):
        lines += [
            "    for i in range(n):",
            f"        ys[i] = y[i] + h * ({_combination(A[s, :s])})",
            call(f"t + {float(C[s])!r} * h", "ys", f"k{s}"),
        ]
    lines += [
        "    for i in range(n):",
        "        dy = ynew[i] - y[i]",
        "        F[0, i] = dy",
        "        F[1, i] = h * k0[i] - dy",
        "        F[2, i] = 2.0 * dy - h * (k12[i] + k0[i])",
    ]
    for r in range(D.shape[0]):
        lines.append(f"        F[{3 + r}, i] = h * ({_combination(D[r])})")
    lines += ["", "", "def field_eval(rhs, t, y, p, mode, dydt):"]
    if piecewise:
        lines.append("    return field(t, y, p, mode, dydt)")
    else:
        lines += ["    rhs(t, y, p, dydt)", "    return 0"]
    return "\n".join(lines) + "\n"


_SOURCES = {kind: _kernel_source(kind) for kind in (False, True)}
_KERNELS: dict = {}


def _kernels(rhs):
    """The kernels ``stages``, ``dense``, ``field_eval`` for ``rhs`` (a dispatcher or its type)."""
    key = _key(rhs)
    if key not in _KERNELS:
        entry = _PIECEWISE.get(key)
        piecewise = entry is not None
        namespace = {"field": entry[0] if piecewise else None}
        code = compile(_SOURCES[piecewise], f"<rotorrub.integrator kernels, piecewise={piecewise}>", "exec")
        exec(code, namespace)
        _KERNELS[key] = namespace
    return _KERNELS[key]


def rk_stages(rhs, t, h, y, K, ys, ynew, p, mode):
    """Stages 1–11 of a DOP853 step from ``(t, y)`` with ``K[0] = f(t, y)``, and ``ynew``.

    Returns the first node ``c`` (fraction of ``h``) whose stage state lies outside
    region ``mode``, ``2.0`` if none does (always for a generic field).
    """
    return _kernels(rhs)["stages"](rhs, t, h, y, K, ys, ynew, p, mode)


def rk_dense(rhs, t, h, y, ynew, K, ys, F, p, mode):
    """Stages 13–15 (``K[12] = f(t+h, ynew)`` given) and the dense-output coefficients ``F`` (7, n)."""
    return _kernels(rhs)["dense"](rhs, t, h, y, ynew, K, ys, F, p, mode)


def eval_field(rhs, t, y, p, mode, dydt):
    """Evaluate branch ``mode`` of ``rhs`` (the field itself if generic); return the state's mode."""
    return _kernels(rhs)["field_eval"](rhs, t, y, p, mode, dydt)


_KERNEL_JIT = {"error_model": "numpy"}


@overload(rk_stages, jit_options=_KERNEL_JIT)
def _ol_rk_stages(rhs, t, h, y, K, ys, ynew, p, mode):
    return _kernels(rhs)["stages"]


@overload(rk_dense, jit_options=_KERNEL_JIT)
def _ol_rk_dense(rhs, t, h, y, ynew, K, ys, F, p, mode):
    return _kernels(rhs)["dense"]


@overload(eval_field, jit_options=_KERNEL_JIT)
def _ol_eval_field(rhs, t, y, p, mode, dydt):
    return _kernels(rhs)["field_eval"]


# ------------------------------------------------------------ one DOP853 step


@njit(cache=True, error_model="numpy", inline="always")
def _error_norm(h, y, ynew, K, rtol, atol):
    """Hairer's DOP853 error measure (accept when ``<= 1``); ``inf`` if anything is non-finite.

    ``err = |h| e5² / sqrt(n (e5² + 0.01 e3²))`` with ``e5``, ``e3`` the RMS-scaled
    5th- and 3rd-order estimates (HNW I, §II.10), scale ``atol + rtol·max(|y|, |y_new|)``.
    """
    n = y.shape[0]
    e5 = 0.0
    e3 = 0.0
    finite = 0.0
    for i in range(n):
        a5 = 0.0
        a3 = 0.0
        for s in range(N_STAGES):
            a5 += E5[s] * K[s, i]
            a3 += E3[s] * K[s, i]
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        q5 = a5 / sc
        q3 = a3 / sc
        e5 += q5 * q5
        e3 += q3 * q3
        finite += ynew[i] - ynew[i]  # NaN if any component is inf or NaN
    if not (finite == 0.0 and math.isfinite(e5) and math.isfinite(e3)):
        return math.inf
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit(cache=True, error_model="numpy", inline="always")
def _dense_eval(F, y, x, out):
    """The dense output at ``t + x·h`` (``0 ≤ x ≤ 1``) into ``out``."""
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


@njit(cache=True, error_model="numpy", inline="always")
def _locate(rhs, t, h, y, F, p, mode, ytmp):
    """First switching point in a step from the dense output: ``x`` in ``(0, 1]`` just past it.

    Brackets the first node of the step (in time order) where ``switching < 0``,
    then narrows the bracket by the Illinois method to ``4 ulp(t)``. Returns
    ``-1.0`` if the dense output stays inside region ``mode``.
    """
    a = 0.0
    ga = max(0.0, switching_value(rhs, t, y, p, mode))
    b = -1.0
    gb = 0.0
    for x in _SCAN:
        _dense_eval(F, y, x, ytmp)
        gx = switching_value(rhs, t + x * h, ytmp, p, mode)
        if gx < 0.0:
            b = x
            gb = gx
            break
        a = x
        ga = gx
    if b < 0.0:
        return -1.0
    width = 4.0 * (np.nextafter(abs(t) + abs(h), np.inf) - (abs(t) + abs(h))) / abs(h)
    side = 0
    for _ in range(200):
        if b - a <= width:
            break
        x = b - gb * (b - a) / (gb - ga)
        if not (a < x < b):
            x = 0.5 * (a + b)
        _dense_eval(F, y, x, ytmp)
        gx = switching_value(rhs, t + x * h, ytmp, p, mode)
        if gx < 0.0:
            b = x
            gb = gx
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a = x
            ga = gx
            if side == 1:
                gb *= 0.5
            side = 1
    return b


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def integrate(rhs, t0, y0, t_samples, p, rtol, atol, h0, max_steps, out, stats):
    """Integrate ``y' = rhs(t, y, p)`` from ``(t0, y0)``, landing on every ``t_samples[j]``.

    Parameters
    ----------
    rhs : Numba function ``rhs(t, y, p, dydt)`` writing ``dydt``; if it was
        registered with :func:`register_piecewise`, it is stepped region by region.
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
    (status, t_reached, h_next) : a ``STATUS_*`` code, the last time reached,
    and the step size the controller proposes next (to continue a run).
    """
    n = y0.shape[0]
    ns = t_samples.shape[0]
    piecewise = is_piecewise(rhs)
    count_events = stats.shape[0] > STAT_EVENTS
    K = np.empty((16, n))
    F = np.empty((7, n))
    y = y0.copy()
    ynew = np.empty(n)
    ys = np.empty(n)
    ytmp = np.empty(n)
    work = np.empty((2, n))
    k0 = K[0]
    k12 = K[12]

    t = t0
    mode = eval_field(rhs, t, y, p, MODE_TRUE, k0)  # the field itself: also the branch of y's region
    stats[STAT_EVALS] += 1
    h = h0
    if h <= 0.0:
        h = initial_step(rhs, t0, y, k0, p, rtol, atol, work)
        stats[STAT_EVALS] += 1
    attempts = 0
    rejected_last = False
    nonfinite_last = False
    in_place = 0  # consecutive mode switches without a step
    after_event = False
    h_mode = np.zeros(_N_MODE_MEMORY)  # last step size proposed in each mode (0: none yet)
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

        # the field itself after repeated switches in place (no progress otherwise)
        step_mode = mode if in_place < _MAX_SWITCHES_IN_PLACE else MODE_TRUE
        first_out = rk_stages(rhs, t, h_try, y, K, ys, ynew, p, step_mode)
        stats[STAT_EVALS] += 11
        err = _error_norm(h_try, y, ynew, K, rtol, atol)

        if not math.isfinite(err):
            stats[STAT_REJECTED] += 1
            nonfinite_last = True
            rejected_last = True
            h = h_try * _FAC_MIN
            continue
        nonfinite_last = False
        if err > 1.0:
            stats[STAT_REJECTED] += 1
            h = h_try * max(_FAC_MIN, _SAFETY * err**_EXPONENT)
            if piecewise and step_mode != MODE_TRUE and first_out <= 1.0:
                # the step left its region (the branch's extension beyond it may be
                # far from smooth): retry with a step that ends about where it left
                h = min(h, first_out * h_try)
            if stats.shape[0] > 10:
                stats[5 + step_mode] += 1
                if after_event:
                    stats[9] += 1
                if rejected_last:
                    stats[10] += 1
            rejected_last = True
            continue

        # accepted by error control
        t_new = target if clipped else t + h_try
        region = eval_field(rhs, t_new, ynew, p, step_mode, k12)
        stats[STAT_EVALS] += 1
        fac = _FAC_MAX if err == 0.0 else min(_FAC_MAX, _SAFETY * err**_EXPONENT)
        if rejected_last:
            fac = min(1.0, fac)
        h_next = h_try * fac
        if clipped and h_next < h and fac >= 1.0:
            h_next = h  # a step shortened to land on a sample says nothing against h

        if piecewise and step_mode != MODE_TRUE and (first_out <= 1.0 or region != mode):
            # the step left its region: find where, redo the step to end just past it
            rk_dense(rhs, t, h_try, y, ynew, K, ys, F, p, mode)
            stats[STAT_EVALS] += 3
            x = _locate(rhs, t, h_try, y, F, p, mode, ytmp)
            if x > 0.0:
                _dense_eval(F, y, x, ytmp)
                new_mode = eval_field(rhs, t + x * h_try, ytmp, p, MODE_TRUE, ys)
                stats[STAT_EVALS] += 1
                if count_events:
                    stats[STAT_EVENTS] += 1
                h_event = x * h_try
                if x < 1.0 and h_event >= min_step:
                    # the first attempt is discarded (counted as rejected), the redo is the step
                    stats[STAT_REJECTED] += 1
                    attempts += 1
                    rk_stages(rhs, t, h_event, y, K, ys, ynew, p, mode)
                    stats[STAT_EVALS] += 11
                    err = _error_norm(h_event, y, ynew, K, rtol, atol)
                    if not err <= 1.0:  # cannot happen for a smooth branch; be safe
                        stats[STAT_REJECTED] += 1
                        h = h_event * max(_FAC_MIN, _SAFETY * err**_EXPONENT) if math.isfinite(err) else h_event * _FAC_MIN
                        rejected_last = True
                        continue
                    t_new = t + h_event
                    in_place = 0
                elif x < 1.0:
                    # the region is left right at the start: switch without a step
                    in_place += 1
                    mode = new_mode
                    eval_field(rhs, t, y, p, mode, k0)
                    stats[STAT_EVALS] += 1
                    stats[STAT_REJECTED] += 1
                    continue
                else:
                    in_place = 0
                # the crossing ends the step: go on with the new region's branch
                if 0 <= mode < _N_MODE_MEMORY:
                    h_mode[mode] = h_next
                mode = new_mode
                after_event = True
                h = h_next
                if 0 <= mode < _N_MODE_MEMORY and h_mode[mode] > 0.0:
                    h = min(h, h_mode[mode])
                t = t_new
                for i in range(n):
                    y[i] = ynew[i]
                region = eval_field(rhs, t_new, ynew, p, mode, k12)
                for i in range(n):
                    k0[i] = k12[i]
                stats[STAT_STEPS] += 1
                rejected_last = False
                continue
                region = eval_field(rhs, t_new, ynew, p, mode, k12)
                stats[STAT_EVALS] += 1
        elif step_mode == MODE_TRUE:
            mode = region
            in_place = 0
        else:
            in_place = 0

        h = h_next
        t = t_new
        for i in range(n):
            y[i] = ynew[i]
            k0[i] = k12[i]
        stats[STAT_STEPS] += 1
        rejected_last = False
        after_event = False
    h_mode = np.zeros(_N_MODE_MEMORY)  # last step size proposed in each mode (0: none yet)
    return STATUS_OK, t, h
