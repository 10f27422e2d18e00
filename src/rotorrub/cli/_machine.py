"""The shared ``--machine FILE.toml`` and ``--units si`` options (docs/units.md).

Any command that takes the model options can add them with
:func:`machine_options` and resolve them with :func:`apply_machine`::

    @cli.command("run")
    @point_options
    @machine_options
    def run_command(machine, units, **values):
        options, rotor = apply_machine(collect_options(values), machine, units)

No numerics here: the conversion is :func:`rotorrub.model.machine.machine_parameters`.
"""

from __future__ import annotations

import click

from ..model.parameters import ParameterError

UNITS = ("nd", "si")


def machine_options(func):
    """Attach ``--machine FILE.toml`` and ``--units nd|si``."""
    func = click.option(
        "--units", "units", default=None, metavar="|".join(UNITS),
        help="summary units: si (rpm, Hz, µm, N; the default with --machine or a --model with SI scales) or nd "
             "(nondimensional / model units; the default without scales)",
    )(func)
    func = click.option(
        "--machine", "machine", default=None, metavar="FILE.toml",
        help="a [machine] table of dimensional quantities (\"25 kg\", \"0.2 mm\"); --speed then takes a "
             "quantity (\"3000 rpm\") and the machine fixes m, Jp, beta, e, zeta, g, R, zeta_s, zeta_hc",
    )(func)
    return func


def resolved_units(units: str | None, has_scales: bool,
                   needs: str = "--machine FILE.toml or a --model with SI scales") -> str:
    """``--units`` as given, else ``si`` where there are SI scales and ``nd`` where not; ``si`` without scales is
    refused (never silently ignored)."""
    if units is None:
        return "si" if has_scales else "nd"
    if units not in UNITS:
        raise ParameterError("units", f"got {units!r}; allowed: {', '.join(UNITS)}")
    if units == "si" and not has_scales:
        raise ParameterError("units", f"si needs {needs} (the scales come from it); allowed: nd")
    return units


def apply_machine(options: dict, machine: str | None, units: str):
    """``(options, rotor)``: the model options made nondimensional by the machine (``rotor`` None without one).

    With a machine, ``speed`` (if given) is a quantity and the other model
    options must be ones the machine leaves free; the returned options hold the
    machine's nondimensional parameters, so the library call is unchanged.
    """
    units = resolved_units(units, machine is not None, "--machine FILE.toml")
    if machine is None:
        return options, None
    from ..model.machine import load_machine, machine_parameters
    from ..model.parameters import MODEL_FIELDS

    rotor = load_machine(machine)
    model = {k: v for k, v in options.items() if k in MODEL_FIELDS or k == "friction"}
    rest = {k: v for k, v in options.items() if k not in model}
    speed = model.pop("speed", None)
    params = machine_parameters(rotor, speed=speed, **model)
    merged = {k: v for k, v in params.to_dict().items()}
    return {**merged, **rest}, rotor
