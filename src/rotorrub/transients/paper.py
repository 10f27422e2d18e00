"""The paper, extended: basin maps at the Figs. 6/9 points and run-up / coast-down pairs (issue 11).

The paper does not say how its runs were started; several attractors coexist
at its Fig. 6/9 speed Ω̂ = 3.39 (no contact, bouncing, backward full rub).
These two calls give the reproduction what it needs to say how likely each is:

* :func:`paper_basins` — a basin map over the displacement plane
  ``(φx, φy) ∈ [−2, 2]²`` (the velocities 0) at Ω̂ = 3.39, μ = 0.1, for
  ê = 0.353 and 0.494;
* :func:`paper_ramps` — a run-up from ``low`` to ``high`` and the coast-down that
  follows it (:func:`rotorrub.transients.runup.runup_coastdown`), at μ = 0.1,
  for the same two eccentricities.
"""

from __future__ import annotations

from ..model.parameters import RotorParameters, SimulationSettings
from .basins import BasinAxis, BasinSlice, basin_map
from .runup import runup_coastdown

PAPER_ECCENTRICITIES = (0.353, 0.494)
PAPER_SPEED = 3.39
PAPER_MU = 0.1


def paper_basins(n: int = 101, workers=None, scheduler=None, out_dir=None, settings: SimulationSettings | None = None,
                 progress: bool = False) -> dict:
    """``{ê: BasinMap}`` at Ω̂ = 3.39, μ = 0.1 on an ``n × n`` grid of ``(φx, φy) ∈ [−2, 2]²``.

    ``out_dir``: also write each map to ``out_dir/basin_e{ê}.zarr``.
    """
    from pathlib import Path

    sl = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, n), BasinAxis("phi_y", -2.0, 2.0, n))
    maps = {}
    for e in PAPER_ECCENTRICITIES:
        out = None if out_dir is None else Path(out_dir) / f"basin_e{e}.zarr"
        maps[e] = basin_map(RotorParameters(speed=PAPER_SPEED, e=e, mu=PAPER_MU), sl, settings, workers=workers,
                            scheduler=scheduler, out=out, progress=progress)
    return maps


def paper_ramps(low: float = 1.0, high: float = 8.0, rate: float = 2e-3, lead_in: int = 200,
                settings: SimulationSettings | None = None) -> dict:
    """``{ê: (run_up, coast_down)}`` at μ = 0.1, from rest at ``low`` (after ``lead_in`` periods) to ``high`` and back."""
    return {e: runup_coastdown(RotorParameters(speed=low, e=e, mu=PAPER_MU), low, high, rate, settings,
                               lead_in=lead_in)
            for e in PAPER_ECCENTRICITIES}


__all__ = ["PAPER_ECCENTRICITIES", "paper_basins", "paper_ramps"]
