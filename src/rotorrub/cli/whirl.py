"""``rotorrub whirl``: the dry-whip families of a rotor, and the existence scan of its backward whirl (docs/dry-whip.md).

Parses the options, calls :func:`rotorrub.analysis.dry_whip.dry_whip_report` or
:func:`rotorrub.transients.whirl_scan.existence_scan`, prints the result. No
numerics here. The speed range of ``--scan`` is parsed by :func:`parse_scan`
(small and on its own, to be swapped for the shared range parser).
"""

from __future__ import annotations

import json
import math

import click

from ..model.parameters import FRICTION_LAWS, MODEL_FIELDS, ParameterError
from ._model import model_options, parse_values
from .group import cli

_BUILTIN = {"e": "e", "mu": "mu", "zeta": "zeta", "beta": "beta", "Jp": "Jp", "R": "R", "v-min": "v_min", "g": "g"}
_SCAN_ALLOWED = "START:STOP:STEP with an optional unit, e.g. '600:3000:200 rpm' or '0.4:1.2:0.1' (model units)"
MAX_SCAN = 500


def parse_scan(text: str) -> list:
    """``"600:3000:200 rpm"`` → ``["600 rpm", "800 rpm", …, "3000 rpm"]``; ``"0.4:0.8:0.2"`` → ``[0.4, 0.6, 0.8]``.

    STOP is included when it lies on the grid; STEP > 0, STOP ≥ START;
    ``ParameterError`` (field ``scan``) otherwise.
    """
    body, _, unit = str(text).strip().partition(" ")
    parts = body.split(":")
    try:
        a, b, step = (float(s) for s in parts) if len(parts) == 3 else (math.nan,) * 3
    except ValueError:
        a = b = step = math.nan
    if not all(math.isfinite(v) for v in (a, b, step)) or step <= 0.0 or b < a or a <= 0.0:
        raise ParameterError("scan", f"got {text!r}; allowed: {_SCAN_ALLOWED}, START > 0")
    n = int(math.floor((b - a) / step + 1e-9)) + 1
    if n > MAX_SCAN:
        raise ParameterError("scan", f"got {text!r}: {n} speeds; allowed: at most {MAX_SCAN}")
    values = [round(a + i * step, 12) for i in range(n)]
    unit = unit.strip()
    return [f"{v:g} {unit}" for v in values] if unit else values


def _families(text: str | None):
    if text is None or text in ("rolling", "all"):
        return text or "rolling"
    try:
        out = [int(s) for s in text.split(",")]
    except ValueError:
        out = []
    if not out or any(k < 1 for k in out):
        raise ParameterError("families", f"got {text!r}; allowed: rolling, all, or family numbers '1,3'")
    return out


