"""The ``asymbot`` command line. Each subcommand lives in its own module, which provides
``register(subparsers)``; the parser it adds sets ``func`` to a callable taking the parsed
arguments and returning an exit code."""

from __future__ import annotations

import argparse
import importlib
import sys

#: subcommand modules, imported lazily so that ``asymbot --help`` stays fast
SUBCOMMANDS = (
    "asymbot.commands.torques",
    "asymbot.commands.validate",
    "asymbot.commands.reproduce",
    "asymbot.commands.control",
    "asymbot.commands.params",
    "asymbot.commands.export",
    "asymbot.commands.animate",
    "asymbot.commands.plan",
    "asymbot.commands.min_effort",
    "asymbot.commands.design",
    "asymbot.commands.excite",
    "asymbot.commands.identify",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="asymbot",
        description="Kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:  # every asymbot error is a ValueError
        print(f"asymbot {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
