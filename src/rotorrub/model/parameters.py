"""Model parameters of the overhung rub rotor (docs/model.md §1–2), validated once.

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
import numbers
import os
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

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
            parts = [f">= {int(self.low)}"] if self.low is not None else []
            if self.high is not None:
                parts.append(f"<= {int(self.high)}" if self.high < 1e6 else f"<= {self.high:g}")
            return ("an integer " + " and ".join(parts)).strip()
        if self.low is None and self.high is None:
            return "any finite number"
        parts = []
        if self.low is not None:
            parts.append(("> " if self.low_open else ">= ") + f"{self.low:g}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}")
        return "a finite number " + " and ".join(parts)

    def _refuse(self, value: Any, why: str = "") -> ParameterError:
        return ParameterError(self.name, f"got {_shown(value)}{why}; allowed: {self.allowed()}")

    def check(self, value: Any) -> Any:
        """Return ``value`` converted to float (or int for integer fields), or raise ParameterError.

        Integer fields take integral floats and their text (``1e3`` → 1000); any
        value too large for a float is refused with the allowed range, never an
        ``OverflowError``.
        """
        if isinstance(value, bool):
            raise self._refuse(value)
        if isinstance(value, numbers.Integral):
            v: int | float = int(value)
        else:
            try:
                v = float(value.strip() if isinstance(value, str) else value)
            except OverflowError:
                raise self._refuse(value, ", too large") from None
            except (TypeError, ValueError):
                raise self._refuse(value, ", not a number") from None
            if not math.isfinite(v):
                raise self._refuse(value)
        if self.integer and not isinstance(v, int):
            if not float(v).is_integer():
                raise self._refuse(value, ", not an integer")
            v = int(v)
        if self.low is not None and (v <= self.low if self.low_open else v < self.low):
            raise self._refuse(value)
        if self.high is not None and v > self.high:
            raise self._refuse(value)
        if not self.integer:
            try:
                v = float(v)
            except OverflowError:  # a huge integer in a field without an upper bound
                raise self._refuse(value, ", too large") from None
        return v


def _shown(value: Any, limit: int = 40) -> str:
    """``repr(value)``, shortened when it is long (a 400-digit integer)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:12]}…{text[-4:]} ({len(text)} characters)"


#: the fastest spin speed of every model, in the model's unit ω1 (Ω̂ = 1 is the built-in's bearing natural
#: frequency): far beyond any rotor, the cap ``campbell`` keeps; docs/models.md "One speed rule"
MAX_SPEED = 1000.0


def check_speed(speed: float, field: str = "speed", given: Any = None, time_s: float | None = None) -> float:
    """``speed`` (model units) if ``0 < speed <= MAX_SPEED``; else a ParameterError naming ``field``, echoing ``given``
    (what was typed) and, where the model has SI scales (``time_s`` seconds per model time unit), the limit in rpm."""
    shown = _shown(speed if given is None else given)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ParameterError(field, f"got {shown}; allowed: a finite spin speed > 0")
    if speed > MAX_SPEED:
        limit = f"{MAX_SPEED:g} × the model's unit ω1"
        if time_s is not None and time_s > 0.0:
            limit += f" = {MAX_SPEED / time_s * 60.0 / (2.0 * math.pi):.6g} rpm"
        raise ParameterError(field, f"got {shown}; allowed: a spin speed <= {limit}")
    return speed


