"""Parameter studies: a TOML file that names a grid of operating points and what to keep.

A study is the whole recipe of a bifurcation sweep (docs/model.md §5): the fixed
model parameters, a grid over any of them, the numerical settings, the
initial-state strategy and the analyses. :func:`load_study` reads and
validates it once, at the boundary; everything downstream
(:mod:`rotorrub.study.sweep`, :mod:`rotorrub.study.store`) works on the validated
:class:`Study`. The format is documented in ``docs/study-format.md``; a
minimal file::

    [parameters]
    e = 0.353
    mu = 0.1

    [grid]
    speed = { start = 1.0, stop = 8.0, step = 0.05 }

    [initial]
    strategy = "continue-down"

Unknown tables and keys and bad values raise
:class:`~rotorrub.model.parameters.ParameterError` whose ``field`` is the dotted key
(``grid.speed.num``) and whose message says what is allowed.

Initial-state strategies (docs/model.md §5, last paragraph: several attractors
coexist, the start decides which one a run lands on):

* ``rest`` — every point from the state ``x0`` (default: rest, centred);
* ``continue-up`` / ``continue-down`` — along the ``along`` axis (default
  ``speed``), in increasing / decreasing value, each point starts from the
  final state of its neighbour (a slow run-up or run-down); the first point of
  each chain starts from ``x0``;
* ``multi-start`` — ``starts`` seeded random initial states per point
  (optionally the first one at ``x0``), to expose coexisting attractors.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from decimal import Decimal, InvalidOperation
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import (
    FRICTION_LAWS,
    MODEL_FIELDS,
    SETTINGS_FIELDS,
    check_steady,
    ParameterError,
    RotorParameters,
    SimulationSettings,
    parse_state,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

STRATEGIES = ("rest", "continue-up", "continue-down", "multi-start")
TABLES = ("study", "parameters", "grid", "settings", "initial", "analysis", "execution", "model")
GRID_PARAMETERS = tuple(MODEL_FIELDS) + ("friction",)
MAX_POINTS = 10_000_000

#: allowed ranges (inclusive) of the study's counts, checked before anything is made from them: each keeps
#: one run, one point or the whole grid within what a machine can hold (the store and memory estimate of
#: :mod:`rotorrub.study.resources` then checks the combination against this machine)
LIMITS: dict[str, tuple[int, int]] = {
    "grid.points": (1, MAX_POINTS),
    "settings.periods": (1, 10**8),
    "settings.keep": (1, 10**7),
    "settings.samples_per_period": (1, 10**6),
    "settings.max_steps": (1, 10**12),
    "initial.starts": (1, 10_000),
    "analysis.peaks": (0, 1000),
    "analysis.bins": (1, 200_001),
    "execution.batch": (1, 100_000),
    "study.seed": (0, 2**63 - 1),
}
#: largest magnitude of an initial state component or a multi-start radius (scaled by the clearance, docs/model.md §2)
MAX_STATE = 1e6


def _error(key: str, message: str) -> ParameterError:
    return ParameterError(key, message)


def _reraise(prefix: str, exc: ParameterError) -> ParameterError:
    """A ParameterError of a nested field, renamed to its dotted study key."""
    message = str(exc)
    head = f"{exc.field}: "
    if message.startswith(head):
        message = message[len(head):]
    return ParameterError(f"{prefix}.{exc.field}", message)


def _check_keys(table: dict, allowed: tuple[str, ...], prefix: str) -> None:
    for key in table:
        if key not in allowed:
            where = f"{prefix}.{key}" if prefix else key
            raise _error(where, f"unknown key; allowed: {', '.join(allowed)}")


def _bool(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise _error(key, f"got {value!r}; allowed: true or false")
    return value


def _shown(value: Any) -> str:
    """``repr`` of a value, shortened (a 400-digit integer is not echoed in full)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"a {len(str(abs(value)))}-digit integer"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _bounded(value: Any, key: str) -> Any:
    """Refuse a number outside ``LIMITS[key]`` before any conversion (no overflow, no allocation)."""
    low, high = LIMITS[key]
    number = isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))
    if number and not isinstance(value, bool) and not low <= value <= high:
        raise _error(key, f"got {_shown(value)}; allowed: an integer from {low} to {high}")
    return value


