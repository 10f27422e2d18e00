"""``rotorrub map``: a two-parameter chart of motion regions with the continued boundary curves (docs/maps.md).

Parses the options (or a ``[map]`` study file: :mod:`rotorrub.transients.map_study`), calls
:func:`rotorrub.transients.motion_map.motion_map` or, with ``--out``, the store's runner
:func:`rotorrub.transients.map_store.run_map`, prints or draws the result; no numerics here. The two
axes are given as ranges ``A:B:STEP`` (:func:`rotorrub.transients.map_study.parse_range`).
"""

from __future__ import annotations

import json

import click

from ..model.parameters import MODEL_FIELDS, ParameterError
from ..transients.map_study import MAX_AXIS, RANGE_ALLOWED, parse_range  # noqa: F401  (parse_range: the axes)
from ._output import failed_after_work, writable_file, writable_folder
from .group import cli

def _options(func):
    for name in reversed(list(MODEL_FIELDS)):
        spec = MODEL_FIELDS[name]
        func = click.option(f"--{name.replace('_', '-')}", name, default=None, metavar="VALUE|A:B:STEP",
                            help=f"{spec.symbol}: {spec.long_name} (a range for the --vary/--and axes) "
                                 f"[{spec.allowed()}]")(func)
    return func


@cli.command("map")
@click.argument("study", metavar="[STUDY.toml]", required=False, type=click.Path(dir_okay=False))
@click.option("--vary", "first", default=None, metavar="NAME", help="the horizontal axis [default speed]")
@click.option("--and", "second", default=None, metavar="NAME", help="the vertical axis (e.g. mu, e) [required]")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the map with its curves")
@click.option("--no-curves", "no_curves", is_flag=True, help="the regions only (no codim-2 continuation)")
@click.option("--out", "out", default=None, metavar="MAP.zarr", type=click.Path(file_okay=False),
              help="write the map to this Zarr store as its rows finish (read it with `rotorrub info`, `rotorrub plot`)")
@click.option("--resume", is_flag=True, help="continue (and repair) the map stored at --out")
@click.option("--workers", default=None, metavar="N",
              help="local worker processes for the rows [default: every core; 0: in this process]")
@click.option("--machine", "machine", default=None, metavar="FILE.toml",
              help="a [machine] table (docs/units.md): the speed axis then in rpm ('1000:8000:50 rpm'), the e axis "
                   "in µm ('20:150:5 um'), drawn and summarised in those units")
@_options
def map_command(study, first, second, as_json, plot_path, no_curves, out, resume, workers, machine, **values):
    """Chart the regions (no contact, partial rub, full forward rub, backward whirl; coexistence) over two
    parameters from branches, with the continued boundaries (contact, fold, Hopf, grazing; the backward whirl's
    existence boundary) over them (docs/maps.md). STUDY.toml: a [map] study file instead of the axis options."""
    if study is not None:
        given = [f"--{k}" for k, v in (("vary", first), ("and", second), *values.items()) if v is not None]
        if given or no_curves:
            raise ParameterError((given[0] if given else "--no-curves").lstrip("-"),
                                 "not with STUDY.toml (the study file sets the map); allowed: --out, --resume, "
                                 "--workers, --json, --plot")
        from ..transients.map_study import load_map_study

        if machine is not None:
            raise ParameterError("machine", "not with STUDY.toml; allowed: the axis options with --machine")
        request = load_map_study(study)
    else:
        request = _request(first or "speed", second, values, no_curves, machine)
    run_request(request, out, resume, _workers(workers), as_json, plot_path)


def _request(first, second, values, no_curves, machine=None) -> dict:
    """The map the options ask for (as :func:`rotorrub.transients.map_study.load_map_study` returns one)."""
    from ..continuation.problem import CONTINUABLE
    from ..model.parameters import RotorParameters
    from ..transients.motion_map import check_axes

    if second is None:
        raise ParameterError("and", f"required (the vertical axis); allowed: {', '.join(CONTINUABLE)}")
    if first == second:
        raise ParameterError("and", f"got {second!r} twice; allowed: a parameter other than --vary {first!r}")
    for name, option in ((first, "vary"), (second, "and")):
        if name not in CONTINUABLE:
            raise ParameterError(option, f"got {name!r}; allowed: {', '.join(CONTINUABLE)}")
        if values.get(name) is None:
            raise ParameterError(name, f"required as the --{option} axis; allowed: {RANGE_ALLOWED}")
    if machine is not None:
        from ..transients.map_study import machine_request

        texts = {name: values.pop(name) for name in (first, second)}
        request = machine_request(machine, first, second, texts, {k: v for k, v in values.items() if v is not None},
                                  curves=not no_curves)
        check_axes(first, request["first_values"], second, request["second_values"])
        return request
    axes = {name: parse_range(values.pop(name), name) for name in (first, second)}
    check_axes(first, axes[first], second, axes[second])  # the grid's size, before any work
    fixed = {k: v for k, v in values.items() if v is not None}
    fixed[first] = axes[first][0]
    fixed[second] = axes[second][0]
    return {"params": RotorParameters(**fixed), "first": first, "first_values": axes[first], "second": second,
            "second_values": axes[second], "curves": not no_curves}


