"""``rotorrub campbell``: forward/backward natural frequencies vs speed (docs/model.md §4).

Parses the options, calls :func:`rotorrub.analysis.campbell.campbell`, writes the result
(JSON, a table, and optionally a figure). No numerics here.
"""

from __future__ import annotations

import json
import math

import click

from ..model.parameters import MODEL_FIELDS, ParameterError, RotorParameters
from ._output import failed_after_work, writable_file
from .group import cli
from ._model import model_options, resolve_model

MAX_SPEEDS = 1_000_000
MAX_SPEED = 1000.0  # far beyond any rotor (Ω̂ = 1 is the bearing's natural frequency); keeps ω² finite in JSON
MAX_RADIUS = 1e6
_SPEEDS_ALLOWED = (
    "a range 'start:stop:step' (stop included when it lies on the grid), 'start:stop:#N' (N speeds) "
    f"or a comma list '4,6.9' of numbers from 0 to {MAX_SPEED:g}; with --model a unit too ('1000:3000:25 rpm')"
)


def parse_speed_values(text: str):
    """``--speeds`` in the one range syntax (:mod:`rotorrub.model.ranges`): the magnitudes and their unit."""
    from ..model.ranges import parse_values

    return parse_values((text or "").strip(), "speeds", max_values=MAX_SPEEDS)


def parse_speeds(text: str) -> list[float]:
    """The built-in rotor's ``--speeds`` (Ω̂, no unit): ``"a:b:step"``, ``"a:b:#n"`` or ``"a,b,c"`` → the list.

    Raises :class:`~rotorrub.model.parameters.ParameterError` (field ``speeds``) on bad input.
    """
    values = parse_speed_values(text)
    if values.unit is not None:
        raise ParameterError("speeds", f"got {text!r}: the built-in rotor's speeds are nondimensional (Ω̂); "
                                       f"allowed: {_SPEEDS_ALLOWED}")
    out = values.magnitudes.tolist()
    if any(v < 0.0 or v > MAX_SPEED for v in out):
        raise ParameterError("speeds", f"got {text!r}; allowed: {_SPEEDS_ALLOWED}")
    return out


def model_speeds(model, text: str) -> list[float]:
    """``--speeds`` of a model in model units: numbers as they are, quantities by the one conversion
    (:func:`rotorrub.model.conversion.to_model`, value by value; a zero speed is zero in any unit)."""
    from ..model.conversion import to_model

    values = parse_speed_values(text)
    out = [0.0 if m == 0.0 else to_model(model, "speed", q, "speeds")
           for m, q in zip(values.magnitudes, values.quantities())]
    if any(v < 0.0 for v in out):
        raise ParameterError("speeds", f"got {text!r}; allowed: speeds >= 0")
    return out


