"""``rotorrub run``: one operating point from the command line."""

from __future__ import annotations

import json

import click

from ..model.parameters import (MODEL_FIELDS, SETTINGS_FIELDS, FRICTION_LAWS, ParameterError, RotorParameters,
                                SimulationSettings, aliasing_warning, check_spectrum_window, check_steady, split_options)
from ._output import failed_after_work, writable_file
from .group import cli
from ._machine import apply_machine, machine_options, resolved_units
from ._model import model_options, resolve_model

# command-line flag → library field name (flags follow the paper's symbols)
_MODEL_FLAGS = {
    "speed": "speed",
    "e": "e",
    "mu": "mu",
    "zeta": "zeta",
    "beta": "beta",
    "m": "m",
    "Jp": "Jp",
    "g": "g",
    "R": "R",
    "v-min": "v_min",
    "speed-rate": "speed_rate",
    "zeta-s": "zeta_s",
    "zeta-hc": "zeta_hc",
}
_SETTINGS_FLAGS = {
    "periods": "periods",
    "keep": "keep",
    "samples-per-period": "samples_per_period",
    "rtol": "rtol",
    "atol": "atol",
    "max-steps": "max_steps",
}


def point_options(func):
    """Attach the model and numerics options, generated from the parameter metadata."""
    for flag, name in reversed(list(_SETTINGS_FLAGS.items())):
        spec = SETTINGS_FIELDS[name]
        func = click.option(
            f"--{flag}", name, default=None, metavar="INT" if spec.integer else "FLOAT",
            help=f"{spec.long_name} [default {'min(200, periods)' if name == 'keep' else f'{spec.default:g}'}; "
                 f"{spec.allowed()}]",
        )(func)
    func = click.option("--x0", "x0", default=None, metavar="A,B,C,D",
                        help="initial state phi_x,phi_y,phi_x',phi_y', or dry-whip[:FAMILY] (a backward whirl's seed, "
                             "docs/dry-whip.md) [default: at rest, centred]")(func)
    func = click.option("--friction", "friction", default=None, metavar="|".join(FRICTION_LAWS),
                        help="friction law [default ramp]")(func)
    for flag, name in reversed(list(_MODEL_FLAGS.items())):
        spec = MODEL_FIELDS[name]
        default = "required" if spec.default is None else f"default {spec.default:g}"
        func = click.option(f"--{flag}", name, default=None, metavar="FLOAT",
                            help=f"{spec.symbol}: {spec.long_name} [{default}; {spec.allowed()}]")(func)
    return func


def settle_options(func):
    """``--settle`` and ``--max-periods`` (rotorrub.analysis.settle), for the commands that analyse a steady point."""
    func = click.option("--max-periods", "max_periods", default=None, metavar="INT",
                        help="with --settle extend: most periods of the extended run [default 5 × periods]")(func)
    return click.option("--settle", "settle", default=None, type=click.Choice(["off", "extend"]),
                        help="extend: continue a run whose kept window still drifts (unsettled), keep periods at "
                             "a time, until it settles or reaches --max-periods [default off]")(func)


def collect_options(values: dict) -> dict:
    """Drop options the user did not give (the library supplies the defaults)."""
    return {k: v for k, v in values.items() if v is not None}


@cli.command("run")
@point_options
@settle_options
@machine_options
@model_options
@click.option("--lyapunov", is_flag=True, help="also compute the Lyapunov spectrum (costs a few runs)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png",
              help="write the orbit / Poincaré / r(τ) / spectrum panel (the paper's Fig. 6/9)")
