"""The continuation-study side of ``rotorrub sweep`` and ``rotorrub plot --branches`` (docs/continuation.md §7).

``cli/study.py`` hands over here in two lines: a study file with a
``[continuation]`` table is run by :func:`rotorrub.continuation.study.run_continuation_study`,
and ``--branches STORE`` overlays a branch store on a bifurcation diagram
(:func:`rotorrub.plots.branch.save_overlay_figure`). Parsing and printing only.
"""

from __future__ import annotations

import click

from ..model.parameters import ParameterError


class BranchUsageError(click.ClickException):
    """A usage error with branch stores (exit code 2)."""

    exit_code = 2


def sweep_branches(study_file: str, out: str, resume: bool, quiet: bool) -> bool:
    """Run ``study_file`` into ``out`` if it is a continuation study; ``False`` (nothing done) otherwise."""
    from ..continuation.study import BranchStoreError, is_continuation_study, load_continuation_study, run_continuation_study

    if not is_continuation_study(study_file):
        return False
    study = load_continuation_study(study_file)

    def report(job, branch):
        if not quiet:
            where = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in job.grid_point.items())
            click.echo(f"{job.group} {job.continuation.name}{' (' + where + ')' if where else ''}: {branch.status}, "
                       f"{len(branch.points)} points, {len(branch.special)} special; {branch.reason}")

    try:
        branches = run_continuation_study(study, out, resume=resume, progress=report)
    except BranchStoreError as exc:
        raise BranchUsageError(str(exc)) from None
    if not quiet:
        failed = sum(1 for b in branches if b.status == "failed")
        click.echo(f"{out}: {len(branches)}/{study.size} branches stored ({failed} failed starts)")
    return True


def plot_branches(ds, kind: str, branches_path: str, out: str, dpi: int, **options):
    """``rotorrub plot SWEEP --kind bifurcation --branches STORE``: the overlay figure's path."""
    from ..continuation.study import BranchStoreError, open_branches
    from ..plots.branch import save_overlay_figure

    if kind != "bifurcation":
        raise ParameterError("branches", f"not with --kind {kind}; allowed: --kind bifurcation")
    try:
        branch_set = open_branches(branches_path)
    except BranchStoreError as exc:
        raise BranchUsageError(str(exc)) from None
    return save_overlay_figure(ds, branch_set, out, dpi=dpi, **options)
