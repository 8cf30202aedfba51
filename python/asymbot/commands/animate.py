"""``asymbot animate``: the robot in motion as a GIF, an MP4 or a self-contained 3-D HTML page."""

from __future__ import annotations

import argparse
import sys

from ..types import MODELS


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "animate",
        help="animate the robot (bars, joints, platform, end-effector trace, efforts) as GIF, MP4 or HTML",
        description="Draw the robot moving through one of the paper's simulations or a trajectory from a CSV "
        "file, with the time and the actuator efforts beside it. The format follows the extension of --out: "
        ".gif (Pillow), .mp4 (needs ffmpeg on PATH) or .html (one page that works offline, three.js embedded; "
        "needs pip install 'asymbot[animate]').",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--sim", type=int, choices=(1, 2), help="the paper's simulation (default 2)")
    source.add_argument(
        "--trajectory", metavar="T.csv",
        help="your own trajectory: t and q1..q3 (or x1..x3), derivatives optional, as for asymbot torques",
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="robot.gif, robot.mp4 or robot.html")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument(
        "--model", choices=MODELS, default="distributed", help="mass model of the efforts (default distributed)"
    )
    parser.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed, 0.25 = four times slower (default 1)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import animation
    from ._common import load_params

    params = load_params(args.params)
    try:
        if args.trajectory:
            sc = animation.trajectory_scene(args.trajectory, params, args.model, args.fps, args.speed)
        else:
            sc = animation.simulation_scene(args.sim or 2, params, args.model, args.fps, args.speed)
        animation.write(sc, args.out, args.fps)
    except animation.WriterUnavailableError as exc:
        print(f"asymbot animate: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"asymbot animate: error: {exc.filename or args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(sc.t)} frames)")
    return 0
