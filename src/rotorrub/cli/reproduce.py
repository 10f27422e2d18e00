"""Placeholder: the `reproduce` subcommands are registered here."""