def _no_huge_integers(table: dict, prefix: str) -> None:
    """An integer beyond any float (``10**400``) is refused here, before a conversion could overflow."""
    for key, value in table.items():
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**300:
            raise _error(f"{prefix}.{key}", f"got {_shown(value)}; allowed: a finite number within the field's range")


def _int(value: Any, key: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _error(key, f"got {_shown(value)}; allowed: an integer >= {low}"
                     + (f" and <= {LIMITS[key][1]}" if key in LIMITS else ""))
    if key in LIMITS:
        _bounded(value, key)
    return int(value)


def _float(value: Any, key: str, low: float | None = None, low_open: bool = False, high: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or (isinstance(value, int) and abs(value) > 10**300) or not math.isfinite(value):
        raise _error(key, f"got {_shown(value)}; allowed: a finite number")
    v = float(value)
    if high is not None and v > high:
        raise _error(key, f"got {_shown(value)}; allowed: a number <= {high:g}")
    if low is not None and (v <= low if low_open else v < low):
        raise _error(key, f"got {value!r}; allowed: a number {'>' if low_open else '>='} {low:g}")
    return v


def _str(value: Any, key: str) -> str:
    if not isinstance(value, str):
        raise _error(key, f"got {value!r}; allowed: a string")
    return value


# ---------------------------------------------------------------- grid axes


@dataclass(frozen=True)
class GridAxis:
    """One swept parameter: its name and values, in the order they are stored.

    ``spec`` is the form the study file gave (a list or a range table).
    """

    name: str
    values: tuple
    spec: Any

    @property
    def size(self) -> int:
        return len(self.values)

    @property
    def monotonic(self) -> int:
        """``+1`` increasing, ``−1`` decreasing, ``0`` neither or non-numeric (one value: ``+1``)."""
        if self.name == "friction":
            return 0
        d = np.diff(np.asarray(self.values, dtype=float))
        if np.all(d > 0):
            return 1
        if np.all(d < 0):
            return -1
        return 0

    def to_dict(self) -> Any:
        return self.spec


_EXACT = 2**53  # integers below this are exact doubles


def _scaled(values: list[float]) -> tuple[list[int], int] | None:
    """Integers ``I`` and ``k`` with ``value = I / 10**k`` exactly, from each value's shortest decimal form.

    ``None`` when that needs more than 22 decimals or integers beyond 2**53 (then
    the plain floating-point formula is used).
    """
    try:
        decs = [Decimal(repr(float(v))) for v in values]
        k = max(0, max(-int(d.as_tuple().exponent) for d in decs))
        if k > 22 or any(d.adjusted() + k > 15 for d in decs if d != 0):
            return None
        ints = [int(d.scaleb(k)) for d in decs]
    except (InvalidOperation, OverflowError, ValueError):
        return None
    if any(abs(i) >= _EXACT for i in ints):
        return None
    return ints, k


def _range_values(spec: dict, key: str) -> np.ndarray:
    """The values of a range, as written: ``start + i·step`` is the double nearest the exact decimal value.

    ``{start = 1.0, stop = 8.0, step = 0.05}`` gives 1.45 (the double written
    ``1.45``), not ``1.0 + 9·0.05 = 1.4500000000000002``: each value is
    ``(S + i·T) / 10**k`` with the integers ``S, T`` of the decimal forms of
    start and step, one correctly rounded division (for a range by count,
    ``(S·(n−1) + i·(E−S)) / ((n−1)·10**k)``). So ``ds.sel(speed=1.45)`` finds
    the point and labels read as written. The number of values is counted
    exactly too (``stop`` is included when it lies on the grid), and bounded
    (``LIMITS['grid.points']``) before any value is made.
    """
    allowed = ("start", "stop", "num", "step")
    _check_keys(spec, allowed, key)
    for need in ("start", "stop"):
        if need not in spec:
            raise _error(f"{key}.{need}", "required in a range; allowed: {start, stop, num} or {start, stop, step}")
    start = _float(spec["start"], f"{key}.start")
    stop = _float(spec["stop"], f"{key}.stop")
    if ("num" in spec) == ("step" in spec):
        raise _error(key, "a range needs exactly one of num or step; allowed: {start, stop, num} or {start, stop, step}")
    high = LIMITS["grid.points"][1]
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= high:
            raise _error(f"{key}.num", f"got {_shown(num)}; allowed: an integer from 1 to {high} (at most {high} points)")
        if num > 1 and start == stop:
            raise _error(f"{key}.stop", f"got {stop!r} = start with num = {num}; allowed: stop != start")
        if num == 1:
            return np.array([start])
        sc = _scaled([start, stop])
        d = num - 1
        if sc is not None:
            (s_, e_), k = sc
            den = d * 10**k
            if den < _EXACT and max(abs(s_ * d), abs(e_ * d)) < _EXACT:
                return (s_ * d + np.arange(num, dtype=np.int64) * (e_ - s_)) / float(den)
        return np.linspace(start, stop, num)
    step = _float(spec["step"], f"{key}.step")
    # signs compared, not the product (it underflows to zero for tiny values: 1e-167 · 1e-167)
    if step == 0.0 or (stop != start and (stop > start) != (step > 0.0)):
        raise _error(f"{key}.step", f"got {step!r}; allowed: a non-zero step with the sign of stop - start")
    sc = _scaled([start, stop, step])
    if sc is not None:
        (s_, e_, t_), k = sc
        n = (e_ - s_) // t_ + 1
    else:
        ratio = (stop - start) / step
        n = int(math.floor(ratio * (1.0 + 1e-12) + 1e-9)) + 1 if ratio < 2 * high else 2 * high
    if n > high:
        raise _error(f"{key}.step", f"got {step!r}: {n} values; allowed: at most {high} points")
    if sc is not None and abs(s_) + (n - 1) * abs(t_) < _EXACT:
        return (s_ + np.arange(n, dtype=np.int64) * t_) / 10.0**k
    return start + np.arange(n, dtype=np.float64) * step


def _axis_size(spec: Any) -> int:
    """The number of values an axis will have, without making them (0 when the spec is malformed)."""
    if isinstance(spec, list):
        return len(spec)
    if not isinstance(spec, dict):
        return 0
    try:
        if "num" in spec and isinstance(spec["num"], int):
            return int(spec["num"])
        start, stop, step = float(spec["start"]), float(spec["stop"]), float(spec["step"])
        sc = _scaled([start, stop, step])
        if sc is not None:
            (s_, e_, t_), _ = sc
            return max(0, (e_ - s_) // t_ + 1)
        return max(0, int(min(1e18, math.floor((stop - start) / step))) + 1)
    except (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError):
        return 0


def _parse_axis(name: str, spec: Any, model=None) -> GridAxis:
    key = f"grid.{name}"
    if model is not None and name not in model.parameters():
        raise _error(key, f"unknown value of model {model.name!r}; allowed: {', '.join(model.parameters())}")
    if model is None and name not in GRID_PARAMETERS:
        raise _error(key, f"unknown parameter; allowed: {', '.join(GRID_PARAMETERS)}")
    if name == "friction":
        if not isinstance(spec, list) or not spec:
            raise _error(key, f"got {spec!r}; allowed: a list of friction laws ({', '.join(FRICTION_LAWS)})")
        for v in spec:
            if v not in FRICTION_LAWS:
                raise _error(key, f"got {v!r}; allowed: {', '.join(FRICTION_LAWS)}")
        values = [str(v) for v in spec]
        if len(set(values)) != len(values):
            raise _error(key, "repeated values; allowed: distinct values")
        return GridAxis(name=name, values=tuple(values), spec=spec)
    if isinstance(spec, dict):
        arr = _range_values(spec, key)
        if arr.size > 1 and not (np.all(np.diff(arr) > 0) or np.all(np.diff(arr) < 0)):
            raise _error(f"{key}.step", "repeated values (the step is below the resolution of the numbers); "
                         "allowed: a larger step")
        # a range is monotonic: its ends bound every value, so they alone are checked
        ends = [float(arr.min()), float(arr.max())]
        checked = ends
    elif isinstance(spec, list):
        if not spec:
            raise _error(key, "got an empty list; allowed: a non-empty list of numbers or a range table")
        checked = [_float(v, key) for v in spec]
        if len(set(checked)) != len(checked):
            raise _error(key, "repeated values; allowed: distinct values")
        arr = np.array(checked, dtype=np.float64)
    else:
        raise _error(key, f"got {spec!r}; allowed: a list of values or a range {{start, stop, num|step}}")
    for v in checked:
        try:
            if model is not None:
                model.replace(**{name: v})
            else:
                MODEL_FIELDS[name].check(v)
        except ParameterError as exc:
            raise _reraise("grid", exc) from None
    return GridAxis(name=name, values=tuple(arr.tolist()), spec=spec)


# ---------------------------------------------------------------- option tables


@dataclass(frozen=True)
class InitialOptions:
    """How each point's initial state is chosen (see the module docstring)."""

    strategy: str = "rest"
    along: str | None = None
    x0: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    starts: int = 1
    radius: float = 2.0
    velocity: float = 2.0
    include_rest: bool = True
    attractor_tol: float = 0.01

    @property
    def continuation(self) -> int:
        """``+1`` continue-up, ``−1`` continue-down, ``0`` independent points."""
        return {"continue-up": 1, "continue-down": -1}.get(self.strategy, 0)

    @property
    def multi_start(self) -> bool:
        return self.strategy == "multi-start"

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"strategy": self.strategy, "x0": list(self.x0)}
        if self.continuation:
            d["along"] = self.along
        if self.multi_start:
            d.update(starts=self.starts, radius=self.radius, velocity=self.velocity,
                     include_rest=self.include_rest, attractor_tol=self.attractor_tol)
        return d


_MULTI_KEYS = ("starts", "radius", "velocity", "include_rest", "attractor_tol")


def _parse_initial(table: dict, grid: tuple[GridAxis, ...], model=None) -> InitialOptions:
    _check_keys(table, ("strategy", "along", "x0", *_MULTI_KEYS), "initial")
    strategy = _str(table.get("strategy", "rest"), "initial.strategy")
    if strategy not in STRATEGIES:
        raise _error("initial.strategy", f"got {strategy!r}; allowed: {', '.join(STRATEGIES)}")
    if model is not None:
        x0 = tuple(float(v) for v in (model.parse_state(table["x0"], "initial.x0") if "x0" in table else model.x0()))
    else:
        x0 = parse_state(table.get("x0", (0.0, 0.0, 0.0, 0.0)), "initial.x0")
    if max(abs(v) for v in x0) > MAX_STATE:
        raise _error("initial.x0", f"got {list(x0)!r}; allowed: components of magnitude <= {MAX_STATE:g} "
                     "(displacements in clearances, docs/model.md §2)")
    continuation = strategy in ("continue-up", "continue-down")
    names = [a.name for a in grid]
    along = None
    if "along" in table and not continuation:
        raise _error("initial.along", f"only with strategy = continue-up or continue-down (got {strategy!r}); allowed: remove it, or choose a continuation")
    if continuation:
        along = _str(table.get("along", "speed"), "initial.along")
        if along not in names:
            raise _error("initial.along", f"got {along!r}: not a swept parameter; allowed: {', '.join(names) or 'none (the grid is empty)'}")
        axis = grid[names.index(along)]
        if axis.name == "friction":
            raise _error("initial.along", "got 'friction'; allowed: a numeric swept parameter")
        if axis.monotonic == 0:
            raise _error(f"grid.{along}", "not monotonic; allowed: increasing or decreasing values for a continuation along it")
    for key in _MULTI_KEYS:
        if key in table and strategy != "multi-start":
            raise _error(f"initial.{key}", f"only with strategy = multi-start (got {strategy!r}); allowed: remove it, or set strategy = 'multi-start'")
    opts: dict[str, Any] = {}
    if strategy == "multi-start":
        opts["starts"] = _int(table.get("starts", 8), "initial.starts", 1)
        opts["radius"] = _float(table.get("radius", 2.0), "initial.radius", 0.0, high=MAX_STATE)
        opts["velocity"] = _float(table.get("velocity", 2.0), "initial.velocity", 0.0, high=MAX_STATE)
        opts["include_rest"] = _bool(table.get("include_rest", True), "initial.include_rest")
        opts["attractor_tol"] = _float(table.get("attractor_tol", 0.01), "initial.attractor_tol", 0.0, True)
    return InitialOptions(strategy=strategy, along=along, x0=x0, **opts)


@dataclass(frozen=True)
class AnalysisOptions:
    """What is computed and kept besides the Poincaré points and r statistics.

    * ``motion`` — the motion class, periodicity and spectral peaks of
      :func:`rotorrub.analysis.pipeline.analyse`;
    * ``spectrum`` — the full spectrum (:func:`rotorrub.analysis.spectrum.full_spectrum`)
      resampled onto the common axis ``−fmax … +fmax`` in steps of
      ``frequency_step`` (for waterfalls);
    * ``peaks`` — how many spectral peaks are kept;
    * ``lyapunov`` — the Lyapunov spectrum (:func:`rotorrub.analysis.lyapunov.lyapunov_spectrum`).
    """

    motion: bool = True
    spectrum: bool = True
    fmax: float = 10.0
    frequency_step: float = 0.02
    peaks: int = 4
    lyapunov: bool = False

    @property
    def frequency(self) -> np.ndarray:
        """The common signed angular frequency axis ``k·frequency_step``, ``|k| ≤ fmax/step``."""
        m = int(round(self.fmax / self.frequency_step))
        return np.arange(-m, m + 1, dtype=np.float64) * self.frequency_step

    def to_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _parse_analysis(table: dict) -> AnalysisOptions:
    allowed = tuple(f.name for f in fields(AnalysisOptions))
    _check_keys(table, allowed, "analysis")
    d = AnalysisOptions()
    motion = _bool(table.get("motion", d.motion), "analysis.motion")
    spectrum = _bool(table.get("spectrum", d.spectrum), "analysis.spectrum")
    fmax = _float(table.get("fmax", d.fmax), "analysis.fmax", 0.0, True)
    step = _float(table.get("frequency_step", d.frequency_step), "analysis.frequency_step", 0.0, True)
    if step > fmax:
        raise _error("analysis.frequency_step", f"got {step!r}; allowed: a step <= fmax ({fmax:g})")
    ratio = fmax / step  # may be inf (1e308 / 1e-10): compared, never converted to an integer
    if not ratio <= (LIMITS["analysis.bins"][1] - 1) / 2:
        raise _error("analysis.frequency_step", f"got {step!r} with fmax = {fmax:g}: {2 * ratio + 1:.3g} bins; "
                     f"allowed: at most {LIMITS['analysis.bins'][1]} bins (frequency_step >= fmax / "
                     f"{(LIMITS['analysis.bins'][1] - 1) // 2})")
    peaks = _int(table.get("peaks", d.peaks), "analysis.peaks", 0)
    lyapunov = _bool(table.get("lyapunov", d.lyapunov), "analysis.lyapunov")
    return AnalysisOptions(motion=motion, spectrum=spectrum, fmax=fmax, frequency_step=step,
                           peaks=peaks, lyapunov=lyapunov)


def _parse_settings(table: dict) -> SimulationSettings:
    allowed = (*SETTINGS_FIELDS, "settle", "max_periods")
    _check_keys(table, allowed, "settings")
    values = {}
    for key, value in table.items():
        if key in ("settle", "max_periods"):  # checked by SimulationSettings (rotorrub.analysis.settle)
            if key == "max_periods":  # bounded like periods (LIMITS), before any conversion
                _no_huge_integers({key: value}, "settings")
            values[key] = value
            continue
        if f"settings.{key}" in LIMITS:
            _bounded(value, f"settings.{key}")
        _no_huge_integers({key: value}, "settings")
        try:
            values[key] = SETTINGS_FIELDS[key].check(value)
        except ParameterError as exc:
            raise _reraise("settings", exc) from None
    try:
        return SimulationSettings(**values)
    except ParameterError as exc:
        raise _reraise("settings", exc) from None


# ---------------------------------------------------------------- the study


@dataclass(frozen=True)
class Study:
    """A validated parameter study (see :func:`load_study`).

    ``fixed`` holds the model parameters that are not swept (defaults
    included), ``grid`` the swept axes in dimension order.
    """

    name: str
    description: str
    seed: int
    fixed: dict
    grid: tuple[GridAxis, ...]
    settings: SimulationSettings
    initial: InitialOptions
    analysis: AnalysisOptions
    batch: int
    text: str = field(default="", compare=False)
    #: the model of a ``[model]`` study (``None``: the built-in overhung rotor, ``fixed`` its RotorParameters)
    model: Any = field(default=None, compare=False)
    #: its ``[model]`` table with the paths made absolute (what :meth:`to_dict` records, and parses again)
    model_table: Any = field(default=None, compare=False)

    # --- grid geometry
    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.grid)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.grid)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64)) if self.grid else 1

    @property
    def starts(self) -> int:
        return self.initial.starts if self.initial.multi_start else 1

    def axis(self, name: str) -> GridAxis:
        return self.grid[self.dims.index(name)]

    @property
    def line_dim(self) -> int | None:
        """Index of the axis tasks run along: the continuation axis, else the longest axis."""
        if not self.grid:
            return None
        if self.initial.continuation:
            return self.dims.index(self.initial.along)
        sizes = self.shape
        return int(np.argmax(sizes))

    def point_overrides(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {a.name: a.values[i] for a, i in zip(self.grid, index)}

    def point_parameters(self, index: tuple[int, ...]):
        """The model parameters of the grid point ``index`` (validated): RotorParameters, or the study's model at them."""
        if self.model is not None:
            return self.model.replace(**{**self.fixed, **self.point_overrides(index)})
        return RotorParameters(**{**self.fixed, **self.point_overrides(index)})

    @property
    def n_states(self) -> int:
        return 4 if self.model is None else self.model.n_states

    def to_dict(self) -> dict[str, Any]:
        """The normalised study (defaults filled in): what identifies its results."""
        out = {
            "study": {"name": self.name, "description": self.description, "seed": self.seed},
            "parameters": dict(self.fixed),
            "grid": {a.name: a.to_dict() for a in self.grid},
            "settings": {k: v for k, v in self.settings.to_dict().items() if k != "x0"},
            "initial": self.initial.to_dict(),
            "analysis": self.analysis.to_dict(),
            "execution": {"batch": self.batch},
        }
        if self.model_table is not None:  # only then: the built-in's studies keep their fingerprints
            out["model"] = self.model_table
        return out

    def fingerprint(self) -> str:
        """SHA-256 of :meth:`to_dict` without the ``execution`` and descriptive keys."""
        d = self.to_dict()
        d.pop("execution")
        d["study"].pop("description")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def default_batch(shape: tuple[int, ...], line: int | None) -> int:
    """Points per task (and per stored chunk along the task axis): 16, or the axis length if shorter."""
    if line is None:
        return 1
    return max(1, min(16, shape[line]))


def _study_model(table: Any, base_dir: Path):
    """The model of a study's ``[model]`` table — ``file = "m.toml"`` (a model file) or the model file's table
    inline — and the table as the study records it (the file's path absolute; inline: ``base_dir`` added)."""
    from ..model.files import load_model, model_from_table

    if not isinstance(table, dict):
        raise _error("model", f"got {table!r}; allowed: a table [model] with file = \"model.toml\" or a model's kind")
    if "kind" not in table:
        _check_keys(table, ("file",), "model")
        if not isinstance(table.get("file"), str):
            raise _error("model.file", f"got {table.get('file')!r}; allowed: the path of a model file (TOML)")
        path = (base_dir / table["file"]).resolve()
        return load_model(path, key="model.file"), {"file": str(path)}
    if "base_dir" in table:  # recorded by an earlier parse (a store's study attribute)
        base_dir = Path(str(table["base_dir"]))
        table = {k: v for k, v in table.items() if k != "base_dir"}
    inline = {k: v for k, v in table.items() if k not in ("contact", "unbalance", "probe")}
    data = {"model": inline}
    for key in ("contact", "unbalance", "probe"):
        if key in table:
            data[key] = table[key]
    return model_from_table(data, base_dir), {**table, "base_dir": str(base_dir.resolve())}


def parse_study(data: dict, text: str = "", name: str = "study", base_dir: str | Path | None = None) -> Study:
    """Validate the parsed TOML tables of a study (see :func:`load_study`).

    A ``[model]`` table runs any model (docs/models.md): ``[parameters]`` and
    ``[grid]`` then name the model's values, ``initial.x0`` has its
    ``n_states`` entries; relative paths are read from ``base_dir`` (default
    the working directory).
    """
    if isinstance(data, dict) and "model" in data:
        model, table = _study_model(data["model"], Path(base_dir) if base_dir is not None else Path.cwd())
        if "machine" in data:
            raise _error("machine", "with [model] the model file gives the machine; allowed: one of them")
        return _parse_model_study({k: v for k, v in data.items() if k != "model"}, text, name, model, table)
    if not isinstance(data, dict):
        raise _error("study", "not a table")
    if "machine" in data:  # dimensional quantities, converted once (rotorrub.model.machine, docs/units.md)
        from ..model.machine import apply_machine_table

        data = apply_machine_table(data)
    name, description, seed, grid_table, planned = _header(data, name)
    if planned > MAX_POINTS and len(grid_table) > 1:
        raise _error("grid", f"{planned} points; allowed: at most {MAX_POINTS}")
    grid = tuple(_parse_axis(k, v) for k, v in grid_table.items())
    size = math.prod(a.size for a in grid) if grid else 1
    if size > MAX_POINTS:
        raise _error("grid", f"{size} points; allowed: at most {MAX_POINTS}")

    fixed_table = data.get("parameters", {})
    allowed = tuple(f.name for f in fields(RotorParameters))
    _check_keys(fixed_table, allowed, "parameters")
    _no_huge_integers(fixed_table, "parameters")
    for key in fixed_table:
        if key in grid_table:
            raise _error(f"parameters.{key}", "also swept in [grid]; allowed: fix it or sweep it, not both")
    grid_names = {a.name for a in grid}
    if "speed" not in fixed_table and "speed" not in grid_names:
        raise _error("parameters.speed", "required (fixed in [parameters] or swept in [grid]); allowed: a finite number > 0")
    first = {a.name: a.values[0] for a in grid}
    try:
        base = RotorParameters(**{**fixed_table, **first})
    except ParameterError as exc:
        section = "grid" if exc.field in grid_names else "parameters"
        raise _reraise(section, exc) from None
    fixed = {k: v for k, v in base.to_dict().items() if k not in grid_names}
    for axis in grid:  # a study computes steady operating points: no speed ramp (as `rotorrub run`)
        if axis.name == "speed_rate":
            for v in axis.values:
                check_steady(v, "grid.speed_rate")
    check_steady(base.speed_rate, "parameters.speed_rate")

    settings = _parse_settings(data.get("settings", {}))
    initial = _parse_initial(data.get("initial", {}), grid)
    analysis = _parse_analysis(data.get("analysis", {}))
    if analysis.spectrum and settings.keep * settings.samples_per_period < 4:
        raise _error("settings.keep", "a spectrum needs at least 4 kept samples; allowed: keep * samples_per_period >= 4")

    execution = data.get("execution", {})
    _check_keys(execution, ("batch",), "execution")
    study = Study(name=name, description=description, seed=seed, fixed=fixed, grid=grid,
                  settings=settings, initial=initial, analysis=analysis, batch=1, text=text)
    batch = _int(execution["batch"], "execution.batch", 1) if "batch" in execution else default_batch(study.shape, study.line_dim)
    return Study(name=name, description=description, seed=seed, fixed=fixed, grid=grid,
                 settings=settings, initial=initial, analysis=analysis, batch=batch, text=text)


def aliasing(study: Study) -> str | None:
    """A warning when a study's samples alias the forcing frequency or its spectrum axis at its lowest speed."""
    from ..model.parameters import aliasing_warning

    axis = next((a for a in study.grid if a.name == "speed"), None)
    speed = float(min(axis.values)) if axis is not None else float(study.fixed["speed"])
    fmax = study.analysis.fmax if study.analysis.spectrum else None
    return aliasing_warning(study.settings.samples_per_period, speed, fmax)


def load_study(source: str | Path) -> Study:
    """Read and validate a study from a TOML file path or TOML text.

    A :class:`str` that names an existing file (or ends in ``.toml``) is read
    as a path; otherwise it is parsed as TOML text. Raises
    :class:`~rotorrub.model.parameters.ParameterError` naming the offending key.
    """
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source
                                    and (source.endswith(".toml") or Path(source).is_file())):
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise _error("study", f"cannot read {str(path)!r}: {exc.strerror}") from None
        name = path.stem
        base_dir = path.resolve().parent
    else:
        text = str(source)
        name = "study"
        base_dir = None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _error("study", f"not valid TOML: {exc}") from None
    return parse_study(data, text=text, name=name, base_dir=base_dir)


