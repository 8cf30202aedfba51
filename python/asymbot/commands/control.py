"""``asymbot control``: computed-torque tracking of the paper's simulations, controller on the
lumped or the distributed model, plant on the distributed one (see ``asymbot.control``)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from ..types import MODELS


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "control",
        help="computed-torque tracking of simulations 1 and 2: lumped vs distributed controller model",
        description="Track the paper's simulations (eq. 16-18) with tau = M(q)(qdd_d + Kd e' + Kp e) + h(q, q') "
        "built on the lumped and on the distributed model while the plant follows the distributed model "
        "(RK4, zero-order hold of tau at the control rate, and the continuous-time law for comparison). "
        "Prints the tracking errors as a markdown table (or JSON).",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--sim", choices=("1", "2", "all"), default=None, help="simulation (default all)")
    source.add_argument(
        "--trajectory", metavar="FILE.csv",
        help="track your own trajectory instead (the CSV of 'asymbot torques --trajectory', on a uniform time grid: "
        "the control rate is its sampling rate, the hold zero-order)",
    )
    parser.add_argument("--rate", type=float, default=None, metavar="HZ",
                        help="control rate of --sim in Hz (default 1000)")
    parser.add_argument(
        "--hold", choices=("zoh", "continuous", "both"), default=None,
        help="zero-order hold of tau over each period, the law evaluated at every RK4 stage, or both (default; "
        "zoh for --trajectory)",
    )
    parser.add_argument(
        "--omega", type=float, default=2.0 * math.pi * 20.0, metavar="RAD_S",
        help="bandwidth of the error dynamics, Kp = omega^2, Kd = 2 omega (default 2 pi 20 rad/s)",
    )
    parser.add_argument("--plant", choices=MODELS, default="distributed",
                        help="plant model (default distributed)")
    parser.add_argument("--substeps", type=int, default=1, help="RK4 steps per control period (default 1)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--out", metavar="DIR", help="write tracking.png (and tracking.json) to DIR")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a markdown table")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import control
    from ._common import load_params

    params = load_params(args.params)
    hold = args.hold or ("zoh" if args.trajectory else "both")
    holds = ("zoh", "continuous") if hold == "both" else (hold,)
    if args.trajectory:
        from ..mechanism import Mechanism
        from ..trajectory_csv import parse

        if args.rate is not None:
            raise ValueError("--rate does not apply to --trajectory: the control rate is the file's sampling rate")
        if holds != ("zoh",):
            raise ValueError("--trajectory is tracked with a zero-order hold only (--hold zoh)")
        try:
            sims: tuple = (parse(args.trajectory).trajectory(Mechanism(params)),)
        except OSError as exc:
            print(f"asymbot control: error: cannot read {args.trajectory}: {exc.strerror or exc}", file=sys.stderr)
            return 1
    else:
        sims = (1, 2) if args.sim in (None, "all") else (int(args.sim),)
    runs = control.tracking_runs(
        params, sims, 1000.0 if args.rate is None else args.rate, holds=holds, omega=args.omega,
        plant_model=args.plant, substeps=args.substeps,
    )
    rows = [r.summary() for r in runs]
    figure = None
    if args.out:
        try:
            os.makedirs(args.out, exist_ok=True)
            figure = os.path.join(args.out, "tracking.png")
            control.plot_tracking(runs, figure)
            with open(os.path.join(args.out, "tracking.json"), "w", encoding="utf-8") as fh:
                json.dump({"rows": rows}, fh, indent=2)
        except OSError as exc:
            print(f"asymbot control: error: cannot write to {args.out}: {exc.strerror or exc}", file=sys.stderr)
            return 1
    if args.json:
        json.dump({"rows": rows, "figure": figure}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(control.markdown_table(rows))
        if figure:
            print(f"\nfigure: {figure}")
    return 0