MODEL_FIELDS: dict[str, FieldSpec] = {
    s.name: s
    for s in [
        FieldSpec("m", "normalised mass m a^2/Js", "m̂", 0.9285, 0.0),
        FieldSpec("Jp", "normalised polar inertia Jp/Js", "Ĵp", 0.143, 0.0, 2.0),
        FieldSpec("beta", "stator/rotor stiffness ratio ks/kr", "β", 1.32, 0.0),
        # bounded as a start's |x0| (MAX_STATE): the orbit scales with e, and beyond the runs only spend their budget
        FieldSpec("e", "eccentricity e/c*", "ê", 0.494, 0.0, 1e6),
        FieldSpec("mu", "friction coefficient", "μ0", 0.1, 0.0),
        FieldSpec("zeta", "damping ratio", "ζ", 0.01, 0.0),
        FieldSpec("g", "gravity g/(c* wn^2)", "ĝ", 0.0),
        FieldSpec("R", "contact radius over clearance in the slip speed", "R̂", 1.0, 0.0),
        FieldSpec("v_min", "friction regularisation speed (v_min for ramp, v0 for tanh)", "v_min", 0.01, 0.0, None, True),
        FieldSpec("speed", "spin speed theta' at tau = 0", "Ω̂", None, 0.0, MAX_SPEED, True),
        FieldSpec("speed_rate", "spin acceleration theta'' (linear speed ramp)", "Ω̇", 0.0),
        FieldSpec("zeta_s", "linear contact damping ratio c_s b^2/(2 Js wn)", "ζs", 0.0, 0.0),
        FieldSpec("zeta_hc", "Hunt-Crossley contact damping ratio c_hc b^2 c/(2 Js wn)", "ζhc", 0.0, 0.0),
    ]
}

# Upper bounds of the numerical settings: beyond them a run cannot finish in
# reasonable time or memory on any machine this code is meant for.
# The same bounds as a study's (rotorrub.study.spec.LIMITS); the memory check below refuses what
# a given machine cannot hold.
MAX_PERIODS = 10**8
MAX_KEEP = 10**7
MAX_SAMPLES_PER_PERIOD = 10**6
MAX_STEPS = 10**12
MAX_STATE = 1e6  # |x0| entries; contact starts at r = 1
DEFAULT_KEEP = 200
# memory of one kept sample: τ and the four states (float64), twice over for the analyses' copies
BYTES_PER_SAMPLE = 2 * 5 * 8

SETTINGS_FIELDS: dict[str, FieldSpec] = {
    s.name: s
    for s in [
        FieldSpec("periods", "forcing periods integrated", "N", 1000, 1, MAX_PERIODS, integer=True),
        FieldSpec("keep", "last forcing periods kept (sampled)", "N_keep", DEFAULT_KEEP, 1,
                  MAX_KEEP, integer=True),
        FieldSpec("samples_per_period", "samples per forcing period in the kept window", "n_s", 64, 1,
                  MAX_SAMPLES_PER_PERIOD, integer=True),
        FieldSpec("rtol", "relative tolerance", "rtol", 1e-8, 0.0, 1.0, True),
        FieldSpec("atol", "absolute tolerance", "atol", 1e-10, 0.0, None, True),
        FieldSpec("max_steps", "step budget of one run", "max_steps", 50_000_000, 1, MAX_STEPS, integer=True),
    ]
}