def _header(data: dict, name: str) -> tuple[str, str, int, dict, int]:
    """The tables checked, ``[study]`` read, and the grid's planned size from its axes' sizes alone (before any value is made)."""
    _check_keys(data, TABLES, "")
    for key in TABLES:
        if key in data and not isinstance(data[key], dict):
            raise _error(key, f"got {data[key]!r}; allowed: a table [{key}]")
    meta = data.get("study", {})
    _check_keys(meta, ("name", "description", "seed"), "study")
    name = _str(meta.get("name", name), "study.name")
    description = _str(meta.get("description", ""), "study.description")
    seed = _int(meta.get("seed", 0), "study.seed", 0)
    grid_table = data.get("grid", {})
    planned = 1
    for v in grid_table.values():
        planned *= max(1, _axis_size(v))
    return name, description, seed, grid_table, planned


def _parse_model_study(data: dict, text: str, name: str, model, model_table: dict) -> Study:
    """:func:`parse_study` of a ``[model]`` study (the model already made)."""
    name, description, seed, grid_table, planned = _header(data, name)
    if planned > MAX_POINTS:
        raise _error("grid", f"{planned} points; allowed: at most {MAX_POINTS}")
    grid = tuple(_parse_axis(k, v, model) for k, v in grid_table.items())
    fixed_table = data.get("parameters", {})
    _check_keys(fixed_table, tuple(model.parameters()), "parameters")
    for key in fixed_table:
        if key in grid_table:
            raise _error(f"parameters.{key}", "also swept in [grid]; allowed: fix it or sweep it, not both")
    try:
        base = model.replace(**fixed_table, **{a.name: a.values[0] for a in grid})
    except ParameterError as exc:
        raise _reraise("grid" if exc.field in grid_table else "parameters", exc) from None
    model = base
    fixed = {k: v for k, v in base.parameters().items() if k not in grid_table}
    settings = _parse_settings(data.get("settings", {}))
    initial = _parse_initial(data.get("initial", {}), grid, model)
    analysis = _parse_analysis(data.get("analysis", {}))
    if analysis.spectrum and settings.keep * settings.samples_per_period < 4:
        raise _error("settings.keep", "a spectrum needs at least 4 kept samples; allowed: keep * samples_per_period >= 4")
    execution = data.get("execution", {})
    _check_keys(execution, ("batch",), "execution")
    study = Study(name=name, description=description, seed=seed, fixed=fixed, grid=grid, settings=settings,
                  initial=initial, analysis=analysis, batch=1, text=text, model=model, model_table=model_table)
    batch = (_int(execution["batch"], "execution.batch", 1) if "batch" in execution
             else default_batch(study.shape, study.line_dim))
    return Study(name=name, description=description, seed=seed, fixed=fixed, grid=grid, settings=settings,
                 initial=initial, analysis=analysis, batch=batch, text=text, model=model, model_table=model_table)


def example_study_path() -> Path:
    """The example study shipped with the package (``rotorrub/paper/studies/example.toml``)."""
    return Path(__file__).resolve().parent.parent / "paper" / "studies" / "example.toml"


__all__ = [
    "STRATEGIES",
    "AnalysisOptions",
    "GridAxis",
    "InitialOptions",
    "Study",
    "load_study",
    "parse_study",
    "example_study_path",
]
