"""``rotorrub basin``: the basin map of one operating point over a 2-D slice of initial states."""

from __future__ import annotations

import json

import click

from ..model.parameters import ParameterError
from ._output import failed_after_work, writable_file, writable_folder
from .group import cli
from ._machine import apply_machine, machine_options, resolved_units
from .run import _MODEL_FLAGS, collect_options, point_options
from ._model import model_options, resolve_model


@cli.command("basin")
@point_options
@machine_options
@click.option("--x", "x_axis", required=True, metavar="NAME=A:B:STEP|NAME=A:B:#N|NAME:A:B:NUM",
              help="first axis of the slice (docs/units.md, ranges; with --model a unit such as um converts by the "
                   "model's length scale); NAME: phi_x, phi_y, dphi_x, dphi_y, r0 or phase, or a model's state")
@click.option("--y", "y_axis", required=True, metavar="NAME=A:B:STEP|NAME=A:B:#N|NAME:A:B:NUM",
              help="second axis of the slice")
@click.option("--fix", "fixed", multiple=True, metavar="NAME=VALUE",
              help="a fixed state off the slice (repeatable; with --model a unit such as um too) [default 0]")
@click.option("--attractor-tol", default=0.01, show_default=True, type=float,
              help="relative tolerance on r_min / r_max for two starts to share an attractor")
@click.option("--capture-tol", default=0.05, show_default=True, type=float,
              help="early stopping: distance to an attractor's Poincaré points, relative to its size")
@click.option("--no-early-stop", is_flag=True, help="run every start for the full --periods")
@click.option("--out", "out", default=None, metavar="STORE.zarr",
              help="write the map to this Zarr store, row by row as the starts finish")
@click.option("--resume", is_flag=True, help="continue the map a killed run left in --out")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the map")
@click.option("--workers", type=int, default=None, metavar="N",
              help="local worker processes [default: every core; 0: in this process]")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="run on the Dask cluster at ADDRESS instead")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--quiet", "-q", is_flag=True, help="no progress bar")
@model_options
def basin_command(x_axis, y_axis, fixed, attractor_tol, capture_tol, no_early_stop, out, resume, plot_path,
                  workers, scheduler, as_json, quiet, machine, units, model_path, model_values, **values):
    """Label a grid of initial states by the attractor each reaches (basins of attraction).

    With ``--model FILE.toml``: any model, over two of its state coordinates
    (``--x NAME:…`` with NAME one of its state names), every start run for
    the full ``--periods``.
    """
    from ..transients.basins import run_basin

    if model_path is not None:
        return _model_basin(model_path, model_values, x_axis, y_axis, fixed, attractor_tol, out, plot_path,
                            scheduler, workers, as_json, values, units)
    if model_values:
        raise ParameterError("value", "needs --model FILE.toml")
    units = resolved_units(units, machine is not None, "--machine FILE.toml")
    x_axis, y_axis = _builtin_axis(x_axis, "x"), _builtin_axis(y_axis, "y")
    if workers is not None and scheduler:
        raise ParameterError("workers", "not with --scheduler (the cluster's workers run the map)")
    figure = None  # the plot layer's saver, loaded (with matplotlib) only for --plot
    if plot_path is not None:  # outputs before any work, as for a sweep
        writable_file(plot_path, "plot")
        from ..plots.basin import save_basin_figure as figure
    if out is not None:
        writable_folder(out, "out", create=False)
    options, rotor = apply_machine(collect_options(values), machine, units)
    try:
        report = run_basin(options, x_axis, y_axis, list(fixed), attractor_tol=attractor_tol,
                           capture_tol=capture_tol, early_stop=not no_early_stop, out=out, resume=resume,
                           plot_path=plot_path, workers=workers, scheduler=scheduler,
                           progress=not quiet and not as_json, figure=figure)
    except OSError as exc:
        kept = (f"The rows written before the failure are kept in {out}; free the space or fix the folder, then "
                "run again with --resume." if out else "Nothing was kept: run again with --out STORE.zarr to keep "
                "the map as it is computed.")
        raise failed_after_work(exc.filename or out or plot_path, exc, kept) from None
    if rotor is not None:
        from ..model.si import basin_si

        report["si"] = basin_si(report, rotor, float(options["speed"]))
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=float))
        return
    click.echo(f"rotorrub basin  shape {report['shape'][0]}x{report['shape'][1]}  "
               f"early-stopped {100 * report['early_stopped']:.1f}%  failed {report['failed']}")
    for a in report["attractors"]:
        click.echo(f"  {a['label']:>2}  {a['motion']:<18} {a['periodicity']:<15} r {a['r_min']:.4f}..{a['r_max']:.4f}"
                   f"  share {a['share']:.3f} [{a['share_low']:.3f}, {a['share_high']:.3f}]")
    if units == "si":
        si = report["si"]
        click.echo(f"speed (SI)  {si['speed_rpm']:.1f} rpm; radii at the stator (clearance {si['clearance_um']:.2f} µm):")
        for a in si["attractors"]:
            click.echo(f"  {a['label']:>2}  r {a['r_min_um']:.2f}..{a['r_max_um']:.2f} µm")
    for key in ("out", "plot"):
        if report.get(key):
            click.echo(f"{key:<8}{report[key]}")