def run_command(lyapunov: bool, as_json: bool, plot_path: str | None, machine, units, model_path, model_values,
                **values):
    """Simulate one operating point (docs/model.md §2) and report its response.

    ``--model FILE.toml`` runs any rotor model instead of the built-in one
    (docs/models.md): the report then lists every contact.

    Exit code 0: the run succeeded; 1: the integration failed (the report, with
    its status and reason, is printed all the same); 2: bad input, refused
    before any work.
    """
    if model_path is not None:
        return _run_model(model_path, model_values, collect_options(values), lyapunov, as_json, plot_path, machine,
                          units)
    if model_values:
        raise ParameterError("value", "needs --model FILE.toml (the built-in rotor takes --e, --mu, ... instead)")
    units = resolved_units(units, machine is not None, "--machine FILE.toml")
    options, rotor = apply_machine(collect_options(values), machine, units)
    if "speed" not in options:
        raise ParameterError("speed", "required; allowed: a finite number > 0")
    model_opts, settings_opts = split_options(options)
    params = RotorParameters(**model_opts)  # every check before any work (the library checks again, at no cost)
    from ..continuation.seeds import is_dry_whip

    if is_dry_whip(options.get("x0")):  # --x0 dry-whip[:FAMILY]: Black's seed (docs/dry-whip.md §1)
        from ..analysis.dry_whip import parse_seed
        from ..continuation.seeds import builtin_seed

        seed = builtin_seed(params, parse_seed(options["x0"]), where="x0")
        options["x0"] = settings_opts["x0"] = ",".join(repr(v) for v in seed)
    check_steady(params.speed_rate)  # a ramp is summarised by `rotorrub runup`, not as a steady point
    settings = SimulationSettings(**settings_opts)
    check_spectrum_window(settings)
    warning = aliasing_warning(settings.samples_per_period, params.speed)
    if warning:
        click.echo(f"Warning: {warning}", err=True)
    figure = None  # the plot layer's saver, loaded (with matplotlib) only for --plot
    if plot_path is not None:
        writable_file(plot_path, "plot")
        from ..plots.point import save_point_figure as figure
    from ..analysis.point import run_operating_point

    try:
        report = run_operating_point(options, lyapunov=lyapunov, plot_path=plot_path, figure=figure)
    except OSError as exc:
        if plot_path is None:
            raise
        raise failed_after_work(plot_path, exc, "The run was computed but its figure could not be written; "
                                "run again without --plot to get its report.") from None
    if rotor is not None:
        from ..model.machine import physical_summary

        report["si"] = physical_summary(report, rotor)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=_json_default))
    else:
        click.echo(format_summary(report))
        if units == "si":
            click.echo(format_si_summary(report["si"]))
    if report["status"] != "ok":
        raise click.exceptions.Exit(1)


def _run_model(model_path, model_values, options, lyapunov, as_json, plot_path, machine, units):
    """``run --model``: any model, its contacts in the report (SI where the model has scales, else or with
    ``--units nd`` model units)."""
    if machine is not None:
        raise ParameterError("machine", "with --model the model file gives the machine; allowed: one of them")
    figure = None  # the plot layer's saver, loaded (with matplotlib) only for --plot
    if plot_path is not None:
        writable_file(plot_path, "plot")
        from ..plots.point import save_point_figure as figure
    model, settings_opts, x0 = resolve_model(model_path, model_values, options, {*_MODEL_FLAGS.values(), "friction"})
    units = resolved_units(units, model.scales is not None, "a --model with SI scales")
    if model.speed_rate != 0.0:  # a speed ramp: a transient, summarised per revolution as `runup --model` does
        if lyapunov or "settle" in settings_opts:
            raise ParameterError("lyapunov" if lyapunov else "settle", "not with a speed ramp (a transient, not a "
                                 "steady point); allowed: speed_rate = 0 for it")
        return _run_model_rate(model, settings_opts, x0, as_json, plot_path, units)
    check_spectrum_window(SimulationSettings(**settings_opts))
    if lyapunov:  # states × exponents, before any run (issue 24)
        from ..study.resources import check_tangent

        check_tangent(model.n_states)
    from ..analysis.point import run_model_point

    try:
        report = run_model_point(model, settings_opts, x0, lyapunov=lyapunov, plot_path=plot_path, figure=figure)
    except OSError as exc:
        if plot_path is None:
            raise
        raise failed_after_work(plot_path, exc, "The run was computed but its figure could not be written; "
                                "run again without --plot to get its report.") from None
    from ..model.conversion import contacts_in_model_units, speed_si

    report["units"] = units
    if units == "si":
        report.update(speed_si(model))
    elif model.scales is not None:
        report["contacts"] = contacts_in_model_units(report.get("contacts") or [], model.scales)
    if as_json:
        click.echo(json.dumps(report, allow_nan=False, default=_json_default))
    else:
        click.echo(format_model_summary(report, model, units))
        if report.get("plot"):
            click.echo(f"figure        {report['plot']}")
    if report["status"] != "ok":
        raise click.exceptions.Exit(1)


