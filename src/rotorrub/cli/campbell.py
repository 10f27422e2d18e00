"""Placeholder: the `campbell` subcommands are registered here."""
