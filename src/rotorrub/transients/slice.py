"""The slice of state space a basin map covers: two axes of initial states, the others fixed.

States are named :data:`STATE_NAMES`: ``phi_x``, ``phi_y``, ``dphi_x``,
``dphi_y`` (the state ``(φx, φy, φx', φy')`` of docs/model.md §2), or the polar
displacement ``r0`` / ``phase`` with ``φx = r0 cos(phase)``,
``φy = r0 sin(phase)`` (not mixed with ``phi_x`` / ``phi_y``). Everything is
validated here, once, with errors that name the option (``x``, ``y``,
``fix``) or the state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.parameters import MAX_STATE, ParameterError

#: the most values of one axis, and of starts in a map (a 2000 x 2000 map holds about 0.4 GB of results)
MAX_AXIS = 100_000
MAX_STARTS = 4_000_000
STATE_NAMES = ("phi_x", "phi_y", "dphi_x", "dphi_y", "r0", "phase")
_CARTESIAN = {"phi_x": 0, "phi_y": 1, "dphi_x": 2, "dphi_y": 3}
_LONG_NAMES = {
    "phi_x": "initial φ̂x", "phi_y": "initial φ̂y", "dphi_x": "initial φ̂x'", "dphi_y": "initial φ̂y'",
    "r0": "initial radius r0", "phase": "initial phase of (φ̂x, φ̂y)",
}


@dataclass(frozen=True)
class BasinAxis:
    """One axis of the slice: ``num`` equally spaced values of state ``name`` from ``start`` to ``stop``."""

    name: str
    start: float
    stop: float
    num: int

    def __post_init__(self):
        if self.name not in STATE_NAMES:
            raise ParameterError("axis", f"got {self.name!r}; allowed: {', '.join(STATE_NAMES)}")
        for key in ("start", "stop"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"{self.name}.{key}", f"got {v!r}; allowed: a finite number")
            if abs(v) > MAX_STATE:
                raise ParameterError(f"{self.name}.{key}", f"got {v!r}; allowed: a finite number with "
                                                           f"|value| <= {MAX_STATE:g} (as run's --x0)")
        if isinstance(self.num, bool) or not isinstance(self.num, (int, np.integer)) or not 1 <= self.num <= MAX_AXIS:
            raise ParameterError(f"{self.name}.num", f"got {self.num!r}; allowed: an integer from 1 to {MAX_AXIS}")
        if self.name == "r0" and min(self.start, self.stop) < 0.0:
            raise ParameterError("r0.start", f"got {min(self.start, self.stop)!r}; allowed: a finite number >= 0")

    @classmethod
    def parse(cls, text: str, option: str = "x") -> "BasinAxis":
        """``"NAME:START:STOP:NUM"`` (the command line's ``--x`` / ``--y``)."""
        parts = str(text).split(":")
        if len(parts) != 4:
            raise ParameterError(option, f"got {text!r}; allowed: NAME:START:STOP:NUM with NAME one of "
                                         f"{', '.join(STATE_NAMES)}")
        name = parts[0].strip()
        if name not in STATE_NAMES:
            raise ParameterError(option, f"got state {name!r}; allowed: {', '.join(STATE_NAMES)}")
        try:
            start, stop = float(parts[1]), float(parts[2])
        except ValueError:
            raise ParameterError(option, f"got {text!r}; allowed: NAME:START:STOP:NUM with START and STOP "
                                         "finite numbers") from None
        try:
            num = float(parts[3])
            if not (math.isfinite(num) and num.is_integer()):
                raise ValueError
            num = int(num)
        except (ValueError, OverflowError):
            raise ParameterError(option, f"got {text!r}; allowed: NAME:START:STOP:NUM with NUM an integer from 1 "
                                         f"to {MAX_AXIS}") from None
        try:
            return cls(name, start, stop, num)
        except ParameterError as exc:  # echo what was typed
            raise ParameterError(option, f"in {text!r}, {exc}") from None

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.num)


@dataclass(frozen=True)
class BasinSlice:
    """The 2-D slice: axes ``x`` and ``y`` and the fixed values of the other states (default 0)."""

    x: BasinAxis
    y: BasinAxis
    fixed: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.x.name == self.y.name:
            raise ParameterError("y", f"got {self.y.name!r} twice; allowed: two different states")
        names = {self.x.name, self.y.name}
        for key, value in self.fixed.items():
            if key not in STATE_NAMES:
                raise ParameterError(key, f"unknown state; allowed: {', '.join(STATE_NAMES)}")
            if key in names:
                raise ParameterError(key, "is an axis of the slice; allowed: a state not on --x/--y")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(key, f"got {value!r}; allowed: a finite number")
        used = names | set(self.fixed)
        if used & {"r0", "phase"} and used & {"phi_x", "phi_y"}:
            raise ParameterError("x", "mixes polar (r0, phase) and Cartesian (phi_x, phi_y) displacements; "
                                      "allowed: one of the two")
        if self.fixed.get("r0", 0.0) < 0.0:
            raise ParameterError("r0", f"got {self.fixed['r0']!r}; allowed: a finite number >= 0")
        for key, value in self.fixed.items():
            if abs(value) > MAX_STATE:
                raise ParameterError(key, f"got {value!r}; allowed: a finite number with |value| <= {MAX_STATE:g}")
        if self.x.num * self.y.num > MAX_STARTS:
            raise ParameterError("y", f"got a {self.x.num} x {self.y.num} grid ({self.x.num * self.y.num:,} starts); "
                                      f"allowed: at most {MAX_STARTS:,} starts (e.g. 2000 x 2000)")

    @property
    def shape(self) -> tuple[int, int]:
        return (self.x.num, self.y.num)

    @property
    def polar(self) -> bool:
        return bool(({self.x.name, self.y.name} | set(self.fixed)) & {"r0", "phase"})

    def states(self) -> np.ndarray:
        """``(nx, ny, 4)`` initial states ``(φx, φy, φx', φy')`` of the grid."""
        xs, ys = np.meshgrid(self.x.values, self.y.values, indexing="ij")
        vals = {k: np.full(xs.shape, float(v)) for k, v in self.fixed.items()}
        vals[self.x.name] = xs
        vals[self.y.name] = ys
        zero = np.zeros(xs.shape)
        out = np.zeros(xs.shape + (4,))
        if self.polar:
            r0, ph = vals.get("r0", zero), vals.get("phase", zero)
            out[..., 0], out[..., 1] = r0 * np.cos(ph), r0 * np.sin(ph)
        else:
            out[..., 0], out[..., 1] = vals.get("phi_x", zero), vals.get("phi_y", zero)
        out[..., 2], out[..., 3] = vals.get("dphi_x", zero), vals.get("dphi_y", zero)
        return out


def parse_fixed(items) -> dict[str, float]:
    """``["dphi_x=0.5", ...]`` (the command line's ``--fix``) into ``{"dphi_x": 0.5}``."""
    fixed: dict[str, float] = {}
    for item in items:
        name, sep, value = str(item).partition("=")
        name = name.strip()
        if not sep or name not in STATE_NAMES:
            raise ParameterError("fix", f"got {item!r}; allowed: NAME=VALUE with NAME one of {', '.join(STATE_NAMES)}")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            raise ParameterError(name, f"got {value!r}; allowed: a finite number")
        fixed[name] = v
    return fixed


__all__ = ["STATE_NAMES", "BasinAxis", "BasinSlice", "parse_fixed"]