def run_request(request: dict, out, resume: bool, workers: int, as_json: bool, plot_path, quiet: bool = False) -> None:
    """Compute the map ``request`` (into the store ``out`` when given), then print (unless ``quiet``) and draw it."""
    from ..transients.motion_map import check_axes, motion_map

    first, second = request["first"], request["second"]
    check_axes(first, request["first_values"], second, request["second_values"])
    if resume and out is None:
        raise ParameterError("resume", "needs --out (the store to continue); allowed: --out MAP.zarr --resume")
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    args = (request["params"], first, request["first_values"], second, request["second_values"])
    if out is not None:
        from ..transients.map_store import run_map

        writable_folder(out, "out", create=False)
        try:
            result, repaired = run_map(*args, out, curves=request["curves"], resume=resume, workers=workers,
                                       scales=request.get("scales"))
        except OSError as exc:
            raise failed_after_work(exc.filename or out, exc, f"The rows written before the failure are kept in {out}; "
                                    "free the space or fix the folder, then run again with --resume.") from None
        if repaired is not None and not as_json:
            click.echo(f"repaired         {'; '.join(repaired.lines(limit=3))}", err=True)
    else:
        result = motion_map(*args, curves=request["curves"], workers=workers, scales=request.get("scales"))
    if plot_path is not None:
        from ..plots.motion_map import save_motion_map_figure

        try:
            save_motion_map_figure(result, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The map was computed but its figure could not be written; "
                                    "run again without --plot to get its report.") from None
    report = result.to_dict()
    if out is not None:
        report["store"] = str(out)
    if quiet:
        return
    click.echo(json.dumps(report, allow_nan=False) if as_json else format_summary(report, plot_path))


def sweep_map(study_file: str, out: str, resume: bool, quiet: bool, workers, scheduler) -> bool:
    """``rotorrub sweep STUDY.toml --out MAP.zarr`` of a ``[map]`` study; ``False`` (nothing done) for another study."""
    from ..transients.map_study import is_map_study, load_map_study

    if not is_map_study(study_file):
        return False
    if scheduler is not None:  # never silently ignored
        raise ParameterError("scheduler", f"got {scheduler!r}: a [map] study runs on local workers; allowed: no "
                                          "--scheduler (--workers N)")
    run_request(load_map_study(study_file), out, resume, _workers(workers), False, None, quiet)
    return True


def _workers(text) -> int:
    """``--workers``: an integer 0..4096; None: every core this process may use."""
    if text is None:
        from ..study.backends import default_workers

        return default_workers()
    try:
        n = int(str(text).strip())
    except ValueError:
        n = -1
    if not 0 <= n <= 4096:
        raise ParameterError("workers", f"got {text!r}; allowed: an integer 0..4096 (0: in this process)")
    return n


def format_summary(report: dict, plot_path=None) -> str:
    """The text report: cells per region, the curves with their codim-2 points, the timing and notes."""
    first, second = report["first"], report["second"]
    xs, ys = report[first], report[second]
    lines = [f"map              {first} {xs[0]:g}..{xs[-1]:g} ({len(xs)}) x {second} {ys[0]:g}..{ys[-1]:g} ({len(ys)})"]
    for name, values in ((first, xs), (second, ys)):
        scale = (report.get("scales") or {}).get(name)
        if scale:
            f = scale["factor"]
            lines.append(f"in units         {name} {values[0] * f:.6g}..{values[-1] * f:.6g} {scale['unit']}")
    lines.append("cells            " + ", ".join(f"{k} {v}" for k, v in report["counts"].items() if v))
    lines.append(f"unsteady         {report['unsteady']} cells without a stable steady state (drawn as partial rub)")
    for c in report["curves"]:
        pts = c["points"]
        lines.append(f"curve            {c['kind']} of {c['solution']}: {len(pts)} points, {c['status']}")
        for s in c["special"]:
            lines.append(f"  {s['type']:<22} {first} {s[first]:.6g}, {second} {s[second]:.6g}")
    t = report["timing"]
    lines.append(f"time             {t['wall_s']:.1f} s wall, {t['cpu_s']:.1f} s CPU")
    for note in report["notes"]:
        lines.append(f"note             {note}")
    if report.get("store"):
        lines.append(f"store            {report['store']}")
    if plot_path is not None:
        lines.append(f"figure           {plot_path}")
    return "\n".join(lines)


def format_map_info(info: dict) -> str:
    """``rotorrub info MAP.zarr``: the human-readable form of :func:`rotorrub.transients.map_store.map_summary`."""
    from ._output import printable

    axes = "  ".join(f"{a['name']} {a['start']:g} … {a['stop']:g} ({a['num']})" for a in info["axes"])
    lines = [f"{printable(info['path'])}  (map store, rotorrub {info.get('rotorrub_version')})",
             f"  axes   {axes}",
             "  fixed  " + ", ".join(f"{k}={v}" for k, v in info["fixed"].items()),
             f"  rows   {info['rows_done']}/{info['rows']} done" + (" — complete" if info["complete"] else "")]
    if info["counts"]:
        lines.append("  cells  " + ", ".join(f"{k} {v}" for k, v in info["counts"].items() if v))
    for c in info["curves"]:
        special = f" ({', '.join(c['special'])})" if c["special"] else ""
        lines.append(f"  curve  {c['kind']} of {c['solution']}: {c['points']} points, {c['status']}{special}")
    if info.get("model_identity"):
        lines.append(f"  model  sha256 {info['model_identity']['digest']}")
    t = info.get("timing") or {}
    if t:
        lines.append(f"  time   {t.get('wall_s', 0):.1f} s wall, {t.get('cpu_s', 0):.1f} s CPU on "
                     f"{t.get('workers', 0)} worker(s)")
    for problem in info["problems"]:
        lines.append(f"  {'DAMAGED ' if not problem.startswith('note:') else ''}{printable(problem)}")
    if not info["intact"]:
        lines.append("  repair: rerun the same `rotorrub map ... --out STORE --resume` (it recomputes the affected rows)")
    return "\n".join(lines)
