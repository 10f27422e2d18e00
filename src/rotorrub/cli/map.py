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
from ._output import failed_after_work, writable_file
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
@_options
def map_command(first, second, as_json, plot_path, no_curves, **values):
    """Chart the regions (no contact, partial rub, full forward rub, backward whirl; coexistence) over two
    parameters from branches, with the continued boundaries (contact, fold, Hopf, grazing; the backward whirl's
    existence boundary) over them (docs/maps.md)."""
    from ..continuation.problem import CONTINUABLE
    from ..model.parameters import RotorParameters
    from ..transients.motion_map import motion_map

    if first == second:
        raise ParameterError("and", f"got {second!r} twice; allowed: a parameter other than --vary {first!r}")
    for name, option in ((first, "vary"), (second, "and")):
        if name not in CONTINUABLE:
            raise ParameterError(option, f"got {name!r}; allowed: {', '.join(CONTINUABLE)}")
        if values.get(name) is None:
            raise ParameterError(name, f"required as the --{option} axis; allowed: {RANGE_ALLOWED}")
    axes = {name: parse_range(values.pop(name), name) for name in (first, second)}
    fixed = {k: v for k, v in values.items() if v is not None}
    fixed[first] = axes[first][0]
    fixed[second] = axes[second][0]
    params = RotorParameters(**fixed)
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    result = motion_map(params, first, axes[first], second, axes[second], curves=not no_curves)
    if plot_path is not None:
        from ..plots.motion_map import save_motion_map_figure

        try:
            save_motion_map_figure(result, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The map was computed but its figure could not be written; "
                                    "run again without --plot to get its report.") from None
    report = result.to_dict()
    click.echo(json.dumps(report, allow_nan=False) if as_json else format_summary(report, plot_path))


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
    if plot_path is not None:
        lines.append(f"figure           {plot_path}")
    return "\n".join(lines)
