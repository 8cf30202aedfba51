"""Subcommands of the ``asymbot`` command line, one module each."""
