"""Placeholder: the `study` subcommands are registered here."""
