"""Period-N orbits of the stroboscopic map in the fixed frame (docs/continuation.md §4.6).

Where the model is not rotation invariant (gravity ĝ ≠ 0) there is no
rotating frame in which it is autonomous; its steady states are then fixed
points of the N-th iterate of the stroboscopic map ``P`` (the flow of the
fixed-frame model, docs/model.md §2, over one forcing period ``2π/Ω`` from
``θ = 0``):

    P^N(y0) − y0 = 0.

No phase condition is needed (the forcing fixes the phase). The Jacobian is
``M − I`` with ``M`` the monodromy matrix over ``N·2π/Ω`` from the model's own
tangent system (:func:`rotorrub.model.field.rub_tangent_rhs`, integrated region
by region); ``∂/∂λ`` is a central difference. The multipliers are the
eigenvalues of ``M`` (no trivial one: the system is forced), the exponents
``ln|ρ|/(N·2π/Ω)``. A synchronous whirl is a period-1 fixed point. Events:
``fold``, ``period_doubling``, ``neimark_sacker``, ``grazing`` as for the
rotating-frame orbits (:mod:`.orbits`); for models also ``contact`` (r_max
reaches the clearance) and ``nonsmooth`` (a stability change at a contact or
grazing point: :func:`rotorrub.continuation.branch.name_special_points`).

**Any model** (:class:`ModelLens`, :class:`ModelStroboscopicMap`): the same
map of a :class:`~rotorrub.model.interface.Model` with ``n`` states, through
its ``rhs`` and its ``tangent_rhs`` (``n + n² + 1`` states on
``tangent_pack()``); the geometry (radii, whirl) is that of its first
contact (:meth:`~rotorrub.model.interface.Model.observe` on the orbit's
samples, 64 a period), grazing where ``r_min`` reaches its clearance.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.field import rub_rhs, rub_tangent_rhs
from ..model.parameters import P_SPEED, SimulationSettings
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from .branch import Branch, BranchPoint, SpecialPoint, name_special_points
from .newton import newton
from .orbits import ORBIT_SETTINGS, OrbitFailure, motion_of, multiplier_event_confirmed
from .palc import ContinuationProblem, ContinuationSettings, continue_problem
from .problem import ParameterLens

RTOL, ATOL = 1e-11, 1e-13
MAX_STEPS = 5_000_000
SAMPLES_PER_PERIOD = 64
MAX_PERIOD = 16
#: relative step of the central-difference monodromy (models whose field jumps at contact onset)
FD_STEP = 1e-6


class StroboscopicMap:
    """``P^N`` and its monodromy for the packed parameters at λ, cached per ``(y0, λ)``."""

    def __init__(self, lens: ParameterLens, n: int):
        self.lens = lens
        self.n = n
        self._cache: dict = {}

    clearance = 1.0
    #: locate ``contact`` (r_max reaches the clearance) too: model branches (the built-in's stay as documented)
    contact_event = False

    def period(self, lam: float) -> float:
        return self.n * 2.0 * math.pi / float(self.lens.record(lam)[P_SPEED])

    def geometry(self, y0, lam) -> dict:
        return _geometry(y0, lam, self)

    def flow(self, y0, lam, tangent: bool = True):
        key = (np.asarray(y0, dtype=float).tobytes(), float(lam), tangent)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        p = self.lens.record(lam)
        if tangent:
            y = np.zeros(20)
            y[:4] = y0
            y[4::5] = 1.0
            rhs = rub_tangent_rhs
        else:
            y = np.array(y0, dtype=float)
            rhs = rub_rhs
        out = (np.full(4, np.nan), np.full((4, 4), np.nan))
        if np.all(np.isfinite(y)) and p[P_SPEED] > 0.0:
            buf = np.zeros((1, y.shape[0]))
            stats = np.zeros(3, dtype=np.int64)
            status, _, _ = integrate(rhs, 0.0, y, np.array([self.period(lam)]), p, RTOL, ATOL, 0.0, MAX_STEPS, buf, stats)
            if status == STATUS_OK:
                end = buf[0]
                out = (end[:4].copy(), end[4:20].reshape(4, 4).T if tangent else None)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = out
        return out


def _geometry(y0, lam, smap: StroboscopicMap) -> dict:
    p = smap.lens.record(lam)
    speed = float(p[P_SPEED])
    count = SAMPLES_PER_PERIOD * smap.n
    t = np.linspace(0.0, smap.period(lam), count + 1)
    out = np.zeros((count + 1, 4))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(rub_rhs, 0.0, np.asarray(y0, dtype=float), t, p, RTOL, ATOL, 0.0, MAX_STEPS, out, stats)
    if status != STATUS_OK:
        raise OrbitFailure(STATUS_MESSAGES[status])
    z = out[:-1, 1] - 1j * out[:-1, 0]
    r = np.abs(z)
    from .orbits import refined_radius

    turns = float(np.sum(np.angle(np.append(z[1:], z[0]) / z))) / (2.0 * math.pi)
    amp = np.abs(np.fft.fft(z))
    order = np.argsort(-amp, kind="stable")[:6]
    order = order[amp[order] > 1e-6 * amp[order[0]]]
    harmonics = np.fft.fftfreq(len(z), d=1.0 / len(z))[order]
    period = smap.period(lam)
    return {
        "r_min": refined_radius(out[:-1], t[1] - t[0], int(np.argmin(r)), -1),
        "r_max": refined_radius(out[:-1], t[1] - t[0], int(np.argmax(r)), +1),
        "whirl_speed": 2.0 * math.pi * round(turns) / period,
        "frequencies": tuple((2.0 * math.pi * harmonics / period).tolist()),
        "speed": speed,
    }


def map_problem(lens: ParameterLens, smap: StroboscopicMap) -> ContinuationProblem:
    """Fixed points of ``P^N`` as a continuation problem in ``lens.name``."""

    def residual(x, lam, mode):
        y, _ = smap.flow(x, lam, tangent=False)
        return y - x

    def jacobian(x, lam, mode):
        _, mono = smap.flow(x, lam)
        h = 1e-5 * (1.0 + abs(lam))
        plus, _ = smap.flow(x, lam + h, tangent=False)
        minus, _ = smap.flow(x, lam - h, tangent=False)
        return mono - np.eye(len(x)), (plus - minus) / (2.0 * h)

    def describe(x, lam, mode):
        _, mono = smap.flow(x, lam)
        if not np.all(np.isfinite(mono)):
            return {"ok": False}
        rho = np.linalg.eigvals(mono)
        rho = rho[np.argsort(-np.abs(rho), kind="stable")]
        info = {"ok": True, "multipliers": rho, "nontrivial": rho, "stable": bool(np.all(np.abs(rho) < 1.0)),
                "exponents": np.sort(np.log(np.abs(rho)) / smap.period(lam))[::-1], "T": smap.period(lam)}
        info.update(smap.geometry(x, lam))
        return info

    def tests(info, tangent):
        if not info.get("ok"):
            return {}
        rho = info["multipliers"]
        ns = 1.0 + 0.0j
        for i in range(len(rho)):
            for j in range(i + 1, len(rho)):
                ns *= rho[i] * rho[j] - 1.0
        return {"fold": float(tangent[-1]), "period_doubling": float(np.prod(rho + 1.0).real),
                "neimark_sacker": float(ns.real), "grazing": info["r_min"] - smap.clearance,
                **({"contact": info["r_max"] - smap.clearance} if smap.contact_event else {})}

    def confirm(name, info):
        return multiplier_event_confirmed(name, info.get("multipliers", np.array([])))

    def valid(info):
        return (bool(info.get("ok")), "the map's integration failed")

    return ContinuationProblem(residual=residual, jacobian=jacobian, parameter=lens.name, bounds=lens.bounds,
                               describe=describe, tests=tests, confirm=confirm, valid=valid, corrector_step_tol=1e-6)


def map_branch(lens: ParameterLens, to, max_points, x0, settings, simulation, direction, start: str) -> Branch:
    """The branch of the period-N fixed point that a run of ``lens.params`` from ``x0`` lands on."""
    from ..analysis.motion import periodicity_tolerance, return_distances
    from ..solver.simulate import run_point

    settings = settings or ORBIT_SETTINGS
    settings = ContinuationSettings(**{**settings.__dict__, "max_points": max_points})
    branch = Branch(parameter=lens.name, kind="periodic_orbit", params=lens.params)
    sim = simulation or SimulationSettings()
    res = run_point(lens.params, sim, x0)
    if not res.ok:
        branch.status, branch.reason = "failed", f"the run from x0 failed: {res.status}"
        return branch
    d = return_distances(res.poincare, MAX_PERIOD)
    tol = periodicity_tolerance(sim.rtol)
    periodic = np.nonzero(d <= max(tol, 1e-3))[0]
    if len(periodic) == 0:
        branch.status, branch.reason = "failed", (
            f"the run is not period-N for N <= {MAX_PERIOD} (quasi-periodic or chaotic): "
            "the stroboscopic map has no fixed point to continue")
        return branch
    n = 1 if start == "synchronous" and periodic[0] == 0 else int(periodic[0]) + 1
    smap = (ModelStroboscopicMap if isinstance(lens, ModelLens) else StroboscopicMap)(lens, n)
    problem = map_problem(lens, smap)
    lam = lens.value
    guess = res.poincare[-1]
    result = newton(lambda y: problem.residual(y, lam, 0), lambda y: problem.jacobian(y, lam, 0)[0], guess,
                    tol=settings.tol, step_tol=1e-8, max_iter=20)
    branch.newton = {"converged": result.converged, "iterations": result.iterations,
                     "residual": result.residual, "reason": result.reason, "N": n}
    if not result.converged:
        branch.status, branch.reason = "failed", f"no period-{n} point of the stroboscopic map: Newton: {result.reason}"
        return branch
    run = continue_problem(problem, result.x, lam, direction, settings, stop_at=to)
    branch.points = [_point(raw, smap.clearance) for raw in run.points if raw.info.get("ok")]
    branch.special = [_special(ev) for ev in run.events if ev.point.info.get("ok")]
    branch.status, branch.reason = run.status, run.reason
    if smap.contact_event:
        branch.special = name_special_points(branch, smap.clearance)
    return branch


def _point(raw, clearance: float = 1.0) -> BranchPoint:
    info = raw.info
    return BranchPoint(
        value=raw.lam, state=tuple(float(v) for v in raw.x), r_min=info["r_min"], r_max=info["r_max"],
        stable=info["stable"], exponents=tuple(float(v) for v in info["exponents"]), period=info["T"],
        motion=motion_of(info["r_min"] / clearance, info["r_max"] / clearance, info["whirl_speed"]),
        whirl_speed=info["whirl_speed"],
        frequencies=info["frequencies"], multipliers=tuple(complex(v) for v in info["multipliers"]),
    )


def _special(event) -> SpecialPoint:
    raw = event.point
    return SpecialPoint(type=event.type, value=raw.lam, r_max=raw.info["r_max"], r_min=raw.info["r_min"],
                        state=tuple(float(v) for v in raw.x), period=raw.info["T"],
                        detail="of the stroboscopic map (fixed frame)")


# ---------------------------------------------------------------- any model


class ModelLens:
    """A model with one of its values (``name``) set to ``λ``: the records its kernels read."""

    def __init__(self, model, name: str):
        from ..model.parameters import ParameterError

        values = model.parameters()
        if name not in values:
            raise ParameterError("vary", f"got {name!r}; allowed: a value of model {model.name!r}: {', '.join(values)}")
        if model.speed_rate != 0.0:
            raise ParameterError("speed_rate", f"got {model.speed_rate!r}; allowed: 0 (a steady state needs a "
                                 "periodic forcing)")
        self.params = model
        self.name = name
        self.bounds = (1e-9, math.inf) if name == "speed" else (-math.inf, math.inf)

    @property
    def value(self) -> float:
        return float(self.params.parameters()[self.name])

    def at(self, lam: float):
        """The model at ``λ`` (validated: a ParameterError where the model refuses it)."""
        return self.params.replace(**{self.name: float(lam)})

    def record(self, lam: float) -> np.ndarray:
        return self.at(lam).pack()

    def step(self, lam: float) -> float:
        return 1e-7 * (1.0 + abs(lam))


class ModelStroboscopicMap(StroboscopicMap):
    """:class:`StroboscopicMap` of any model (module docstring)."""

    contact_event = True

    def __init__(self, lens: ModelLens, n: int):
        from ..solver.simulate import prepare

        super().__init__(lens, n)
        self.clearance = float(lens.params.contacts[0].clearance)
        #: the field jumps at contact onset (linear contact damping): the tangent system misses the saltation
        #: there, so the monodromy is the central difference of the map itself (docs/continuation.md §4.7)
        self.finite_difference = lens.params.tangent_caveat() is not None
        prepare(lens.params)

    def _difference_monodromy(self, y0, lam):
        """``∂P^N/∂y`` by central differences, step :data:`FD_STEP` · max(1, |y_j|): exact across contact onset."""
        y0 = np.asarray(y0, dtype=float)
        n = y0.shape[0]
        mono = np.full((n, n), np.nan)
        for j in range(n):
            h = FD_STEP * max(1.0, abs(y0[j]))
            step = np.zeros(n)
            step[j] = h
            plus, _ = self.flow(y0 + step, lam, tangent=False)
            minus, _ = self.flow(y0 - step, lam, tangent=False)
            mono[:, j] = (plus - minus) / (2.0 * h)
        return mono

    def period(self, lam: float) -> float:
        return self.n * 2.0 * math.pi / self.lens.at(lam).speed

    def flow(self, y0, lam, tangent: bool = True):
        from ..model.parameters import ParameterError

        key = (np.asarray(y0, dtype=float).tobytes(), float(lam), tangent)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        n = np.asarray(y0).shape[0]
        if tangent and self.finite_difference:
            end, _ = self.flow(y0, lam, tangent=False)
            out = (end, self._difference_monodromy(y0, lam) if np.all(np.isfinite(end)) else np.full((n, n), np.nan))
            self._cache[key] = out
            return out
        out = (np.full(n, np.nan), np.full((n, n), np.nan))
        try:
            model = self.lens.at(lam)
        except ParameterError:
            model = None
        if model is not None and np.all(np.isfinite(y0)):
            if tangent:
                y = np.zeros(n + n * n + 1)
                y[:n] = y0
                y[n:n + n * n:n + 1] = 1.0
                rhs, p = model.tangent_rhs, model.tangent_pack()
            else:
                y, rhs, p = np.array(y0, dtype=float), model.rhs, model.pack()
            buf = np.zeros((1, y.shape[0]))
            stats = np.zeros(3, dtype=np.int64)
            status, _, _ = integrate(rhs, 0.0, y, np.array([self.period(lam)]), p, RTOL, ATOL, 0.0, MAX_STEPS, buf,
                                     stats)
            if status == STATUS_OK:
                end = buf[0]
                out = (end[:n].copy(), end[n:n + n * n].reshape(n, n).T if tangent else None)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = out
        return out

    def geometry(self, y0, lam) -> dict:
        model = self.lens.at(lam)
        count = SAMPLES_PER_PERIOD * self.n
        period = self.period(lam)
        t = np.linspace(0.0, period, count + 1)
        out = np.zeros((count + 1, model.n_states))
        stats = np.zeros(3, dtype=np.int64)
        status, _, _ = integrate(model.rhs, 0.0, np.asarray(y0, dtype=float), t, model.pack(), RTOL, ATOL, 0.0,
                                 MAX_STEPS, out, stats)
        if status != STATUS_OK:
            raise OrbitFailure(STATUS_MESSAGES[status])
        obs = model.observe(t[:-1], out[:-1])[0]
        z = obs.x + 1j * obs.y
        r = np.abs(z)
        safe = np.where(z == 0, 1.0, z)
        turns = float(np.sum(np.angle(np.append(safe[1:], safe[0]) / safe))) / (2.0 * math.pi)
        amp = np.abs(np.fft.fft(z))
        order = np.argsort(-amp, kind="stable")[:6]
        order = order[amp[order] > 1e-6 * amp[order[0]]] if amp[order[0]] > 0 else order[:0]
        harmonics = np.fft.fftfreq(len(z), d=1.0 / len(z))[order]
        return {"r_min": float(r.min()), "r_max": float(r.max()),
                "whirl_speed": 2.0 * math.pi * round(turns) / period,
                "frequencies": tuple((2.0 * math.pi * harmonics / period).tolist()), "speed": model.speed}


def model_branch(model, vary: str = "speed", to: float | None = None, max_points: int = 200, x0=None,
                 simulation: SimulationSettings | None = None, direction: int | None = None,
                 settings: ContinuationSettings | None = None) -> Branch:
    """The branch of period-N points of the stroboscopic map of any model, from the orbit a run lands on.

    A run of ``model`` from ``x0`` (default ``model.x0()``) must settle on a
    period-N motion (N ≤ 16); its last Poincaré point is refined by Newton on
    ``P^N(y) = y`` and continued in the value ``vary`` towards ``to`` (or in
    ``direction``, +1 default) by pseudo-arclength. Stability from the
    multipliers of ``P^N``; fold, period doubling, Neimark–Sacker and grazing
    are located as for the built-in rotor.
    """
    from ..model.parameters import ParameterError

    lens = ModelLens(model, vary)
    if to is not None:
        to = float(to)
        if not math.isfinite(to) or to == lens.value:
            raise ParameterError("to", f"got {to!r}; allowed: a finite value of {vary} other than the start "
                                 f"{lens.value:g}")
        lens.at(to)  # the model must accept the end value
        direction = 1 if to > lens.value else -1
    direction = 1 if direction is None else int(np.sign(direction) or 1)
    x0 = None if x0 is None else model.parse_state(x0)
    branch = map_branch(lens, to, max_points, x0, settings, simulation, direction, "orbit")
    caveat = model.tangent_caveat()
    if caveat is not None:  # linear contact damping: the tangent system would miss the jump at contact onset
        branch.newton["monodromy"] = "central differences of the stroboscopic map"
        branch.reason += ("; monodromy by central differences of the map (linear contact damping jumps at contact "
                          "onset, where the tangent system has no saltation matrix)")
    return branch


__all__ = ["ModelLens", "ModelStroboscopicMap", "StroboscopicMap", "map_problem", "map_branch", "model_branch"]
