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


def sweep_branches(study_file: str, out: str, resume: bool, quiet: bool, scheduler: str | None = None) -> bool:
    """Run ``study_file`` into ``out`` if it is a continuation study; ``False`` (nothing done) otherwise."""
    from ..continuation.study import BranchStoreError, is_continuation_study, load_continuation_study, run_continuation_study

    if not is_continuation_study(study_file):
        return False
    study = load_continuation_study(study_file)
    if scheduler is not None:  # never silently ignored
        raise ParameterError("scheduler", f"got {scheduler!r}: a [continuation] study continues its branches in this "
                                          "process; allowed: no --scheduler (a [grid] study runs on a cluster)")
    from ._output import writable_folder

    writable_folder(out, "out", create=False)  # before any work, as for a sweep

    def report(job, branch):
        if not quiet:
            where = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in job.grid_point.items())
            click.echo(f"{job.group} {job.continuation.name}{' (' + where + ')' if where else ''}: {branch.status}, "
                       f"{len(branch.points)} points, {len(branch.special)} special; {branch.reason}")

    try:
        branches = run_continuation_study(study, out, resume=resume, progress=report)
    except BranchStoreError as exc:
        raise BranchUsageError(str(exc)) from None
    except OSError as exc:  # a full disk, a folder made read-only meanwhile: what was stored is kept
        from ._output import failed_after_work

        raise failed_after_work(exc.filename or out, exc, f"The branches stored before the failure are kept in "
                                f"{out}; free the space or fix the folder, then run again with --resume.") from None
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


def info_branches(path: str, as_json: bool) -> bool:
    """``rotorrub info BRANCHES.zarr``: what a branch store holds; ``False`` when ``path`` is no branch store."""
    import json

    from ..continuation.study import is_branch_store, open_branches
    from ..store.identity import describe

    if not is_branch_store(path):
        return False
    bs = open_branches(path, damaged="skip")  # the damage is listed, the intact branches shown
    rows = [{**lab, "kind": b.kind, "status": b.status, "reason": b.reason, "points": len(b.points),
             "special": [{"type": s.type, b.parameter: s.value} for s in b.special],
             "stable": [iv.to_dict() for iv in b.stable_intervals()]} for b, lab in zip(bs.branches, bs.labels)]
    total = len(json.loads(bs.attrs["branches"]))
    if as_json:
        click.echo(json.dumps({"path": str(path), "title": bs.attrs.get("title"), "kind": "branches",
                               "rotorrub_version": bs.attrs.get("rotorrub_version"), "branches_total": total,
                               "parameters": json.loads(bs.attrs["parameters"]), "branches": rows,
                               "intact": bs.report.ok, "problems": bs.report.lines(),
                               "model_identity": describe(bs.attrs)}))
        return True
    from ._output import printable

    click.echo(f"{printable(path)}  ({printable(bs.attrs.get('title'))}, branch store, rotorrub "
               f"{bs.attrs.get('rotorrub_version')}): {len(rows)}/{total} branches stored")
    if describe(bs.attrs):
        click.echo(f"  model  sha256 {describe(bs.attrs)['digest']}")
    for line in bs.report.lines():
        click.echo(f"  {'' if line.startswith('note:') else 'DAMAGED '}{printable(line)}")
    if not bs.report.ok:
        click.echo("  repair: rerun `rotorrub sweep STUDY.toml --out STORE --resume` (it continues the damaged "
                   "branches again)")
    for r in rows:
        where = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()
                          if k not in ("group", "continuation", "kind", "status", "reason", "points", "special", "stable"))
        stable = "; ".join(f"{iv['solution']} {iv['from']:.5g}..{iv['to']:.5g}" for iv in r["stable"]) or "none"
        special = ", ".join(f"{s['type']} {next(v for k, v in s.items() if k != 'type'):.5g}" for s in r["special"])
        click.echo(f"  {r['group']} {r['continuation']:<16} {where:<20} {r['kind']:<15} {r['status']:<8} "
                   f"{r['points']:>4} points, stable {stable}" + (f"; {special}" if special else "")
                   + (f"; {r['reason']}" if r["status"] == "failed" else ""))
    return True
