"""Integrate one start in blocks of forcing periods and stop once it has settled on a known attractor.

A basin map (:mod:`rotorrub.transients.basins`) labels each start of a grid by
the attractor it reaches. Running every start for the full ``periods`` (1000,
docs/model.md §5) wastes most of the time: a start that has come close to a known
attractor and stays there is not going anywhere else. :func:`settle` therefore
integrates in blocks of ``block`` forcing periods, landing exactly on the
stroboscopic section ``τ = k·2π/Ω̂`` (docs/model.md §2), and after each block asks
whether the last ``settle_periods`` Poincaré points all lie on one of the
**reference attractors**:

    d(P_k, A) = min_j |P_k − A_j| / s_A  ≤  tol_A     for every k in the window,

where ``A_j`` are the stored Poincaré points of attractor ``A``, ``s_A`` their
RMS size (at least 1, the clearance), and ``tol_A = max(tol, 2·h_A)`` with
``h_A`` the largest nearest-neighbour gap of ``A``'s own points (a
quasi-periodic attractor is known only at ``keep`` points of its invariant
curve; a period-N attractor has ``h_A = 0``). ``tol`` is the capture
tolerance (default 0.05 of the attractor's size, over the last 100 periods):
coarser than the label tolerance ``attractor_tol`` (0.01, on ``r_min`` and
``r_max``), because a quasi-periodic attractor's few hundred stored points
cover its section only coarsely and the lightly damped approach is slow; the
attractors of this model lie far apart on that scale, and the benchmark and
the tests compare every early-stopped label with the full-length run's.

The reference attractors are fixed before any start is run (see
:func:`rotorrub.transients.basins.reference_attractors`), so a start's result
depends only on the start: the same labels for any number of workers.

A start whose free vibration can no longer reach the stator settles on the
no-contact attractor for certain (:func:`no_contact_certain`, the linear
closed form of docs/model.md §4); this is tested first, as it decides many starts
within a few dozen periods where the Poincaré test would wait for the slow,
lightly damped decay (``ζ = 0.01``: ~300 periods to 1 %).

A start that has not settled by ``periods − keep`` periods is run to the end
with the full kept window and classified like a multi-start run (motion,
periodicity, ``r_min``/``r_max``), so it can still be matched to an attractor
or reveal a new one. The result records which of the two happened
(``early_stopped``) and after how many periods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..model.field import rub_rhs
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..solver.integrator import STATUS_MESSAGES, STATUS_OK, integrate
from ..solver.simulate import Response, sample_times
from ..vocabulary import Motion


@dataclass(frozen=True)
class Attractor:
    """One attractor of a basin map: its label, class, envelope and Poincaré points ``(n, 4)``."""

    label: int
    motion: Motion
    periodicity: str
    r_min: float
    r_max: float
    poincare: np.ndarray = field(repr=False)

    @property
    def scale(self) -> float:
        """``s_A``: RMS size of the Poincaré points, at least 1 (the clearance)."""
        p = np.asarray(self.poincare, dtype=float)
        return max(1.0, math.sqrt(float(np.mean(np.sum(p * p, axis=1))))) if p.size else 1.0

    def capture_tolerance(self, tol: float) -> float:
        """``tol_A = max(tol, 2·h_A)`` (module docstring), relative to :attr:`scale`."""
        return max(float(tol), 2.0 * largest_gap(np.asarray(self.poincare, dtype=float)) / self.scale)

    def to_dict(self) -> dict:
        return {"label": int(self.label), "motion": self.motion.label, "periodicity": self.periodicity,
                "r_min": float(self.r_min), "r_max": float(self.r_max)}


def largest_gap(points: np.ndarray) -> float:
    """Largest distance from a point to its nearest other point (0 for a repeated point)."""
    if points.shape[0] < 2:
        return 0.0
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    return float(nearest.max())


@njit(cache=True)
def settled_on(window, refs, offsets, scales, tols):
    """Index of the first reference attractor every point of ``window`` lies on, or −1.

    ``refs`` stacks the Poincaré points of all attractors (``(Σn, 4)``), the
    ``k``-th being ``refs[offsets[k]:offsets[k+1]]``; a point lies on ``k`` when
    its nearest reference point is within ``tols[k]·scales[k]`` (module docstring).
    """
    n_att = offsets.shape[0] - 1
    for k in range(n_att):
        limit = tols[k] * scales[k]
        limit2 = limit * limit
        ok = True
        for i in range(window.shape[0]):
            best = np.inf
            for j in range(offsets[k], offsets[k + 1]):
                d = 0.0
                for c in range(4):
                    diff = window[i, c] - refs[j, c]
                    d += diff * diff
                if d < best:
                    best = d
                    if best <= limit2:
                        break
            if best > limit2:
                ok = False
                break
        if ok:
            return k
    return -1


def linear_modes(params: RotorParameters) -> tuple[complex, complex, complex, complex]:
    """``(A, Z_g, s1, s2)`` of the free linear system at constant speed (docs/model.md §3–4).

    Without contact ``Z'' + (2ζ − i Ĵp Ω̂) Z' + Z = m̂ ê Ω̂² e^{iΩ̂τ} − i m̂ ĝ``; its
    steady solution is ``Z_p = A e^{iΩ̂τ} + Z_g`` with
    ``A = m̂ ê Ω̂² / (1 − (1 − Ĵp) Ω̂² + 2iζΩ̂)`` and ``Z_g = −i m̂ ĝ``, and the
    free vibration ``c1 e^{s1 τ} + c2 e^{s2 τ}`` has the roots ``s`` of
    ``s² + (2ζ − i Ĵp Ω̂) s + 1 = 0``.
    """
    w = params.speed
    a = params.m * params.e * w * w / complex(1.0 - (1.0 - params.Jp) * w * w, 2.0 * params.zeta * w)
    zg = complex(0.0, -params.m * params.g)
    b = complex(2.0 * params.zeta, -params.Jp * w)
    root = np.sqrt(b * b - 4.0 + 0j)
    return a, zg, (-b + root) / 2.0, (-b - root) / 2.0


def synchronous_state(params: RotorParameters) -> tuple[float, float, float, float]:
    """The state ``(φx, φy, φx', φy')`` of the steady no-contact solution at ``θ = 0`` (docs/model.md §4).

    ``Z = A + Z_g``, ``Z' = iΩ̂A`` (:func:`rotorrub.transients.early_stop.linear_modes`),
    with ``Z = φy − iφx``: a start without free vibration (a run-up started from it
    follows the steady curve up to the lag the ramp itself causes).
    """
    a, zg, _, _ = linear_modes(params.replace(speed_rate=0.0))
    z, dz = a + zg, 1j * params.speed * a
    return (-z.imag, z.real, -dz.imag, dz.real)


def no_contact_certain(params: RotorParameters, t: float, state) -> bool:
    """True when, from ``state`` at time ``t``, the rotor can never touch the stator again.

    With ``W = Z − Z_p`` (``Z = φy − iφx``) the free vibration is
    ``W(τ) = c1 e^{s1 τ} + c2 e^{s2 τ}``, ``c1 = (W' − s2 W)/(s1 − s2)``,
    ``c2 = (s1 W − W')/(s1 − s2)`` (at ``τ = t``), and both terms decay when
    ``ζ > 0``. Hence ``r(τ) ≤ |A| + |Z_g| + |c1| + |c2|`` for all later ``τ`` as
    long as there is no contact, and when that bound is below 1 there never is:
    the motion tends to the synchronous no-contact attractor. Only for a
    constant speed with ``ζ > 0``.
    """
    if params.zeta <= 0.0 or params.speed_rate != 0.0:
        return False
    a, zg, s1, s2 = linear_modes(params)
    phase = np.exp(1j * params.speed * t)
    z = complex(state[1], -state[0])
    dz = complex(state[3], -state[2])
    w = z - (a * phase + zg)
    dw = dz - 1j * params.speed * a * phase
    c1 = (dw - s2 * w) / (s1 - s2)
    c2 = (s1 * w - dw) / (s1 - s2)
    return abs(a) + abs(zg) + abs(c1) + abs(c2) < 1.0


@dataclass
class SettleResult:
    """How one start ended.

    ``attractor`` is the index of the reference attractor it settled on
    (``−1``: it did not settle and ``response`` holds its full kept window);
    ``periods`` the forcing periods integrated; ``status`` ``"ok"`` or
    ``"failed: <reason>"``.
    """

    x0: tuple
    attractor: int
    periods: int
    status: str
    response: Response | None
    poincare_tail: np.ndarray
    steps: int

    @property
    def early_stopped(self) -> bool:
        return self.attractor >= 0

    @property
    def ok(self) -> bool:
        return self.status == "ok"


@dataclass(frozen=True)
class References:
    """The reference attractors packed once for :func:`settled_on` (stacked points, offsets, scales, tolerances)."""

    attractors: tuple
    tol: float
    points: np.ndarray
    offsets: np.ndarray
    scales: np.ndarray
    tols: np.ndarray
    no_contact: int | None

    @classmethod
    def build(cls, attractors, tol: float = 0.05) -> "References":
        attractors = tuple(attractors)
        if not attractors:
            pts = np.zeros((0, 4))
            offsets = np.zeros(1, dtype=np.int64)
        else:
            pts = np.ascontiguousarray(np.concatenate(
                [np.asarray(a.poincare, dtype=np.float64).reshape(-1, 4) for a in attractors]))
            sizes = [np.asarray(a.poincare).reshape(-1, 4).shape[0] for a in attractors]
            offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        scales = np.array([a.scale for a in attractors], dtype=np.float64)
        tols = np.array([a.capture_tolerance(tol) for a in attractors], dtype=np.float64)
        no_contact = next((k for k, a in enumerate(attractors) if a.motion == Motion.NO_CONTACT), None)
        return cls(attractors, float(tol), pts, offsets, scales, tols, no_contact)


def _budget(settings: SimulationSettings, stats: np.ndarray) -> int:
    """Step attempts left of the run's ``max_steps`` (accepted + rejected so far, as one call would count)."""
    return max(0, int(settings.max_steps) - int(stats[0]) - int(stats[1]))


def settle(params: RotorParameters, settings: SimulationSettings, x0, references: References,
           block: int = 25, settle_periods: int = 100) -> SettleResult:
    """Run ``x0`` until its Poincaré points have settled on one of the ``references`` (module docstring).

    The periods are integrated block by block (``block`` periods a call of the
    integrator, continuing with its proposed step); the test runs after each
    block on the last ``settle_periods`` points. Without a settling the last
    ``keep`` periods are sampled ``samples_per_period`` times a period and
    returned as a :class:`~rotorrub.solver.simulate.Response`.
    """
    if params.speed_rate != 0.0:
        raise ParameterError("speed_rate", f"got {params.speed_rate!r}; allowed: 0 (a basin is a steady operating point)")
    refs, offsets, scales, tols = references.points, references.offsets, references.scales, references.tols
    no_contact = references.no_contact
    p = params.pack()
    spp = settings.samples_per_period
    head = settings.periods - settings.keep  # periods that may be cut short
    y = np.array(x0, dtype=np.float64)
    t, h = 0.0, 0.0
    stats = np.zeros(3, dtype=np.int64)
    section = np.empty((max(head, 1), 4))
    done = 0
    status = STATUS_OK
    while done < head and status == STATUS_OK:
        n = min(block, head - done)
        times = sample_times(params, done + 1, n, 1)
        out = section[done: done + n]
        status, t, h = integrate(rub_rhs, t, y, times, p, settings.rtol, settings.atol, h,
                                 _budget(settings, stats), out, stats)
        if status != STATUS_OK:
            break
        done += n
        y = out[-1].copy()
        if no_contact is not None and no_contact_certain(params, t, y):
            return SettleResult(tuple(x0), no_contact, done, "ok", None, section[max(0, done - block): done].copy(),
                                int(stats[0]))
        if done >= settle_periods and offsets.shape[0] > 1:
            k = settled_on(section[done - settle_periods: done], refs, offsets, scales, tols)
            if k >= 0:
                return SettleResult(tuple(x0), k, done, "ok", None,
                                    section[done - settle_periods: done].copy(), int(stats[0]))
    if status != STATUS_OK:
        return SettleResult(tuple(x0), -1, done, f"failed: {STATUS_MESSAGES[status]}", None,
                            np.zeros((0, 4)), int(stats[0]))
    first = head * spp + 1
    times = sample_times(params, first, settings.keep * spp, spp)
    kept = np.zeros((times.shape[0], 4))
    status, t, h = integrate(rub_rhs, t, y, times, p, settings.rtol, settings.atol, h,
                             _budget(settings, stats), kept, stats)
    text = "ok" if status == STATUS_OK else f"failed: {STATUS_MESSAGES[status]}"
    resp = Response(params=params, settings=settings, t=times, y=kept, status=text,
                    steps=int(stats[0]), rejected=int(stats[1]), evaluations=int(stats[2]), elapsed_s=0.0)
    return SettleResult(tuple(x0), -1, settings.periods, text, resp,
                        resp.poincare.copy() if resp.ok else np.zeros((0, 4)), int(stats[0]))



def _warm_kernels() -> None:
    """The basins' early stop (``settled_on``), for the ``trajectory`` family."""
    settled_on(np.zeros((1, 4)), np.zeros((1, 4)), np.array([0, 1]), np.ones(1), np.ones(1))


def _declare_kernels() -> None:
    from ..solver.warmup import register_family

    register_family("trajectory", "", "rotorrub.transients.early_stop:_warm_kernels", weight=1.0)


_declare_kernels()  # basins stop trajectories early: part of the trajectory family (rotorrub.solver.warmup)

__all__ = ["Attractor", "References", "SettleResult", "largest_gap", "linear_modes", "no_contact_certain", "settle",
           "settled_on", "synchronous_state"]
