"""Codim-2 continuation: special points of a branch continued in a second parameter (docs/maps.md).

* :mod:`.core` — the two-parameter lens, the :class:`Curve` result, the PALC driver;
* :mod:`.equilibria` — folds, Hopf points and contact of the synchronous whirl (rotating-frame equilibria);
* :mod:`.orbits` — grazing of periodic orbits (backward whirl) by shooting with the tangency condition;
* :mod:`.orbit_fold` — folds of periodic orbits (the backward whirl's existence boundary), located at steps;
* :func:`continue_special` — the one entry point, from a :class:`~rotorrub.continuation.branch.SpecialPoint`.
"""

from __future__ import annotations

from ...model.parameters import ParameterError
from ..branch import Branch, SpecialPoint
from .core import CODIM2_TYPES, CURVE_KINDS, Codim2Point, Curve, CurvePoint, PairLens


def continue_special(branch: Branch, special: SpecialPoint, vary: str, to: float | None = None,
                     direction: int = 1, max_points: int = 400, settings=None, box=None) -> Curve:
    """The curve of the special point ``special`` of ``branch`` (its parameter ``λ1``) in the parameter ``vary``.

    ``fold``, ``hopf`` and ``contact`` of an equilibrium branch, ``grazing`` of a periodic-orbit branch
    (rotating frame). The curve starts at ``vary``'s value in ``branch.params`` and goes towards ``to``
    (ending exactly there) or in ``direction``; ``box = (low, high)`` stops it where the branch's parameter
    leaves that range (a map's axis); see :func:`both_ways` for the two halves joined.

        >>> from rotorrub import RotorParameters
        >>> from rotorrub.continuation import continue_branch
        >>> b = continue_branch(RotorParameters(speed=0.5, e=0.353, mu=0.0), vary="speed", to=2.0)
        >>> c = continue_special(b, b.special_of("contact")[0], "e", to=0.3)
        >>> c.status, round(c.points[-1].second, 6)
        ('ok', 0.3)
    """
    if not isinstance(branch, Branch) or not isinstance(special, SpecialPoint):
        raise ParameterError("special", "allowed: a SpecialPoint of a Branch (Branch.special)")
    if branch.params.g != 0.0:
        raise ParameterError("g", f"got {branch.params.g!r}; allowed: 0 (codim-2 curves are continued in the "
                                  "rotating frame; the stroboscopic map's are not done)")
    lens = PairLens(branch.params.replace(**{branch.parameter: special.value}), branch.parameter, vary, box)
    if to is not None and float(to) == lens.value2:
        raise ParameterError("to", f"got {to!r}; allowed: a value different from the start {vary} = {lens.value2:g}")
    if branch.kind == "equilibrium" and special.type in ("fold", "hopf", "contact"):
        from .equilibria import equilibrium_curve

        return equilibrium_curve(special.type, lens, special.state, special.value, to, direction, max_points, settings)
    if branch.kind == "periodic_orbit" and special.type == "grazing":
        from .orbits import grazing_curve

        return grazing_curve(lens, special.state, special.period, special.value, to, direction, max_points, settings)
    raise ParameterError("special", f"got a {special.type!r} point of a {branch.kind} branch; allowed: fold, hopf, "
                                    "contact (equilibria), grazing (periodic orbits)")


def both_ways(branch: Branch, special: SpecialPoint, vary: str, low: float, high: float, max_points: int = 400,
              settings=None, box=None) -> Curve:
    """The curve of ``special`` in ``vary`` from its start down to ``low`` and up to ``high``, joined."""
    start = float(getattr(branch.params, vary))
    down = continue_special(branch, special, vary, to=low, max_points=max_points, settings=settings, box=box) \
        if low < start else None
    up = continue_special(branch, special, vary, to=high, max_points=max_points, settings=settings, box=box) \
        if high > start else None
    if down is None or not down.ok:
        return up if up is not None else down
    if up is None or not up.ok:
        return down
    return down.joined(up)


__all__ = ["continue_special", "both_ways", "Curve", "CurvePoint", "Codim2Point", "PairLens", "CODIM2_TYPES",
           "CURVE_KINDS"]
