"""``rotorrub branch``: continue a branch of steady states (docs/continuation.md) from the command line."""

from __future__ import annotations

import json

import click

from ..model.parameters import FRICTION_LAWS, MODEL_FIELDS, SETTINGS_FIELDS, ParameterError
from ._output import failed_after_work, writable_file
from .group import cli
from ._machine import apply_machine, machine_options, resolved_units
from ._model import model_options, resolve_model

STARTS = ("synchronous", "orbit")


def _model_options(func):
    """The model options of ``run``, generated from the same metadata (flag = field name, ``_`` → ``-``)."""
    for name in ("periods", "rtol", "atol", "max_steps"):
        spec = SETTINGS_FIELDS[name]
        func = click.option(f"--{name.replace('_', '-')}", name, default=None, metavar="INT" if spec.integer else "FLOAT",
                            help=f"start run (--from orbit): {spec.long_name} [default {spec.default:g}; {spec.allowed()}]")(func)
    func = click.option("--friction", "friction", default=None, metavar="|".join(FRICTION_LAWS),
                        help="friction law [default ramp]")(func)
    for name in reversed(list(MODEL_FIELDS)):
        spec = MODEL_FIELDS[name]
        default = "required: the start value" if spec.default is None else f"default {spec.default:g}"
        func = click.option(f"--{name.replace('_', '-')}", name, default=None, metavar="FLOAT",
                            help=f"{spec.symbol}: {spec.long_name} [{default}; {spec.allowed()}]")(func)
    return func


@cli.command("branch")
@_model_options
@machine_options
@click.option("--from", "start", default=None, metavar="|".join(STARTS) + "|dry-whip[:FAMILY]",
              help="synchronous: the synchronous whirl (an equilibrium of the rotating frame); "
                   "orbit: the periodic orbit a run from --x0 lands on; dry-whip[:FAMILY]: the backward whirl "
                   "of Black's seed (docs/dry-whip.md; on a model: the existence scan over --max-points speeds "
                   "up to --to) [default synchronous; with --model orbit]")
@click.option("--x0", "x0", default=None, metavar="A,B,C,D",
              help="orbit: the run's initial state (fixed frame) [default at rest]; "
                   "synchronous: a rotating-frame guess for Newton [default the closed form]")
@click.option("--vary", "vary", default="speed", metavar="NAME", help="the continued parameter [default speed]")
@click.option("--to", "to", default=None, metavar="VALUE", help="end value of the continued parameter")
@click.option("--max-points", "max_points", default=None, metavar="N",
              help="most points of the branch [default 500 (rotorrub.continuation.branch.DEFAULT_MAX_POINTS); "
                   "a branch that reaches it is stopped]")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the branch (stable solid, unstable dashed)")
@model_options
def branch_command(start, x0, vary, to, max_points, as_json, plot_path, machine, units, model_path, model_values,
                   **values):
    """Continue a branch of synchronous whirl or backward whirl and locate its bifurcations.

    With ``--model FILE.toml``: the period-N points of the stroboscopic map of
    any model, from the orbit a run from ``--x0`` (default the model's
    ``x0``) lands on, continued in ``--vary`` (one of the model's values).
    """
    from ..continuation import branch_from_options

    if model_path is not None:
        return _model_branch(model_path, model_values, start, x0, vary, to, max_points, as_json, plot_path, machine,
                             values, units)
    if model_values:
        raise ParameterError("value", "needs --model FILE.toml")
    units = resolved_units(units, machine is not None, "--machine FILE.toml")

    options, rotor = apply_machine({k: v for k, v in values.items() if v is not None}, machine, units)
    if rotor is not None and vary == "speed" and to is not None:
        from ..model.machine import speed_ratio

        to = repr(speed_ratio(rotor, to, "to"))  # with a machine, --to of the speed is a quantity
    from ..continuation.seeds import parse_start

    start = "synchronous" if start is None else start
    parse_start(start)  # synchronous, orbit, dry-whip[:FAMILY]; else exit 2 naming --from
    from ..continuation.api import check_max_points

    options.update(start=start, vary=vary, x0=x0, to=to)
    if max_points is not None:  # else the library's default (DEFAULT_MAX_POINTS)
        options["max_points"] = check_max_points(max_points)
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    branch = branch_from_options(options)
    if plot_path is not None and branch.points:
        from ..plots.branch import save_branch_figure

        try:
            save_branch_figure(branch, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The branch was computed but its figure could not be "
                                    "written; run again without --plot to get its report.") from None
    report = branch.to_dict()
    if rotor is not None:
        from ..model.si import branch_si

        report["si"] = branch_si(report, rotor)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False))
    else:
        click.echo(format_summary(branch, plot_path))
        if units == "si":
            click.echo(format_si(report["si"], branch.parameter))
    if branch.status == "failed":  # the report is printed all the same
        raise click.exceptions.Exit(1)


