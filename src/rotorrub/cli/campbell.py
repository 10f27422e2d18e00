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
    "a range 'start:stop:step' (step > 0, stop >= start, stop included when it lies on the grid) "
    f"or a comma list '4,6.9' of numbers from 0 to {MAX_SPEED:g}"
)


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise ParameterError("speeds", f"{what} {text!r} is not a number; allowed: {_SPEEDS_ALLOWED}") from None
    if not math.isfinite(v):
        raise ParameterError("speeds", f"{what} {text!r} is not finite; allowed: {_SPEEDS_ALLOWED}")
    return v


def parse_speeds(text: str) -> list[float]:
    """``"a:b:step"`` → ``[a, a+step, …]`` (``b`` included when on the grid) or ``"a,b,c"`` → the list.

    Raises :class:`~rotorrub.model.parameters.ParameterError` (field ``speeds``) on bad input.
    """
    text = (text or "").strip()
    if not text:
        raise ParameterError("speeds", f"got an empty value; allowed: {_SPEEDS_ALLOWED}")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError("speeds", f"got {text!r}; allowed: {_SPEEDS_ALLOWED}")
        a, b, step = (_number(s.strip(), w) for s, w in zip(parts, ("start", "stop", "step")))
        if step <= 0.0 or b < a:
            raise ParameterError("speeds", f"got {text!r}; allowed: {_SPEEDS_ALLOWED}")
        span = (b - a) / step
        n = int(math.floor(span + 1e-9))
        if n + 1 > MAX_SPEEDS:
            raise ParameterError("speeds", f"got {text!r}: {n + 1} speeds; allowed: at most {MAX_SPEEDS}")
        values = [round(a + i * step, 12) for i in range(n + 1)]
    else:
        values = [_number(s.strip(), "speed") for s in text.split(",")]
        if len(values) > MAX_SPEEDS:
            raise ParameterError("speeds", f"got {len(values)} speeds; allowed: at most {MAX_SPEEDS}")
    if any(v < 0.0 or v > MAX_SPEED for v in values):
        raise ParameterError("speeds", f"got {text!r}; allowed: {_SPEEDS_ALLOWED}")
    return values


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


def _model_campbell(model, speeds, as_json: bool) -> None:
    from ..analysis.campbell import model_campbell

    result = model_campbell(model, speeds)
    result["model"] = model.name
    if model.scales is not None:
        hz = 1.0 / (2.0 * math.pi * model.scales.time_s)
        for row in result["modes"]:
            for mode in row:
                mode["frequency_hz"] = mode["frequency"] * hz
    if as_json:
        click.echo(json.dumps(_json_ready(result), allow_nan=False))
        return
    click.echo(f"model {model.name}: modes of the linear part (frequency, rad per unit time; F forward, "
               "B backward whirl at the first contact)")
    for speed, row in zip(result["speeds"], result["modes"]):
        cells = "  ".join(f"{m['frequency']:.4f}{'' if m['whirl'] is None else m['whirl'][0].upper()}" for m in row)
        click.echo(f"{speed:10.4f}  {cells}")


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
@click.option("--speeds", default="0:8:0.05", show_default=True, metavar="A:B:STEP|A,B,...",
              help="Spin speeds Ω̂: a range start:stop:step (stop included on the grid) or a comma list.")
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
@model_options
def campbell_command(speeds, Jp, beta, radius, rolling, R, zeta, mu, as_json, plot_path, model_path, model_values):
    """Campbell diagram: forward and backward natural frequencies vs spin speed (docs/model.md §4).

    Linear (k = 1) and stiffened (k = 1 + β) systems; frequencies are positive
    magnitudes in rad per unit τ. With ``--model FILE.toml``: the modes of any
    model's linear part (eigenvalues of its linear state matrix; speeds and
    frequencies in the model's time unit, Hz added where it has SI scales).
    """
    from ..analysis.campbell import campbell

    values = parse_speeds(speeds)
    if model_path is not None:
        given = {k: v for k, v in {"Jp": Jp, "beta": beta, "R": R, "zeta": zeta, "mu": mu}.items() if v is not None}
        if radius is not None or rolling or plot_path is not None:
            raise ParameterError("model", "--radius, --rolling and --plot are options of the built-in rotor; "
                                 "allowed with --model: --speeds, --value, --json")
        model, _, _ = resolve_model(model_path, model_values, given, set(given))
        return _model_campbell(model, values, as_json)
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
    if as_json:
        click.echo(json.dumps(_json_ready(result), allow_nan=False))
    else:
        click.echo(_table(result))
    if plot_path is not None:
        from ..plots.campbell import save_campbell

        try:
            save_campbell(result, plot_path)
        except OSError as exc:
            raise failed_after_work(plot_path, exc, "The diagram's numbers were printed above.") from None
        if not as_json:
            click.echo(f"wrote {plot_path}")
