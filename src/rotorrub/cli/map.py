"""``rotorrub map``: a two-parameter chart of motion regions with the continued boundary curves (docs/maps.md).

Parses the options, calls :func:`rotorrub.transients.motion_map.motion_map`,
prints or draws the result; no numerics here. The two axes are given as
ranges ``A:B:STEP`` by :func:`parse_range` (small and on its own, to be swapped
for the shared range parser).
"""

from __future__ import annotations

import json
import math

import click

from ..model.parameters import MODEL_FIELDS, ParameterError
from ._output import failed_after_work, writable_file, writable_folder
from .group import cli

RANGE_ALLOWED = "A:B:STEP in model units, A < B, STEP > 0, e.g. '1:8:0.05'"
MAX_AXIS = 2000


def parse_range(text: str, name: str) -> list[float]:
    """``"1:8:0.05"`` → ``[1.0, 1.05, …, 8.0]`` (B included when on the grid, values ``A + k·STEP``);
    a :class:`ParameterError` naming ``name`` otherwise."""
    parts = str(text).strip().split(":")
    try:
        a, b, step = (float(s) for s in parts) if len(parts) == 3 else (math.nan,) * 3
    except ValueError:
        a = b = step = math.nan
    if not all(math.isfinite(v) for v in (a, b, step)) or step <= 0.0 or b <= a:
        raise ParameterError(name, f"got {text!r}; allowed: {RANGE_ALLOWED}")
    n = int(math.floor((b - a) / step + 1e-9)) + 1
    if n > MAX_AXIS:
        raise ParameterError(name, f"got {text!r}: {n} values; allowed: at most {MAX_AXIS}")
    return [round(a + k * step, 12) for k in range(n)]


def _options(func):
    for name in reversed(list(MODEL_FIELDS)):
        spec = MODEL_FIELDS[name]
        func = click.option(f"--{name.replace('_', '-')}", name, default=None, metavar="VALUE|A:B:STEP",
                            help=f"{spec.symbol}: {spec.long_name} (a range for the --vary/--and axes) "
                                 f"[{spec.allowed()}]")(func)
    return func


@cli.command("map")
@click.option("--vary", "first", default="speed", metavar="NAME", help="the horizontal axis [default speed]")
@click.option("--and", "second", required=True, metavar="NAME", help="the vertical axis (e.g. mu, e)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object instead of a summary")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png", help="draw the map with its curves")
@click.option("--no-curves", "no_curves", is_flag=True, help="the regions only (no codim-2 continuation)")
@click.option("--out", "out", default=None, metavar="MAP.zarr", type=click.Path(file_okay=False),
              help="write the map to this Zarr store as its rows finish (read it with `rotorrub info`, `rotorrub plot`)")
@click.option("--resume", is_flag=True, help="continue (and repair) the map stored at --out")
@click.option("--workers", default=None, metavar="N",
              help="local worker processes for the rows [default: every core; 0: in this process]")
@_options
def map_command(first, second, as_json, plot_path, no_curves, out, resume, workers, **values):
    """Chart the regions (no contact, partial rub, full forward rub, backward whirl; coexistence) over two
    parameters from branches, with the continued boundaries (contact, fold, Hopf, grazing; the backward whirl's
    existence boundary) over them (docs/maps.md)."""
    from ..continuation.problem import CONTINUABLE
    from ..model.parameters import RotorParameters
    from ..transients.motion_map import check_axes, motion_map

    if first == second:
        raise ParameterError("and", f"got {second!r} twice; allowed: a parameter other than --vary {first!r}")
    for name, option in ((first, "vary"), (second, "and")):
        if name not in CONTINUABLE:
            raise ParameterError(option, f"got {name!r}; allowed: {', '.join(CONTINUABLE)}")
        if values.get(name) is None:
            raise ParameterError(name, f"required as the --{option} axis; allowed: {RANGE_ALLOWED}")
    axes = {name: parse_range(values.pop(name), name) for name in (first, second)}
    check_axes(first, axes[first], second, axes[second])  # the grid's size, before any work
    workers = _workers(workers)
    if resume and out is None:
        raise ParameterError("resume", "needs --out (the store to continue); allowed: --out MAP.zarr --resume")
    fixed = {k: v for k, v in values.items() if v is not None}
    fixed[first] = axes[first][0]
    fixed[second] = axes[second][0]
    params = RotorParameters(**fixed)
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    if out is not None:
        from ..transients.map_store import run_map

        writable_folder(out, "out", create=False)
        try:
            result, repaired = run_map(params, first, axes[first], second, axes[second], out, curves=not no_curves,
                                       resume=resume, workers=workers)
        except OSError as exc:
            raise failed_after_work(exc.filename or out, exc, f"The rows written before the failure are kept in {out}; "
                                    "free the space or fix the folder, then run again with --resume.") from None
        if repaired is not None and not as_json:
            click.echo(f"repaired         {'; '.join(repaired.lines(limit=3))}", err=True)
    else:
        result = motion_map(params, first, axes[first], second, axes[second], curves=not no_curves, workers=workers)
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
    click.echo(json.dumps(report, allow_nan=False) if as_json else format_summary(report, plot_path))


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