def _plain(field: str, text) -> float:
    """A number of the built-in rotor without a machine (no units: it is nondimensional)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ParameterError(field, f"got {text!r}; allowed: a number (the built-in rotor is nondimensional; "
                             "quantities such as '800 rpm' need --machine FILE.toml)") from None


def _builtin_model(speed, values: dict, machine: str | None):
    """``(model, scales, to_model_speed)`` of the built-in rotor (with a machine: SI scales and speed quantities)."""
    from ..model.interface import Scales
    from ..model.overhung import OverhungRotor

    if machine is None:
        model = OverhungRotor.from_values(speed=1.0 if speed is None else speed, **values)
        return model, None, lambda s: _plain("scan", s)
    from ..model.machine import load_machine, machine_parameters, scales, speed_ratio

    rotor = load_machine(machine)
    params = machine_parameters(rotor, speed=speed, **values)
    s = scales(rotor)
    sc = Scales(length_m=s["stator_displacement_m"], time_s=1.0 / s["natural_frequency_rad_s"], force_N=s["force_N"])
    return OverhungRotor(params), sc, lambda q: speed_ratio(rotor, q, "scan")


@cli.command("whirl")
@click.option("--speed", default=None, metavar="SPEED",
              help="spin speed: model units, or a quantity ('800 rpm') for a model with scales or a machine")
@click.option("--contact", default=0, type=int, show_default=True, help="which contact (index)")
@click.option("--scan", default=None, metavar="A:B:STEP [UNIT]",
              help="existence scan: run from each seed at each speed until settled ('600:3000:200 rpm')")
@click.option("--families", default=None, metavar="rolling|all|1,3",
              help="with --scan: which families to start from [default rolling: |μ_needed| <= μ]")
@click.option("--from-rest", is_flag=True, help="with --scan: also run from rest at each speed, for comparison")
@click.option("--max-periods", default=None, type=int, metavar="INT",
              help="with --scan: most forcing periods of a run [default 600]")
@click.option("--units", default=None, type=click.Choice(["si", "nd"]),
              help="si (rpm, Hz, µm, N; the default where the model has scales) or nd (model units)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--machine", default=None, metavar="FILE.toml", help="the built-in rotor in SI: a [machine] table")
@click.option("--friction", default=None, type=click.Choice(FRICTION_LAWS), help="built-in: friction law")
@model_options
def whirl_command(speed, contact, scan, families, from_rest, max_periods, units, as_json, machine, friction,
                  model_path, model_values, **builtin):
    """Backward whirls in rolling contact (dry whip, Black's construction) and the friction each needs.

    Lists per family the whirl frequency, orbit radius, penetration, normal
    force and μ_needed beside the model's μ (docs/dry-whip.md). ``--scan``
    runs from each seed over a speed grid and classifies where each run
    settles: where the backward whirl exists and persists, rolling or slipping.
    """
    given = {k: v for k, v in builtin.items() if v is not None}
    if friction is not None:
        given["friction"] = friction
    if model_path is not None:
        if given or machine is not None:
            raise ParameterError(sorted(given)[0] if given else "machine", "is an option of the built-in rotor; "
                                 "with --model allowed: --value NAME=VALUE, --speed")
        from ..model.files import load_model

        model = load_model(model_path)
        values = parse_values(model_values)
        if speed is not None:
            values["speed"] = speed
        model = model.replace(**values) if values else model
        sc = model.scales

        def to_speed(s):
            return model.replace(speed=s).speed
    else:
        if model_values:
            raise ParameterError("value", "needs --model FILE.toml (the built-in rotor takes --e, --mu, ...)")
        values = {k: v if k == "friction" else _plain(k, v) for k, v in given.items()}
        if machine is None and speed is not None:
            speed = _plain("speed", speed)
        model, sc, to_speed = _builtin_model(speed, values, machine)
    if units == "si" and sc is None:
        raise ParameterError("units", "si needs scales: a model file with SI matrices or --machine FILE.toml")
    shown = sc if (units or ("si" if sc is not None else "nd")) == "si" else None
    if scan is None:
        if families is not None or from_rest or max_periods is not None:
            raise ParameterError("families" if families is not None else "from_rest" if from_rest else "max_periods",
                                 "is an option of --scan")
        from ..analysis.dry_whip import dry_whip_report

        report = dry_whip_report(model, None, contact, scales=sc)
        click.echo(json.dumps(report, allow_nan=False) if as_json else format_families(report, shown))
        return
    grid = [to_speed(s) for s in parse_scan(scan)]
    from ..transients.whirl_scan import ScanSettings, existence_scan

    settings = ScanSettings() if max_periods is None else ScanSettings(max_periods=max_periods)
    chosen = _families(families)
    if not as_json:
        click.echo(scan_header(model, shown, contact))
    result = existence_scan(model, grid, chosen, settings, contact, scales=sc, from_rest=from_rest,
                            progress=None if as_json else (lambda row: click.echo(format_scan_row(row, shown))))
    click.echo(json.dumps(result, allow_nan=False) if as_json else format_scan_summary(result, shown))


def _speed_text(speed, rpm, si) -> str:
    return f"{rpm:.1f} rpm" if si and rpm is not None else f"{speed:.6g}"


def format_families(report: dict, sc) -> str:
    """The families as a table: SI (Hz, µm, N) with scales ``sc``, model units without."""
    si = sc is not None
    head = (f"rotorrub whirl  model {report['model']}  speed {_speed_text(report['speed'], report.get('speed_rpm'), si)}"
            f"  contact {report['contact']}  clearance "
            + (f"{report['clearance_um']:.4g} µm" if si else f"{report['clearance']:.4g}") + f"  mu {report['mu']:g}")
    lines = [head]
    if not report["families"]:
        lines.append("no backward whirl in rolling contact at this speed")
    else:
        if si:
            lines.append("family   whirl Hz  whirl/spin      r µm   penetr. µm   force N  mu_needed  rolls  ellipticity")
        else:
            lines.append("family      whirl  whirl/spin         r  penetration     force  mu_needed  rolls  ellipticity")
        for f in report["families"]:
            w, r, p, n = ((f["frequency_hz"], f["radius_um"], f["penetration_um"], f["normal_force_N"]) if si
                          else (f["frequency"], f["radius"], f["penetration"], f["normal_force"]))
            lines.append(f"{f['number']:6d} {w:+10.4g} {f['whirl_over_spin']:+11.4g} {r:9.4g} {p:12.4g} {n:9.4g} "
                         f"{f['mu_needed']:+10.3g}  {'yes' if f['rolls'] else 'no':>5}  {_small(f['ellipticity']):>11}")
        lines.append(f"(mu_needed = |tangential| / normal force for rolling, signed: + against the forward slip; "
                     f"rolls: |mu_needed| <= mu = {report['mu']:g})")
    iso = report.get("isotropy")
    if iso is not None:
        lines.append("contact isotropy: axisymmetric (|h_c/h_d| < 1e-9): the whirls are circles" if iso < 1e-9 else
                     f"contact isotropy: max |h_c/h_d| {iso:.3g}: anisotropic: the backward whirl is an ellipse, "
                     "in general quasi-periodic in every frame (--scan finds where it persists)")
    for c in report.get("caveats") or []:
        lines.append(f"note: {c}")
    return "\n".join(lines)


def _small(v: float) -> str:
    """A ratio shown to 3 digits, rounding-error sizes (< 1e-9) as 0."""
    return "0" if abs(v) < 1e-9 else f"{v:.3g}"


def scan_header(model, sc, contact: int = 0) -> str:
    si = sc is not None
    cols = ("speed rpm" if si else "speed") + "  start      mu_needed  end                settled  periods  " + (
        "whirl Hz   r µm (min..max)      penetr. µm  force N   slip m/s" if si else
        "whirl      r (min..max)         penetration force     slip")
    name = model.contacts[contact].name if 0 <= contact < len(model.contacts) else contact
    return f"rotorrub whirl --scan  model {model.name}  contact {name}\n{cols}"


_SI_KEYS = {"whirl_frequency": "whirl_frequency_hz", "r_min": "r_min_um", "r_max": "r_max_um",
            "penetration_mean": "penetration_mean_um", "force_mean": "force_mean_N", "mean_slip": "mean_slip_m_s"}


def _get(end: dict, key: str, si: bool):
    return end.get(_SI_KEYS[key] if si else key)


def _fmt(v, spec=".4g") -> str:
    return "-" if v is None else format(v, spec)


def format_scan_row(row: dict, sc) -> str:
    si = sc is not None
    end = row["end"]
    speed = _speed_text(row["speed"], row.get("speed_rpm"), si).replace(" rpm", "")
    if row["start"] is None:
        return f"{speed:>9}  -          {end['status']}"
    cls = end["class"] if end["class"] else "-"
    need = "-" if row["family"] is None else f"{row['family']['mu_needed']:+.3g}"
    return (f"{speed:>9}  {row['start']:<10} {need:>9}  {cls:<18} {'yes' if row['settled'] else 'no':>7} {row['periods']:8d}  "
            f"{_fmt(_get(end, 'whirl_frequency', si), '+.4g'):>8}  "
            f"{_fmt(_get(end, 'r_min', si))}..{_fmt(_get(end, 'r_max', si)):<12} "
            f"{_fmt(_get(end, 'penetration_mean', si)):>10} {_fmt(_get(end, 'force_mean', si)):>8}  "
            f"{_fmt(_get(end, 'mean_slip', si), '+.3g')}")


def format_scan_summary(result: dict, sc) -> str:
    s = result["summary"]
    si = sc is not None and "backward_rpm" in s
    unit = " rpm" if si else ""

    def listed(values):
        return ", ".join(f"{v:.6g}" for v in values) + unit if values else "none"

    lines = [f"criterion: {result['criterion']}",
             f"backward whirl exists and persists at: {listed(s['backward_rpm' if si else 'backward_speeds'])}"
             f"  (mu {result['mu']:g})"]
    for start, entry in s["by_start"].items():
        kinds = sorted({c.replace("backward_", "") for c in entry["classes"]})
        lines.append(f"  from {start}: {listed(entry['rpm' if si else 'speeds'])} ({', '.join(kinds)})")
    return "\n".join(lines)


for _flag, _name in reversed(list(_BUILTIN.items())):
    _spec = MODEL_FIELDS[_name]
    whirl_command = click.option(f"--{_flag}", _name, default=None, metavar="FLOAT",
                                 help=f"built-in: {_spec.symbol}, {_spec.long_name}")(whirl_command)
