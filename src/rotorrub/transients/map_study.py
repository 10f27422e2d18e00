"""The ``[map]`` study file: a motion map as a file, run by ``rotorrub sweep STUDY.toml`` or ``rotorrub map STUDY.toml``.

::

    title = "backward whirl, Ω × μ0"     # optional
    [map]
    vary = "speed"                       # the horizontal axis (default speed)
    and = "mu"                           # the vertical axis
    speed = "1:8:0.05"                   # the axes: ranges A:B:STEP in model units
    mu = "0:0.3:0.01"
    e = 0.353                            # any other model value
    curves = true                        # optional: false for the regions only

Every key is checked when the file is read (unknown keys and bad values named, with what is allowed); the axes
with :func:`parse_range`. The request is what ``rotorrub map --vary … --and … --out`` computes (docs/maps.md §5).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..model.parameters import MODEL_FIELDS, ParameterError, RotorParameters

RANGE_ALLOWED = "A:B:STEP in model units, A < B, STEP > 0, e.g. '1:8:0.05'"
MAX_AXIS = 2000
OWN_KEYS = ("vary", "and", "curves")


def parse_range(text: str, name: str) -> list[float]:
    """``"1:8:0.05"`` → ``[1.0, 1.05, …, 8.0]`` (B included when on the grid, values ``A + k·STEP``);
    a :class:`ParameterError` naming ``name`` otherwise (more than :data:`MAX_AXIS` values refused before any
    is made)."""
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


def is_map_study(source: str | Path) -> bool:
    """Whether a study file has a ``[map]`` table (so ``rotorrub sweep`` hands it to the map)."""
    try:
        return "map" in _toml(Path(source).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ParameterError):
        return False


def _toml(text: str) -> dict:
    import tomllib

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("study", f"not valid TOML: {exc}") from None


def load_map_study(source: str | Path) -> dict[str, Any]:
    """The map a ``[map]`` study file asks for: ``params``, ``first``, ``first_values``, ``second``,
    ``second_values``, ``curves``, ``title`` (every key checked; ParameterError naming the field)."""
    from ..continuation.problem import CONTINUABLE

    path = Path(source)
    try:
        data = _toml(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError("study", f"cannot read {str(path)!r} ({type(exc).__name__}); allowed: a TOML file") from None
    extra = sorted(set(data) - {"map", "title"})
    if extra:
        raise ParameterError(extra[0], "not a key of a [map] study; allowed: title, [map]")
    table = data.get("map")
    if not isinstance(table, dict):
        raise ParameterError("map", "allowed: a [map] table")
    unknown = sorted(set(table) - set(OWN_KEYS) - set(MODEL_FIELDS))
    if unknown:
        raise ParameterError(f"map.{unknown[0]}", f"unknown key; allowed: {', '.join(OWN_KEYS + tuple(MODEL_FIELDS))}")
    first, second = table.get("vary", "speed"), table.get("and")
    for key, name in (("vary", first), ("and", second)):
        if name not in CONTINUABLE:
            raise ParameterError(f"map.{key}", f"got {name!r}; allowed: {', '.join(CONTINUABLE)}")
    if first == second:
        raise ParameterError("map.and", f"got {second!r} twice; allowed: a parameter other than vary {first!r}")
    curves = table.get("curves", True)
    if not isinstance(curves, bool):
        raise ParameterError("map.curves", f"got {curves!r}; allowed: true, false")
    axes = {}
    for name in (first, second):
        if not isinstance(table.get(name), str):
            raise ParameterError(f"map.{name}", f"got {table.get(name)!r}; allowed: {RANGE_ALLOWED} (as a string)")
        axes[name] = parse_range(table[name], f"map.{name}")
    values = {k: v for k, v in table.items() if k in MODEL_FIELDS and k not in axes}
    try:
        params = RotorParameters(**values, **{first: axes[first][0], second: axes[second][0]})
    except ParameterError as exc:
        raise ParameterError(f"map.{exc.field}", str(exc)[len(exc.field) + 2:]) from None
    title = data.get("title", "")
    if not isinstance(title, str):
        raise ParameterError("title", f"got {title!r}; allowed: a string")
    return {"params": params, "first": first, "first_values": axes[first], "second": second,
            "second_values": axes[second], "curves": curves, "title": title}


#: the axes a machine file lets one give in its units, and the dimension of each
MACHINE_AXES = ("speed", "e")


def machine_request(machine, first: str, second: str, texts: dict[str, str], options: dict[str, Any],
                    curves: bool = True) -> dict[str, Any]:
    """The map of a machine (``--machine FILE.toml``): the axes ``texts[name]`` given as ``"A:B:STEP UNIT"``
    (speed in rpm, rad/s, Hz; e in µm, mm; others nondimensional), made nondimensional by the machine
    (Ω̂ = Ω/ωn, ê = e/c*: both linear), ``options`` the model values the machine leaves free. The request's
    ``scales`` say how the figure and the summary show each axis in its unit (``{"unit", "factor"}``: the
    value in the unit is the nondimensional one × factor).
    """
    from ..model.machine import LENGTH, fixed_by, load_machine, machine_parameters, speed_ratio
    from ..model.units import to_si

    rotor = load_machine(machine)
    for name in (first, second):
        if name not in MACHINE_AXES and name in fixed_by(rotor):
            raise ParameterError(name, "fixed by the machine; allowed as an axis with --machine: speed (rpm), "
                                       "e (µm), or a parameter the machine leaves free (mu, ...)")
    typed = {}
    for name in (first, second):
        numbers, _, unit = str(texts[name]).strip().partition(" ")
        typed[name] = (parse_range(numbers, name), unit.strip())
        if name in MACHINE_AXES and not unit.strip():
            example = "'1000:8000:50 rpm'" if name == "speed" else "'20:150:5 um'"
            raise ParameterError(name, f"got {texts[name]!r}; allowed with --machine: A:B:STEP UNIT, e.g. {example}")
        if name not in MACHINE_AXES and unit.strip():
            raise ParameterError(name, f"got {texts[name]!r}; allowed: a nondimensional range ({RANGE_ALLOWED})")
    free = {k: v for k, v in options.items() if k not in (first, second, "speed")}
    speed = options.get("speed") if "speed" not in typed else f"{typed['speed'][0][0]!r} {typed['speed'][1]}"
    base = machine_parameters(rotor, speed=speed if speed is not None and "speed" not in fixed_by(rotor) else None,
                              **free)
    per_metre = base.e / rotor.e  # ê of one metre of eccentricity
    axes, scales = {}, {}
    for name in (first, second):
        raw, unit = typed[name]
        if name not in MACHINE_AXES:
            axes[name] = raw
            continue
        if name == "speed":
            axes[name] = [speed_ratio(rotor, f"{v!r} {unit}") for v in raw]
        else:
            axes[name] = [to_si(f"{v!r} {unit}", "e", LENGTH) * per_metre for v in raw]
        scales[name] = {"unit": unit, "factor": raw[-1] / axes[name][-1]}
    params = base.replace(**{first: axes[first][0], second: axes[second][0]})  # every value checked here
    return {"params": params, "first": first, "first_values": axes[first], "second": second,
            "second_values": axes[second], "curves": curves, "scales": scales}


__all__ = ["MACHINE_AXES", "MAX_AXIS", "RANGE_ALLOWED", "is_map_study", "load_map_study", "machine_request",
           "parse_range"]
