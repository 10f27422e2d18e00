"""Run-up and coast-down of any model (``rotorrub runup --model``): the speed ramp through the model interface.

The same ramp as the built-in's (:mod:`rotorrub.transients.runup`): the spin angle
``θ(t) = Ω₀t + Ω̇t²/2`` of the model interface (:mod:`rotorrub.model.interface`,
``speed`` and ``speed_rate`` in the model's time unit), after ``lead_in``
constant-speed periods at the first speed, samples at equal increments of the
spin angle (``samples_per_period`` a revolution). Speed-dependent bearings and
seals of an N-DOF rotor follow the speed along the ramp: the model's record
carries its ``K(Ω), C(Ω)`` table and the kernels interpolate it at ``θ'(t)``
(:mod:`rotorrub.model.ndof_speed`, :mod:`rotorrub.model.ndof_field`); nothing is
re-done here, except that the model is first set to the ramp's top speed, so
that a table that stops below it is extended (``NDofRotor.replace``) rather than
clamped.

Per revolution ``k`` and contact ``c`` (the contact's observables,
:meth:`~rotorrub.model.interface.Model.observe`): ``speed`` (``θ'`` at the middle
of the revolution's time span), ``r_max``, ``r_min`` (of the displacement from
the stator centre), ``force_max`` (the largest normal force) and the motion
class of that revolution (:func:`rotorrub.analysis.motion.classify_motion`).

**Passage of the criticals.** A linear rotor driven through a critical at a
finite rate responds late: its peak lies beyond the critical on a run-up (below
it on a coast-down) and lower than the steady peak, the more so the faster the
ramp (Lewis 1932; the built-in's closed form in docs/transients.md).
:meth:`ModelRampResponse.passages` gives, per contact, the speeds of the peaks
of ``r_max`` against speed (``scipy.signal.find_peaks``, prominence at least
``prominence`` of the largest ``r_max``): where the ramp passed each critical.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analysis.motion import classify_motion
from ..model.interface import Model
from ..model.parameters import ParameterError, SimulationSettings, as_settings
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..solver.simulate import Response, prepare, run_point, sample_times
from ..vocabulary import Motion
from .runup import _MAX_SAMPLES, MAX_NATURAL_PERIODS, _integer

RPM = 30.0 / math.pi  # rad/s -> rpm


def ramp_speeds(model: Model, speed_from, speed_to, rate) -> tuple[float, float, float]:
    """``(Ω_from, Ω_to, |Ω̇|)`` in the model's units from what a user types (the one rate parser of a model ramp).

    ``"500 rpm"``, ``"52 rad/s"`` for the speeds and ``"100 rpm/s"``, ``"10 rad/s^2"`` for the rate are
    converted with the model's ``scales`` (``Ω T``, ``Ω̇ T²``; :func:`rotorrub.model.units.to_si`); a bare
    number is in model units. A model without scales takes numbers only. Speeds must be > 0 and differ,
    the rate > 0 (its sign follows the direction).
    """
    from ..model.ndof_units import SPEED, SPIN_RATE, to_si

    def value(name, text, dimension, power):
        if isinstance(text, bool):
            raise ParameterError(name, f"got {text!r}; allowed: {dimension.allowed()} or a number in model units")
        try:
            v = float(text)
        except (TypeError, ValueError):
            if model.scales is None:
                raise ParameterError(name, f"got {text!r}: the model has no SI scales; allowed: a number in model "
                                           "units") from None
            v = to_si(str(text), name, dimension) * model.scales.time_s ** power
        if not (math.isfinite(v) and v > 0.0):
            raise ParameterError(name, f"got {text!r}; allowed: a value > 0 ({dimension.allowed()}, or a number "
                                       "in model units)")
        return v

    a = value("from", speed_from, SPEED, 1)
    b = value("to", speed_to, SPEED, 1)
    r = value("rate", rate, SPIN_RATE, 2)
    if a == b:
        raise ParameterError("to", f"got {speed_to!r}, equal to --from; allowed: a different speed")
    return a, b, r


@dataclass
class ModelRampResponse:
    """A ramp of a model: samples and the per-revolution, per-contact summary (model units; module docstring).

    ``r_max``, ``r_min``, ``force_max`` and ``motion`` are ``(n_contacts, n_revolutions)``; ``status`` ``"ok"``
    or ``"failed: <reason>"`` (the revolutions completed before a failure are kept).
    """

    model: Model
    settings: SimulationSettings
    speed_from: float
    speed_to: float
    rate: float
    t: np.ndarray
    y: np.ndarray
    speed: np.ndarray
    r_max: np.ndarray
    r_min: np.ndarray
    force_max: np.ndarray
    motion: np.ndarray
    status: str
    lead_in: int
    elapsed_s: float
    contact_names: tuple = field(default=())
    criticals: tuple = field(default=())  # the linear 1× critical speeds in the ramp's range (critical_speeds)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def direction(self) -> str:
        return "run-up" if self.rate > 0 else "coast-down"

    def instantaneous_speed(self, t) -> np.ndarray:
        """``θ'(t) = Ω₀ + Ω̇t``."""
        return self.speed_from + self.rate * np.asarray(t, dtype=float)

    def whirl(self, contact: int = 0) -> np.ndarray:
        """The whirl ``x + iy`` at a contact (``+ω`` forward), the signal of the spectrogram."""
        stored = self.__dict__.get("_whirl")  # a ramp read from its store (rotorrub.transients.ramp_store)
        if stored is not None:
            return stored[contact]
        obs = self.model.observe(self.t, self.y)[contact]
        return obs.x + 1j * obs.y

    def passages(self, prominence: float = 0.5) -> list[dict[str, Any]]:
        """Per contact, where the ramp passed the criticals (model units; module docstring).

        ``peak``: the largest ``r_max`` and its speed; ``peaks``: the peaks of ``r_max`` against speed with a
        prominence of at least ``prominence`` times the largest (``scipy.signal.find_peaks``; the beats that
        follow a fast passage, free vibration at the natural frequency against the unbalance, are lower);
        ``critical``: the linear critical speed the peak follows on the ramp (the last of :attr:`criticals`
        passed before it), ``lag`` the peak's speed minus it (``> 0`` on a run-up past its critical);
        ``in_contact``: the peak's revolution touched the stator (then it is not a linear critical's passage).
        """
        from scipy.signal import find_peaks

        out = []
        for c in range(self.r_max.shape[0]):
            r = self.r_max[c]
            if r.size == 0:
                out.append({"peak": None, "peaks": [], "critical": None, "lag": None, "in_contact": None})
                continue
            k = int(np.argmax(r))
            padded = np.concatenate([[-np.inf], r, [-np.inf]])  # a peak at either end counts
            idx, _ = find_peaks(padded, prominence=prominence * float(r.max()))
            peak = float(self.speed[k])
            up = self.rate > 0
            passed = [w for w in self.criticals if (w <= peak if up else w >= peak)]
            critical = (max(passed) if up else min(passed)) if passed else None
            out.append({"peak": {"speed": peak, "r_max": float(r[k])},
                        "peaks": [{"speed": float(self.speed[i - 1]), "r_max": float(r[i - 1])} for i in sorted(idx)],
                        "critical": critical, "lag": None if critical is None else peak - critical,
                        "in_contact": bool(self.force_max[c, k] > 0.0)})
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (model units; :func:`si_report` adds the SI)."""
        passages = self.passages()
        return {
            "model": self.model.describe(),
            "direction": self.direction,
            "speed_from": self.speed_from,
            "speed_to": self.speed_to,
            "rate": self.rate,
            "status": self.status,
            "lead_in": self.lead_in,
            "speed": [float(v) for v in self.speed],
            "contacts": [{"name": name,
                          "r_max": [float(v) for v in self.r_max[c]],
                          "r_min": [float(v) for v in self.r_min[c]],
                          "force_max": [float(v) for v in self.force_max[c]],
                          "motion": [Motion(int(m)).label for m in self.motion[c]],
                          "clearance": float(self.model.contacts[c].clearance),
                          "passage": passages[c]}
                         for c, name in enumerate(self.contact_names)],
            "criticals": list(self.criticals),
        }


def revolution_summary(model: Model, settings: SimulationSettings, t: np.ndarray, y: np.ndarray):
    """``(speed, r_max, r_min, force_max, motion)`` per revolution (and per contact) of samples ``t``, ``y``."""
    spp = settings.samples_per_period
    n_rev = t.shape[0] // spp
    n_c = len(model.contacts)
    speed = np.empty(n_rev)
    r_max, r_min, force_max = (np.empty((n_c, n_rev)) for _ in range(3))
    motion = np.empty((n_c, n_rev), dtype=np.int8)
    observed = model.observe(t, y) if n_rev else []
    for k in range(n_rev):
        # the revolution's samples, with the last sample of the previous one as its start
        a, b = max(0, k * spp - 1), (k + 1) * spp
        window = Response(None, settings, t[a:b], y[a:b], "ok", 0, 0, 0, 0.0, model=model)
        window.__dict__["_contacts"] = [type(o)(*(np.asarray(v)[a:b] for v in (o.x, o.y, o.vx, o.vy, o.normal_force,
                                                                                 o.slip_speed))) for o in observed]
        speed[k] = model.speed + model.speed_rate * 0.5 * (t[a] + t[b - 1])
        for c, obs in enumerate(window.__dict__["_contacts"]):
            r = obs.r
            r_max[c, k], r_min[c, k] = r.max(), r.min()
            force_max[c, k] = obs.normal_force.max()
            motion[c, k] = int(Motion.from_label(classify_motion(window, contact=c)["motion"]))
    return speed, r_max, r_min, force_max, motion


def model_ramp(model: Model, speed_from: float, speed_to: float, rate: float,
               settings: SimulationSettings | None = None, lead_in: int = 200, x0=None) -> ModelRampResponse:
    """Run ``model`` from ``speed_from`` to ``speed_to`` at ``|Ω̇| = rate`` (model units; module docstring).

    ``settings``: tolerances, ``samples_per_period`` (per revolution), ``max_steps``; its ``periods``/``keep``
    are not used. ``lead_in`` constant-speed periods at ``speed_from`` from ``x0`` (default ``model.x0()``)
    precede the ramp (0: none).
    """
    for name, v in (("from", speed_from), ("to", speed_to), ("rate", rate)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not (math.isfinite(v) and v > 0):
            raise ParameterError(name, f"got {v!r}; allowed: a finite number > 0 (model units)")
    a, b, rate = float(speed_from), float(speed_to), float(rate)
    if a == b:
        raise ParameterError("to", f"got {speed_to!r}, equal to --from; allowed: a different speed")
    lead_in = _integer("lead_in", lead_in)
    settings = SimulationSettings() if settings is None else as_settings(settings)
    signed = rate if b > a else -rate
    _check_duration(a, b, rate, lead_in)
    start = time.perf_counter()
    y0 = np.array(model.x0() if x0 is None else x0, dtype=np.float64)
    if y0.shape != (model.n_states,):
        raise ParameterError("x0", f"got {y0.shape} entries; allowed: {model.n_states} ({', '.join(model.state_names)})")
    if "speed_rate" not in model.parameters():
        raise ParameterError("model", f"{model.name!r} has no speed_rate among its values "
                                      f"({', '.join(model.parameters())}): it does not model a speed ramp; allowed: a "
                                      "model whose values include speed_rate (N-DOF rotors, the built-in)")
    # the model at the ramp's top speed first: an N-DOF rotor whose bearings follow the speed extends its K(Ω), C(Ω)
    # table there when the table stops below it (once, with ROSS's warning), instead of clamping along the ramp
    model = model.replace(speed=max(a, b)).replace(speed=a)
    ramped = prepare(model.replace(speed=a, speed_rate=signed))
    if lead_in > 0:
        lead = run_point(model.replace(speed=a, speed_rate=0.0),
                         settings.replace(periods=lead_in, keep=1, samples_per_period=1), y0)
        if not lead.ok:
            return _failed(ramped, settings, a, b, signed, lead.status, lead_in, start)
        y0 = lead.final_state
    # revolutions until the speed reaches speed_to: θ_end = (b² − a²) / (2 Ω̇)
    n_rev = int(math.floor((b * b - a * a) / (2.0 * signed) / (2.0 * math.pi)))
    if n_rev < 1:
        raise ParameterError("rate", f"got {rate!r}: the ramp lasts less than one revolution; allowed: a smaller rate")
    spp = settings.samples_per_period
    if n_rev * spp > _MAX_SAMPLES or n_rev * spp * model.n_states > 8 * _MAX_SAMPLES:
        raise ParameterError("rate", f"got {rate!r}: {n_rev} revolutions at {spp} samples each are too many samples "
                                     f"(at most {_MAX_SAMPLES:,}); allowed: a larger rate, a shorter range or fewer "
                                     "samples per period")
    times = sample_times(ramped, 1, n_rev * spp, spp)
    out = np.zeros((times.shape[0], model.n_states))
    stats = np.zeros(3, dtype=np.int64)
    status, t_end, _ = integrate(ramped.rhs, 0.0, y0, times, ramped.pack(), settings.rtol, settings.atol, 0.0,
                                 settings.max_steps, out, stats)
    text = "ok" if status == STATUS_OK else f"failed: {STATUS_MESSAGES[status]}"
    done = times.shape[0] if status == STATUS_OK else int(np.searchsorted(times, t_end, side="right"))
    done = (done // spp) * spp
    t, y = times[:done], out[:done]
    speed, r_max, r_min, force_max, motion = revolution_summary(ramped, settings, t, y)
    return ModelRampResponse(ramped, settings, a, b, signed, t, y, speed, r_max, r_min, force_max, motion, text,
                             int(lead_in), time.perf_counter() - start, tuple(c.name for c in ramped.contacts),
                             critical_speeds(model, min(a, b), max(a, b)))


def critical_speeds(model: Model, low: float, high: float, n: int = 201) -> tuple[float, ...]:
    """The linear 1× critical speeds in ``[low, high]`` (model units): the speeds where a damped natural frequency
    of ``A(Ω)`` (:meth:`~rotorrub.model.interface.Model.linear_state_matrix`, the bearings at ``Ω``) equals ``Ω``.

    ``g_j(Ω) = ω_j(Ω) − Ω`` with ``ω_j`` the ``j``-th smallest positive imaginary part of the eigenvalues; a change
    of sign of ``g_j`` between two of ``n`` even speeds is refined by bisection (to 1e-10 relative). A model
    without ``linear_state_matrix`` has none.
    """
    def frequencies(w):
        ev = np.linalg.eigvals(model.linear_state_matrix(w))
        return np.sort(ev.imag[ev.imag > 1e-12])

    try:
        grid = np.linspace(low, high, n)
        table = [frequencies(w) for w in grid]
    except NotImplementedError:
        return ()
    found = []
    for i in range(n - 1):
        f0, f1 = table[i], table[i + 1]
        for j in range(min(f0.size, f1.size)):
            g0, g1 = f0[j] - grid[i], f1[j] - grid[i + 1]
            if g0 > 0.0 >= g1 or g0 <= 0.0 < g1:
                a, b = grid[i], grid[i + 1]
                for _ in range(60):
                    mid = 0.5 * (a + b)
                    fm = frequencies(mid)
                    gm = (fm[j] if j < fm.size else np.inf) - mid
                    if (gm > 0.0) == (g0 > 0.0):
                        a = mid
                    else:
                        b = mid
                    if b - a <= 1e-10 * b:
                        break
                found.append(float(0.5 * (a + b)))
    return tuple(sorted(found))


def _failed(model, settings, a, b, signed, status, lead_in, start) -> ModelRampResponse:
    n_c = len(model.contacts)
    empty = np.zeros((n_c, 0))
    return ModelRampResponse(model, settings, a, b, signed, np.zeros(0), np.zeros((0, model.n_states)), np.zeros(0),
                             empty, empty.copy(), empty.copy(), np.zeros((n_c, 0), dtype=np.int8), status, lead_in,
                             time.perf_counter() - start, tuple(c.name for c in model.contacts))


def _check_duration(a: float, b: float, rate: float, lead_in: int) -> None:
    """Refuse, before any work, a lead-in or a ramp longer than the bound on one run (model time units / 2π)."""
    if lead_in / a > MAX_NATURAL_PERIODS:
        raise ParameterError("from", f"got {a!r}: the lead-in of {lead_in} periods at that speed is too long; "
                                     "allowed: a higher speed or a shorter --lead-in")
    ramp_periods = abs(b - a) / rate / (2.0 * math.pi)
    if ramp_periods > MAX_NATURAL_PERIODS:
        raise ParameterError("rate", f"got {rate!r}: the ramp lasts {ramp_periods:.3g} time units / 2π; allowed: a "
                                     f"rate >= {abs(b - a) / (2 * math.pi * MAX_NATURAL_PERIODS):.3g} (model units) "
                                     "for that speed range")


def si_report(response: ModelRampResponse) -> dict[str, Any] | None:
    """The ramp in rpm, rpm/s, µm and N where the model has SI scales (``None`` without)."""
    sc = response.model.scales
    if sc is None:
        return None
    to_rpm = RPM / sc.time_s
    um = sc.length_m * 1e6

    def passage(p):
        return {"peak_rpm": p["peak"] and p["peak"]["speed"] * to_rpm, "peak_um": p["peak"] and p["peak"]["r_max"] * um,
                "peaks": [{"speed_rpm": q["speed"] * to_rpm, "r_max_um": q["r_max"] * um} for q in p["peaks"]],
                "critical_rpm": None if p["critical"] is None else p["critical"] * to_rpm,
                "lag_rpm": None if p["lag"] is None else p["lag"] * to_rpm, "in_contact": p["in_contact"]}

    passages = response.passages()
    return {
        "speed_from_rpm": response.speed_from * to_rpm,
        "speed_to_rpm": response.speed_to * to_rpm,
        "rate_rpm_s": response.rate * to_rpm / sc.time_s,
        "speed_rpm": [float(v) * to_rpm for v in response.speed],
        "contacts": [{"name": name,
                      "r_max_um": [float(v) * sc.length_m * 1e6 for v in response.r_max[c]],
                      "r_min_um": [float(v) * sc.length_m * 1e6 for v in response.r_min[c]],
                      "force_max_N": [float(v) * sc.force_N for v in response.force_max[c]],
                      "clearance_um": float(response.model.contacts[c].clearance) * sc.length_m * 1e6,
                      "passage": passage(passages[c])}
                     for c, name in enumerate(response.contact_names)],
        "criticals_rpm": [w * to_rpm for w in response.criticals],
    }


__all__ = ["ModelRampResponse", "critical_speeds", "model_ramp", "ramp_speeds", "revolution_summary", "si_report"]
