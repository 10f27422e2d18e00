"""What the branches say about a parameter set: existence and stability intervals (for claims and reports).

:func:`paper_branches` continues, over a speed range, the synchronous whirl
(from the low end) and the backward whirl that a run from rest at the high end
lands on (down to the low end); :func:`intervals` reads off where a branch has
a given motion and stability. The reproduction (Figs. 5/8 overlays, claims)
calls these; no numerics beyond :func:`rotorrub.continuation.continue_branch`.
"""

from __future__ import annotations

from typing import Any

from ..model.parameters import RotorParameters
from ..vocabulary import Motion
from .api import continue_branch
from .branch import Branch


def intervals(branch: Branch, motion: Motion | None = None, stable: bool | None = True) -> list[tuple[float, float]]:
    """Parameter intervals ``(low, high)`` of consecutive points with ``motion`` (any if None) and stability ``stable``."""
    out, run = [], []
    for p in branch.points:
        ok = (motion is None or p.motion is motion) and (stable is None or p.stable == stable)
        if ok:
            run.append(p.value)
        elif run:
            out.append((min(run), max(run)))
            run = []
    if run:
        out.append((min(run), max(run)))
    return out


def paper_branches(e: float, mu: float, low: float = 0.5, high: float = 8.0, max_points: int = 3000,
                   **model: Any) -> dict[str, Any]:
    """The synchronous and backward-whirl branches of ``(e, mu)`` over ``[low, high]`` and their intervals.

    Returns ``{"synchronous": Branch, "backward_whirl": Branch, "synchronous_full_rub_stable": [...],
    "backward_whirl_full_rub_stable": [...], "backward_whirl_lower_end": float | None}``; the backward-whirl
    branch is a failed one (with its reason) when the run from rest at ``high`` is not a backward whirl.
    """
    params = RotorParameters(speed=low, e=e, mu=mu, **model)
    sync = continue_branch(params, vary="speed", to=high, max_points=max_points)
    bw = continue_branch(params.replace(speed=high), start="orbit", vary="speed", to=low, max_points=max_points)
    bw_full = intervals(bw, Motion.FULL_RUB_BACKWARD, True) if bw.points else []
    return {
        "synchronous": sync,
        "backward_whirl": bw,
        "synchronous_full_rub_stable": intervals(sync, Motion.FULL_RUB_FORWARD, True),
        "synchronous_no_contact_stable": intervals(sync, Motion.NO_CONTACT, True),
        "backward_whirl_full_rub_stable": bw_full,
        "backward_whirl_lower_end": min((a for a, _ in bw_full), default=None),
    }


__all__ = ["intervals", "paper_branches"]