def _run_model_rate(model, settings_opts, x0, as_json, plot_path, units="si"):
    """``run --model`` with ``speed_rate`` (model file or ``--value speed_rate=...``): the ramp over ``--periods``."""
    from ..transients.ramp_run import run_model_rate
    from ._ramp_format import format_model_ramp

    figure = None
    if plot_path is not None:
        from ..plots.runup import save_model_ramp_figure as figure
    report = run_model_rate(model, settings_opts, x0, plot_path=plot_path, figure=figure)
    click.echo(json.dumps(report, allow_nan=False, default=_json_default) if as_json
               else format_model_ramp(report, units == "si" and report.get("si") is not None, "run"))
    if report["status"] != "ok":
        raise click.exceptions.Exit(1)


def format_model_summary(report: dict, model, units: str = "si") -> str:
    """The summary of a ``run --model`` point: per contact, in µm, rpm, Hz and N (``units`` si, the report's
    contacts in SI) or in model units (nd: lengths in L, frequencies in rad per unit time, speed Ω T)."""
    if units == "si":
        speed = f"{report['speed_rpm']:.1f} rpm"
        length, lunit, funit, force = 1e6, "µm", "Hz", "N"
    else:
        speed, length, lunit, funit, force = f"{model.speed:g}", 1.0, "", "rad/unit time", ""
    lines = [f"rotorrub run  model {model.name}  speed {speed}  ({model.n_states} states, "
             f"{len(model.contacts)} contact{'s' if len(model.contacts) != 1 else ''})",
             f"status        {report['status']}"]
    if report["status"] == "ok":
        if report.get("periodicity"):
            lines.append(f"periodicity   {report['periodicity']}")
        for c in report.get("contacts") or []:
            if c["r_max"] is None:
                continue
            lines.append(f"contact {c['name']}: r {c['r_min'] * length:.4g} .. {c['r_max'] * length:.4g} {lunit}  "
                         f"in contact {100 * c['contact_share']:.1f}%  {c['motion']} ({c['whirl']} whirl)  "
                         f"force max {c['force_max']:.4g} {force}".rstrip())
            unit = f" {lunit}" if lunit else ""
            lines.append(f"  penetration max {c['penetration_max'] * length:.4g}{unit} = "
                         f"{c['penetration_clearances']:.3g} clearances (valid up to "
                         f"{c['max_penetration'] * length:.4g}{unit})")
            if c["peaks"]:
                text = ", ".join(f"{pk['frequency']:+.4g}" for pk in c["peaks"][:4])
                lines.append(f"  peaks       {text} {funit}   (+ forward, − backward)")
        for p in report.get("probes") or []:
            lines.append(f"probe {p['name']}: r {p['r_min'] * length:.4g} .. {p['r_max'] * length:.4g} {lunit}" + (
                "  peaks " + ", ".join(f"{pk['frequency']:+.4g}" for pk in p["peaks"][:4]) + f" {funit}"
                if p["peaks"] else ""))
        for b in report.get("bearings") or []:
            lines.append(f"{b['name']}: load max {b['load_max']:.4g} N, mean {b['load_mean']:.4g} N")
        if report.get("lyapunov") is not None:
            lines.append("lyapunov      " + "  ".join(f"{v:+.5f}" for v in report["lyapunov"]))
        lines.extend(validity_lines(report))
    s = report["stats"]
    lines.append(f"integration   {s['steps']} steps, {s['rejected']} rejected, {s['elapsed_s'] * 1e3:.1f} ms")
    lines.extend(getattr(model, "summary_notes", list)())  # N-DOF rotors: bearings that follow the speed, truncation
    return "\n".join(lines)