def format_si(si: dict, name: str) -> str:
    """The SI lines of ``branch --machine ... --units si``: the stable intervals and special points in rpm, r in µm."""
    unit, key = ("rpm", "speed_rpm") if name == "speed" else ("", name)
    lines = ["stable (SI)      " + ("; ".join(f"{iv['solution']} {iv['from']:.0f}..{iv['to']:.0f} {unit}"
                                              for iv in si["stable_intervals"]) or "none")]
    for s in si["special"]:
        lines.append(f"{s['type'] + ' (SI)':<16} {s[key]:.1f} {unit}  r_max {s['r_max_um']:.1f} µm at the stator")
    return "\n".join(lines)


def _model_branch(model_path, model_values, start, x0, vary, to, max_points, as_json, plot_path, machine, values,
                  units):
    from ..continuation.api import check_max_points
    from ..continuation.branch import DEFAULT_MAX_POINTS
    from ..continuation.seeds import parse_start
    from ..continuation.stroboscopic import model_branch
    from ..model.parameters import SimulationSettings

    if machine is not None:
        raise ParameterError("machine", "not available with --model (the model file gives the machine); allowed: "
                             "--value, --speed, --from, --vary, --to, --max-points, --x0, --json, --plot and the run "
                             "settings")
    kind, family = parse_start("orbit" if start is None else start)
    if kind == "synchronous":
        raise ParameterError("from", "got 'synchronous'; with --model allowed: orbit (the period-N point of the "
                             "stroboscopic map a run from --x0 lands on: a synchronous whirl is its period-1 point), "
                             "dry-whip, dry-whip:FAMILY")
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    options = {k: v for k, v in values.items() if v is not None}
    if x0 is not None:
        if kind == "dry-whip":
            raise ParameterError("x0", "the dry-whip seed is the start state; allowed: --x0 or --from dry-whip, "
                                 "not both")
        options["x0"] = x0
    model, sim, x0 = resolve_model(model_path, model_values, options, {*MODEL_FIELDS, "friction"})
    units = resolved_units(units, model.scales is not None, "a --model with SI scales")
    if kind == "dry-whip":
        return _model_dry_whip(model, family, vary, to, max_points, as_json, plot_path, sim, units)
    if vary not in model.parameters():
        raise ParameterError("vary", f"got {vary!r}; allowed: {', '.join(model.parameters())}")
    from ..model.conversion import model_branch_si, to_model

    end = None if to is None else to_model(model, vary, to, "to")  # "3000 rpm": the one conversion
    branch = model_branch(model, vary=vary, to=end,
                          max_points=DEFAULT_MAX_POINTS if max_points is None else check_max_points(max_points), x0=x0, simulation=SimulationSettings(**sim))
    if plot_path is not None and branch.points:
        from ..plots.branch import save_branch_figure

        try:
            save_branch_figure(branch, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The branch was computed but its figure could not be "
                                    "written; run again without --plot to get its report.") from None
    report = branch.to_dict()
    report["units"] = units
    if units == "si":
        report["si"] = model_branch_si(report, model)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False))
    else:
        click.echo(format_summary(branch, plot_path))
        if units == "si":
            click.echo(format_model_si(report["si"], branch.parameter))
    if branch.status == "failed":
        raise click.exceptions.Exit(1)


#: speeds of the existence scan of ``branch --model --from dry-whip`` when --max-points is not given
SCAN_SPEEDS = 5


