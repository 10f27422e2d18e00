"""The kernels that call the field: Runge–Kutta stages of each tableau, and one evaluation.

For each field, the kernels are ordinary Numba functions built as closures
over that field's branch (no source text is generated): :func:`_stage_kernel`
is the one stage routine, instantiated for DOP853's stages 1–12 (the 12th at
the new solution, FSAL), its dense-output stages 13–15 and DOPRI5's stages
1–6, with the tableau and the stage range as constants of the closure. The
field is a free variable of the closure, so the call is direct, with nothing
between the stage arithmetic and the field, and a field declared
``inline="always"`` (as the rub model's branches are) is inlined into the
kernel, which about halves the cost of an evaluation. (An inlined helper
around the call, or the field passed as an argument, would add reference
counting of the argument arrays at every evaluation: about 17 ns, a third of
an evaluation of the rub model.) Each kernel calls the field at one place,
inside its loop over the stages, so that an inlined field is inlined once per
kernel (unrolled stages would inline a dozen copies: minutes of compilation
for 10 % of speed).

The step code calls the stubs :func:`dop853_stages`, :func:`dop853_dense_stages`,
:func:`dopri5_stages` and :func:`eval_field` with the field as their first
argument; their ``@overload`` picks the kernels of that field, so they are
compiled into :func:`rotorrub.solver.driver.integrate` and cached with it. A
generic field (not registered as piecewise, see :mod:`rotorrub.solver.registry`)
is seen through a one-region adapter whose mode is always 0.

The sums over a tableau row run in stage order over all its entries from
``0.0``; a zero coefficient adds an exact zero. Fields are called inside code
compiled without Numba's runtime (:data:`rotorrub.solver.compat.WITHOUT_REFCOUNTS`),
so a field must not allocate arrays: it writes into the buffer it is given.
"""

from __future__ import annotations

from numba import njit
from numba.extending import overload

from .registry import _key, piecewise_field
from .tableau import A, C, DP5_A, DP5_C, DP5_N_STAGES, N_DENSE_STAGES, N_STAGES

_KERNEL_JIT = {"error_model": "numpy"}


def dop853_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    """DOP853's stages 1–12 (the 12th, FSAL, at ``t_new``: the new state) into ``S`` (``K``); see :func:`_stage_kernel`."""
    return _kernels(rhs).dop853(rhs, t, h, t_new, y, S, ys, ynew, p, mode)


def dop853_dense_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    """DOP853's dense-output stages 13–15 into ``S`` (``K``; ``ynew`` is not written); see :func:`_stage_kernel`."""
    return _kernels(rhs).dense(rhs, t, h, t_new, y, S, ys, ynew, p, mode)


def dopri5_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    """DOPRI5's stages 1–6 (the 6th, FSAL, at ``t_new``: the new state) into ``S`` (``Q``); see :func:`_stage_kernel`."""
    return _kernels(rhs).dopri5(rhs, t, h, t_new, y, S, ys, ynew, p, mode)


def eval_field(rhs, t, y, p, mode, dydt):
    """Evaluate branch ``mode`` of ``rhs`` (the field itself if generic) into ``dydt``; return the state's mode."""
    return _kernels(rhs).eval(rhs, t, y, p, mode, dydt)


@overload(dop853_stages, jit_options=_KERNEL_JIT)
def _ol_dop853_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    return _kernels(rhs).dop853


@overload(dop853_dense_stages, jit_options=_KERNEL_JIT)
def _ol_dop853_dense_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    return _kernels(rhs).dense


@overload(dopri5_stages, jit_options=_KERNEL_JIT)
def _ol_dopri5_stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
    return _kernels(rhs).dopri5


@overload(eval_field, jit_options=_KERNEL_JIT)
def _ol_eval_field(rhs, t, y, p, mode, dydt):
    return _kernels(rhs).eval


class _Kernels:
    """The compiled-in kernels of one field: its stages for each tableau, one evaluation, its ``switching`` function."""

    __slots__ = ("dop853", "dense", "dopri5", "eval", "switching")

    def __init__(self, branch, switching):
        self.dop853 = _stage_kernel(branch, A, C, 1, N_STAGES, True)
        self.dense = _stage_kernel(branch, A, C, N_STAGES + 1, N_DENSE_STAGES - 1, False)
        self.dopri5 = _stage_kernel(branch, DP5_A, DP5_C, 1, DP5_N_STAGES, True)
        self.eval = _evaluation(branch)
        self.switching = switching


_KERNELS: dict = {}


def _kernels(rhs) -> _Kernels:
    """The kernels of ``rhs`` (a dispatcher or its Numba type), built once per field."""
    key = _key(rhs)
    if key not in _KERNELS:
        declared = piecewise_field(key)
        if declared is None:
            _KERNELS[key] = _Kernels(_generic_branch(key), _inside_everywhere)
        else:
            _KERNELS[key] = _Kernels(declared.branch_rhs, declared.switching)
    return _KERNELS[key]


def _generic_branch(field):
    """A generic field as a piecewise one with a single region, mode 0."""

    @njit(error_model="numpy", inline="always")
    def branch(t, y, p, mode, dydt):
        field(t, y, p, dydt)
        return 0

    return branch


@njit(cache=True, error_model="numpy")
def _inside_everywhere(t, y, p, mode):
    """The switching function of a generic field: its one region is everywhere."""
    return 1.0


def _stage_kernel(branch, a, c, first, last, lands):
    """The kernel of stages ``first … last`` of the tableau ``(a, c)`` for a field with smooth branches ``branch``.

    ``kernel(rhs, t, h, t_new, y, S, ys, ynew, p, mode)``: with ``S[0] = f(t, y)``
    and the rows before ``first`` given, stage ``s`` evaluates branch ``mode``
    at ``t + c[s]·h`` and ``y + h Σ_{k<s} a[s, k] S[k]`` into ``S[s]``. If
    ``lands``, the last stage is the FSAL stage: it is evaluated at ``t_new``
    (``t + h`` as the caller sets it, e.g. a sample's exact time) and its state
    is the new solution, copied into ``ynew``; the FSAL evaluation is made
    whether or not the step is accepted (it is needed for the next step, and
    rejected steps are few). Returns the first node ``c[s]`` whose stage state
    lies outside region ``mode``, ``2.0`` if none does (always for a generic
    field). The tableau and the stage range are constants of the kernel.
    """

    def stages(rhs, t, h, t_new, y, S, ys, ynew, p, mode):
        n = y.shape[0]
        first_out = 2.0
        for s in range(first, last + 1):
            for i in range(n):
                acc = 0.0
                for k in range(s):
                    acc += a[s, k] * S[k, i]
                ys[i] = y[i] + h * acc
            ts = t + c[s] * h
            if lands:
                if s == last:  # the FSAL stage, at the new solution
                    ts = t_new
                    for i in range(n):
                        ynew[i] = ys[i]
            if branch(ts, ys, p, mode, S[s]) != mode:
                first_out = min(first_out, c[s])
        return first_out

    return stages


def _evaluation(branch):
    def eval_(rhs, t, y, p, mode, dydt):
        return branch(t, y, p, mode, dydt)

    return eval_


__all__ = ["dop853_dense_stages", "dop853_stages", "dopri5_stages", "eval_field"]