@dataclass(frozen=True)
class RotorParameters:
    """Nondimensional model parameters (docs/model.md §2 table) and the speed law.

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
        """A copy with some fields changed (validated again); unknown names are refused."""
        return _replace(self, changes, "parameter")

    def pack(self) -> "numpy.ndarray":
        """The flat ``float64`` record the kernels read (``P_*`` indices)."""
        import numpy as np  # here, so that the command line's --help need not load NumPy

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
    """Numerical settings of one run (docs/model.md §5 defaults: 1000 periods, last 200 kept).

    ``keep`` defaults to ``min(200, periods)``, so a short run just works. The
    kept window must fit in memory: ``keep × samples_per_period`` samples are
    refused before any work when they would need more than the machine has.
    """

    periods: int = 1000
    keep: int | None = None
    samples_per_period: int = 64
    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 50_000_000
    x0: tuple[float, float, float, float] = field(default=(0.0, 0.0, 0.0, 0.0))
    # "extend": a run whose kept window is still drifting is continued, `keep` periods at a time,
    # until it settles or reaches max_periods (rotorrub.analysis.settle); "off": the window is what it is
    settle: str = "off"
    max_periods: int | None = None
    # whether keep was given (False: it follows periods, also through replace(periods=...))
    keep_given: bool = field(default=False, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "keep_given", self.keep is not None)
        if self.keep is None:
            periods = SETTINGS_FIELDS["periods"].check(self.periods)
            object.__setattr__(self, "keep", min(DEFAULT_KEEP, periods))
        for name in SETTINGS_FIELDS:
            object.__setattr__(self, name, SETTINGS_FIELDS[name].check(getattr(self, name)))
        if self.keep > self.periods:
            raise ParameterError("keep", f"got {self.keep}; allowed: an integer <= periods ({self.periods})")
        object.__setattr__(self, "x0", parse_state(self.x0))
        _check_settle(self)
        check_memory(self.keep, self.samples_per_period)

    def replace(self, **changes) -> "SimulationSettings":
        """A copy with some fields changed (validated again); unknown names are refused.

        A ``keep`` that was never given follows a new ``periods`` (``min(200, periods)``).
        """
        if "periods" in changes and "keep" not in changes and not self.keep_given:
            changes = {**changes, "keep": None}
        return _replace(self, changes, "setting")

    @property
    def kept_samples(self) -> int:
        """Samples in the kept window, ``keep × samples_per_period``."""
        return self.keep * self.samples_per_period

    def to_dict(self) -> dict[str, Any]:
        """The fields as a dict; ``settle`` and ``max_periods`` only when settling is on.

        With ``settle = "off"`` (the default) the record is the one written before
        settling existed, so stored results and JSON outputs stay identical.
        """
        d = asdict(self)
        d.pop("keep_given")
        d["x0"] = list(self.x0)
        if self.settle == "off":
            del d["settle"], d["max_periods"]
        return d


SETTLE_MODES = ("off", "extend")
#: max_periods when settle = "extend" gives none: this many times `periods`
DEFAULT_SETTLE_FACTOR = 5


def _check_settle(settings: "SimulationSettings") -> None:
    """``settle`` one of :data:`SETTLE_MODES`; ``max_periods`` (default 5 × periods) in periods … MAX_PERIODS."""
    if settings.settle not in SETTLE_MODES:
        raise ParameterError("settle", f"got {_shown(settings.settle)}; allowed: {', '.join(SETTLE_MODES)}")
    if settings.settle == "off":
        if settings.max_periods is not None:
            raise ParameterError("max_periods", f"got {_shown(settings.max_periods)} with settle = \"off\"; "
                                 "allowed: only with settle = \"extend\"")
        return
    spec = FieldSpec("max_periods", "most forcing periods of a run extended to settle", "N_max", None,
                     settings.periods, MAX_PERIODS, integer=True)
    value = settings.max_periods
    value = min(DEFAULT_SETTLE_FACTOR * settings.periods, MAX_PERIODS) if value is None else spec.check(value)
    object.__setattr__(settings, "max_periods", value)


def _replace(obj, changes: dict, what: str):
    names = [f.name for f in fields(obj) if f.init]
    unknown = sorted(set(changes) - set(names))
    if unknown:
        raise ParameterError(unknown[0], f"unknown {what}; allowed: {', '.join(names)}")
    return replace(obj, **changes)


def split_options(options: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split keyword options into model fields and settings fields; refuse the rest."""
    model, settings = {}, {}
    for key, value in options.items():
        if key in MODEL_FIELDS or key == "friction":
            model[key] = value
        elif key in SETTINGS_FIELDS or key in ("x0", "settle", "max_periods"):
            settings[key] = value
        else:
            allowed = ", ".join([*MODEL_FIELDS, "friction", *SETTINGS_FIELDS, "x0", "settle", "max_periods"])
            raise ParameterError(key, f"unknown option; allowed: {allowed}")
    return model, settings


MIN_KEPT_SAMPLES = 4  # the spectrum and the motion class need a window of at least this many samples


def check_spectrum_window(settings: "SimulationSettings", prefix: str = "") -> None:
    """Refuse a kept window too short for a spectrum (``keep × samples_per_period >= 4``), before any work."""
    if settings.kept_samples < MIN_KEPT_SAMPLES:
        raise ParameterError(
            f"{prefix}keep",
            f"keep ({settings.keep}) × samples_per_period ({settings.samples_per_period}) = {settings.kept_samples} "
            f"kept samples; allowed: keep × samples_per_period >= {MIN_KEPT_SAMPLES} (the spectrum needs them)")


