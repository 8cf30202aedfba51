"""Subcommands of the ``asymbot`` command line, one module each."""

from ._common import CommandError, Parser

__all__ = ["CommandError", "Parser"]
