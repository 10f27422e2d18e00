"""The shared ``--model FILE.toml`` and ``--value NAME=VALUE`` options (docs/models.md).

``--model`` loads a model file (:func:`rotorrub.model.files.load_model`);
``--value`` (repeatable) changes one of the model's values, ``--speed`` its
speed. The overhung rotor's own flags (``--e``, ``--mu`` …) belong to the
built-in model and are refused with ``--model``. No numerics here.
"""

from __future__ import annotations

import click

from ..model.parameters import ParameterError


def model_options(func):
    """Attach ``--model FILE.toml`` and ``--value NAME=VALUE``."""
    func = click.option("--value", "model_values", multiple=True, metavar="NAME=VALUE",
                        help="with --model: set one of the model's values (repeatable)")(func)
    func = click.option("--model", "model_path", default=None, metavar="FILE.toml",
                        help="run any rotor model: a model file with a [model] table (kind = python, matrices, "
                             "ross; docs/models.md)")(func)
    return func


def parse_values(items) -> dict[str, float]:
    """``("e=0.3", ...)`` → ``{"e": "0.3"}`` (the model checks the numbers)."""
    out = {}
    for item in items:
        name, sep, value = str(item).partition("=")
        if not sep or not name.strip():
            raise ParameterError("value", f"got {item!r}; allowed: NAME=VALUE, e.g. --value e=0.3")
        if name.strip() in out:
            raise ParameterError("value", f"got {name.strip()!r} twice ({name.strip()}={out[name.strip()]}, "
                                 f"{name.strip()}={value.strip()}); allowed: each name once")
        out[name.strip()] = value.strip()
    return out


def resolve_model(model_path: str, model_values, options: dict, overhung_names):
    """``(model, settings_options, x0)`` for a command run with ``--model``; bad input is a ParameterError."""
    from ..model.files import load_model

    given = sorted(k for k in options if k in overhung_names and k != "speed")
    if given:
        raise ParameterError(given[0], "is an option of the built-in overhung rotor; with --model allowed: "
                             "--value NAME=VALUE for the model's values, --speed, and the numerical settings")
    model = load_model(model_path)
    values = parse_values(model_values)
    if "speed" in options:
        values["speed"] = options.pop("speed")
    model = model.replace(**values)
    x0 = options.pop("x0", None)
    if x0 is not None:
        from ..continuation.seeds import is_dry_whip

        if is_dry_whip(x0):  # Black's seed of a backward whirl family (docs/dry-whip.md §1)
            from ..analysis.dry_whip import parse_seed
            from ..continuation.seeds import dry_whip_start

            x0 = dry_whip_start(model, parse_seed(x0), where="x0").state
        else:
            x0 = model.parse_state(x0)
    return model, options, x0
