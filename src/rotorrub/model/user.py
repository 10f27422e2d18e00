"""A model written in Python: a field, its Jacobian, what to observe — everything else derived (docs/models.md).

:class:`FieldModel` is the small public way into the
:class:`~rotorrub.model.interface.Model` interface, as DynamicalSystems.jl's
``CoupledODEs(f, u0, p)``: the user gives

* ``rhs(t, y, p, dydt)`` and ``jacobian(t, y, p, J)``, Numba ``@njit`` kernels
  that allocate nothing, reading the record ``p = pack()`` — the ``values``
  in their order;
* ``values``: the named numbers a study may vary (``speed`` among them, the
  spin speed in the model's time unit; ``speed_rate`` optional);
* ``contacts`` and ``observe(model, t, y) -> [ContactObservables per contact]``
  (plain NumPy);
* optionally ``piecewise = (branch_rhs, switching)`` (the contract of
  :func:`rotorrub.solver.registry.register_piecewise`), so that no step
  straddles contact onset or a friction kink, and ``scales`` to SI.

Derived: the tangent system (:func:`~rotorrub.model.interface.tangent_system`,
built once per field), the linear state matrix (the Jacobian at the state
``x0()``, by default the origin, out of contact; override
``linear_state_matrix`` where that is not the linear part), validation of
values (finite numbers, ``speed > 0``, names known; ``check(values)`` may refuse
more with a :class:`~rotorrub.model.parameters.ParameterError`).

Pickling (sweep workers, Dask): a model made by :func:`load_python_model`
from a file travels as ``(file, factory, values)`` and is made again there
from the same file; another is pickled as its parts (its kernels must then be
importable module-level functions).
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .interface import Contact, ContactObservables, Model, Scales, tangent_system, with_workspace
from .parameters import ParameterError, check_speed

_TANGENTS: dict = {}  # (rhs, jacobian, n) -> tangent kernel: one compilation per field, whatever its values


def _tangent_for(rhs, jacobian, n: int):
    key = (rhs, jacobian, n)
    if key not in _TANGENTS:
        _TANGENTS[key] = tangent_system(rhs, jacobian, n)
    return _TANGENTS[key]


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number") from None
    if not math.isfinite(v):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number")
    return v


def _time_s(scales: Scales | None) -> float | None:
    return None if scales is None else scales.time_s


class FieldModel(Model):
    """A model from its kernels and values (module docstring). Immutable: :meth:`replace` returns a new one."""

    def __init__(self, *, name: str, state_names, contacts, rhs, jacobian, values: dict[str, Any],
                 observe: Callable, piecewise=None, scales: Scales | None = None, x0=None,
                 check: Callable | None = None, linear: Callable | None = None, origin=None):
        self.name = str(name)
        self.state_names = tuple(str(s) for s in state_names)
        self.contacts = tuple(contacts)
        if not self.contacts or not all(isinstance(c, Contact) for c in self.contacts):
            raise ParameterError("contacts", "allowed: one or more rotorrub.model.Contact")
        self.rhs, self.jacobian = rhs, jacobian
        self.scales = scales
        self._observe, self._piecewise, self._check, self._linear = observe, piecewise, check, linear
        self._origin = origin
        self._values = {str(k): _number(str(k), v) for k, v in dict(values).items()}
        if "speed" not in self._values or self._values["speed"] <= 0.0:
            raise ParameterError("speed", f"got {self._values.get('speed')!r}; allowed: a finite number > 0 "
                                 "(the spin speed, in the model's time unit)")
        check_speed(self._values["speed"], "speed", values.get("speed"), _time_s(scales))
        if check is not None:
            check(dict(self._values))
        self._x0 = np.zeros(self.n_states) if x0 is None else self.parse_state(x0)
        self.tangent_rhs = _tangent_for(rhs, jacobian, self.n_states)
        self.piecewise = () if piecewise is None else ((rhs, *piecewise),)

    # ---------------------------------------------------------------- values

    @property
    def speed(self) -> float:
        return self._values["speed"]

    @property
    def speed_rate(self) -> float:
        return self._values.get("speed_rate", 0.0)

    def pack(self) -> np.ndarray:
        return np.array(list(self._values.values()), dtype=np.float64)

    def tangent_pack(self) -> np.ndarray:
        return with_workspace(self.pack(), self.n_states)

    def parameters(self) -> dict[str, float]:
        return dict(self._values)

    def replace(self, **changes: Any) -> "FieldModel":
        if not changes:
            return self
        unknown = sorted(set(changes) - set(self._values))
        if unknown:
            raise ParameterError(unknown[0], f"unknown value of model {self.name!r}; allowed: "
                                 f"{', '.join(self._values)}")
        new = object.__new__(FieldModel)
        new.__dict__.update(self.__dict__)
        values = dict(self._values)
        values.update({k: _number(k, v) for k, v in changes.items()})
        if values["speed"] <= 0.0:
            raise ParameterError("speed", f"got {changes.get('speed')!r}; allowed: a finite number > 0")
        check_speed(values["speed"], "speed", changes.get("speed"), _time_s(self.scales))
        if self._check is not None:
            self._check(dict(values))
        new._values = values
        return new

    def x0(self) -> np.ndarray:
        return self._x0.copy()

    # ---------------------------------------------------------------- what the analyses read

    def observe(self, t, y) -> list[ContactObservables]:
        out = list(self._observe(self, np.asarray(t, dtype=float), np.asarray(y, dtype=float)))
        if len(out) != len(self.contacts):
            raise ValueError(f"observe: model {self.name!r} returned {len(out)} contacts; it declares "
                             f"{len(self.contacts)}")
        return out

    def linear_state_matrix(self, speed: float) -> np.ndarray:
        """The Jacobian at ``x0()`` and ``t = 0`` at ``speed`` (module docstring), unless ``linear(model, speed)`` was given."""
        if self._linear is not None:
            return np.asarray(self._linear(self, float(speed)), dtype=float)
        values = dict(self._values)
        values["speed"] = _number("speed", speed)  # 0 allowed here: the standing rotor's modes
        jac = np.zeros((self.n_states, self.n_states))
        self.jacobian(0.0, self.x0(), np.array(list(values.values()), dtype=np.float64), jac)
        return jac

    # ---------------------------------------------------------------- identity and pickling

    def __eq__(self, other):
        return (isinstance(other, FieldModel) and other.name == self.name and other.rhs is self.rhs
                and other._values == self._values and np.array_equal(other._x0, self._x0))

    def __hash__(self):
        return hash((self.name, tuple(self._values.items())))

    def __repr__(self):
        return f"FieldModel({self.name!r}, {self._values})"

    def __reduce__(self):
        if self._origin is not None:
            path, factory, options = self._origin
            return (_rebuild, (path, factory, options, self._values))
        return (_assemble, (self.__dict__,))


def _assemble(state):
    new = object.__new__(FieldModel)
    new.__dict__.update(state)
    return new


def _rebuild(path, factory, options, values):
    return load_python_model(path, factory, options, vet=False).replace(**values)


# ---------------------------------------------------------------- a model from a Python file


def import_file(path: str | Path):
    """Import the Python file ``path`` once per process (the same module object on every call)."""
    path = Path(path).resolve()
    digest = hashlib.sha1(str(path).encode()).hexdigest()[:12]
    name = f"rotorrub_user_models.{path.stem}_{digest}"
    module = sys.modules.get(name)
    if module is not None:
        return module
    if "rotorrub_user_models" not in sys.modules:
        import types

        package = types.ModuleType("rotorrub_user_models")
        package.__path__ = []
        sys.modules["rotorrub_user_models"] = package
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


#: what a model file's ``check_jacobian`` may ask (docs/models.md §3): a warning, a refusal, or no check
JACOBIAN_CHECKS = ("warn", "refuse", "off")
#: the largest relative difference between a model's Jacobian and central differences of its rhs, at load
JACOBIAN_TOL = 1e-4


def load_python_model(path: str | Path, factory: str = "make_model", options: dict | None = None,
                      key: str = "model", check_jacobian: str = "warn", vet: bool = True) -> Model:
    """``factory(**options)`` of the Python file ``path``: a :class:`Model` (``ParameterError`` names ``key.file`` /
    ``key.factory`` when the file or the function is missing or returns something else).

    With ``vet`` (not when a worker makes the model again) its kernels are tried once before any work
    (:func:`vet_model`: the file and line of a fault in the message) and its Jacobian compared with central
    differences of its rhs (``check_jacobian``: ``"warn"``, ``"refuse"`` or ``"off"``).
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise ParameterError(f"{key}.file", f"no such file: {path}; allowed: a Python file defining {factory}()")
    try:
        module = import_file(path)
    except Exception as exc:
        raise ParameterError(f"{key}.file", f"{_where(exc, path)} could not be imported: "
                             f"{_why(exc)}") from None
    make = getattr(module, factory, None)
    if not callable(make):
        raise ParameterError(f"{key}.factory", f"got {factory!r}: {path.name} defines no such function; allowed: "
                             "the name of a function in the file that returns a rotorrub Model")
    options = dict(options or {})
    try:
        model = make(**options)
    except ParameterError as exc:
        raise ParameterError(f"{key}.{exc.field}", str(exc)[len(exc.field) + 2:]) from None
    except TypeError as exc:
        raise ParameterError(key, f"{factory}() refused the values {sorted(options)} ({_where(exc, path)}): "
                             f"{exc}") from None
    except Exception as exc:
        raise ParameterError(f"{key}.factory", f"{factory}() raised at {_where(exc, path)}: {_why(exc)}") from None
    if not isinstance(model, Model):
        raise ParameterError(f"{key}.factory", f"{factory}() returned a {type(model).__name__}; allowed: a rotorrub "
                             "Model (e.g. rotorrub.model.FieldModel)")
    if vet:
        vet_model(model, key, check_jacobian)
    if isinstance(model, FieldModel):
        model._origin = (str(path), factory, options)
    return model


