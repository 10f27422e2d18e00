"""``python -m rotorrub`` is the ``rotorrub`` command."""

from .cli import main

main()
