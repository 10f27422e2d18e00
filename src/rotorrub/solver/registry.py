"""Which fields are piecewise smooth, and fixed identities of fields for the compiled-code cache.

A field ``rhs(t, y, p, dydt)`` is integrated by the generic path unless it is
*registered* as piecewise smooth, with its smooth branches and its switching
function (the contract is :class:`rotorrub.model.field.PiecewiseField`; the
model's branches are described in docs/model.md). The model declares its own
piecewise fields in :data:`rotorrub.model.field.PIECEWISE_FIELDS`; they are
registered here when the solver is imported (the model does not import the
solver). Any other field registers with :func:`register_piecewise` before the
first call of :func:`rotorrub.solver.driver.integrate` with it.

Whether a field is piecewise is a compile-time constant of the integrator
(:func:`is_piecewise`, usable in compiled code).
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

from numba.extending import overload

from ..model import field as _model_field
from ..model.field import MODE_TRUE, PiecewiseField
from .compat import is_dispatcher, set_fixed_uuid

_PIECEWISE: dict = {}  # rhs dispatcher -> PiecewiseField

# the solver modules whose code is compiled into the integrator for a field
_SOLVER_MODULES = ("tableau", "registry", "kernels", "events", "step", "driver")


def register_piecewise(rhs, branch_rhs, switching):
    """Declare ``rhs`` piecewise smooth: :func:`~rotorrub.solver.driver.integrate` then steps it region by region.

    ``branch_rhs(t, y, p, mode, dydt) -> int`` writes the smooth branch of region
    ``mode`` (``mode = MODE_TRUE``: the state's own) and returns the mode of the
    region ``y`` lies in (an integer ``>= 0``); ``switching(t, y, p, mode) -> float``
    is continuous, ``≥ 0`` in region ``mode`` and ``< 0`` outside.
    ``branch_rhs(.., MODE_TRUE, ..)`` must equal ``rhs``. All three are Numba
    dispatchers; declare ``branch_rhs`` ``inline="always"`` (and write it so
    that Numba keeps no reference counting in it, see :mod:`rotorrub.model.field`)
    for the fastest stepping. Register before the first call of ``integrate``
    with ``rhs``: the compiled (and cached) code of ``integrate`` for ``rhs``
    has the branches built in. Returns the :class:`~rotorrub.model.field.PiecewiseField`.
    """
    declared = PiecewiseField(rhs, branch_rhs, switching)
    for fn in declared:
        cacheable(fn)
    _PIECEWISE[rhs] = declared
    return declared


def piecewise_field(rhs) -> PiecewiseField | None:
    """The registered :class:`~rotorrub.model.field.PiecewiseField` of ``rhs`` (a dispatcher or its Numba type), else ``None``."""
    return _PIECEWISE.get(_key(rhs))


def is_piecewise(rhs) -> bool:
    """Whether ``rhs`` was registered with :func:`register_piecewise` (a constant in compiled code)."""
    return _key(rhs) in _PIECEWISE


@overload(is_piecewise, inline="always")
def _ol_is_piecewise(rhs):
    flag = _key(rhs) in _PIECEWISE
    return lambda rhs: flag


def _key(rhs):
    """The dispatcher behind ``rhs`` (a dispatcher or its Numba type)."""
    return getattr(rhs, "dispatcher", rhs)


def cacheable(dispatcher):
    """Give ``dispatcher`` a fixed identity, so that code compiled *for* it is found in the cache by a new process.

    The cache key of ``integrate`` holds the Numba type of its ``rhs``, rebuilt
    from the dispatcher's identity (:mod:`rotorrub.solver.compat`). The fixed
    identity is the function's module and name, a hash of the source files of
    its module and of the modules of its package that it uses (directly or
    not), and a hash of the solver's modules (the code compiled into
    ``integrate`` for it comes from both), so that an edit of either gives new
    keys rather than stale code. :func:`register_piecewise` calls it for its
    three functions; call it (or use it as a decorator, above ``@njit``) for
    any other ``rhs`` whose integration should be cached across processes.
    Returns ``dispatcher``; does nothing if its identity was already handed out.
    """
    if is_dispatcher(dispatcher):
        py_func = dispatcher.py_func
        set_fixed_uuid(dispatcher, f"{py_func.__module__}.{py_func.__qualname__}@{_identity_digest(py_func.__module__)}")
    return dispatcher


def _identity_digest(module_name: str) -> str:
    """A hash of the field's sources (see :func:`_source_files`) and of the solver's."""
    here = Path(__file__).resolve().parent
    files = sorted(_source_files(module_name)) + [str(here / f"{name}.py") for name in _SOLVER_MODULES]
    digest = hashlib.sha1()
    for file in files:
        with open(file, "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()[:16]


def _source_files(module_name: str) -> set[str]:
    """The source files of module ``module_name`` and of the modules of its package it uses (transitively)."""
    package = module_name.split(".")[0]
    seen, todo, files = set(), [module_name], set()
    while todo:
        name = todo.pop()
        module = sys.modules.get(name)
        if name in seen or module is None:
            continue
        seen.add(name)
        if getattr(module, "__file__", None):
            files.add(module.__file__)
        for value in vars(module).values():
            used = value.__name__ if isinstance(value, type(sys)) else getattr(value, "__module__", None)
            if isinstance(used, str) and used.split(".")[0] == package:
                todo.append(used)
    return files


def _register_declared(module) -> None:
    """Register the piecewise fields a model module declares in its ``PIECEWISE_FIELDS``."""
    for declared in getattr(module, "PIECEWISE_FIELDS", ()):
        register_piecewise(*declared)


_register_declared(_model_field)

__all__ = ["MODE_TRUE", "cacheable", "is_piecewise", "piecewise_field", "register_piecewise"]