def _model_dry_whip(model, family, vary, to, max_points, as_json, plot_path, sim, units):
    """``branch --model --from dry-whip``: say what can be continued, and run the existence scan (docs/dry-whip.md §3)."""
    from ..continuation.api import check_max_points
    from ..continuation.seeds import dry_whip_start, scan_speeds
    from ..transients.whirl_scan import ScanSettings, existence_scan
    from .whirl import format_scan_row, format_scan_summary, scan_header

    if vary != "speed":
        raise ParameterError("vary", f"got {vary!r}; with --model --from dry-whip allowed: speed (the scan's grid)")
    if to is None:
        raise ParameterError("to", "required with --model --from dry-whip: the last speed of the existence scan")
    if plot_path is not None:
        raise ParameterError("plot", "not available for the existence scan of --from dry-whip on a model; allowed: "
                             "--json, or --from orbit --plot")
    if sim:
        raise ParameterError(sorted(sim)[0], "not available for the existence scan (its runs follow its settling "
                             "criterion, docs/dry-whip.md §3); allowed: --speed, --to, --max-points, --value")
    from ..model.conversion import to_model

    end = to_model(model, "speed", to, "to")  # "3000 rpm": the one conversion
    count = SCAN_SPEEDS if max_points is None else check_max_points(max_points)
    seed = dry_whip_start(model, family)
    contact = model.contacts[0].name
    if seed.axisymmetric:
        line = (f"from dry-whip: model {model.name} is axisymmetric at contact {contact} (|h_c/h_d| < 1e-9): its "
                "backward whirl is a periodic orbit only in the frame rotating with the spin, which model branches do "
                f"not have (the built-in does); existence scan instead over {count} speeds")
    else:
        line = (f"from dry-whip: model {model.name} is anisotropic at contact {contact} (max |h_c/h_d| "
                f"{seed.isotropy:.3g}): its backward whirl is quasi-periodic in every frame, no periodic orbit to "
                f"continue; existence scan instead over {count} speeds")
    sc = model.scales if units == "si" else None
    grid = scan_speeds(model.speed, end, count)
    if not as_json:
        click.echo(line)
        click.echo(scan_header(model, sc))
    result = existence_scan(model, grid, "rolling" if family is None else [family], ScanSettings(), scales=model.scales,
                            progress=None if as_json else (lambda row: click.echo(format_scan_row(row, sc))))
    if as_json:
        click.echo(json.dumps({"kind": "existence_scan", "reason": line, "isotropy": seed.isotropy, **result},
                              allow_nan=False))
    else:
        click.echo(format_scan_summary(result, sc))


def format_model_si(si: dict, name: str) -> str:
    """The SI lines of ``branch --model``: the stable intervals and special points in rpm (a speed branch), r in µm."""
    unit, key = ("rpm", "speed_rpm") if name == "speed" else ("", name)

    def value(v):
        return "-" if v is None else f"{v:.1f}" if unit else f"{v:.6g}"

    lines = ["stable (SI)      " + ("; ".join(f"{iv['solution']} {value(iv['from'])}..{value(iv['to'])} {unit}".rstrip()
                                              for iv in si["stable_intervals"]) or "none")]
    for s in si["special"]:
        r = "-" if s["r_max_um"] is None else f"{s['r_max_um']:.2f}"
        lines.append(f"{s['type'] + ' (SI)':<16} {value(s[key])} {unit}  r_max {r} µm at the first contact")
    return "\n".join(lines)



def format_summary(branch, plot_path=None) -> str:
    """A few human-readable lines about a branch."""
    name = branch.parameter
    lines = [f"rotorrub branch  {branch.kind} in {name}", f"status           {branch.status}: {branch.reason}"]
    if branch.points:
        v = branch.values
        lines.append(f"points           {len(branch.points)}, {name} from {v[0]:g} to {v[-1]:g} (range {v.min():g}..{v.max():g})")
        stable = "; ".join(iv.text() for iv in branch.stable_intervals()) or "none"
        lines.append(f"stable           {stable}")
        unstable = "; ".join(iv.text() for iv in branch.intervals() if not iv.stable)
        if unstable:
            lines.append(f"unstable         {unstable}")
        for s in branch.special:
            lines.append(f"{s.type:<16} {name} {s.value:.8g}  r_max {s.r_max:.6g}  {s.detail}")
    if plot_path and branch.points:
        lines.append(f"figure           {plot_path}")
    return "\n".join(lines)
