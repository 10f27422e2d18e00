"""The top-level ``rotorrub`` command group."""

import click

from .. import __version__


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="rotorrub")
def cli():
    """Nonlinear dynamics of an overhung rotor rubbing on its stator (docs/model.md)."""
