"""``continue_branch``: one call from a start (synchronous whirl or a simulated attractor) to a :class:`Branch`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..model.parameters import FieldSpec, P_SPEED, ParameterError, RotorParameters, SimulationSettings, parse_state
from ..vocabulary import Motion
from . import equilibria as eq
from .branch import DEFAULT_MAX_POINTS, Branch, BranchPoint, SpecialPoint
from .frame import MODE_FREE
from .palc import ContinuationRun, ContinuationSettings, continue_problem
from .problem import ParameterLens

STARTS = ("synchronous", "orbit")
#: the most points a branch may have (``max_points``): beyond, a branch is a runaway, not a result
MAX_BRANCH_POINTS = 100_000
MAX_POINTS_FIELD = FieldSpec("max_points", "most points of the branch", "N", 200, 2, MAX_BRANCH_POINTS, integer=True)


def _check_start(start: str) -> str:
    if start not in STARTS:
        raise ParameterError("from", f"got {start!r}; allowed: {', '.join(STARTS)}")
    return start


def check_max_points(value, name: str = "max_points") -> int:
    """``max_points`` as an int from 2 to :data:`MAX_BRANCH_POINTS` (integral floats and ``"1e3"`` accepted)."""
    try:
        return int(MAX_POINTS_FIELD.check(value))
    except ParameterError as exc:
        raise ParameterError(name, str(exc)[len("max_points: "):]) from None


def _check_to(to, vary: str):
    if to is None:
        return None
    if isinstance(to, bool):
        raise ParameterError("to", f"got {to!r}; allowed: a finite value of {vary}")
    try:
        return float(to.strip() if isinstance(to, str) else to)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError("to", f"got {to!r}, not a number; allowed: a finite value of {vary}") from None


def _check_types(params, settings, simulation, direction) -> None:
    """The Python API's arguments are of their types (a :class:`ParameterError` naming the argument otherwise)."""
    for name, value, kind, what in (("params", params, RotorParameters, "a RotorParameters"),
                                    ("settings", settings, ContinuationSettings, "a ContinuationSettings or None"),
                                    ("simulation", simulation, SimulationSettings, "a SimulationSettings or None")):
        if (value is not None or name == "params") and not isinstance(value, kind):
            raise ParameterError(name, f"got {type(value).__name__} {_short(value)}; allowed: {what}")
    if direction is not None and (isinstance(direction, bool) or not isinstance(direction, (int, float, np.integer))
                                  or not math.isfinite(direction)):
        raise ParameterError("direction", f"got {direction!r}; allowed: +1, -1 or None")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def continue_branch(
    params: RotorParameters,
    start: str = "synchronous",
    vary: str = "speed",
    to: float | None = None,
    max_points: int = DEFAULT_MAX_POINTS,
    x0=None,
    settings: ContinuationSettings | None = None,
    simulation: SimulationSettings | None = None,
    direction: int | None = None,
) -> Branch:
    """Continue a branch of steady states of ``params`` in the parameter ``vary``.

    ``start = "synchronous"``: the synchronous whirl at ``params`` (an
    equilibrium of the rotating frame, Newton from the no-contact closed form,
    or from ``x0`` given as a rotating-frame state); ``"orbit"``: the periodic
    orbit (backward whirl) of the rotating frame that a run of ``params`` from
    ``x0`` (fixed frame; default at rest) lands on, refined by shooting. The
    branch goes towards ``to`` (ending exactly there) or, without ``to``, in the
    direction ``direction`` (+1 default) until ``max_points``, a bound of the
    parameter, or the corrector fails. Bad input raises
    :class:`~rotorrub.model.parameters.ParameterError`; a start where Newton
    fails gives a branch with ``status = "failed"`` and the reason.

        >>> from rotorrub import RotorParameters
        >>> b = continue_branch(RotorParameters(speed=0.5, e=0.1, mu=0.0), vary="speed", to=0.9, max_points=50)
        >>> b.status, b.points[-1].value, b.points[-1].motion.label
        ('ok', 0.9, 'no_contact')
    """
    _check_types(params, settings, simulation, direction)
    _check_start(start)
    x0 = None if x0 is None else parse_state(x0)
    rotating = params.g == 0.0
    if not isinstance(vary, str):
        raise ParameterError("vary", f"got {vary!r}; allowed: the name of a parameter")
    lens = ParameterLens(params, vary, rotating=rotating)
    max_points = check_max_points(max_points)
    to = _check_to(to, vary)
    if to is not None:
        if not math.isfinite(to) or not (lens.bounds[0] <= to <= lens.bounds[1]):
            raise ParameterError("to", f"got {to!r}; allowed: a finite value of {vary} in its range")
        if to == lens.value:
            raise ParameterError("to", f"got {to!r}; allowed: a value different from the start {vary} = {lens.value:g}")
        direction = 1 if to > lens.value else -1
    direction = 1 if direction is None else int(np.sign(direction) or 1)
    if not rotating:
        # no rotating frame (ĝ ≠ 0): steady states are period-N points of the stroboscopic map
        from .stroboscopic import map_branch

        return map_branch(lens, to, max_points, x0, settings, simulation, direction, start)
    if start == "synchronous":
        return _equilibrium_branch(lens, to, max_points, x0, settings, direction)
    from .orbits import orbit_branch

    return orbit_branch(lens, to, max_points, x0, settings, simulation, direction)


