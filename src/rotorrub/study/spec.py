"""Parameter studies: a TOML file that names a grid of operating points and what to keep.

A study is the whole recipe of a bifurcation sweep (MODEL.md §5): the fixed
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

Initial-state strategies (MODEL.md §5, last paragraph: several attractors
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
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import (
    FRICTION_LAWS,
    MODEL_FIELDS,
    SETTINGS_FIELDS,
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
TABLES = ("study", "parameters", "grid", "settings", "initial", "analysis", "execution")
GRID_PARAMETERS = tuple(MODEL_FIELDS) + ("friction",)
MAX_POINTS = 10_000_000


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


def _int(value: Any, key: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _error(key, f"got {value!r}; allowed: an integer >= {low}")
    return int(value)


def _float(value: Any, key: str, low: float | None = None, low_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _error(key, f"got {value!r}; allowed: a finite number")
    v = float(value)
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


def _range_values(spec: dict, key: str) -> list[float]:
    allowed = ("start", "stop", "num", "step")
    _check_keys(spec, allowed, key)
    for need in ("start", "stop"):
        if need not in spec:
            raise _error(f"{key}.{need}", "required in a range; allowed: {start, stop, num} or {start, stop, step}")
    start = _float(spec["start"], f"{key}.start")
    stop = _float(spec["stop"], f"{key}.stop")
    if ("num" in spec) == ("step" in spec):
        raise _error(key, "a range needs exactly one of num or step; allowed: {start, stop, num} or {start, stop, step}")
    if "num" in spec:
        num = _int(spec["num"], f"{key}.num", 1)
        if num > 1 and start == stop:
            raise _error(f"{key}.stop", f"got {stop!r} = start with num = {num}; allowed: stop != start")
        return [float(v) for v in np.linspace(start, stop, num)]
    step = _float(spec["step"], f"{key}.step")
    if step == 0.0 or (stop - start) * step < 0.0:
        raise _error(f"{key}.step", f"got {step!r}; allowed: a non-zero step with the sign of stop - start")
    n = int(math.floor((stop - start) / step * (1.0 + 1e-12) + 1e-9)) + 1
    if n > MAX_POINTS:
        raise _error(f"{key}.step", f"got {step!r}: {n} values; allowed: at most {MAX_POINTS}")
    return [float(start + i * step) for i in range(n)]


def _parse_axis(name: str, spec: Any) -> GridAxis:
    key = f"grid.{name}"
    if name not in GRID_PARAMETERS:
        raise _error(key, f"unknown parameter; allowed: {', '.join(GRID_PARAMETERS)}")
    if name == "friction":
        if not isinstance(spec, list) or not spec:
            raise _error(key, f"got {spec!r}; allowed: a list of friction laws ({', '.join(FRICTION_LAWS)})")
        for v in spec:
            if v not in FRICTION_LAWS:
                raise _error(key, f"got {v!r}; allowed: {', '.join(FRICTION_LAWS)}")
        values = [str(v) for v in spec]
    else:
        if isinstance(spec, dict):
            raw = _range_values(spec, key)
        elif isinstance(spec, list):
            if not spec:
                raise _error(key, "got an empty list; allowed: a non-empty list of numbers or a range table")
            raw = [_float(v, key) for v in spec]
        else:
            raise _error(key, f"got {spec!r}; allowed: a list of values or a range {{start, stop, num|step}}")
        values = []
        for v in raw:
            try:
                values.append(float(MODEL_FIELDS[name].check(v)))
            except ParameterError as exc:
                raise _reraise("grid", exc) from None
    if len(set(values)) != len(values):
        raise _error(key, "repeated values; allowed: distinct values")
    return GridAxis(name=name, values=tuple(values), spec=spec)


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


def _parse_initial(table: dict, grid: tuple[GridAxis, ...]) -> InitialOptions:
    _check_keys(table, ("strategy", "along", "x0", *_MULTI_KEYS), "initial")
    strategy = _str(table.get("strategy", "rest"), "initial.strategy")
    if strategy not in STRATEGIES:
        raise _error("initial.strategy", f"got {strategy!r}; allowed: {', '.join(STRATEGIES)}")
    x0 = parse_state(table.get("x0", (0.0, 0.0, 0.0, 0.0)), "initial.x0")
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
        opts["radius"] = _float(table.get("radius", 2.0), "initial.radius", 0.0)
        opts["velocity"] = _float(table.get("velocity", 2.0), "initial.velocity", 0.0)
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
    if fmax / step > 100_000:
        raise _error("analysis.frequency_step", f"got {step!r}: {2 * int(fmax / step) + 1} bins; allowed: at most 200001 bins")
    peaks = _int(table.get("peaks", d.peaks), "analysis.peaks", 0)
    lyapunov = _bool(table.get("lyapunov", d.lyapunov), "analysis.lyapunov")
    return AnalysisOptions(motion=motion, spectrum=spectrum, fmax=fmax, frequency_step=step,
                           peaks=peaks, lyapunov=lyapunov)


def _parse_settings(table: dict) -> SimulationSettings:
    allowed = tuple(SETTINGS_FIELDS)
    _check_keys(table, allowed, "settings")
    values = {}
    for key, value in table.items():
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

    def point_parameters(self, index: tuple[int, ...]) -> RotorParameters:
        """The model parameters of the grid point ``index`` (validated)."""
        return RotorParameters(**{**self.fixed, **self.point_overrides(index)})

    def to_dict(self) -> dict[str, Any]:
        """The normalised study (defaults filled in): what identifies its results."""
        return {
            "study": {"name": self.name, "description": self.description, "seed": self.seed},
            "parameters": dict(self.fixed),
            "grid": {a.name: a.to_dict() for a in self.grid},
            "settings": {k: v for k, v in self.settings.to_dict().items() if k != "x0"},
            "initial": self.initial.to_dict(),
            "analysis": self.analysis.to_dict(),
            "execution": {"batch": self.batch},
        }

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


def parse_study(data: dict, text: str = "", name: str = "study") -> Study:
    """Validate the parsed TOML tables of a study (see :func:`load_study`)."""
    if not isinstance(data, dict):
        raise _error("study", "not a table")
    if "machine" in data:  # dimensional quantities, converted once (rotorrub.model.machine, docs/units.md)
        from ..model.machine import apply_machine_table

        data = apply_machine_table(data)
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
    grid = tuple(_parse_axis(k, v) for k, v in grid_table.items())
    size = int(np.prod([a.size for a in grid], dtype=np.int64)) if grid else 1
    if size > MAX_POINTS:
        raise _error("grid", f"{size} points; allowed: at most {MAX_POINTS}")

    fixed_table = data.get("parameters", {})
    allowed = tuple(f.name for f in fields(RotorParameters))
    _check_keys(fixed_table, allowed, "parameters")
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
    else:
        text = str(source)
        name = "study"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _error("study", f"not valid TOML: {exc}") from None
    return parse_study(data, text=text, name=name)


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