def validity_lines(report: dict) -> list[str]:
    """The summary's validity line: only where a result is beyond the contact model's rule (docs/models.md)."""
    v = report.get("validity")
    return [f"validity      {v['reason']}"] if v and v.get("status") == "outside" else []


def _json_default(obj):
    try:
        return float(obj)
    except (TypeError, ValueError):
        return str(obj)


def format_summary(report: dict) -> str:
    """A few human-readable lines about one operating point."""
    p = report["params"]
    lines = [
        f"rotorrub run  speed {p['speed']:g}  e {p['e']:g}  mu {p['mu']:g}  ({p['friction']} friction)",
        f"status        {report['status']}",
    ]
    if report["status"] == "ok":
        lines.append(
            f"radius        r_min {report['r_min']:.4f}  r_max {report['r_max']:.4f}  "
            f"contact {100 * report['contact_fraction']:.1f}% of the kept window"
        )
        if "motion" in report:
            lines.append(f"motion        {report['motion']}, {report['periodicity']}{_settling(report)}")
        peaks = report.get("peaks") or []
        if peaks:
            text = ", ".join(f"{pk['frequency']:+.4f} ({pk['amplitude']:.3g})" for pk in peaks[:4])
            lines.append(f"peaks         {text}   (+ forward, − backward)")
        if report.get("lyapunov") is not None:
            lines.append("lyapunov      " + "  ".join(f"{v:+.5f}" for v in report["lyapunov"]))
        lines.extend(validity_lines(report))
    s = report["stats"]
    lines.append(f"integration   {s['steps']} steps, {s['rejected']} rejected, {s['elapsed_s'] * 1e3:.1f} ms")
    if report.get("kernels"):
        lines.append(format_kernels(report["kernels"]))
    if report.get("plot"):
        lines.append(f"figure        {report['plot']}")
    return "\n".join(lines)


def format_kernels(kernels: dict) -> str:
    """The line on the compiled kernels: loaded from the cache, or compiled (and how long), apart from the run."""
    names = ", ".join(kernels["families"])
    if all(k.get("already_loaded") for k in kernels["families"].values()):
        return f"kernels       {names} already loaded in this process"
    if kernels["from_cache"]:
        return f"kernels       {names} loaded from the cache in {kernels['load_s'] * 1e3:.0f} ms"
    return (f"kernels       {names} compiled in {kernels['load_s']:.1f} s (once; `rotorrub compile` "
            "does it ahead for every command)")


def _settling(report: dict) -> str:
    """What the summary says about settling: the drift of an unsettled window, the periods of an extended run."""
    run = report.get("periods_run")
    extended = "settle" in report.get("settings", {})
    if report.get("periodicity") == "unsettled":
        contraction = report.get("drift_contraction")
        how = "" if contraction is None else f", its steps ×{contraction:.2g} over the kept window"
        advice = (f"; not settled by max_periods = {report['settings']['max_periods']}" if extended
                  else "; --settle extend continues it")
        return f" (still drifting: Poincaré step {report['drift']:.2g} of its size per period{how}{advice})"
    if extended and run is not None:
        return f" (settled after {run} periods)"
    return ""


def format_si_summary(si: dict) -> str:
    """The SI lines of a run with ``--machine ... --units si`` (docs/units.md)."""
    lines = [f"speed (SI)    {si['speed_rpm']:.1f} rpm  {si['speed_hz']:.3f} Hz  "
             f"(natural frequency {si['natural_frequency_hz']:.3f} Hz)"]
    if si.get("r_max_um") is not None:
        lines.append(f"radius (SI)   {si['r_min_um']:.2f} .. {si['r_max_um']:.2f} µm at the stator "
                     f"(clearance {si['clearance_um']:.2f} µm); elastic contact force max "
                     f"{si['elastic_contact_force_max_N']:.4g} N")
    if si.get("peaks_hz"):
        lines.append("peaks (SI)    " + ", ".join(f"{f:+.3f} Hz" for f in si["peaks_hz"][:4]))
    return "\n".join(lines)