def _builtin_axis(text: str, option: str) -> str:
    """The built-in's axis in any form of the one range syntax, as the ``NAME:START:STOP:NUM`` it reads (its
    states are in clearances: no unit)."""
    from ..model.ranges import parse_axis
    from ..transients.slice import STATE_NAMES

    if "=" not in str(text):
        return text  # the old form, read (and checked) by rotorrub.transients.slice.BasinAxis.parse
    name, values = parse_axis(text, STATE_NAMES, option)
    if values.unit is not None:
        raise ParameterError(option, f"got {text!r}: the built-in rotor's states are nondimensional (clearances); "
                                     "allowed: numbers without a unit")
    v = values.magnitudes
    return f"{name}:{float(v[0])!r}:{float(v[-1])!r}:{v.size}"


def _model_basin(model_path, model_values, x_axis, y_axis, fixed, attractor_tol, out, plot_path, scheduler,
                 workers, as_json, values, units):
    from ..model.parameters import SimulationSettings
    from ..transients.model_basin import model_basin

    for name, given in (("out", out), ("plot", plot_path), ("scheduler", scheduler)):
        if given:
            raise ParameterError(name, "not available with --model yet; allowed: --json or the summary")
    model, sim, _ = resolve_model(model_path, model_values, collect_options(values), {*_MODEL_FLAGS.values(), "friction"})
    from ..study.resources import check_basin_size  # the grid's size, before any start is made (issue 24)

    check_basin_size(x_axis, y_axis, model.n_states, workers)
    units = resolved_units(units, model.scales is not None, "a --model with SI scales")
    from ..model.conversion import model_basin_si, state_to_model
    from ..model.ranges import parse_axis

    axes = []
    for text, option in ((x_axis, "x"), (y_axis, "y")):
        name, axis_values = parse_axis(text, model.state_names, option)
        axes.append((name, state_to_model(model, name, axis_values, option)))
    check_basin_size(len(axes[0][1]), len(axes[1][1]), model.n_states, workers)  # the NAME=RANGE forms too
    pairs = {}
    for item in fixed:
        name, sep, value = str(item).partition("=")
        if not sep or not value.strip() or "," in value or ":" in value:
            raise ParameterError("fix", f"got {item!r}; allowed: NAME=VALUE with a number, or a value with a unit "
                                        "(e.g. q3=10 um)")
        pairs[name.strip()] = float(state_to_model(model, name.strip(), value.strip(), "fix")[0])
    report = model_basin(model, axes[0], axes[1], pairs, SimulationSettings(**sim), attractor_tol=attractor_tol,
                         workers=0 if workers is None else workers)
    report["units"] = units
    if units == "si":
        report["si"] = model_basin_si(report, model)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=float))
        return
    click.echo(f"rotorrub basin  model {report['model']}  {report['x']['name']} x {report['y']['name']}  "
               f"shape {report['shape'][0]}x{report['shape'][1]}  failed {report['failed']}")
    for a in report["attractors"]:
        click.echo(f"  {a['label']:>2}  {a['motion']:<18} {a['periodicity']:<15} r {a['r_min']:.4f}..{a['r_max']:.4f}"
                   f"  share {a['share']:.3f} [{a['share_low']:.3f}, {a['share_high']:.3f}]")
    if units == "si":
        si = report["si"]
        clear = ", ".join(f"{c:.2f}" for c in si["clearance_um"])
        click.echo(f"speed (SI)  {si['speed_rpm']:.1f} rpm; radii at the first contact (clearance {clear} µm):")
        for a in si["attractors"]:
            click.echo(f"  {a['label']:>2}  r {a['r_min_um']:.2f}..{a['r_max_um']:.2f} µm")
