"""``rotorrub shares``: the share of each attractor a disturbed rotor ends on, along one parameter (docs/shares.md)."""

from __future__ import annotations

import json

import click

from ..model.parameters import ParameterError
from ._output import failed_after_work, writable_file
from .group import cli

DEFAULT = "box:phi_x=-2:2,phi_y=-2:2"  # rotorrub.transients.disturbance.DEFAULT_DISTURBANCE
from ._machine import machine_options
from ._model import model_options, resolve_model
from .run import _MODEL_FLAGS, collect_options, point_options


@cli.command("shares")
@click.option("--along", required=True, metavar="NAME=START:STOP:STEP",
              help="the parameter varied and its values (STOP included), or NAME=V1,V2,...; e.g. speed=2:8:0.5")
@point_options
@click.option("--n", "n", type=int, default=200, show_default=True, help="starts drawn from the disturbance set")
@click.option("--disturbance", default=DEFAULT, show_default=True, metavar="box:NAME=LO:HI,...|ball:R:NAME,...",
              help="where the starts are drawn (uniformly); NAME: phi_x, phi_y, dphi_x, dphi_y (others 0); "
                   "with --model its state names [default the first two in -2..2]")
@click.option("--seed", type=int, default=1, show_default=True, help="seed of the draws (the same draws at every value)")
@click.option("--match-tol", default=0.5, show_default=True, type=float,
              help="largest feature distance for an attractor to continue one of the previous value")
@click.option("--no-early-stop", is_flag=True, help="run every start for the full --periods")
@click.option("--workers", type=int, default=None, metavar="N",
              help="local worker processes [default: every core; 0: in this process]")
@click.option("--out", "out", default=None, metavar="FILE.nc|FILE.json", help="write the shares to this file")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the stacked shares")
@machine_options
@model_options
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
def shares_command(along, n, disturbance, seed, match_tol, no_early_stop, workers, out, plot_path, model_path,
                   model_values, machine, units, as_json, **values):
    """Shares of the attractors reached from N seeded disturbed starts, at each value of one parameter.

    Attractors are matched from one value to the next by motion class, whirl
    direction, radius range and dominant frequency; each share comes with its
    Wilson 95 % interval. With ``--model FILE.toml``: any model, the
    disturbance over its state names, every start run for the full
    ``--periods``.
    """
    if model_values and model_path is None:
        raise ParameterError("value", "needs --model FILE.toml")
    if units == "si" and machine is None:
        raise ParameterError("units", "si needs --machine FILE.toml (the scales come from the machine)")
    if machine is not None and model_path is not None:
        raise ParameterError("machine", "not with --model (a model file has its own units)")
    if plot_path is not None:  # outputs checked before any work
        writable_file(plot_path, "plot")
    if out is not None:
        writable_file(out, "out", (".nc", ".json"))
    if model_path is not None:
        from ..transients.model_shares import run_model_shares

        if no_early_stop:
            raise ParameterError("no_early_stop", "with --model every start runs the full length already")
        model, settings, _ = resolve_model(model_path, model_values, collect_options(values),
                                           {*_MODEL_FLAGS.values(), "friction"})
        result = run_model_shares(model, settings, along, n=n,
                                  disturbance=None if disturbance == DEFAULT else disturbance, seed=seed,
                                  match_tol=match_tol, workers=workers, out=out)
    else:
        from ..transients.shares import run_shares

        result = run_shares(collect_options(values), along, n=n, disturbance=disturbance, seed=seed,
                            match_tol=match_tol, early_stop=not no_early_stop, workers=workers, out=out,
                            machine=machine)
    report = result.to_dict()
    try:
        if out is not None:
            result.save(out)
            report["out"] = str(out)
        if plot_path is not None:
            from ..plots.shares import save_shares_figure

            save_shares_figure(result, plot_path)
            report["plot"] = str(plot_path)
    except OSError as exc:
        raise failed_after_work(exc.filename or out or plot_path, exc,
                                "Nothing was kept: run again with --json to print the shares.") from None
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=float))
        return
    unit = f" ({report['values_typed']['unit']})" if "values_typed" in report else ""
    click.echo(f"rotorrub shares  along {report['along']}{unit}  {report['n']} starts from {report['disturbance']}"
               f"  seed {report['seed']}")
    shown = report.get("values_typed", {}).get("values", report["values"])
    header = "  ".join(f"{v:>8.4g}" for v in shown)
    click.echo(f"  {'':<2}  {'attractor':<28} {header}")
    for a in report["attractors"]:
        cells = []
        for j in range(len(report["values"])):
            cells.append(f"{100 * a['share'][j]:>7.1f}%" if a["exists"][j] else f"{'-':>8}")
        click.echo(f"  {a['label']:>2}  {a['motion'] + ' ' + a['whirl']:<28} {'  '.join(cells)}")
    click.echo("  shares in % of the successful starts; --json gives the Wilson 95 % intervals")
    for key in ("out", "plot"):
        if report.get(key):
            click.echo(f"{key:<8}{report[key]}")
