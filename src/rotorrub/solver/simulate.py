"""One operating point: integrate a rotor model and keep the sampled window.

:func:`simulate` runs a model (:class:`rotorrub.model.interface.Model`; by
default the overhung rotor of :mod:`rotorrub.model.field`) with the integrator
of :mod:`rotorrub.solver.integrator` for ``periods`` forcing periods from ``x0`` and
keeps the last ``keep`` periods sampled ``samples_per_period`` times a period.
Samples sit at equal increments of the spin angle, ``θ(τ_k) = 2π k / n_s``;
at constant speed that is ``τ_k = (k / n_s)·2π/Ω̂``, so every ``n_s``-th
sample lies exactly on the stroboscopic Poincaré section ``τ = k·2π/Ω̂``
(docs/model.md §2) and is landed on by the integrator, not interpolated.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..model.interface import ContactObservables, Model
from ..model.overhung import OverhungRotor, as_model
from ..model.parameters import (ParameterError, RotorParameters, SimulationSettings,
                                as_parameters, as_settings, split_options)


def sample_times(params: RotorParameters | Model, first: int, count: int, per_period: int) -> np.ndarray:
    """Times ``τ_k`` with ``θ(τ_k) = 2π k / per_period`` for ``k = first … first+count−1``.

    Constant speed: ``τ_k = (k / per_period)·T`` with ``T = 2π/Ω̂``, which is
    exactly ``n·T`` on section samples. Speed ramp ``θ = Ω̂τ + Ω̇τ²/2``: the root
    ``τ = 2θ / (Ω̂ + sqrt(Ω̂² + 2Ω̇θ))`` (stable for either sign of Ω̇).
    """
    k = np.arange(first, first + count, dtype=np.float64)
    if params.speed_rate == 0.0:
        return (k / per_period) * params.forcing_period
    phase = 2.0 * math.pi * k / per_period
    disc = params.speed**2 + 2.0 * params.speed_rate * phase
    if np.any(disc <= 0.0):
        raise ParameterError(
            "speed_rate",
            f"got {params.speed_rate!r}: the spin speed would reach zero before the last period; "
            "allowed: a rate that keeps speed + speed_rate*tau > 0 over the run",
        )
    return 2.0 * phase / (params.speed + np.sqrt(disc))


@dataclass
class Response:
    """The kept window of one run and how the integration went.

    ``t`` (n,) and ``y`` (n, n_states) are the samples of the model's state
    (the overhung rotor's ``(φx, φy, φx', φy')``); ``poincare`` (keep, n_states)
    the states on the stroboscopic section, ``poincare_t`` their times.
    ``status`` is ``"ok"`` or ``"failed: <reason>"``. ``model`` is the model
    run; ``params`` its :class:`RotorParameters` for the overhung rotor, else
    ``None``. :meth:`contacts` gives the observables per contact; ``r``,
    ``r_min``, ``r_max`` and ``contact_fraction`` are those of the first contact.
    """

    params: RotorParameters | None
    settings: SimulationSettings
    t: np.ndarray
    y: np.ndarray
    status: str
    steps: int
    rejected: int
    evaluations: int
    elapsed_s: float
    model: Model | None = None

    def __post_init__(self):
        if self.model is None and self.params is not None:
            self.model = OverhungRotor(self.params)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def samples_per_period(self) -> int:
        return self.settings.samples_per_period

    @property
    def poincare(self) -> np.ndarray:
        n = self.samples_per_period
        return self.y[n - 1 :: n]

    @property
    def poincare_t(self) -> np.ndarray:
        n = self.samples_per_period
        return self.t[n - 1 :: n]

    def contacts(self) -> list[ContactObservables]:
        """Per contact of the model, its observables at the kept samples (computed once)."""
        cached = self.__dict__.get("_contacts")
        if cached is None:
            cached = self.model.observe(self.t, self.y)
            self.__dict__["_contacts"] = cached
        return cached

    @property
    def r(self) -> np.ndarray:
        """Radial displacement at the first contact (overhung: of the disc centre, ``sqrt(φx² + φy²)``, contact at r = 1; computed once)."""
        cached = self.__dict__.get("_r")
        if cached is None:
            if isinstance(self.model, OverhungRotor):
                cached = np.hypot(self.y[:, 0], self.y[:, 1])
            else:
                cached = self.contacts()[0].r
            self.__dict__["_r"] = cached
        return cached

    @property
    def clearance(self) -> float:
        """Clearance of the first contact (1 for the overhung rotor)."""
        return float(self.model.contacts[0].clearance)

    @property
    def r_max(self) -> float:
        return float(np.max(self.r)) if self.ok else float("nan")

    @property
    def r_min(self) -> float:
        return float(np.min(self.r)) if self.ok else float("nan")

    @property
    def contact_fraction(self) -> float:
        """Share of kept samples in contact at the first contact (``r >`` its clearance)."""
        return float(np.mean(self.r > self.clearance)) if self.ok else float("nan")

    @property
    def final_state(self) -> np.ndarray:
        return self.y[-1].copy()

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of the command line (``rotorrub run --json``); a model other than the overhung adds ``"model"``."""
        if not isinstance(self.model, OverhungRotor):
            return {
                "model": self.model.describe(),
                "settings": self.settings.to_dict(),
                "speed": self.model.speed,
                "r_max": _finite_or_none(self.r_max),
                "r_min": _finite_or_none(self.r_min),
                "contact_fraction": _finite_or_none(self.contact_fraction),
                "poincare": self.poincare.tolist() if self.ok else [],
                "status": self.status,
                "stats": {"steps": self.steps, "rejected": self.rejected, "evaluations": self.evaluations,
                          "elapsed_s": self.elapsed_s},
            }
        return {
            "params": self.params.to_dict(),
            "settings": self.settings.to_dict(),
            "speed": self.params.speed,
            "r_max": _finite_or_none(self.r_max),
            "r_min": _finite_or_none(self.r_min),
            "contact_fraction": _finite_or_none(self.contact_fraction),
            "poincare": self.poincare.tolist() if self.ok else [],
            "status": self.status,
            "stats": {
                "steps": self.steps,
                "rejected": self.rejected,
                "evaluations": self.evaluations,
                "elapsed_s": self.elapsed_s,
            },
        }


def _finite_or_none(v: float):
    return v if math.isfinite(v) else None


def simulate(
    params: RotorParameters | None = None,
    settings: SimulationSettings | None = None,
    *,
    model: Model | None = None,
    **options: Any,
) -> Response:
    """Simulate one operating point and return its kept window.

    Either pass ``params`` / ``settings`` objects, or keyword options by the
    field names of :class:`RotorParameters` and :class:`SimulationSettings`
    (they override the objects' fields). ``model`` runs any
    :class:`~rotorrub.model.interface.Model` instead; keyword options are then
    its values (:meth:`~rotorrub.model.interface.Model.parameters`) and the
    settings, and ``x0`` has the model's ``n_states`` entries::

        >>> from rotorrub import simulate
        >>> res = simulate(speed=3.0, e=0.494, periods=200, keep=50)
        >>> round(res.r_max, 3)   # no contact at Ω = 3.0 (docs/model.md §4)
        0.615
    """
    if model is not None:
        if params is not None:
            raise ParameterError("params", "given with model; allowed: one of them (a model carries its values)")
        model = as_model(model)
        values = {k: v for k, v in options.items() if k not in _SETTING_NAMES}
        settings_opts = {k: v for k, v in options.items() if k in _SETTING_NAMES and k != "x0"}
        x0 = options.get("x0")
        model = model.replace(**values) if values else model
        if settings is not None:
            settings = as_settings(settings)
        settings = SimulationSettings(**settings_opts) if settings is None else settings.replace(**settings_opts)
        return run_point(model, settings, None if x0 is None else model.parse_state(x0))
    model_opts, settings_opts = split_options(options)
    if params is not None:
        params = as_parameters(params)
    if settings is not None:
        settings = as_settings(settings)
    if params is None:
        if "speed" not in model_opts:
            raise ParameterError("speed", "required; allowed: a finite number > 0")
        params = RotorParameters(**model_opts)
    elif model_opts:
        params = params.replace(**model_opts)
    settings = SimulationSettings(**settings_opts) if settings is None else settings.replace(**settings_opts)
    return run_point(params, settings)


_PREPARED: set = set()


def prepare(model: Model) -> Model:
    """Make ``model``'s kernels ready for the solver, once, before anything integrates them; returns ``model``.

    * registers the piecewise fields it declares (:attr:`~rotorrub.model.interface.Model.piecewise`);
    * gives ``rhs``, ``jacobian`` and ``tangent_rhs`` fixed identities
      (:func:`~rotorrub.solver.registry.cacheable`): the compiled
      :func:`~rotorrub.solver.driver.integrate` for them is cached under keys
      that a new process finds again, instead of keys that name a function of
      a process that has ended (Numba cannot read those back: "underlying
      object has vanished"). A tangent system made by
      :func:`~rotorrub.model.interface.tangent_system` (a closure) gets an
      identity from those of its ``rhs`` and ``jacobian``, its size and the
      source of the interface.
    """
    key = (model.rhs, model.jacobian, model.tangent_rhs)
    if key in _PREPARED:
        return model
    from .compat import fixed_uuid, set_fixed_uuid
    from .registry import _identity_digest, cacheable, is_piecewise, register_piecewise

    for rhs, branch_rhs, switching in model.piecewise:
        if not is_piecewise(rhs):
            register_piecewise(rhs, branch_rhs, switching)
    cacheable(model.rhs)
    cacheable(model.jacobian)
    parts = getattr(model.tangent_rhs, "rotorrub_parts", None)
    if parts is None:
        cacheable(model.tangent_rhs)
    elif fixed_uuid(model.tangent_rhs) is None:
        rhs, jacobian, n = parts
        cacheable(rhs)
        cacheable(jacobian)
        set_fixed_uuid(model.tangent_rhs, f"rotorrub.model.interface.tangent_system[{fixed_uuid(rhs)}|"
                       f"{fixed_uuid(jacobian)}|{n}]@{_identity_digest('rotorrub.model.interface')}")
    _PREPARED.add(key)
    return model


_SETTING_NAMES = frozenset([*SimulationSettings.__dataclass_fields__]) - {"keep_given"}


def initial_state(model: Model, settings: SimulationSettings, x0=None) -> np.ndarray:
    """The start of a run: ``x0`` if given, else ``settings.x0`` for the overhung rotor, else ``model.x0()``."""
    if x0 is not None:
        return np.array(x0, dtype=np.float64)
    if isinstance(model, OverhungRotor):
        return np.array(settings.x0, dtype=np.float64)
    return np.array(model.x0(), dtype=np.float64)


def run_point(params: RotorParameters | Model, settings: SimulationSettings, x0=None) -> Response:
    """Integrate validated inputs (the shared core of :func:`simulate` and the sweeps).

    ``params``: a :class:`~rotorrub.model.interface.Model`, or the
    :class:`RotorParameters` of the overhung rotor.
    """
    model = prepare(as_model(params))
    speed = model.speed
    if speed is None or not math.isfinite(float(speed)) or float(speed) <= 0.0:
        raise ParameterError("speed", f"got {speed!r}; allowed: a finite number > 0 (the model's spin speed: "
                             "--speed, or speed in the model file)")
    spp = settings.samples_per_period
    first = (settings.periods - settings.keep) * spp + 1
    count = settings.keep * spp
    t_samples = sample_times(model, first, count, spp)
    y0 = initial_state(model, settings, x0)
    if y0.shape != (model.n_states,):
        raise ParameterError("x0", f"got {y0.shape[0] if y0.ndim == 1 else y0.shape} entries; allowed: "
                             f"{model.n_states} ({', '.join(model.state_names)})")
    out = np.zeros((count, model.n_states))
    stats = np.zeros(3, dtype=np.int64)
    p = model.pack()
    start = time.perf_counter()
    status, _, _ = integrate(
        model.rhs, 0.0, y0, t_samples, p, settings.rtol, settings.atol, 0.0, settings.max_steps, out, stats
    )
    elapsed = time.perf_counter() - start
    text = "ok" if status == STATUS_OK else f"failed: {STATUS_MESSAGES[status]}"
    return Response(
        params=model.params if isinstance(model, OverhungRotor) else None,
        settings=settings,
        t=t_samples,
        y=out,
        status=text,
        steps=int(stats[0]),
        rejected=int(stats[1]),
        evaluations=int(stats[2]),
        elapsed_s=elapsed,
        model=model,
    )


__all__ = ["Response", "initial_state", "prepare", "simulate", "run_point", "sample_times", "split_options"]
