"""Model parameters of the overhung rub rotor (MODEL.md §1–2), validated once.

Every user-configurable number passes through :class:`RotorParameters` (the
model) or :class:`SimulationSettings` (the numerics). Each field is described
once, in :data:`MODEL_FIELDS` / :data:`SETTINGS_FIELDS`, and that metadata is
what the validation, the command line, the JSON output and the dataset
attributes all use.

The kernels never see these objects: :meth:`RotorParameters.pack` flattens
them into a plain ``float64`` record indexed by the ``P_*`` constants below.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

FRICTION_LAWS = ("ramp", "tanh")

# Indices of the packed parameter record read by the Numba kernels.
P_M, P_JP, P_BETA, P_E, P_MU, P_ZETA, P_G, P_R, P_VMIN, P_LAW, P_SPEED, P_RATE = range(12)
# contact damping (docs/units.md "Contact damping"): linear and Hunt–Crossley ratios
P_ZETA_S, P_ZETA_HC = 12, 13
N_PARAMS = 14


class ParameterError(ValueError):
    """A parameter outside its allowed values; ``field`` names it."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


@dataclass(frozen=True)
class FieldSpec:
    """What one parameter is: symbol, meaning, default and allowed range."""

    name: str
    long_name: str
    symbol: str
    default: Any
    low: float | None = None
    high: float | None = None
    low_open: bool = False  # True: value must be > low (not >=)
    integer: bool = False
    units: str = "1"

    def allowed(self) -> str:
        if self.integer:
            lo = "" if self.low is None else f">= {int(self.low)}"
            return f"an integer {lo}".strip()
        if self.low is None and self.high is None:
            return "any finite number"
        parts = []
        if self.low is not None:
            parts.append(("> " if self.low_open else ">= ") + f"{self.low:g}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}")
        return "a finite number " + " and ".join(parts)

    def check(self, value: Any) -> Any:
        """Return ``value`` converted to float/int, or raise ParameterError."""
        if isinstance(value, bool):
            raise ParameterError(self.name, f"got {value!r}; allowed: {self.allowed()}")
        try:
            v = int(value) if self.integer and float(value) == int(float(value)) else float(value)
        except (TypeError, ValueError):
            raise ParameterError(self.name, f"got {value!r}, not a number; allowed: {self.allowed()}") from None
        if self.integer and not isinstance(v, int):
            raise ParameterError(self.name, f"got {value!r}; allowed: {self.allowed()}")
        if not math.isfinite(v):
            raise ParameterError(self.name, f"got {value!r}; allowed: {self.allowed()}")
        if self.low is not None and (v <= self.low if self.low_open else v < self.low):
            raise ParameterError(self.name, f"got {value!r}; allowed: {self.allowed()}")
        if self.high is not None and v > self.high:
            raise ParameterError(self.name, f"got {value!r}; allowed: {self.allowed()}")
        return v


MODEL_FIELDS: dict[str, FieldSpec] = {
    s.name: s
    for s in [
        FieldSpec("m", "normalised mass m a^2/Js", "m̂", 0.9285, 0.0),
        FieldSpec("Jp", "normalised polar inertia Jp/Js", "Ĵp", 0.143, 0.0, 2.0),
        FieldSpec("beta", "stator/rotor stiffness ratio ks/kr", "β", 1.32, 0.0),
        FieldSpec("e", "eccentricity e/c*", "ê", 0.494, 0.0),
        FieldSpec("mu", "friction coefficient", "μ0", 0.1, 0.0),
        FieldSpec("zeta", "damping ratio", "ζ", 0.01, 0.0),
        FieldSpec("g", "gravity g/(c* wn^2)", "ĝ", 0.0),
        FieldSpec("R", "contact radius over clearance in the slip speed", "R̂", 1.0, 0.0),
        FieldSpec("v_min", "friction regularisation speed (v_min for ramp, v0 for tanh)", "v_min", 0.01, 0.0, None, True),
        FieldSpec("speed", "spin speed theta' at tau = 0", "Ω̂", None, 0.0, None, True),
        FieldSpec("speed_rate", "spin acceleration theta'' (linear speed ramp)", "Ω̇", 0.0),
        FieldSpec("zeta_s", "linear contact damping ratio c_s b^2/(2 Js wn)", "ζs", 0.0, 0.0),
        FieldSpec("zeta_hc", "Hunt-Crossley contact damping ratio c_hc b^2 c/(2 Js wn)", "ζhc", 0.0, 0.0),
    ]
}

SETTINGS_FIELDS: dict[str, FieldSpec] = {
    s.name: s
    for s in [
        FieldSpec("periods", "forcing periods integrated", "N", 1000, 1, integer=True),
        FieldSpec("keep", "last forcing periods kept (sampled)", "N_keep", 200, 1, integer=True),
        FieldSpec("samples_per_period", "samples per forcing period in the kept window", "n_s", 64, 1, integer=True),
        FieldSpec("rtol", "relative tolerance", "rtol", 1e-8, 0.0, 1.0, True),
        FieldSpec("atol", "absolute tolerance", "atol", 1e-10, 0.0, None, True),
        FieldSpec("max_steps", "step budget of one run", "max_steps", 50_000_000, 1, integer=True),
    ]
}


