"""A study's option tables: ``[initial]``, ``[analysis]`` and ``[settings]`` read and checked
(docs/study-format.md; the strategies are those of :mod:`rotorrub.study.spec`'s docstring).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..model.parameters import SETTINGS_FIELDS, ParameterError, SimulationSettings, parse_state
from .checks import (LIMITS, MAX_STATE, _bool, _bounded, _check_keys, _error, _float, _int, _no_huge_integers,
                     _reraise, _str)
from .grid import GridAxis

STRATEGIES = ("rest", "continue-up", "continue-down", "multi-start")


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


__all__ = ["STRATEGIES", "AnalysisOptions", "InitialOptions"]
