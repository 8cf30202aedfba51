"""``asymbot export``: the robot as an MJCF model for MuJoCo, or as a URDF with its loop
closures in an Extended-URDF side file."""

from __future__ import annotations

import argparse
import os

from ..robot.types import MODELS

#: The format a file name's extension implies.
SUFFIXES = {".xml": "mjcf", ".mjcf": "mjcf", ".urdf": "urdf"}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "export",
        help="write the robot as MJCF (MuJoCo) or URDF plus its loop closures",
        description="Write the mechanism's cut tree with its loop closures: MJCF for MuJoCo (equality "
        "constraints, motors tau1..tau3, the home keyframe, solver settings for closed loops), or URDF "
        "plus an Extended-URDF side file (FILE.yaml beside FILE.urdf) with the closures.",
    )
    parser.add_argument("--format", choices=("mjcf", "urdf"), help="format (default: from the extension of --out)")
    parser.add_argument("--out", required=True, metavar="FILE", help="file to write (robot.xml, robot.urdf)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument(
        "--model", choices=MODELS, default="distributed",
        help="masses: point masses (lumped) or rods (distributed) (default distributed)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..export import write
    from ._common import CommandError, load_params, writing

    fmt = args.format or SUFFIXES.get(os.path.splitext(args.out)[1].lower())
    if fmt is None:
        raise CommandError(f"cannot tell the format from {args.out}: give --format")
    params = load_params(args.params)
    with writing(args.out):
        paths = write(fmt, args.out, params, args.model)
    print("wrote " + " and ".join(paths))
    return 0