@dataclass(frozen=True)
class RotorParameters:
    """Nondimensional model parameters (MODEL.md §2 table) and the speed law.

    The spin angle is ``θ(τ) = Ω̂ τ + Ω̇ τ²/2`` (``speed`` = Ω̂, ``speed_rate`` = Ω̇);
    the paper uses constant speed (Ω̇ = 0). ``zeta_s`` / ``zeta_hc`` add a normal
    viscous contact damping, linear / Hunt–Crossley (docs/units.md "Contact
    damping"); both 0 (the default) is the paper's purely elastic contact.
    """

    speed: float
    m: float = 0.9285
    Jp: float = 0.143
    beta: float = 1.32
    e: float = 0.494
    mu: float = 0.1
    zeta: float = 0.01
    g: float = 0.0
    R: float = 1.0
    friction: str = "ramp"
    v_min: float = 0.01
    speed_rate: float = 0.0
    zeta_s: float = 0.0
    zeta_hc: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            if f.name == "friction":
                continue
            object.__setattr__(self, f.name, MODEL_FIELDS[f.name].check(getattr(self, f.name)))
        if self.friction not in FRICTION_LAWS:
            raise ParameterError(
                "friction", f"got {self.friction!r}; allowed: {', '.join(FRICTION_LAWS)}"
            )

    def replace(self, **changes) -> "RotorParameters":
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            name = sorted(unknown)[0]
            raise ParameterError(name, f"unknown parameter; allowed: {', '.join(f.name for f in fields(self))}")
        return replace(self, **changes)

    def pack(self) -> np.ndarray:
        """The flat ``float64`` record the kernels read (``P_*`` indices)."""
        p = np.zeros(N_PARAMS)
        p[P_M], p[P_JP], p[P_BETA], p[P_E] = self.m, self.Jp, self.beta, self.e
        p[P_MU], p[P_ZETA], p[P_G], p[P_R] = self.mu, self.zeta, self.g, self.R
        p[P_VMIN] = self.v_min
        p[P_LAW] = FRICTION_LAWS.index(self.friction)
        p[P_SPEED], p[P_RATE] = self.speed, self.speed_rate
        p[P_ZETA_S], p[P_ZETA_HC] = self.zeta_s, self.zeta_hc
        return p

    def to_dict(self) -> dict[str, Any]:
        """The fields as a dict; the contact damping only when it is on.

        With ``zeta_s = zeta_hc = 0`` (the paper's elastic contact) the record is
        the one written before contact damping existed, so stored results and
        JSON outputs of undamped runs stay identical; the missing keys read back
        as their default, 0.
        """
        d = asdict(self)
        if self.zeta_s == 0.0 and self.zeta_hc == 0.0:
            del d["zeta_s"], d["zeta_hc"]
        return d

    @property
    def forcing_period(self) -> float:
        """``T = 2π/Ω̂`` (for a speed ramp: the period at τ = 0)."""
        return 2.0 * math.pi / self.speed


@dataclass(frozen=True)
class SimulationSettings:
    """Numerical settings of one run (MODEL.md §5 defaults: 1000 periods, last 200 kept)."""

    periods: int = 1000
    keep: int = 200
    samples_per_period: int = 64
    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 50_000_000
    x0: tuple[float, float, float, float] = field(default=(0.0, 0.0, 0.0, 0.0))

    def __post_init__(self):
        for f in fields(self):
            if f.name == "x0":
                continue
            object.__setattr__(self, f.name, SETTINGS_FIELDS[f.name].check(getattr(self, f.name)))
        if self.keep > self.periods:
            raise ParameterError("keep", f"got {self.keep}; allowed: an integer <= periods ({self.periods})")
        object.__setattr__(self, "x0", parse_state(self.x0))

    def replace(self, **changes) -> "SimulationSettings":
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["x0"] = list(self.x0)
        return d


def parse_state(value: Any, name: str = "x0") -> tuple[float, float, float, float]:
    """An initial state ``(φx, φy, φx', φy')`` from a sequence or ``"a,b,c,d"``."""
    if isinstance(value, str):
        items = [s.strip() for s in value.split(",")]
    else:
        try:
            items = list(value)
        except TypeError:
            items = [value]
    if len(items) != 4:
        raise ParameterError(name, f"got {value!r}; allowed: four finite numbers phi_x,phi_y,phi_x',phi_y'")
    out = []
    for item in items:
        try:
            v = float(item)
        except (TypeError, ValueError):
            v = float("nan")
        if not math.isfinite(v):
            raise ParameterError(name, f"got {value!r}; allowed: four finite numbers phi_x,phi_y,phi_x',phi_y'")
        out.append(v)
    return tuple(out)
