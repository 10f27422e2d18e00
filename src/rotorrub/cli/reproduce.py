"""``rotorrub reproduce``: every figure of the paper, its claims checked, one HTML report."""

from __future__ import annotations

import sys

import click

from .group import cli


@cli.command("reproduce")
@click.option("--out", "out", required=True, metavar="DIR", help="folder for the figures, claims.json, report.html and data/")
@click.option("--quick", is_flag=True, help="coarse grids and short runs (a smoke run of about a minute)")
@click.option("--workers", default=None, metavar="N", help="local worker processes [default: all cores]")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="run the studies on this Dask scheduler")
@click.option("--quiet", is_flag=True, help="no progress output")
@click.option("--svg/--no-svg", "vector", default=None,
              help="also write every figure as SVG [default: yes; with --quick, no]")
def reproduce_command(out: str, quick: bool, workers, scheduler, quiet: bool, vector):
    """Regenerate the paper's figures (docs/model.md §5) and check its claims."""
    from ..model.parameters import ParameterError
    from ..paper.reproduce import reproduce

    n = None
    if workers is not None:
        try:
            n = int(workers)
        except ValueError:
            n = 0
        if n < 1:
            raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 1")
    from ._output import failed_after_work, writable_folder

    if scheduler is not None:  # reached before anything is written (as a sweep's)
        from ..study.backends import connect_scheduler

        connect_scheduler(scheduler).close()
    writable_folder(out, "out", create=True)  # before any work
    show = not quiet and sys.stderr.isatty()
    log = None if quiet else (lambda msg: click.echo(msg, err=True))
    from ..study.store import StoreError
    from ..study.sweep import SweepError

    try:
        result = reproduce(out, quick=quick, workers=n, scheduler=scheduler, progress=show, log=log, vector=vector)
    except StoreError as exc:
        raise click.UsageError(str(exc)) from None
    except SweepError as exc:
        raise click.ClickException(str(exc)) from None
    except OSError as exc:
        raise failed_after_work(exc.filename or out, exc, f"What was written before the failure is kept in {out} "
                                "(the study stores under data/ are complete up to their last point).") from None
    counts = {}
    for c in result.claims:
        key = c["verdict"].split(":")[0].split(" (")[0]
        counts[key] = counts.get(key, 0) + 1
    click.echo(f"{len(result.figures)} figures, claims: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    click.echo(f"report: {result.report}  ({result.timings['total']:.1f} s)")
