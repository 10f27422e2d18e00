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

The parts live in their modules, their names importable from here too: the
checks of single values (:mod:`rotorrub.study.checks`), the grid's values
(:mod:`rotorrub.study.grid`: lists, range tables and range strings, with units
through :mod:`rotorrub.model.ranges` and :mod:`rotorrub.model.conversion`) and
the option tables (:mod:`rotorrub.study.options`); this module assembles the
:class:`Study`.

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
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import ParameterError, RotorParameters, SimulationSettings, check_steady
# the study's parts, each in its module (validation, the grid's values, the option tables); their names stay
# importable from here
from .checks import (LIMITS, MAX_POINTS, MAX_STATE, _bool, _bounded, _check_keys, _error, _float, _int,  # noqa: F401
                     _no_huge_integers, _reraise, _shown, _str)
from .grid import GRID_PARAMETERS, GridAxis, _axis_size, _parse_axis, _range_values  # noqa: F401
from .options import (STRATEGIES, AnalysisOptions, InitialOptions, _MULTI_KEYS, _parse_analysis,  # noqa: F401
                      _parse_initial, _parse_settings)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

TABLES = ("study", "parameters", "grid", "settings", "initial", "analysis", "execution", "model")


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