def _equilibrium_branch(lens, to, max_points, x0, settings, direction) -> Branch:
    p = lens.record(lens.value)
    guess = eq.synchronous_guess(p) if x0 is None else np.array(x0, dtype=float)
    result, mode = eq.find_equilibrium(p, guess)
    branch = Branch(parameter=lens.name, kind="equilibrium", params=lens.params,
                    newton={"converged": result.converged, "iterations": result.iterations,
                            "residual": result.residual, "reason": result.reason})
    if not result.converged:
        branch.status, branch.reason = "failed", f"no equilibrium at the start: Newton: {result.reason}"
        return branch
    settings = settings or ContinuationSettings()
    settings = ContinuationSettings(**{**settings.__dict__, "max_points": max_points})
    run = continue_problem(eq.equilibrium_problem(lens), result.x, lens.value, direction, settings, mode=mode, stop_at=to)
    return _fill(branch, run, lens, _equilibrium_point, _equilibrium_special)


def _fill(branch: Branch, run: ContinuationRun, lens, point_of, special_of) -> Branch:
    branch.points = [point_of(raw, lens) for raw in run.points]
    branch.special = [special_of(ev, lens) for ev in run.events]  # in branch order, as they were located
    branch.status = run.status
    branch.reason = run.reason
    return branch


def _equilibrium_point(raw, lens) -> BranchPoint:
    info = raw.info
    eig = info["eigenvalues"]
    r = info["r"]
    speed = float(lens.record(raw.lam)[P_SPEED])
    return BranchPoint(
        value=raw.lam,
        state=tuple(float(v) for v in raw.x),
        r_min=r,
        r_max=r,
        stable=info["stable"],
        exponents=tuple(float(v) for v in eig.real),
        period=None,
        # by the branch's region, so that a point located on r = 1 belongs to the branch it starts
        motion=Motion.NO_CONTACT if raw.mode == MODE_FREE else Motion.FULL_RUB_FORWARD,
        whirl_speed=speed,
        frequencies=(speed,),
        eigenvalues=tuple(complex(v) for v in eig),
        mode=raw.mode,
    )


def _equilibrium_special(event, lens) -> SpecialPoint:
    raw = event.point
    r = raw.info["r"]
    detail = ""
    if event.type == "hopf":
        eig = raw.info["eigenvalues"]
        k = int(np.argmin(np.abs(eig.real) - 1e-12 * np.abs(eig.imag) + (np.abs(eig.imag) < 1e-8)))
        omega = abs(float(eig[k].imag))
        speed = float(lens.record(raw.lam)[P_SPEED])
        detail = (f"rotating-frame frequency {omega:.6g}: fixed-frame whirl at {speed - omega:+.6g} "
                  f"(and {speed + omega:+.6g})")
    elif event.type == "contact":
        detail = "the synchronous whirl touches the stator (r = 1): the Jacobian jumps"
    elif event.type == "fold":
        detail = "saddle-node: the branch turns back in the parameter"
    return SpecialPoint(type=event.type, value=raw.lam, r_max=r, r_min=r, state=tuple(float(v) for v in raw.x),
                        detail=detail)


def branch_from_options(options: dict[str, Any]) -> Branch:
    """The library call behind ``rotorrub branch``: options by field name (model fields + branch options)."""
    from ..solver.simulate import split_options

    opts = dict(options)
    start = opts.pop("start", "synchronous")
    vary = opts.pop("vary", "speed")
    to = opts.pop("to", None)
    max_points = opts.pop("max_points", DEFAULT_MAX_POINTS)
    x0 = opts.pop("x0", None)
    model, sim = split_options(opts)
    if "speed" not in model:
        raise ParameterError("speed", "required; allowed: a finite number > 0")
    params = RotorParameters(**model)
    if str(start).startswith("dry-whip"):  # the backward whirl of Black's seed, an orbit of the rotating frame
        from .seeds import builtin_seed, parse_start

        _, family = parse_start(start)
        if x0 is not None:
            raise ParameterError("x0", "the dry-whip seed is the start state; allowed: --x0 or --from dry-whip, not both")
        start, x0 = "orbit", builtin_seed(params, family)
    simulation = SimulationSettings(**sim)
    return continue_branch(params, start=start, vary=vary, to=to, max_points=max_points, x0=x0, simulation=simulation)


__all__ = ["continue_branch", "branch_from_options", "check_max_points", "MAX_BRANCH_POINTS", "STARTS"]
