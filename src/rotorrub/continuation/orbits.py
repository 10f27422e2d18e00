"""Backward whirl: periodic orbits of the rotating frame by shooting, Floquet multipliers, branches (docs/continuation.md §4).

A whirl at a frequency other than the spin's is a periodic orbit of the
rotating-frame field :mod:`.frame` (quasi-periodic in the fixed frame). Its
initial point ``s0`` and period ``T`` solve (single shooting, with a phase
condition that fixes the point on the orbit)

    φ_T(s0) − s0 = 0,      f(s_ref) · (s0 − s_ref) = 0

where ``φ_T`` is the flow of the piecewise-smooth field (integrated with
:func:`rotorrub.solver.integrator.integrate` region by region, so that no step
straddles contact or a friction-band edge) and ``s_ref`` the previous point
of the branch. The Jacobian of the shooting equations is
``[[M − I, f(φ_T(s0))], [f(s_ref)ᵀ, 0]]`` with the monodromy matrix ``M``
from the variational equations (:func:`.frame.rotating_tangent_rhs`; the
contact force is continuous, so no saltation matrix, docs/model.md §4). The Floquet
multipliers are the eigenvalues of ``M``; one of them is the trivial 1 (the
field is autonomous); the exponents are ``ln|ρ|/T``. The orbit is stable when
the three others lie inside the unit circle. Events: ``fold`` (tangent),
``period_doubling`` (a multiplier crosses −1: ``∏(ρ + 1)`` changes sign),
``neimark_sacker`` (a complex pair crosses the unit circle:
``∏_{i<j}(ρ_i ρ_j − 1)`` changes sign and the pair is complex) and ``grazing``
(``r_min − 1`` changes sign).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import P_SPEED, SimulationSettings
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..vocabulary import Motion
from .branch import Branch, BranchPoint, SpecialPoint
from .frame import rotating_rhs, rotating_tangent_rhs, to_rotating
from .newton import newton
from .palc import ContinuationProblem, ContinuationSettings, continue_problem
from .problem import ParameterLens

RTOL, ATOL = 1e-11, 1e-13
MAX_STEPS = 2_000_000
MIN_SIZE = 1e-3  # an orbit smaller than this (max |W − ⟨W⟩|) has shrunk onto an equilibrium
N_SAMPLES = 64  # samples of one period for r_min, r_max, winding and harmonics
ORBIT_SETTINGS = ContinuationSettings(ds=0.02, ds_min=1e-6, ds_max=0.4, tol=1e-8, max_iter=8, locate_tol=1e-7, max_locate=40)


class OrbitFailure(RuntimeError):
    """An integration of the shooting problem failed (its status message)."""


class Shooting:
    """The flow and monodromy of the rotating-frame field, cached per ``(s0, T, λ)``."""

    def __init__(self, lens: ParameterLens):
        self.lens = lens
        self._cache: dict = {}
        self.ref = None
        self.fref = None
        self.integrations = 0
        self.last_jacobian = None

    def flow(self, s0, T, lam, tangent: bool = True):
        key = (np.asarray(s0, dtype=float).tobytes(), float(T), float(lam), tangent)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        p = self.lens.record(lam)
        if tangent:
            y0 = np.zeros(20)
            y0[:4] = s0
            y0[4::5] = 1.0  # Φ(0) = I, column-major in y[4:20]
            rhs = rotating_tangent_rhs
        else:
            y0 = np.array(s0, dtype=float)
            rhs = rotating_rhs
        if not (T > 0.0 and np.all(np.isfinite(y0))):
            out = (np.full(4, np.nan), np.full((4, 4), np.nan))
        else:
            buf = np.zeros((1, y0.shape[0]))
            stats = np.zeros(3, dtype=np.int64)
            status, _, _ = integrate(rhs, 0.0, y0, np.array([float(T)]), p, RTOL, ATOL, 0.0, MAX_STEPS, buf, stats)
            self.integrations += 1
            if status != STATUS_OK:
                out = (np.full(4, np.nan), np.full((4, 4), np.nan))
            else:
                end = buf[0]
                mono = end[4:20].reshape(4, 4).T if tangent else None
                out = (end[:4].copy(), mono)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = out
        return out


def multiplier_event_confirmed(name: str, rho: np.ndarray) -> bool:
    """Whether the multipliers ``rho`` at a located zero of a test function show event ``name``.

    The Neimark–Sacker test function ``Π (ρi ρj − 1)`` also vanishes for a real
    pair with product 1 (a neutral saddle), so a Neimark–Sacker point is kept
    only where a complex pair sits on the unit circle, and a period doubling
    only where a multiplier sits at −1 (both to 1e-3). Shared by the orbits and
    the stroboscopic map; other events need no confirmation.
    """
    if name == "neimark_sacker":
        return bool(np.any((np.abs(rho.imag) > 1e-6) & (np.abs(np.abs(rho) - 1.0) < 1e-3)))
    if name == "period_doubling":
        return bool(np.any(np.abs(rho + 1.0) < 1e-3))
    return True


def field_at(s, p) -> np.ndarray:
    out = np.empty(4)
    rotating_rhs(0.0, np.asarray(s, dtype=float), p, out)
    return out


def sample_orbit(s0, T, p, n: int = N_SAMPLES) -> np.ndarray:
    """``n + 1`` states of the orbit at ``τ = kT/n``, ``k = 0 … n``."""
    t = np.linspace(0.0, T, n + 1)
    out = np.zeros((n + 1, 4))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(rotating_rhs, 0.0, np.asarray(s0, dtype=float), t, p, RTOL, ATOL, 0.0, MAX_STEPS, out, stats)
    if status != STATUS_OK:
        raise OrbitFailure(STATUS_MESSAGES[status])
    return out


def _unit_roots(a: float, b: float, c: float) -> list[float]:
    """Real roots in [0, 1] of ``a s² + b s + c`` (a linear or constant polynomial when ``a = 0``)."""
    if a == 0.0:
        return [-c / b] if b != 0.0 and 0.0 <= -c / b <= 1.0 else []
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return []
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))  # no cancellation (Numerical Recipes §5.6)
    roots = [q / a] + ([c / q] if q != 0.0 else [])
    return [x for x in roots if 0.0 <= x <= 1.0]


def refined_radius(y: np.ndarray, h: float, k: int, kind: int) -> float:
    """The extremum (``kind`` +1: maximum, −1: minimum) of ``r`` next to sample ``k`` of one period of states ``y``
    (``n`` samples ``h`` apart, periodic).

    ``ρ = r²`` and ``ρ' = 2(x x' + y y')`` are known at the samples (the state
    holds the velocities), so on the interval where ``ρ'`` changes sign the
    cubic Hermite interpolant of ``ρ`` (error ``O(h⁴)``) is extremal where its
    derivative, a quadratic, vanishes.
    """
    n = len(y)
    rho = y[:, 0] ** 2 + y[:, 1] ** 2
    drho = 2.0 * (y[:, 0] * y[:, 2] + y[:, 1] * y[:, 3])
    best = rho[k]
    for i0 in ((k - 1) % n, k):
        i1 = (i0 + 1) % n
        f0, f1, g0, g1 = rho[i0], rho[i1], drho[i0] * h, drho[i1] * h
        if g0 * g1 > 0.0:
            continue
        # H(s) = f0 + g0 s + (3(f1 − f0) − 2 g0 − g1) s² + (2(f0 − f1) + g0 + g1) s³
        c2 = 3.0 * (f1 - f0) - 2.0 * g0 - g1
        c3 = 2.0 * (f0 - f1) + g0 + g1
        for x in _unit_roots(3.0 * c3, 2.0 * c2, g0):
            value = f0 + g0 * x + c2 * x * x + c3 * x * x * x
            if kind * (value - best) > 0.0:
                best = value
    return float(math.sqrt(max(best, 0.0)))


def orbit_geometry(s0, T, speed: float, p) -> dict:
    """r_min, r_max, winding, fixed-frame whirl speed and harmonics of an orbit (docs/continuation.md §4.3)."""
    y = sample_orbit(s0, T, p)
    w = y[:-1, 1] - 1j * y[:-1, 0]
    r = np.abs(w)
    h = T / (len(y) - 1)
    r_min = refined_radius(y[:-1], h, int(np.argmin(r)), -1)
    r_max = refined_radius(y[:-1], h, int(np.argmax(r)), +1)
    # winding number of W about the origin: the sum of the phase increments between samples
    turns = float(np.sum(np.angle(np.append(w[1:], w[0]) / w))) / (2.0 * math.pi)
    whirl = speed + 2.0 * math.pi * round(turns) / T
    amp = np.abs(np.fft.fft(w))
    order = np.argsort(-amp, kind="stable")[:6]
    order = order[amp[order] > 1e-6 * amp[order[0]]]
    harmonics = np.fft.fftfreq(len(w), d=1.0 / len(w))[order]
    freqs = tuple((speed + 2.0 * math.pi * harmonics / T).tolist())
    size = float(np.max(np.abs(w - w.mean())))
    return {"r_min": r_min, "r_max": r_max, "winding": int(round(turns)), "whirl_speed": whirl, "frequencies": freqs,
            "size": size}


def floquet(mono: np.ndarray, T: float) -> dict:
    """Multipliers (the trivial one last), exponents ``ln|ρ|/T`` largest first, stability."""
    rho = np.linalg.eigvals(mono)
    trivial = int(np.argmin(np.abs(rho - 1.0)))
    others = np.delete(rho, trivial)
    others = others[np.argsort(-np.abs(others), kind="stable")]
    exps = np.sort(np.log(np.abs(rho)) / T)[::-1]
    return {
        "multipliers": np.append(others, rho[trivial]),
        "nontrivial": others,
        "exponents": exps,
        "stable": bool(np.all(np.abs(others) < 1.0)),
    }


def orbit_problem(lens: ParameterLens, shooting: Shooting) -> ContinuationProblem:
    """Periodic orbits of the rotating frame as a continuation problem in ``lens.name`` (unknowns ``(s0, T)``)."""

    def residual(x, lam, mode):
        s_t, _ = shooting.flow(x[:4], x[4], lam, tangent=False)
        return np.append(s_t - x[:4], shooting.fref @ (x[:4] - shooting.ref))

    def jacobian(x, lam, mode):
        s_t, mono = shooting.flow(x[:4], x[4], lam)
        a = np.zeros((5, 5))
        a[:4, :4] = mono - np.eye(4)
        a[:4, 4] = field_at(s_t, lens.record(lam))
        a[4, :4] = shooting.fref
        h = 1e-5 * (1.0 + abs(lam))
        plus, _ = shooting.flow(x[:4], x[4], lam + h, tangent=False)
        minus, _ = shooting.flow(x[:4], x[4], lam - h, tangent=False)
        dl = np.append((plus - minus) / (2.0 * h), 0.0)  # central differences: O(h²) + integration error / h
        shooting.last_jacobian = (a, dl)
        return a, dl

    def corrector_jacobian(x, lam, mode):
        # the chord method: the Jacobian of the last point whose tangent was computed (its phase row
        # refreshed); the corrector's limit does not depend on it, and each iteration costs one plain run
        if shooting.last_jacobian is None:
            return jacobian(x, lam, mode)
        a, dl = shooting.last_jacobian
        a = a.copy()
        a[4, :4] = shooting.fref
        return a, dl

    def describe(x, lam, mode):
        p = lens.record(lam)
        _, mono = shooting.flow(x[:4], x[4], lam)
        if not np.all(np.isfinite(mono)):
            return {"ok": False}
        info = floquet(mono, x[4])
        info.update(orbit_geometry(x[:4], x[4], float(p[P_SPEED]), p))
        info["ok"] = True
        info["T"] = float(x[4])
        return info

    def tests(info, tangent):
        if not info.get("ok"):
            return {}
        rho = info["nontrivial"]
        pd = float(np.prod(rho + 1.0).real)
        ns = 1.0 + 0.0j
        for i in range(len(rho)):
            for j in range(i + 1, len(rho)):
                ns *= rho[i] * rho[j] - 1.0
        return {"fold": float(tangent[-1]), "period_doubling": pd, "neimark_sacker": float(ns.real),
                "grazing": info["r_min"] - 1.0}

    def confirm(name, info):
        return multiplier_event_confirmed(name, info.get("nontrivial", np.array([])))

    def valid(info):
        if not info.get("ok"):
            return False, "the orbit's integration failed"
        if info["size"] < MIN_SIZE:
            return False, (f"the orbit shrinks onto an equilibrium (size {info['size']:.2g} < {MIN_SIZE:g}: "
                           "a Hopf point, smooth or at contact; continue the equilibrium from here)")
        return True, ""

    def on_accept(x, lam):
        shooting.ref = np.array(x[:4], dtype=float)
        shooting.fref = field_at(shooting.ref, lens.record(lam))

    return ContinuationProblem(residual=residual, jacobian=jacobian, parameter=lens.name, bounds=lens.bounds,
                               describe=describe, tests=tests, confirm=confirm, on_accept=on_accept, valid=valid,
                               corrector_jacobian=corrector_jacobian, corrector_step_tol=1e-6)


def estimate_orbit(lens: ParameterLens, x0, simulation: SimulationSettings | None):
    """``(s0, T, why)`` from a run at the start value: its last state turned into the rotating frame, and the period.

    The period is ``2π/|ω|`` with ``ω`` the mean angular speed of ``W − ⟨W⟩``
    over 40 forcing periods of the rotating-frame flow; ``why`` is not empty when
    the run failed or landed on an equilibrium of the rotating frame.
    """
    from ..solver.simulate import run_point

    settings = simulation or SimulationSettings()
    params = lens.params
    res = run_point(params, settings, x0)
    if not res.ok:
        return None, None, f"the run from x0 failed: {res.status}"
    speed = params.speed
    s = to_rotating(res.t[-1], res.y[-1], speed)
    period = 2.0 * math.pi / speed
    t = np.linspace(0.0, 40.0 * period, 40 * 64 + 1)
    out = np.zeros((len(t), 4))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(rotating_rhs, 0.0, s, t, lens.record(lens.value), RTOL, ATOL, 0.0, MAX_STEPS, out, stats)
    if status != STATUS_OK:
        return None, None, f"the rotating-frame run failed: {STATUS_MESSAGES[status]}"
    w = out[:, 1] - 1j * out[:, 0]
    d = np.abs(w - w.mean())
    quarter = len(d) // 4
    first, last = float(np.max(d[:quarter])), float(np.max(d[-quarter:]))
    # a synchronous whirl, or a decaying transient towards one (the free vibration decays as e^{−ζτ})
    if last < 1e-3 * max(1.0, float(np.max(np.abs(w)))) or last < 0.9 * first:
        return None, None, ("the run landed on a synchronous whirl (an equilibrium of the rotating frame, or a "
                            "transient decaying towards one): use start 'synchronous'")
    d = w - w.mean()
    phase = np.unwrap(np.angle(d))
    omega = np.polyfit(t, phase, 1)[0]
    if abs(omega) < 1e-6:
        return None, None, "no whirl around the mean position in the rotating frame (no periodic orbit found)"
    return s, 2.0 * math.pi / abs(omega), ""


def find_orbit(lens: ParameterLens, shooting: Shooting, s0, T, settings: ContinuationSettings):
    """Newton on the shooting equations at the start value (phase condition at ``s0``)."""
    lam = lens.value
    shooting.ref = np.array(s0, dtype=float)
    shooting.fref = field_at(shooting.ref, lens.record(lam))
    problem = orbit_problem(lens, shooting)
    x = np.append(s0, T)
    return newton(lambda u: problem.residual(u, lam, 0), lambda u: problem.jacobian(u, lam, 0)[0], x,
                  tol=settings.tol, step_tol=1e-8, max_iter=20, max_step=0.5)


def orbit_branch(lens: ParameterLens, to, max_points, x0, settings, simulation, direction) -> Branch:
    """The branch of the periodic orbit a run from ``x0`` lands on (see :func:`rotorrub.continuation.continue_branch`)."""
    settings = settings or ORBIT_SETTINGS
    settings = ContinuationSettings(**{**settings.__dict__, "max_points": max_points})
    branch = Branch(parameter=lens.name, kind="periodic_orbit", params=lens.params)
    s0, T, why = estimate_orbit(lens, x0, simulation)
    if why:
        branch.status, branch.reason = "failed", why
        return branch
    shooting = Shooting(lens)
    result = find_orbit(lens, shooting, s0, T, settings)
    branch.newton = {"converged": result.converged, "iterations": result.iterations,
                     "residual": result.residual, "reason": result.reason}
    if not result.converged:
        branch.status, branch.reason = "failed", f"no periodic orbit at the start: Newton: {result.reason}"
        return branch
    problem = orbit_problem(lens, shooting)
    run = continue_problem(problem, result.x, lens.value, direction, settings, stop_at=to)
    branch.points = [_orbit_point(raw, lens) for raw in run.points if raw.info.get("ok")]
    branch.special = [_orbit_special(ev, lens) for ev in run.events if ev.point.info.get("ok")]
    branch.status, branch.reason = run.status, run.reason
    return branch


def continue_from_hopf(branch: Branch, special: SpecialPoint, to: float | None = None, max_points: int = 500,
                       amplitude: float = 0.02, settings: ContinuationSettings | None = None) -> Branch:
    """The periodic-orbit branch born at a Hopf point of an equilibrium branch (docs/continuation.md §4.4).

    With ``iω`` the critical eigenvalue at the Hopf point ``(s_H, λ_H)`` and
    ``v`` its eigenvector (``|v| = 1``), the first orbit is solved with λ free
    from ``s0 = s_H + a Re v``, ``T = 2π/ω``, under ``Im v · (s0 − s_H) = 0``
    (phase) and ``Re v · (s0 − s_H) = a |Re v|²`` (amplitude ``a``); the
    branch then goes on by PALC in the direction of growing amplitude
    (towards ``to`` only if that is the side the orbits are on).
    """
    from .equilibria import jacobian as eq_jacobian, region as eq_region
    from ..model.parameters import ParameterError

    if branch.kind != "equilibrium" or special.type != "hopf":
        raise ParameterError("special", f"got a {special.type!r} point of a {branch.kind} branch; allowed: a hopf point of an equilibrium branch")
    settings = settings or ORBIT_SETTINGS
    settings = ContinuationSettings(**{**settings.__dict__, "max_points": max_points})
    lens = ParameterLens(branch.params, branch.parameter)
    lam_h = special.value
    s_h = np.array(special.state)
    p = lens.record(lam_h)
    eig, vec = np.linalg.eig(eq_jacobian(s_h, p, eq_region(s_h, p)))
    k = int(np.argmin(np.abs(eig.real) + (eig.imag <= 1e-8) * 1e9))
    omega = float(eig[k].imag)
    v = vec[:, k] / np.linalg.norm(vec[:, k])
    vr, vi = v.real, v.imag
    out = Branch(parameter=lens.name, kind="periodic_orbit", params=lens.at(lam_h))
    shooting = Shooting(lens)
    shooting.ref = s_h + amplitude * vr
    shooting.fref = vi.copy()  # the phase row is Im v · (s0 − s_H) = 0 for the start
    target = amplitude * float(vr @ vr)

    def res(u):
        s_t, _ = shooting.flow(u[:4], u[4], u[5], tangent=False)
        return np.concatenate([s_t - u[:4], [vi @ (u[:4] - s_h), vr @ (u[:4] - s_h) - target]])

    def jac(u):
        s_t, mono = shooting.flow(u[:4], u[4], u[5])
        a = np.zeros((6, 6))
        a[:4, :4] = mono - np.eye(4)
        a[:4, 4] = field_at(s_t, lens.record(u[5]))
        h = 1e-5 * (1.0 + abs(u[5]))
        plus, _ = shooting.flow(u[:4], u[4], u[5] + h, tangent=False)
        minus, _ = shooting.flow(u[:4], u[4], u[5] - h, tangent=False)
        a[:4, 5] = (plus - minus) / (2.0 * h)
        a[4, :4] = vi
        a[5, :4] = vr
        return a

    start = newton(res, jac, np.concatenate([s_h + amplitude * vr, [2.0 * math.pi / omega, lam_h]]),
                   tol=settings.tol, step_tol=1e-8, max_iter=20)
    out.newton = {"converged": start.converged, "iterations": start.iterations, "residual": start.residual, "reason": start.reason}
    if not start.converged:
        out.status, out.reason = "failed", f"no periodic orbit near the Hopf point: Newton: {start.reason}"
        return out
    x0, lam0 = start.x[:5], float(start.x[5])
    shooting.ref = x0[:4].copy()
    shooting.fref = field_at(shooting.ref, lens.record(lam0))
    seed = np.concatenate([vr, [0.0, 0.0]])  # orient the first tangent towards growing amplitude
    run = continue_problem(orbit_problem(lens, shooting), x0, lam0, 1, settings, stop_at=to, seed=seed)
    out.points = [_orbit_point(raw, lens) for raw in run.points if raw.info.get("ok")]
    out.special = [_orbit_special(ev, lens) for ev in run.events if ev.point.info.get("ok")]
    out.status, out.reason = run.status, run.reason
    return out


def motion_of(r_min: float, r_max: float, whirl_speed: float) -> Motion:
    if r_max <= 1.0:
        return Motion.NO_CONTACT
    if r_min <= 1.0:
        return Motion.BOUNCING
    return Motion.FULL_RUB_FORWARD if whirl_speed > 0 else Motion.FULL_RUB_BACKWARD


def _orbit_point(raw, lens) -> BranchPoint:
    info = raw.info
    return BranchPoint(
        value=raw.lam,
        state=tuple(float(v) for v in raw.x[:4]),
        r_min=info["r_min"],
        r_max=info["r_max"],
        stable=info["stable"],
        exponents=tuple(float(v) for v in info["exponents"]),
        period=float(raw.x[4]),
        motion=motion_of(info["r_min"], info["r_max"], info["whirl_speed"]),
        whirl_speed=info["whirl_speed"],
        frequencies=info["frequencies"],
        multipliers=tuple(complex(v) for v in info["multipliers"]),
        mode=raw.mode,
    )


def _orbit_special(event, lens) -> SpecialPoint:
    raw = event.point
    info = raw.info
    detail = {
        "fold": "saddle-node of periodic orbits",
        "period_doubling": "a Floquet multiplier crosses -1",
        "neimark_sacker": "a complex pair of Floquet multipliers crosses the unit circle (a torus is born)",
        "grazing": "the orbit's r_min reaches 1 (it starts or stops leaving the stator)",
    }.get(event.type, "")
    return SpecialPoint(type=event.type, value=raw.lam, r_max=info["r_max"], r_min=info["r_min"],
                        state=tuple(float(v) for v in raw.x[:4]), period=float(raw.x[4]), detail=detail)


__all__ = ["Shooting", "orbit_problem", "orbit_branch", "continue_from_hopf", "estimate_orbit", "find_orbit", "floquet", "orbit_geometry",
           "motion_of", "OrbitFailure"]
