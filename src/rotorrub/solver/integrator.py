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

Status codes are the ``STATUS_*`` constants; :data:`STATUS_MESSAGES` says
what each means and what to change.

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
*region by region* instead (HNW I, §II.6, "discontinuous equations"):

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

Cost
----
The kernels that call the field are compiled per field with the field as a
global (see "kernels that call the field" below), so a field declared
``inline="always"`` is inlined into them; every kernel is written so that
Numba prunes its reference counting (``error_model="numpy"``: no exception
paths); all buffers are allocated once before the stepping loop. The FSAL
evaluation of a step is made before its error test (rejections are few).
Compiled code is cached, also across processes (see :func:`cacheable`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import overload

from .tableau import (
    A,
    C,
    D,
    DP5_A,
    DP5_C,
    DP5_E,
    DP5_ERROR_ORDER,
    DP5_N_STAGES,
    DP5_P,
    E3,
    E5,
    ERROR_ORDER,
    N_DENSE_STAGES,
    N_STAGES,
)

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
_EXPONENT5 = -1.0 / (DP5_ERROR_ORDER + 1)
assert ERROR_ORDER + 1 == 8, "_inv_root8 takes DOP853's controller exponent as -1/8"
_PROBE_FRACTION = 0.25  # DOPRI5 is probed on forced steps shorter than this fraction of DOP853's
_REPROBE = 8  # forced DOP853 steps between probes of DOPRI5
_N_MODE_MEMORY = 8  # modes 0..7 remember their step sizes
_MAX_SWITCHES_IN_PLACE = 4  # zero-length mode switches in a row before a step with the field itself

# nodes of a step in increasing order, where a crossing is bracketed first
_SCAN = np.unique(np.append(C[1:N_STAGES], 1.0))
_SCAN5 = np.unique(DP5_C[1:])
METHOD_DOP853 = 8
METHOD_DOPRI5 = 5


# ------------------------------------------------------------ piecewise registry

_PIECEWISE: dict = {}


def register_piecewise(rhs, branch_rhs, switching):
    """Declare ``rhs`` piecewise smooth: :func:`integrate` then steps it region by region.

    ``branch_rhs(t, y, p, mode, dydt) -> int`` writes the smooth branch of region
    ``mode`` (``mode = MODE_TRUE``: the state's own) and returns the mode of the
    region ``y`` lies in (an integer ``>= 0``); ``switching(t, y, p, mode) -> float``
    is continuous, ``≥ 0`` in region ``mode`` and ``< 0`` outside.
    ``branch_rhs(.., MODE_TRUE, ..)`` must equal ``rhs``. All three are Numba
    dispatchers; declare ``branch_rhs`` ``inline="always"`` (and write it so
    that Numba keeps no reference counting in it, see :mod:`rotorrub.model.field`)
    for the fastest stepping. Register before the first call of
    :func:`integrate` with ``rhs``: the compiled (and cached) code of
    :func:`integrate` for ``rhs`` has the branches built in.
    """
    for fn in (rhs, branch_rhs, switching):
        cacheable(fn)
    _PIECEWISE[rhs] = (branch_rhs, switching)
    _KERNELS.pop(rhs, None)


def cacheable(dispatcher):
    """Give ``dispatcher`` a fixed identity, so that code compiled *for* it is found in the cache by a new process.

    Numba keys the cache of :func:`integrate` (cached, ``cache=True``) by its
    signature, which holds the Numba type of the ``rhs`` argument; that type is
    rebuilt from the dispatcher's UUID, a random one per process unless set, so
    a second process would not find the compiled code and compile it again.
    The fixed UUID is the function's module and name plus a hash of the source
    files of its module and of the modules of its package that it uses,
    directly or not (the code compiled into :func:`integrate` for it comes from
    there), so that an edit there gives new keys rather than stale code.
    :func:`register_piecewise` calls it for its three functions; call it (or
    use it as a decorator, above ``@njit``) for any other ``rhs`` whose
    integration should be cached across processes. Returns ``dispatcher``;
    does nothing if its UUID is already in use.
    """
    py_func = getattr(dispatcher, "py_func", None)
    if py_func is None or getattr(dispatcher, "_MemoMixin__uuid", True) is not None:
        return dispatcher  # not a dispatcher (JIT disabled), or its UUID was already handed out
    dispatcher._set_uuid(f"{py_func.__module__}.{py_func.__qualname__}@{_source_digest(py_func.__module__)}")
    return dispatcher


def _source_digest(module_name: str) -> str:
    """A hash of the source of module ``module_name`` and of the modules of its package it uses (transitively)."""
    import hashlib
    import sys

    package = module_name.split(".")[0]
    seen, todo, files = set(), [module_name], []
    while todo:
        name = todo.pop()
        module = sys.modules.get(name)
        if name in seen or module is None:
            continue
        seen.add(name)
        if getattr(module, "__file__", None):
            files.append(module.__file__)
        for value in vars(module).values():
            used = value.__name__ if isinstance(value, type(sys)) else getattr(value, "__module__", None)
            if isinstance(used, str) and used.split(".")[0] == package:
                todo.append(used)
    digest = hashlib.sha1()
    for file in sorted(files):
        with open(file, "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()[:16]


def _key(rhs):
    """The dispatcher behind ``rhs`` (a dispatcher or its Numba type)."""
    return getattr(rhs, "dispatcher", rhs)


def is_piecewise(rhs):
    """Whether ``rhs`` was registered with :func:`register_piecewise` (a constant in compiled code)."""
    return _key(rhs) in _PIECEWISE


@overload(is_piecewise, inline="always")
def _ol_is_piecewise(rhs):
    flag = _key(rhs) in _PIECEWISE
    return lambda rhs: flag


# ------------------------------------------------------------ kernels that call the field
#
# The kernels that evaluate the field are compiled, for each ``rhs``, as the
# implementation of an ``@overload``, from the source below with the field
# bound as a global (``field``; ``switching`` for piecewise fields). The call
# is then direct, with nothing between the stage arithmetic and the field: an
# inlined helper around the call adds reference counting of the argument
# arrays at every evaluation (about 17 ns, a third of an evaluation of the rub
# model), and a field declared ``inline="always"`` (as the rub model's
# branches are) is inlined into the kernel, which about halves the cost of an
# evaluation. Each kernel calls the field at one place, inside its loop over
# the stages, so that an inlined field is inlined once per kernel (unrolled
# stages would inline a dozen copies: minutes of compilation for 10 % of
# speed). The kernels are compiled into :func:`integrate` and cached with it.
#
# DOP853 stages live in ``K`` (16 × n: stages 0–11, FSAL 12, dense output
# 13–15); DOPRI5 stages in ``Q`` (7 × n: stage 0 a copy of ``K[0]``, row 6 the
# FSAL stage). The sums over a tableau row run in stage order over all its
# entries; a zero coefficient adds an exact zero.

_KERNEL_SOURCE = """
def stages(rhs, t, h, t_new, y, K, ys, ynew, p, mode):
    n = y.shape[0]
    first_out = 2.0
    for s in range(1, N_STAGES + 1):
        for i in range(n):
            acc = 0.0
            for k in range(s):
                acc += A[s, k] * K[k, i]
            ys[i] = y[i] + h * acc
        ts = t + C[s] * h
        if s == N_STAGES:  # the FSAL stage, at the new solution
            ts = t_new
            for i in range(n):
                ynew[i] = ys[i]
        TRACKED_CALL(ts, K[s], C[s])
    return first_out


def dense(rhs, t, h, y, ynew, K, ys, F, p, mode):
    n = y.shape[0]
    for s in range(N_STAGES + 1, N_DENSE_STAGES):
        for i in range(n):
            acc = 0.0
            for k in range(s):
                acc += A[s, k] * K[k, i]
            ys[i] = y[i] + h * acc
        CALL(t + C[s] * h, K[s])
    for i in range(n):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for k in range(N_DENSE_STAGES):
                acc += D[r, k] * K[k, i]
            F[3 + r, i] = h * acc


def stages5(rhs, t, h, t_new, y, K, Q, ys, ynew, p, mode):
    n = y.shape[0]
    first_out = 2.0
    for i in range(n):
        Q[0, i] = K[0, i]
    for s in range(1, DP5_N_STAGES + 1):
        for i in range(n):
            acc = 0.0
            for k in range(s):
                acc += DP5_A[s, k] * Q[k, i]
            ys[i] = y[i] + h * acc
        ts = t + DP5_C[s] * h
        if s == DP5_N_STAGES:  # the FSAL stage, at the new solution
            ts = t_new
            for i in range(n):
                ynew[i] = ys[i]
        TRACKED_CALL(ts, Q[s], DP5_C[s])
    return first_out


def field_eval(rhs, t, y, p, mode, dydt):
    EVAL


def locate(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
    LOCATE
"""

_LOCATE_BODY = """
    # the first node, from first_out on, where the dense output is outside the region ...
    scan = SCAN5 if method == METHOD_DOPRI5 else SCAN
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
    return b"""


def _kernel_source(piecewise: bool) -> str:
    """The source of the kernels ``stages``, ``dense``, ``stages5``, ``field_eval``, ``locate`` for one kind of field."""
    src = _KERNEL_SOURCE
    if piecewise:
        src = src.replace(
            "        TRACKED_CALL(ts, K[s], C[s])",
            "        if field(ts, ys, p, mode, K[s]) != mode:\n            first_out = min(first_out, C[s])",
        )
        src = src.replace(
            "        TRACKED_CALL(ts, Q[s], DP5_C[s])",
            "        if field(ts, ys, p, mode, Q[s]) != mode:\n            first_out = min(first_out, DP5_C[s])",
        )
        src = src.replace("        CALL(t + C[s] * h, K[s])", "        field(t + C[s] * h, ys, p, mode, K[s])")
        src = src.replace("    EVAL", "    return field(t, y, p, mode, dydt)")
        src = src.replace("    LOCATE", _LOCATE_BODY.strip("\n"))
    else:
        # no regions: ``dense`` and ``locate`` only serve switching points, never needed here
        src = src.replace("        TRACKED_CALL(ts, K[s], C[s])", "        field(ts, ys, p, K[s])")
        src = src.replace("        TRACKED_CALL(ts, Q[s], DP5_C[s])", "        field(ts, ys, p, Q[s])")
        src = src.replace("    n = y.shape[0]\n    for s in range(N_STAGES + 1", "    return\n    n = y.shape[0]\n    for s in range(N_STAGES + 1")
        src = src.replace("        CALL(t + C[s] * h, K[s])", "        field(t + C[s] * h, ys, p, K[s])")
        src = src.replace("    EVAL", "    field(t, y, p, dydt)\n    return 0")
        src = src.replace("    LOCATE", "    return -1.0")
    assert "CALL" not in src and "EVAL" not in src and "LOCATE" not in src
    return src


_SOURCES = {kind: _kernel_source(kind) for kind in (False, True)}
_KERNELS: dict = {}


def _kernels(rhs):
    """The generated kernels for ``rhs`` (a dispatcher or its Numba type), compiled once per field."""
    key = _key(rhs)
    if key not in _KERNELS:
        entry = _PIECEWISE.get(key)
        piecewise = entry is not None
        namespace = {
            "np": np,
            "field": entry[0] if piecewise else key,
            "switching": entry[1] if piecewise else None,
            "interpolate": _interpolate,
            "A": A, "C": C, "D": D, "DP5_A": DP5_A, "DP5_C": DP5_C,
            "N_STAGES": N_STAGES, "N_DENSE_STAGES": N_DENSE_STAGES, "DP5_N_STAGES": DP5_N_STAGES,
            "SCAN": _SCAN, "SCAN5": _SCAN5, "METHOD_DOPRI5": METHOD_DOPRI5,
        }
        exec(compile(_SOURCES[piecewise], f"<rotorrub.solver.integrator kernels, piecewise={piecewise}>", "exec"), namespace)
        _KERNELS[key] = namespace
    return _KERNELS[key]


def rk_stages(rhs, t, h, t_new, y, K, ys, ynew, p, mode):
    """A DOP853 step from ``(t, y)`` with ``K[0] = f(t, y)``: stages into ``K[1:12]``, ``ynew``, ``K[12] = f(t_new, ynew)``.

    ``t_new`` is ``t + h`` as the caller sets it (a sample's exact time). The
    FSAL evaluation ``K[12]`` is made whether or not the step is accepted: it
    is needed for the next step, and the rejected steps are few. Returns the
    first node ``c`` (fraction of ``h``) whose stage state (the new state
    included, as ``c = 1``) lies outside region ``mode``, ``2.0`` if none does
    (always for a generic field).
    """
    return _kernels(rhs)["stages"](rhs, t, h, t_new, y, K, ys, ynew, p, mode)


def rk_dense(rhs, t, h, y, ynew, K, ys, F, p, mode):
    """Stages 13–15 of DOP853 (``K[12] = f(t+h, ynew)`` given) and its dense-output coefficients ``F`` (7, n)."""
    return _kernels(rhs)["dense"](rhs, t, h, y, ynew, K, ys, F, p, mode)


def rk5_stages(rhs, t, h, t_new, y, K, Q, ys, ynew, p, mode):
    """A DOPRI5 step from ``(t, y)`` with ``K[0] = f(t, y)``: stages into ``Q[1:6]``, ``ynew``, ``Q[6] = f(t_new, ynew)``.

    Returns the first node whose stage state (the new state included) lies outside region ``mode``, else ``2.0``.
    """
    return _kernels(rhs)["stages5"](rhs, t, h, t_new, y, K, Q, ys, ynew, p, mode)


def eval_field(rhs, t, y, p, mode, dydt):
    """Evaluate branch ``mode`` of ``rhs`` (the field itself if generic); return the state's mode."""
    return _kernels(rhs)["field_eval"](rhs, t, y, p, mode, dydt)


def locate_switch(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
    """The first switching point in the last step, from its dense output ``F``: ``x`` in ``(0, 1]`` just past it.

    Starts at the node ``first_out`` where a stage state was found outside
    region ``mode``: brackets the crossing between the first node (from there
    on) where the dense output has ``switching < 0`` and the last node before
    it (or the start) where it is ``≥ 0``, then narrows the bracket by the
    Illinois method to 4 ulp of ``t``. Returns ``-1.0`` if the dense output
    stays inside the region (always for a generic field).
    """
    return _kernels(rhs)["locate"](rhs, method, first_out, t, h, y, F, p, mode, ytmp)


_KERNEL_JIT = {"error_model": "numpy"}


@overload(rk_stages, jit_options=_KERNEL_JIT)
def _ol_rk_stages(rhs, t, h, t_new, y, K, ys, ynew, p, mode):
    return _kernels(rhs)["stages"]


@overload(rk_dense, jit_options=_KERNEL_JIT)
def _ol_rk_dense(rhs, t, h, y, ynew, K, ys, F, p, mode):
    return _kernels(rhs)["dense"]


@overload(rk5_stages, jit_options=_KERNEL_JIT)
def _ol_rk5_stages(rhs, t, h, t_new, y, K, Q, ys, ynew, p, mode):
    return _kernels(rhs)["stages5"]


@overload(eval_field, jit_options=_KERNEL_JIT)
def _ol_eval_field(rhs, t, y, p, mode, dydt):
    return _kernels(rhs)["field_eval"]


@overload(locate_switch, jit_options=_KERNEL_JIT)
def _ol_locate_switch(rhs, method, first_out, t, h, y, F, p, mode, ytmp):
    return _kernels(rhs)["locate"]


# ------------------------------------------------------------ error norms, dense output, step-size helpers


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _error_norm5(h, y, ynew, K, Q, rtol, atol):
    """DOPRI5's error measure: the RMS of ``h Σ E_s k_s`` scaled as in :func:`_error_norm`."""
    n = y.shape[0]
    acc = 0.0
    finite = 0.0
    for i in range(n):
        a = DP5_E[0] * K[0, i]
        for s in range(1, 7):
            a += DP5_E[s] * Q[s, i]
        q = a / (atol + rtol * max(abs(y[i]), abs(ynew[i])))
        acc += q * q
        finite += ynew[i] - ynew[i]
    if not (finite == 0.0 and math.isfinite(acc)):
        return math.inf
    return abs(h) * math.sqrt(acc / n)


@njit(cache=True, error_model="numpy")
def _dense5_prepare(h, K, Q, F):
    """Coefficients of DOPRI5's free continuous extension: ``y(t + x h) = y + Σ_j x^(j+1) F[j]``."""
    for i in range(K.shape[1]):
        for j in range(4):
            acc = DP5_P[0, j] * K[0, i]
            for s in range(1, 7):
                acc += DP5_P[s, j] * Q[s, i]
            F[j, i] = h * acc


@njit(cache=True, error_model="numpy", inline="always")
def _interpolate(method, F, y, x, out):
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


@njit(cache=True, error_model="numpy", inline="always")
def _inv_root8(err):
    """``err^(−1/8)``, DOP853's controller factor (exponent ``−1/(ERROR_ORDER + 1)``), as three square roots."""
    return 1.0 / math.sqrt(math.sqrt(math.sqrt(err)))


@njit(cache=True, error_model="numpy", inline="always")
def _reach5(reach, h, err):
    """DOPRI5's reach after a step of length ``h`` with error ``err``: the longest step it is expected to take.

    ``h·err^(−1/5)``, the length where the predicted error is 1 (no safety
    factor: the length of these steps is forced, not chosen), between ``h/5``
    and ``10 h``. A successful step only raises the previous ``reach`` (a short
    step says little about long ones); a failed one sets it below ``h``.
    """
    if not math.isfinite(err):
        return h * _FAC_MIN
    grown = h * _FAC_MAX if err == 0.0 else h * min(_FAC_MAX, max(_FAC_MIN, err**_EXPONENT5))
    return max(reach, grown) if err <= 1.0 else grown


@njit(cache=True, error_model="numpy", inline="always")
def _slot(mode):
    """Index of ``mode`` in the per-mode step-size memories (``-1``: none)."""
    return mode if 0 <= mode < _N_MODE_MEMORY else -1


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


# ------------------------------------------------------------ the driver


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
    K = np.empty((N_DENSE_STAGES, n))
    Q = np.empty((7, n))
    F = np.empty((7, n))
    y = y0.copy()
    ynew = np.empty(n)
    ys = np.empty(n)
    ytmp = np.empty(n)
    work = np.empty((2, n))
    k0 = K[0]
    h_mode = np.zeros(_N_MODE_MEMORY)  # DOP853's last proposal in each mode (0: none yet)
    h5_mode = np.zeros(_N_MODE_MEMORY)  # DOPRI5's reach (see _reach5) in each mode (0: not known)

    t = t0
    mode = eval_field(rhs, t, y, p, MODE_TRUE, k0)  # the field itself: also the branch of y's region
    stats[STAT_EVALS] += 1
    h = h0
    if h <= 0.0:
        h = initial_step(rhs, t0, y, k0, p, rtol, atol, work)
        stats[STAT_EVALS] += 1
    attempts = 0
    rejected_last = False  # the last DOP853 attempt was rejected
    nonfinite_last = False
    in_place = 0  # consecutive mode switches without a step
    since5 = _REPROBE  # forced DOP853 steps since DOPRI5 was last tried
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
        step_mode = mode if in_place < _MAX_SWITCHES_IN_PLACE else MODE_TRUE
        slot = _slot(step_mode)
        method = METHOD_DOP853
        if clipped and slot >= 0:
            if h_try <= h5_mode[slot] or (since5 >= _REPROBE and h_try <= _PROBE_FRACTION * h):
                method = METHOD_DOPRI5

        t_new = target if clipped else t + h_try
        if method == METHOD_DOPRI5:
            first_out = rk5_stages(rhs, t, h_try, t_new, y, K, Q, ys, ynew, p, step_mode)
            stats[STAT_EVALS] += 6
            err = _error_norm5(h_try, y, ynew, K, Q, rtol, atol)
            since5 = 0
            h5_mode[slot] = _reach5(h5_mode[slot], h_try, err)
            if not err <= 1.0:
                stats[STAT_REJECTED] += 1  # DOP853 takes the step next
                continue
            fsal = Q[6]
        else:
            first_out = rk_stages(rhs, t, h_try, t_new, y, K, ys, ynew, p, step_mode)
            stats[STAT_EVALS] += 12
            err = _error_norm(h_try, y, ynew, K, rtol, atol)
            if clipped:
                since5 += 1
            if not math.isfinite(err):
                stats[STAT_REJECTED] += 1
                nonfinite_last = True
                rejected_last = True
                h = h_try * _FAC_MIN
                continue
            nonfinite_last = False
            if err > 1.0:
                stats[STAT_REJECTED] += 1
                rejected_last = True
                h = h_try * max(_FAC_MIN, _SAFETY * _inv_root8(err))
                if piecewise and step_mode != MODE_TRUE and first_out <= 1.0:
                    # the stages left the region, where the branch need not be smooth:
                    # retry with a step that ends about where they left
                    h = min(h, first_out * h_try)
                continue
            fsal = K[12]

        # accepted by error control; DOP853's controller proposes the next step
        h_next = h
        if method == METHOD_DOP853:
            fac = _FAC_MAX if err == 0.0 else min(_FAC_MAX, _SAFETY * _inv_root8(err))
            if rejected_last:
                fac = min(1.0, fac)
            h_next = h_try * fac
            if clipped and h_next < h and fac >= 1.0:
                h_next = h  # a step shortened to land on a sample says nothing against h
            rejected_last = False

        if piecewise and step_mode != MODE_TRUE and first_out <= 1.0:
            # the step left its region: locate where, redo the step to end just past it
            if method == METHOD_DOPRI5:
                _dense5_prepare(h_try, K, Q, F)
            else:
                rk_dense(rhs, t, h_try, y, ynew, K, ys, F, p, step_mode)
                stats[STAT_EVALS] += 3
            x = locate_switch(rhs, method, first_out, t, h_try, y, F, p, step_mode, ytmp)
            if x > 0.0:
                if count_events:
                    stats[STAT_EVENTS] += 1
                _interpolate(method, F, y, x, ytmp)
                new_mode = eval_field(rhs, t + x * h_try, ytmp, p, MODE_TRUE, ys)
                stats[STAT_EVALS] += 1
                h_event = x * h_try
                if x < 1.0 and h_event < min_step:
                    # the region is left right at the start: switch without a step
                    in_place += 1
                    mode = new_mode
                    eval_field(rhs, t, y, p, mode, k0)
                    stats[STAT_EVALS] += 1
                    stats[STAT_REJECTED] += 1
                    h = h_next
                    continue
                if x < 1.0:
                    # the first attempt is discarded (counted as rejected), the redo is the step
                    stats[STAT_REJECTED] += 1
                    attempts += 1
                    err = 2.0
                    if slot >= 0 and (h_event <= h5_mode[slot] or h_event <= _PROBE_FRACTION * h):
                        rk5_stages(rhs, t, h_event, t + h_event, y, K, Q, ys, ynew, p, step_mode)
                        stats[STAT_EVALS] += 6
                        err = _error_norm5(h_event, y, ynew, K, Q, rtol, atol)
                        h5_mode[slot] = _reach5(h5_mode[slot], h_event, err)
                        since5 = 0
                        if not err <= 1.0:
                            stats[STAT_REJECTED] += 1
                            attempts += 1
                    if not err <= 1.0:
                        rk_stages(rhs, t, h_event, t + h_event, y, K, ys, ynew, p, step_mode)
                        stats[STAT_EVALS] += 12
                        err = _error_norm(h_event, y, ynew, K, rtol, atol)
                    if not err <= 1.0:  # hardly ever: a shorter step of a smooth branch
                        stats[STAT_REJECTED] += 1
                        h = h_event * (max(_FAC_MIN, _SAFETY * _inv_root8(err)) if math.isfinite(err) else _FAC_MIN)
                        rejected_last = True
                        continue
                    t_new = t + h_event
                # the crossing ends the step: go on with the new region's branch and step size
                if slot >= 0:
                    h_mode[slot] = h_next
                mode = new_mode
                new_slot = _slot(mode)
                if new_slot >= 0 and h_mode[new_slot] > 0.0:
                    h_next = min(h_next, h_mode[new_slot])
                h = h_next
                t = t_new
                for i in range(n):
                    y[i] = ynew[i]
                eval_field(rhs, t, y, p, mode, k0)
                stats[STAT_EVALS] += 1
                stats[STAT_STEPS] += 1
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
