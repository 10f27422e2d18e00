"""Run-up and coast-down: the rotor driven through a speed range by a linear speed ramp.

The model carries the ``θ''`` terms of a speed ramp (docs/model.md §2):
``θ(τ) = Ω̂₀τ + Ω̇τ²/2``, so the instantaneous speed is ``Ω̂(τ) = Ω̂₀ + Ω̇τ``.
:func:`ramp` runs the rotor from ``speed_from`` to ``speed_to`` at the rate
``|Ω̇| = rate`` (up or down: the sign follows the direction), after a
``lead_in`` of constant-speed periods at ``speed_from`` from ``x0`` (rest by
default), so the ramp starts from the motion the rotor has at its first speed
and not from the start's transient.

Samples sit at equal increments of the spin angle, ``samples_per_period`` a
revolution (:func:`rotorrub.solver.simulate.sample_times`, landed on exactly),
and the response is summarised **per revolution** ``k`` (``θ ∈ [2πk, 2π(k+1)]``):

* ``speed`` — ``Ω̂`` at the middle of the revolution's time span;
* ``r_max``, ``r_min`` — the extremes of ``r = sqrt(φx² + φy²)`` over its samples;
* ``motion`` — its motion class (:class:`rotorrub.vocabulary.Motion`), by the
  rules of :func:`rotorrub.analysis.motion.classify_motion` applied to that
  revolution: no sample in contact, some, or all (then forward or backward by
  the sign of the mean whirl speed over the revolution).

A revolution is a short window: a bouncing motion that touches the stator
once every few revolutions reads ``no_contact`` on the revolutions between
impacts. That is what the machine does there, not a misclassification.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis.motion import classify_motion
from ..model.field import rub_rhs
from ..model.parameters import (MAX_PERIODS, FieldSpec, ParameterError, RotorParameters, SimulationSettings,
                                as_parameters, as_settings)
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..solver.simulate import Response, run_point, sample_times
from ..vocabulary import Motion
from .early_stop import synchronous_state  # noqa: F401  (re-exported: a ramp's steady start)


_MAX_SAMPLES = 20_000_000  # ~640 MB of samples: beyond, a ramp is refused rather than exhausting memory


def _positive(name: str, value) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number > 0")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, f"got {value!r}, not a number; allowed: a finite number > 0") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(name, f"got {value!r}; allowed: a finite number > 0")
    return v


@dataclass
class RampResponse:
    """A run-up (``rate > 0``) or coast-down (``rate < 0``): samples and the per-revolution summary.

    ``t``, ``y`` the samples of the ramp (``τ`` from the start of the ramp);
    ``speed``, ``r_max``, ``r_min``, ``motion`` (``Motion`` codes) one entry
    per revolution; ``status`` ``"ok"`` or ``"failed: <reason>"`` (the
    revolutions completed before a failure are kept).
    """

    params: RotorParameters
    settings: SimulationSettings
    speed_from: float
    speed_to: float
    rate: float
    t: np.ndarray
    y: np.ndarray
    speed: np.ndarray
    r_max: np.ndarray
    r_min: np.ndarray
    motion: np.ndarray
    status: str
    lead_in: int
    elapsed_s: float

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def direction(self) -> str:
        return "run-up" if self.rate > 0 else "coast-down"

    def instantaneous_speed(self, t) -> np.ndarray:
        """``Ω̂(τ) = Ω̂₀ + Ω̇τ``."""
        return self.speed_from + self.rate * np.asarray(t, dtype=float)

    def whirl(self, contact: int = 0) -> np.ndarray:
        """The whirl ``Z = φy − iφx`` of the disc (``+ω`` forward; the one contact), the spectrogram's signal."""
        return self.y[:, 1] - 1j * self.y[:, 0]

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of ``rotorrub runup --json``: one entry per revolution."""
        return {
            "direction": self.direction,
            "speed_from": self.speed_from,
            "speed_to": self.speed_to,
            "rate": self.rate,
            "status": self.status,
            "speed": [float(v) for v in self.speed],
            "r_max": [float(v) for v in self.r_max],
            "r_min": [float(v) for v in self.r_min],
            "motion": [Motion(int(m)).label for m in self.motion],
            "params": self.params.to_dict(),
        }


def revolution_summary(params: RotorParameters, settings: SimulationSettings, t: np.ndarray, y: np.ndarray):
    """``(speed, r_max, r_min, motion)`` per revolution of samples ``t``, ``y`` (module docstring)."""
    spp = settings.samples_per_period
    n_rev = t.shape[0] // spp
    speed = np.empty(n_rev)
    r_max = np.empty(n_rev)
    r_min = np.empty(n_rev)
    motion = np.empty(n_rev, dtype=np.int8)
    r = np.hypot(y[:, 0], y[:, 1])
    for k in range(n_rev):
        # the revolution's samples, with the last sample of the previous one as its start
        a, b = max(0, k * spp - 1), (k + 1) * spp
        window = Response(params, settings, t[a:b], y[a:b], "ok", 0, 0, 0, 0.0)
        speed[k] = params.speed + params.speed_rate * 0.5 * (t[a] + t[b - 1])
        r_max[k], r_min[k] = r[a:b].max(), r[a:b].min()
        motion[k] = int(Motion.from_label(classify_motion(window)["motion"]))
    return speed, r_max, r_min, motion


def ramp(params: RotorParameters, speed_from: float, speed_to: float, rate: float,
         settings: SimulationSettings | None = None, lead_in: int = 200, x0=None) -> RampResponse:
    """Run the rotor from ``speed_from`` to ``speed_to`` at ``|Ω̇| = rate`` (module docstring).

    ``params`` gives the rotor (its ``speed`` and ``speed_rate`` are replaced);
    ``settings`` the tolerances, ``samples_per_period`` (per revolution) and
    ``max_steps``; its ``periods``/``keep`` are not used. ``lead_in``
    constant-speed periods at ``speed_from`` precede the ramp (0: none).

    >>> from rotorrub.model.parameters import RotorParameters
    >>> up = ramp(RotorParameters(speed=1.0, e=0.01), 0.5, 1.8, 2e-3)    # doctest: +SKIP
    >>> up.speed[int(up.r_max.argmax())]                                  # doctest: +SKIP
    """
    params = as_parameters(params)
    a = _positive("from", speed_from)
    b = _positive("to", speed_to)
    rate = _positive("rate", rate)
    if settings is not None:
        settings = as_settings(settings)
    if a == b:
        raise ParameterError("to", f"got {speed_to!r}, equal to --from; allowed: a different speed")
    lead_in = _integer("lead_in", lead_in)
    settings = SimulationSettings() if settings is None else settings
    signed = rate if b > a else -rate
    _check_duration(a, b, rate, lead_in)
    start = time.perf_counter()
    y0 = np.array(settings.x0 if x0 is None else x0, dtype=np.float64)
    steady = params.replace(speed=a, speed_rate=0.0)
    if lead_in > 0:
        lead = run_point(steady, settings.replace(periods=lead_in, keep=1, samples_per_period=1), y0)
        if not lead.ok:
            return _failed(params, settings, a, b, signed, lead.status, lead_in, start)
        y0 = lead.final_state
    ramped = params.replace(speed=a, speed_rate=signed)
    # revolutions until the speed reaches speed_to: θ_end = (b² − a²) / (2 Ω̇)
    n_rev = int(math.floor((b * b - a * a) / (2.0 * signed) / (2.0 * math.pi)))
    if n_rev < 1:
        raise ParameterError("rate", f"got {rate!r}: the ramp lasts less than one revolution; allowed: a smaller rate")
    spp = settings.samples_per_period
    if n_rev * spp > _MAX_SAMPLES:
        raise ParameterError("rate", f"got {rate!r}: {n_rev} revolutions at {spp} samples each exceed "
                                     f"{_MAX_SAMPLES:,} samples; allowed: a larger rate, a shorter range or fewer "
                                     "samples per period")
    times = sample_times(ramped, 1, n_rev * spp, spp)
    out = np.zeros((times.shape[0], 4))
    stats = np.zeros(3, dtype=np.int64)
    status, t_end, _ = integrate(rub_rhs, 0.0, y0, times, ramped.pack(), settings.rtol, settings.atol, 0.0,
                                 settings.max_steps, out, stats)
    text = "ok" if status == STATUS_OK else f"failed: {STATUS_MESSAGES[status]}"
    done = times.shape[0] if status == STATUS_OK else int(np.searchsorted(times, t_end, side="right"))
    done = (done // spp) * spp
    t, y = times[:done], out[:done]
    speed, r_max, r_min, motion = revolution_summary(ramped, settings, t, y)
    return RampResponse(ramped, settings, a, b, signed, t, y, speed, r_max, r_min, motion, text, int(lead_in),
                        time.perf_counter() - start)


def _failed(params, settings, a, b, signed, status, lead_in, start) -> RampResponse:
    empty = np.zeros(0)
    return RampResponse(params.replace(speed=a, speed_rate=signed), settings, a, b, signed, empty, np.zeros((0, 4)),
                        empty, empty, empty, np.zeros(0, dtype=np.int8), status, lead_in, time.perf_counter() - start)


def runup_coastdown(params: RotorParameters, low: float, high: float, rate: float,
                    settings: SimulationSettings | None = None, lead_in: int = 200, x0=None):
    """A run-up from ``low`` to ``high`` and the coast-down that follows it, back to ``low``: ``(up, down)``.

    The coast-down starts where the run-up ended, from its last state (on the
    section, ``θ ≡ 0 mod 2π``) at its last speed ``Ω̂(τ_end) = low + rate·τ_end``
    (within one revolution's speed change of ``high``), so the pair is one
    continuous history of the machine: where the two traces differ over the
    same speeds, the response depends on the way there (hysteresis).
    """
    up = ramp(params, low, high, rate, settings, lead_in=lead_in, x0=x0)
    if not up.ok or up.t.size == 0:
        return up, _failed(params, up.settings, high, low, -abs(up.rate), "failed: the run-up failed", 0,
                           time.perf_counter())
    top = float(up.instantaneous_speed(up.t[-1]))
    down = ramp(params, top, low, rate, up.settings, lead_in=0, x0=up.y[-1])
    return up, down


def synchronous_amplitude(params: RotorParameters, speed) -> np.ndarray:
    """Steady no-contact response ``|Z| = m̂ ê Ω̂² / |1 − (1 − Ĵp)Ω̂² + 2iζΩ̂|`` (docs/model.md §4)."""
    w = np.asarray(speed, dtype=float)
    return params.m * params.e * w * w / np.abs(1.0 - (1.0 - params.Jp) * w * w + 2j * params.zeta * w)




#: the lead-in and the ramp together: at most this many natural periods of the rotor (τ / 2π), the bound on
#: the periods of one run (rotorrub.model.parameters.MAX_PERIODS); beyond, a ramp would spend its step
#: budget for minutes before failing
MAX_NATURAL_PERIODS = MAX_PERIODS


def _integer(name: str, value) -> int:
    """A count from 0 to :data:`~rotorrub.model.parameters.MAX_PERIODS` (``"1e3"`` accepted, as other integer options)."""
    spec = FieldSpec(name, "constant-speed periods before the ramp", "N", 200, 0, MAX_PERIODS, integer=True)
    return int(spec.check(value))


def _check_duration(a: float, b: float, rate: float, lead_in: int) -> None:
    """Refuse, before any work, a lead-in or a ramp longer than :data:`MAX_NATURAL_PERIODS`."""
    lead = lead_in / a  # lead_in forcing periods of 2π/a: lead_in/a natural periods
    if lead > MAX_NATURAL_PERIODS:
        raise ParameterError("from", f"got {a!r}: the lead-in of {lead_in} periods at that speed lasts {lead:.3g} "
                                     f"natural periods of the rotor; allowed: a speed >= {lead_in / MAX_NATURAL_PERIODS:.3g} "
                                     f"for that lead-in (at most {MAX_NATURAL_PERIODS:.0e} natural periods), or a "
                                     "shorter --lead-in")
    ramp_periods = abs(b - a) / rate / (2.0 * math.pi)
    if ramp_periods > MAX_NATURAL_PERIODS:
        raise ParameterError("rate", f"got {rate!r}: the ramp lasts {ramp_periods:.3g} natural periods of the rotor; "
                                     f"allowed: a rate >= {abs(b - a) / (2 * math.pi * MAX_NATURAL_PERIODS):.3g} "
                                     "for that speed range")


__all__ = ["RampResponse", "ramp", "revolution_summary", "runup_coastdown", "synchronous_amplitude",
           "synchronous_state"]