def aliasing_warning(samples_per_period: int, speed: float, fmax: float | None = None) -> str | None:
    """A warning when the samples alias the forcing frequency, or the frequencies asked for; None otherwise.

    The samples are ``samples_per_period`` a forcing period ``2π/Ω̂``, so the
    full spectrum of ``Z`` is unambiguous for ``|ω| < N·Ω̂/2`` (the Nyquist
    frequency, docs/model.md §2): the forcing at ``ω = Ω̂`` needs ``N > 2``, a
    spectrum axis up to ``fmax`` needs ``N·Ω̂/2 > fmax``.
    """
    nyquist = samples_per_period * speed / 2.0
    if samples_per_period <= 2:
        return (f"samples_per_period = {samples_per_period}: the forcing frequency (the spin speed {speed:g}) is not "
                f"below the Nyquist frequency {nyquist:g} of the samples, so it and every peak reported are aliased; "
                "use samples_per_period >= 4 for a spectrum")
    if fmax is not None and fmax > nyquist:
        return (f"samples_per_period = {samples_per_period} at speed {speed:g}: frequencies above the Nyquist "
                f"frequency {nyquist:g} are aliased, and the spectrum axis reaches fmax = {fmax:g}; use "
                f"samples_per_period >= {math.ceil(2 * fmax / speed) + 1} for it")
    return None


def check_steady(speed_rate: Any, field_name: str = "speed_rate") -> None:
    """Refuse a speed ramp where a steady operating point is computed (run, a study, a basin map, a branch)."""
    if speed_rate != 0.0:
        raise ParameterError(field_name, f"got {speed_rate!r}: a speed ramp is a transient, not a steady operating "
                                         "point; allowed: 0 here (use `rotorrub runup --from A --to B --rate R`)")


def machine_memory() -> int | None:
    """Physical memory of this machine in bytes (``os.sysconf``), or None where it cannot be read."""
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None
    return pages * size if pages > 0 and size > 0 else None


def check_memory(keep: int, samples_per_period: int) -> None:
    """Refuse a kept window that would not fit in this machine's memory (before any work)."""
    need = keep * samples_per_period * BYTES_PER_SAMPLE
    have = machine_memory()
    if have is not None and need > have:
        limit = have // (BYTES_PER_SAMPLE * samples_per_period)
        raise ParameterError(
            "samples_per_period",
            f"keep ({keep}) × samples_per_period ({samples_per_period}) = {keep * samples_per_period:.3g} kept "
            f"samples would need about {need / 2**30:.1f} GiB, and this machine has {have / 2**30:.1f} GiB; "
            f"allowed: keep × samples_per_period <= {have // BYTES_PER_SAMPLE:.3g} "
            f"(e.g. keep <= {limit} at {samples_per_period} samples per period)",
        )


def as_parameters(value: Any) -> "RotorParameters":
    """``value`` if it is a :class:`RotorParameters`; a mapping is refused with advice (a clear ParameterError)."""
    if isinstance(value, RotorParameters):
        return value
    raise ParameterError(
        "params", f"got a {type(value).__name__}; allowed: a RotorParameters object, e.g. "
        "RotorParameters(speed=6.9), or the fields as keywords: simulate(speed=6.9, e=0.353)")


def as_settings(value: Any) -> "SimulationSettings":
    """``value`` if it is a :class:`SimulationSettings`; anything else is refused with advice."""
    if isinstance(value, SimulationSettings):
        return value
    raise ParameterError(
        "settings", f"got a {type(value).__name__}; allowed: a SimulationSettings object, e.g. "
        "SimulationSettings(periods=500), or the fields as keywords: simulate(speed=6.9, periods=500)")


_STATE_ALLOWED = f"four finite numbers phi_x,phi_y,phi_x',phi_y', each of magnitude <= {MAX_STATE:g}"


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
        raise ParameterError(name, f"got {_shown(value, 80)}; allowed: {_STATE_ALLOWED}")
    out = []
    for item in items:
        try:
            v = float(item)
        except (TypeError, ValueError, OverflowError):
            v = float("nan")
        if not math.isfinite(v) or abs(v) > MAX_STATE:
            raise ParameterError(name, f"got {_shown(value, 80)}; allowed: {_STATE_ALLOWED}")
        out.append(v)
    return tuple(out)
