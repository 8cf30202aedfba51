"""``asymbot params``: the parameters as a commented TOML file, to edit and pass back with
``--params``."""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "params",
        help="write Table 1 (or a parameter file, completed) as a commented TOML file",
        description="Write every parameter with its unit and meaning as a TOML file that the other commands "
        "read back with --params: Table 1 of the paper, or the file given with --params completed by Table 1. "
        "The slender-rod inertias that follow their bars are written commented out.",
    )
    parser.add_argument("--out", default="-", metavar="FILE.toml", help="file to write (default '-': stdout)")
    parser.add_argument("--params", metavar="FILE.toml", help="start from these parameters instead of Table 1")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..robot.params import Params
    from ._common import load_params, writing

    params = load_params(args.params) or Params.paper()
    if args.out == "-":
        sys.stdout.write(params.to_toml())
        return 0
    with writing(args.out):
        params.to_toml(args.out)
    return 0
