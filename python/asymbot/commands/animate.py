"""``asymbot animate``: the robot in motion as a GIF, an MP4 or a self-contained 3-D HTML page."""

from __future__ import annotations

import argparse

from ..robot.types import MODELS
from ._common import positive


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
        help="your own trajectory: any trajectory file of asymbot (docs/file-formats.md), t and q1..q3 or "
        "x1..x3 (q used when both are given), qd and qdd used when present; a tau in the file is ignored: the "
        "efforts shown are those of --model",
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="robot.gif, robot.mp4 or robot.html")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument(
        "--model", choices=MODELS, default="distributed", help="mass model of the efforts (default distributed)"
    )
    parser.add_argument("--fps", type=positive, default=25.0, help="frames per second (default 25)")
    parser.add_argument("--speed", type=positive, default=1.0,
                        help="playback speed, 0.25 = four times slower (default 1)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..reports import animation
    from ._common import CommandError, load_params, reading, writing

    params = load_params(args.params)
    if args.trajectory:
        with reading(args.trajectory):
            sc = animation.trajectory_scene(args.trajectory, params, args.model, args.fps, args.speed)
    else:
        sc = animation.simulation_scene(args.sim or 2, params, args.model, args.fps, args.speed)
    try:
        with writing(args.out):
            animation.write(sc, args.out, args.fps)
    except animation.WriterUnavailableError as exc:  # ffmpeg (three.js: its extra, at the top level)
        raise CommandError(str(exc)) from exc
    print(f"wrote {args.out} ({len(sc.t)} frames)")
    return 0