def _json_ready(value):
    """Non-finite floats as ``null``: the output is always valid JSON (never ``Infinity``/``NaN``)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value


def _table(result: dict) -> str:
    cols = [("speed", result["speeds"]),
            ("lin FW", result["linear"]["forward"]), ("lin BW", result["linear"]["backward"]),
            ("stiff FW", result["stiffened"]["forward"]), ("stiff BW", result["stiffened"]["backward"])]
    if "annular" in result:
        r = result["annular"]["radius"]
        cols += [(f"ann FW r={r:g}", result["annular"]["forward"]), (f"ann BW r={r:g}", result["annular"]["backward"])]
    if "rolling" in result:
        cols += [("roll r", result["rolling"]["radius"]), ("roll BW", result["rolling"]["frequency"])]
    width = [max(10, len(name) + 1) for name, _ in cols]
    lines = ["".join(name.rjust(w) for (name, _), w in zip(cols, width))]
    for i in range(len(result["speeds"])):
        cells = []
        for (_, vals), w in zip(cols, width):
            v = vals[i]
            cells.append(("-" if v is None else f"{v:.4f}").rjust(w))
        lines.append("".join(cells))
    return "\n".join(lines)


def _model_campbell(model, speeds, as_json: bool, units: str, plot_path) -> None:
    from ..analysis.campbell import model_campbell, model_campbell_si

    result = model_campbell(model, speeds)
    result["model"] = model.name
    result["units"] = units
    if units == "si":
        si = model_campbell_si(result, model.scales)
        result["si"] = si
        for row, hz_row in zip(result["modes"], si["frequency_hz"]):
            for mode, hz in zip(row, hz_row):
                mode["frequency_hz"] = hz
    def save(result, path):
        from ..plots.campbell import save_model_campbell  # matplotlib only when a figure is asked for

        return save_model_campbell(result, path)

    _print_and_plot(result, as_json, format_model_campbell, save, plot_path)


def _print_and_plot(result: dict, as_json: bool, text, save, plot_path) -> None:
    """Print the result (JSON or ``text(result)``), then write its figure with ``save`` (a failure keeps the
    printed numbers: exit 1 saying so)."""
    click.echo(json.dumps(_json_ready(result), allow_nan=False) if as_json else text(result))
    if plot_path is not None:
        try:
            save(result, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The diagram's numbers were printed above.") from None
        if not as_json:
            click.echo(f"wrote {plot_path}")


def format_model_campbell(result: dict) -> str:
    """The text of ``campbell --model``: per speed, each mode's frequency (F forward, B backward whirl at the first
    contact), damping ratio ζ and log decrement δ; the real eigenvalues; the 1× critical speeds."""
    si = result.get("si")
    sp_unit, f_unit = ("rpm", "Hz") if si else ("", "rad/unit time")
    speeds = si["speeds_rpm"] if si else result["speeds"]
    lines = [f"model {result['model']}: modes of the linear part (speed{' in ' + sp_unit if si else ', model units'}; "
             f"frequency in {f_unit}, F forward / B backward whirl at the first contact; ζ damping ratio, "
             "δ log decrement)"]
    for i, (speed, row) in enumerate(zip(speeds, result["modes"])):
        freqs = si["frequency_hz"][i] if si else [m["frequency"] for m in row]
        cells = "  ".join(f"{f:.4f}{'-' if m['whirl'] is None else m['whirl'][0].upper()} ζ {m['damping_ratio']:.4f} "
                          f"δ {m['log_decrement']:.4f}" for f, m in zip(freqs, row))
        real = result["real"][i]
        if real:
            rates = si["real_per_s"][i] if si else [r["rate"] for r in real]
            cells += "  | real " + ", ".join(f"{v:+.4g}{' 1/s' if si else ''} {r['kind']}" for v, r in zip(rates, real))
        lines.append(f"{speed:10.{1 if si else 4}f}  {cells}")
    crit = si["critical_speeds"] if si else result["critical_speeds"]
    if crit:
        lines.append("critical speeds (1×, a mode's frequency equal to the spin speed):")
        for c in crit:
            at = f"{c['speed_rpm']:.5g} rpm ({c['frequency_hz']:.5g} Hz)" if si else f"{c['speed']:.6g}"
            lines.append(f"  {at}  mode {c['mode']} {c['whirl'] or 'whirl undetermined'}")
    else:
        lines.append("critical speeds (1×): none in the speed range")
    diverging = sum(r["kind"] == "diverging" for row in result["real"] for r in row)
    if diverging:
        lines.append(f"warning: {diverging} diverging real eigenvalue(s): the linear part is unstable there")
    return "\n".join(lines)


def _model_option(name: str, flag: str | None = None):
    spec = MODEL_FIELDS[name]
    return click.option(
        flag or f"--{name}",
        name,
        default=None,
        metavar="X",
        help=f"{spec.long_name} ({spec.symbol}; default {spec.default}).",
    )


@cli.command("campbell")
@click.option("--speeds", default="0:8:0.05", show_default=True, metavar="A:B:STEP|A:B:#N|A,B,... [UNIT]",
              help="Spin speeds: a range start:stop:step (stop included on the grid), start:stop:#N (N speeds) or a "
                   "comma list (docs/units.md, ranges); Ω̂ for the built-in, with --model model units or a unit "
                   "('1000:3000:25 rpm').")
@_model_option("Jp")
@_model_option("beta")
@click.option("--radius", default=None, metavar="R",
              help="Also give the full-annular-contact frequencies with k(r) = 1 + β(1 − 1/r) at this radius (>= 1).")
@click.option("--rolling", is_flag=True, help="Also give the zero-mean-slip backward-whirl predictor (radius, frequency; once called "
                   "the rolling predictor: the simulated whirls slip both ways every cycle).")
@_model_option("R")
@_model_option("zeta")
@_model_option("mu")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png",
              help="Write the Campbell diagram to FILE (.png, .svg or .pdf; missing folders are created).")
@click.option("--units", "units", default=None, metavar="nd|si",
              help="with --model: si (rpm, Hz, 1/s; the default where the model has SI scales) or nd (model units)")
@model_options
def campbell_command(speeds, Jp, beta, radius, rolling, R, zeta, mu, as_json, plot_path, units, model_path,
                     model_values):
    """Campbell diagram: forward and backward natural frequencies vs spin speed (docs/model.md §4).

    Linear (k = 1) and stiffened (k = 1 + β) systems; frequencies are positive
    magnitudes in rad per unit τ. With ``--model FILE.toml``: the modes of any
    model's linear part (eigenvalues of its linear state matrix; speeds and
    frequencies in the model's time unit, Hz added where it has SI scales).
    """
    from ..analysis.campbell import campbell

    if model_path is not None:
        from ._machine import resolved_units

        given = {k: v for k, v in {"Jp": Jp, "beta": beta, "R": R, "zeta": zeta, "mu": mu}.items() if v is not None}
        if radius is not None or rolling:
            raise ParameterError("model", "--radius and --rolling are options of the built-in rotor; "
                                 "allowed with --model: --speeds, --value, --units, --json, --plot")
        model, _, _ = resolve_model(model_path, model_values, given, set(given))
        units = resolved_units(units, model.scales is not None, "a --model with SI scales")
        values = model_speeds(model, speeds)
        if plot_path is not None:
            writable_file(plot_path, "plot")  # before any work
        return _model_campbell(model, values, as_json, units, plot_path)
    if units not in (None, "nd"):
        raise ParameterError("units", f"got {units!r}: the built-in rotor's Campbell diagram is nondimensional; "
                                      "allowed: nd (or --model with SI scales)")
    values = parse_speeds(speeds)
    if model_values:
        raise ParameterError("value", "needs --model FILE.toml")
    given = {k: v for k, v in {"Jp": Jp, "beta": beta, "R": R, "zeta": zeta, "mu": mu}.items() if v is not None}
    params = RotorParameters(speed=1.0, **given)
    if radius is not None:
        try:
            r = float(radius)
        except ValueError:
            r = float("nan")
        if not math.isfinite(r) or not 1.0 <= r <= MAX_RADIUS:
            raise ParameterError("radius", f"got {radius!r}; allowed: a finite number from 1 to {MAX_RADIUS:g}")
        radius = r
    if plot_path is not None:
        writable_file(plot_path, "plot")  # before any work
    result = campbell(values, params, radius=radius, rolling=rolling)

    def save(result, path):
        from ..plots.campbell import save_campbell  # matplotlib only when a figure is asked for

        return save_campbell(result, path)

    _print_and_plot(result, as_json, _table, save, plot_path)