def _why(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "…"


def _where(exc: BaseException, path: Path) -> str:
    """``file:line`` of the deepest frame of ``exc`` in ``path`` (a SyntaxError's own line), else ``file``."""
    import traceback

    if isinstance(exc, SyntaxError) and exc.lineno:
        return f"{path}:{exc.lineno}"
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename).resolve() == path]
    return f"{path}:{frames[-1].lineno}" if frames else str(path)


def _source(kernel) -> str:
    """``file:line`` where a kernel (a Numba dispatcher or a function) is defined."""
    import inspect

    fn = getattr(kernel, "py_func", kernel)
    try:
        return f"{inspect.getsourcefile(fn)}:{fn.__code__.co_firstlineno}"
    except (TypeError, AttributeError):
        return repr(kernel)


def vet_model(model: Model, key: str = "model", check_jacobian: str = "warn") -> None:
    """Try a model's kernels once at its initial state before any work (docs/models.md §3).

    Refused (a ``ParameterError`` naming ``key.file`` with the kernel's file and line): an ``rhs`` or
    ``jacobian`` that is not a Numba kernel; an ``x0()`` of another length than ``state_names``; an ``rhs``
    that raises, writes beyond ``n_states`` entries, leaves one unwritten or gives a value that is not finite
    at ``x0()`` (it is called on arrays padded with NaN, so that it reads and writes nothing of its own
    beyond them); a ``jacobian`` that raises or is not finite there; an ``observe`` that raises or gives
    another number of contacts. Then ``J`` is compared with central differences of ``rhs`` at ``x0()`` and
    two states around it (:func:`jacobian_error`): above ``JACOBIAN_TOL`` a warning, or a refusal with
    ``check_jacobian = "refuse"``.
    """
    import warnings

    from numba.extending import is_jitted

    field = f"{key}.file"
    for name in ("rhs", "jacobian"):
        kernel = getattr(model, name, None)
        if kernel is None or not is_jitted(kernel):
            raise ParameterError(field, f"{name} of model {model.name!r} ({_source(kernel)}) is not a Numba kernel; "
                                 "allowed: a function decorated with numba's @njit")
    n = model.n_states
    x0 = np.asarray(model.x0(), dtype=np.float64)
    if n < 1 or x0.shape != (n,):
        raise ParameterError(field, f"model {model.name!r}: x0() has shape {x0.shape} and state_names "
                             f"{n} entries; allowed: one initial value per state name")
    rhs, where = model.rhs, _source(model.rhs)
    pad = 8
    p = model.pack()
    y = np.full(n + pad, np.nan)
    y[:n] = x0
    dydt = np.full(n + pad, np.nan)
    dydt[n:] = _SENTINEL
    try:
        rhs(0.0, y, np.concatenate([p, np.full(pad, np.nan)]), dydt)
    except Exception as exc:
        raise ParameterError(field, f"rhs ({where}) raised at x0: {_why(exc)}") from None
    if not np.all(dydt[n:] == _SENTINEL):
        raise ParameterError(field, f"rhs ({where}) writes dydt beyond its {n} states (state_names); allowed: an "
                             f"rhs of as many states as state_names ({', '.join(model.state_names)})")
    bad = np.flatnonzero(~np.isfinite(dydt[:n]))
    if bad.size:
        raise ParameterError(field, f"rhs ({where}) gives dydt[{bad[0]}] = {dydt[bad[0]]} at x0 (not finite, not "
                             f"written, or read beyond its {n} states or its {p.size} values); allowed: a finite "
                             "field at the initial state")
    J = np.full((n, n), np.nan)
    try:
        model.jacobian(0.0, x0.copy(), p, J)
    except Exception as exc:
        raise ParameterError(field, f"jacobian ({_source(model.jacobian)}) raised at x0: {_why(exc)}") from None
    if not np.all(np.isfinite(J)):
        i, j = np.argwhere(~np.isfinite(J))[0]
        raise ParameterError(field, f"jacobian ({_source(model.jacobian)}) gives J[{i}, {j}] = {J[i, j]} at x0 "
                             "(not finite, or not written); allowed: a finite Jacobian at the initial state")
    try:
        got = len(model.observe(np.zeros(1), x0[None, :]))
    except Exception as exc:
        raise ParameterError(field, f"observe of model {model.name!r} raised at x0: {_why(exc)}") from None
    if got != len(model.contacts):
        raise ParameterError(field, f"observe of model {model.name!r} gives {got} contacts; it declares "
                             f"{len(model.contacts)}")
    if check_jacobian == "off":
        return
    error, state = jacobian_error(model)
    if error > JACOBIAN_TOL:
        message = (f"jacobian ({_source(model.jacobian)}) differs from central differences of rhs by {error:.3g} "
                   f"(relative, at y = {np.array2string(state, precision=3, max_line_width=10**6)}), above "
                   f"{JACOBIAN_TOL:g}")
        if check_jacobian == "refuse":
            raise ParameterError(field, f"{message}; allowed: a Jacobian ∂f/∂y of the rhs (check_jacobian = "
                                 "\"refuse\")")
        file, _, line = _source(model.jacobian).rpartition(":")
        warnings.warn_explicit(f"{field}: {message}: Lyapunov exponents, Floquet multipliers and branches use it "
                               "(check_jacobian = \"refuse\" refuses such a model, \"off\" skips the check)",
                               RuntimeWarning, file or "<model>", int(line) if line.isdigit() else 0)


