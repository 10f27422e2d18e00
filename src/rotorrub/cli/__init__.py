"""The ``rotorrub`` command line: parse, call one library function, write the result.

No numerics live here. Domain errors (:class:`~rotorrub.model.parameters.ParameterError`)
become usage errors: a one-line message naming the field, exit code 2, no traceback.
Each subcommand lives in its own module and registers itself on :data:`cli`.
"""

from __future__ import annotations

import sys

import click

from ..model.parameters import ParameterError
from .group import cli
from . import run as _run  # noqa: F401  (registers `run`)
from . import campbell as _campbell  # noqa: F401  (registers `campbell`)
from . import study as _study  # noqa: F401  (registers `sweep`, `info`, `plot`)
from . import reproduce as _reproduce  # noqa: F401  (registers `reproduce`)
from . import branch as _branch  # noqa: F401  (registers `branch`)
from . import basin as _basin  # noqa: F401  (registers `basin`)
from . import runup as _runup  # noqa: F401  (registers `runup`)
from . import compile as _compile  # noqa: F401  (registers `compile`)
from . import whirl as _whirl  # noqa: F401  (registers `whirl`)
from . import shares as _shares  # noqa: F401  (registers `shares`)
from . import map as _map  # noqa: F401  (registers `map`)


def main(argv=None) -> int:
    """Console entry point (``rotorrub``)."""
    try:
        code = cli.main(args=argv, prog_name="rotorrub", standalone_mode=False)
    except ParameterError as exc:
        click.echo(f"Error: {exc}", err=True)
        return _exit(2)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        return _exit(1)
    except click.ClickException as exc:
        exc.show()
        return _exit(exc.exit_code)
    except click.exceptions.Exit as exc:
        return _exit(exc.exit_code)
    # a command that ends with click.exceptions.Exit(n) (e.g. `run` whose integration failed: 1) returns n
    return _exit(code if isinstance(code, int) else 0)


def _exit(code: int) -> int:
    sys.exit(code)
