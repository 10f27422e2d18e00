"""Extend a run whose kept window is still drifting until it settles (``settle = "extend"``).

A window is *unsettled* when its Poincaré points are still on their way to an
attractor (:func:`rotorrub.analysis.motion.drift_details`, docs/model.md §5).
With ``settings.settle == "extend"`` such a run is continued from its final
state, ``keep`` forcing periods at a time, and the new ``keep`` periods become
the kept window, until the window is no longer unsettled or the run has
``settings.max_periods`` periods. The continuation is exact in the model: at
constant speed the forcing is ``2π/Ω̂``-periodic and the final state lies on the
Poincaré section, so integrating ``keep`` more periods from it is integrating
the same run further (it is not bit-identical to one longer integration, whose
step sizes differ, but it is deterministic). The returned response is labelled
as the longer run: ``settings.periods`` is the total, ``t`` the true times.

A speed ramp (``speed_rate ≠ 0``) is a transient by definition and is never
extended.
"""

from __future__ import annotations

from dataclasses import replace

from .motion import periodicity_details
from ..vocabulary import Periodicity


def is_unsettled(response) -> bool:
    """Whether ``response``'s kept window is labelled ``unsettled`` (drifting; :func:`periodicity_details`)."""
    return response.ok and periodicity_details(response)["periodicity"] == Periodicity.UNSETTLED.label()


def settle(response, run):
    """``response`` continued ``keep`` periods at a time while unsettled, up to ``max_periods`` (module docstring).

    ``run(settings, x0)`` integrates a run of the same parameters (the
    :func:`rotorrub.solver.simulate.run_point` of the caller); it is called with
    ``settings`` of ``keep`` periods, all kept, from the last state. A failed
    continuation is returned as it is (its status says why).
    """
    settings = response.settings
    if settings.settle != "extend" or response.model.speed_rate != 0.0:
        return response
    done = settings.periods
    step = settings.replace(periods=settings.keep, keep=settings.keep, x0=(0.0, 0.0, 0.0, 0.0))
    period = response.model.forcing_period
    steps, rejected, evaluations, elapsed = response.steps, response.rejected, response.evaluations, response.elapsed_s
    while is_unsettled(response) and done + settings.keep <= settings.max_periods:
        more = run(step, response.final_state)
        steps, rejected = steps + more.steps, rejected + more.rejected
        evaluations, elapsed = evaluations + more.evaluations, elapsed + more.elapsed_s
        done += settings.keep
        response = replace(more, settings=settings.replace(periods=done, keep=settings.keep),
                           t=more.t + (done - settings.keep) * period, steps=steps, rejected=rejected,
                           evaluations=evaluations, elapsed_s=elapsed)
        if not response.ok:
            break
    return response


__all__ = ["is_unsettled", "settle"]