_SENTINEL = 1.2345678901234567e300  # an entry of dydt the rhs must not write (vet_model)


def jacobian_error(model: Model, states: int = 2) -> tuple[float, np.ndarray]:
    """The largest ``max|J − J_fd| / max(1, max|J_fd|)`` over ``x0()`` and ``states`` states around it
    (normal, of standard deviation the largest clearance, seeded: the same states every time), and that state.

    ``J_fd`` are central differences of ``rhs`` with steps ``h_j = 1e-6 max(1, |y_j|)``, exact to
    ``O(h²)`` where the field is smooth (a state within ``h`` of contact onset is not met but by chance).
    """
    n, p = model.n_states, model.pack()
    x0 = np.asarray(model.x0(), dtype=np.float64)
    scale = max([c.clearance for c in model.contacts if c.clearance > 0] or [1.0])
    rng = np.random.default_rng(20240524)
    worst, at = 0.0, x0
    for y in [x0, *(x0 + rng.normal(0.0, scale, n) for _ in range(states))]:
        J = np.zeros((n, n))
        model.jacobian(0.0, y.copy(), p, J)
        fd = np.zeros((n, n))
        fp, fm = np.zeros(n), np.zeros(n)
        for j in range(n):
            h = 1e-6 * max(1.0, abs(y[j]))
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            model.rhs(0.0, yp, p, fp)
            model.rhs(0.0, ym, p, fm)
            fd[:, j] = (fp - fm) / (2.0 * h)
        with np.errstate(invalid="ignore"):
            error = float(np.max(np.abs(J - fd))) / max(1.0, float(np.max(np.abs(fd))))
        if not math.isfinite(error):
            error = math.inf
        if error > worst:
            worst, at = error, y
    return worst, at


__all__ = ["FieldModel", "JACOBIAN_CHECKS", "import_file", "jacobian_error", "load_python_model", "vet_model"]
