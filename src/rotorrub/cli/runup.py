"""``rotorrub runup``: a run-up or coast-down through a speed range at a given rate."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..model.parameters import FRICTION_LAWS, MODEL_FIELDS, SETTINGS_FIELDS, ParameterError
from ._output import failed_after_work, writable_file
from .group import cli
from ._machine import apply_machine, machine_options, resolved_units
from .run import _MODEL_FLAGS, collect_options

# the model options of `rotorrub run` but the speed and its rate (--from/--to/--rate set them)
_RAMP_MODEL = {flag: name for flag, name in _MODEL_FLAGS.items() if name not in ("speed", "speed_rate")}
_RAMP_SETTINGS = {"samples-per-period": "samples_per_period", "rtol": "rtol", "atol": "atol", "max-steps": "max_steps"}


def ramp_options(func):
    """The model and numerics options of a ramp (no ``--speed``: ``--from``/``--to``/``--rate`` replace it)."""
    for flag, name in reversed(list(_RAMP_SETTINGS.items())):
        spec = SETTINGS_FIELDS[name]
        func = click.option(f"--{flag}", name, default=None, metavar="INT" if spec.integer else "FLOAT",
                            help=f"{spec.long_name} [default {spec.default:g}; {spec.allowed()}]")(func)
    func = click.option("--x0", "x0", default=None, metavar="A,B,C,D",
                        help="initial state before the lead-in [default: at rest, centred]")(func)
    func = click.option("--friction", "friction", default=None, metavar="|".join(FRICTION_LAWS),
                        help="friction law [default ramp]")(func)
    for flag, name in reversed(list(_RAMP_MODEL.items())):
        spec = MODEL_FIELDS[name]
        func = click.option(f"--{flag}", name, default=None, metavar="FLOAT",
                            help=f"{spec.symbol}: {spec.long_name} [default {spec.default:g}; {spec.allowed()}]")(func)
    return func


@cli.command("runup")
@click.option("--from", "speed_from", required=True, metavar="FLOAT", help="speed at the start of the ramp")
@click.option("--to", "speed_to", required=True, metavar="FLOAT", help="speed at its end (below --from: a coast-down)")
@click.option("--rate", "rate", required=True, metavar="FLOAT", help="|dΩ/dτ|, the speed change per unit τ")
@click.option("--lead-in", "lead_in", default="200", metavar="INT",
              help="constant-speed periods at --from before the ramp [default 200]")
@ramp_options
@machine_options
@click.option("--json", "as_json", is_flag=True, help="print one JSON object: one entry per revolution")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the trace and the spectrogram")
@click.option("--out", "out", default=None, metavar="RAMP.zarr",
              help="also write the ramp's samples to this new Zarr store (rotorrub plot RAMP.zarr --kind spectrogram)")
def runup_command(speed_from, speed_to, rate, lead_in, as_json, plot_path, machine, units, out, **values):
    """Run the rotor from one speed to another at a given rate (docs/model.md §2 speed ramp)."""
    from ..transients.ramp_run import run_ramp

    figure = None  # the plot layer's saver, loaded (with matplotlib) only for --plot
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
        from ..plots.runup import save_ramp_figure as figure
    if out is not None:
        from ._output import writable_folder

        if Path(out).exists():
            raise ParameterError("out", f"{out!r} exists; allowed: a new folder (a ramp store is written once)")
        writable_folder(out, "out", create=False)
    given = collect_options(values)
    units = resolved_units(units, machine is not None, "--machine FILE.toml")
    # with a machine the nondimensional parameters need a speed: the ramp's start (replaced below)
    options, rotor = apply_machine({**given, "speed": speed_from} if machine else given, machine, units)
    if rotor is not None:  # with a machine --from/--to are speeds and --rate an acceleration, with units
        from ..model.machine import speed_ratio
        from ..model.si import rate_ratio

        options.pop("speed", None)
        options.pop("speed_rate", None)
        speed_from, speed_to = speed_ratio(rotor, speed_from, "from"), speed_ratio(rotor, speed_to, "to")
        rate = rate_ratio(rotor, rate, "rate")
    try:
        report = run_ramp(options, speed_from, speed_to, rate, lead_in, plot_path=plot_path, out=out, figure=figure)
    except OSError as exc:
        if plot_path is None:
            raise
        raise failed_after_work(plot_path, exc, "The ramp was computed but its figure could not be written; "
                                "run again without --plot to get its report.") from None
    if rotor is not None:
        from ..model.si import ramp_si

        report["si"] = ramp_si(report, rotor)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=float))
    else:
        click.echo(format_ramp(report))
        if units == "si":
            si = report["si"]
            peak = max(range(len(si["r_max_um"])), key=lambda i: si["r_max_um"][i]) if si["r_max_um"] else None
            click.echo(f"speed (SI)    {si['speed_rpm'][0]:.0f} .. {si['speed_rpm'][-1]:.0f} rpm"
                       + (f"; largest r {si['r_max_um'][peak]:.1f} µm at {si['speed_rpm'][peak]:.0f} rpm "
                          f"(clearance {si['clearance_um']:.1f} µm)" if peak is not None else ""))
    if report["status"] != "ok":  # a failed ramp: its report is printed all the same
        raise click.exceptions.Exit(1)


def format_ramp(report: dict) -> str:
    """A few lines about a ramp: its range, where the motion changes class, the largest r."""
    speed, motion, r_max = report["speed"], report["motion"], report["r_max"]
    lines = [f"rotorrub runup  {report['direction']} {report['speed_from']:g} -> {report['speed_to']:g}"
             f"  rate {abs(report['rate']):g}  ({len(speed)} revolutions)", f"status        {report['status']}"]
    if r_max:
        k = max(range(len(r_max)), key=r_max.__getitem__)
        lines.append(f"largest r     {r_max[k]:.4f} at speed {speed[k]:.4f}")
        changes = [f"{motion[0]} from {speed[0]:.3f}"]
        for i in range(1, len(motion)):
            if motion[i] != motion[i - 1]:
                changes.append(f"{motion[i]} from {speed[i]:.3f}")
        shown = changes[:8] + ([f"... {len(changes) - 8} more changes"] if len(changes) > 8 else [])
        lines.append("motion        " + "; ".join(shown))
    if report.get("plot"):
        lines.append(f"figure        {report['plot']}")
    return "\n".join(lines)
