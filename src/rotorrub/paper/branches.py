"""The continued branches behind Figs. 5 and 8 (issue 10): computed once into ``out/data``, drawn over the diagrams.

:func:`paper_branch_set` runs the shipped continuation study
``studies/branches.toml`` (ê ∈ {0.353, 0.494} × μ0 ∈ {0, 0.1}: the synchronous
whirl continued up from Ω = 0.5 to 8 and the backward whirl a run from rest at
Ω = 8 lands on, continued down to 0.5) into ``out/data/branches.zarr``,
resuming what an earlier run stored. The branches cost seconds, so ``--quick``
computes them in full too (the same study). :func:`branch_figures` overlays
them on the Fig. 5 / Fig. 8 bifurcation diagrams (``fig5_branches``,
``fig8_branches``); the claims are in :mod:`rotorrub.paper.claims_branches`.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable

from ..continuation.study import BranchSet, load_continuation_study, open_branches, run_continuation_study

STUDY_DIR = Path(__file__).parent / "studies"
BRANCH_STUDY = "branches"
#: (figure key, the sweep it overlays, ê)
OVERLAYS = (("fig5_branches", "fig5", 0.353), ("fig8_branches", "fig8", 0.494))


def branch_study_path() -> Path:
    """The shipped continuation study ``rotorrub/paper/studies/branches.toml``."""
    return STUDY_DIR / f"{BRANCH_STUDY}.toml"


def paper_branch_set(data_dir: str | Path, say: Callable[[str], None] | None = None) -> tuple[BranchSet, dict[str, Any]]:
    """The paper's branches (computed into ``data_dir/branches.zarr``, or read back) and a row for the studies table."""
    study = load_continuation_study(branch_study_path())
    store = Path(data_dir) / f"{BRANCH_STUDY}.zarr"
    if say:
        say(f"Figs. 5/8 branches: {study.size} continued branches ({', '.join(c.name for c in study.continuations)} "
            f"over {' × '.join(name for name, _ in study.grid)})")
    t0 = time.perf_counter()
    run_continuation_study(study, store, resume=store.exists())
    branch_set = open_branches(store)
    elapsed = time.perf_counter() - t0
    row = {
        "name": f"{study.name} ({branch_study_path().name})",
        "figure": "Figs. 5/8 branches, claims: branches",
        "grid": "; ".join(f"{name} ∈ {{{', '.join(f'{v:g}' for v in values)}}}" for name, values in study.grid),
        "points": sum(len(b.points) for b in branch_set.branches),
        "strategy": ", ".join(f"{c.name}: {c.start_kind} from {c.vary} = {c.start:g} to {c.to:g}" for c in study.continuations),
        "settings": "pseudo-arclength continuation (docs/continuation.md); start run "
                    f"{study.settings.periods} periods, rtol {study.settings.rtol:g}, atol {study.settings.atol:g}",
        "elapsed": f"{elapsed:.1f} s",
    }
    return branch_set, row


def branch_figures(out: Path, datasets: dict[str, Any], branch_set: BranchSet) -> list:
    """The overlays ``fig5_branches`` / ``fig8_branches``: ``(ReportFigure, FigureJob)`` pairs to draw into ``out``."""
    from ..plots.branch import overlay_panels
    from .figure_jobs import planned_figure

    figs = []
    for key, sweep, e in OVERLAYS:
        figs.append(planned_figure(
            out, key, f"Fig. {sweep[-1]} — bifurcation diagrams with the continued branches, ê = {e}",
            ("Poincaré r from rest (dots) with the branches of steady states (docs/continuation.md): "
             "green the synchronous whirl (r), purple the full-annular backward whirl (its r_max and r_min); "
             "solid stable, dashed unstable; contact (r = 1), fold and grazing (r_min = 1) marked. "
             "Without friction no run from rest at Ω = 8 lands on a backward whirl, so no orbit branch is drawn."),
            overlay_panels, datasets[sweep], branch_set, x="speed",
            title=f"Fig. {sweep[-1]} with the continued branches, ê = {e}"))
    return figs


__all__ = ["paper_branch_set", "branch_figures", "branch_study_path", "OVERLAYS"]
