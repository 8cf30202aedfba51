"""``asymbot control``: computed-torque tracking of the paper's simulations, controller on the
lumped or the distributed model, plant on the distributed one (see ``asymbot.control``)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from ..robot.types import MODELS
from ._common import count, positive


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "control",
        help="computed-torque tracking of simulations 1 and 2 (or your trajectory): lumped vs distributed controller",
        description="Track the paper's simulations (eq. 16-18) with tau = M(q)(qdd_d + Kd e' + Kp e) + h(q, q') "
        "built on the lumped and on the distributed model while the plant follows the distributed model "
        "(RK4, zero-order hold of tau at the control rate, and the continuous-time law for comparison). "
        "Prints the tracking errors as a markdown table (or JSON); with --out writes tracking.png, "
        "tracking.json and each run's plant motion as a trajectory file (t, q, qd, qdd, x, tau).",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--sim", choices=("1", "2", "all"), default=None, help="simulation (default all)")
    source.add_argument(
        "--trajectory", metavar="FILE.csv",
        help="track your own trajectory instead: any trajectory file of asymbot (docs/file-formats.md), q used "
        "when both q and x are given, qd and qdd when present, tau ignored; tracked with a zero-order hold at "
        "the file's sampling rate. A file off a uniform time grid (plan.csv's final instant) is resampled onto "
        "one at its median step, ending at its last instant (quintic Hermite interpolation of q, qd, qdd)",
    )
    parser.add_argument("--rate", type=positive, default=None, metavar="HZ",
                        help="control rate in Hz (default 1000; for --trajectory the file's sampling rate, "
                        "another rate resamples the reference)")
    parser.add_argument(
        "--hold", choices=("zoh", "continuous", "both"), default=None,
        help="zero-order hold of tau over each period, the law evaluated at every RK4 stage, or both (default; "
        "zoh for --trajectory)",
    )
    parser.add_argument(
        "--omega", type=positive, default=2.0 * math.pi * 20.0, metavar="RAD_S",
        help="bandwidth of the error dynamics, Kp = omega^2, Kd = 2 omega (default 2 pi 20 rad/s)",
    )
    parser.add_argument("--plant", choices=MODELS, default="distributed",
                        help="plant model (default distributed)")
    parser.add_argument("--substeps", type=count(1), default=1, help="RK4 steps per control period (default 1)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--out", metavar="DIR",
                        help="write tracking.png, tracking.json and the runs (tracked_SIM_HOLD_CONTROLLER.csv) to DIR")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a markdown table")
    parser.set_defaults(func=run)


def _reference(path: str, mech, rate: float | None):
    """The trajectory of the file ``path`` on a uniform time grid: as it is when it is on one
    and no ``rate`` is asked for, else resampled onto the grid from its first to its last
    instant whose step is nearest 1/``rate`` (the file's median step without a rate)."""
    import numpy as np

    from ..motion.trajectories import off_grid, resample
    from ._common import read_trajectory

    samples, traj = read_trajectory(path, mech)
    t = traj.t
    off = off_grid(t)
    if off is None and rate is None:
        return traj
    span = float(t[-1] - t[0])
    n = max(1, round(span * rate if rate is not None else span / float(np.median(np.diff(t)))))
    grid = t[0] + span * np.arange(n + 1) / n
    grid[-1] = t[-1]
    if off is not None:
        print(f"asymbot control: note: {path} line {int(samples.lines[off])}: t = {t[off]:.9g} s is off the uniform "
              f"time grid of its first step ({t[1] - t[0]:.6g} s); tracking it at {n / span:.6g} Hz, resampled from "
              f"t = {t[0]:.6g} s to {t[-1]:.6g} s (quintic Hermite interpolation)", file=sys.stderr)
    return resample(traj, grid)


def _write_runs(out: str, runs, mech) -> list[str]:
    """Each run's plant motion as a trajectory file in ``out``; the paths."""
    from ..motion.trajectory_csv import write

    paths = []
    for r in runs:
        tag = r.name.replace("simulation ", "sim") if r.name.startswith("simulation ") else "trajectory"
        paths.append(os.path.join(out, f"tracked_{tag}_{r.hold}_{r.controller_model}.csv"))
        qdd = mech.forward_dynamics(r.q, r.qd, r.tau, r.plant_model)  # the plant's, under the applied tau
        write(paths[-1], r.t, r.q, r.x, r.tau, r.qd, qdd)
    return paths


def run(args: argparse.Namespace) -> int:
    from ..controllers import computed_torque
    from ..robot.mechanism import Mechanism
    from ._common import CommandError, load_params, writing_to

    mech = Mechanism(load_params(args.params))
    hold = args.hold or ("zoh" if args.trajectory else "both")
    holds = ("zoh", "continuous") if hold == "both" else (hold,)
    if args.trajectory:
        if holds != ("zoh",):
            raise CommandError("--trajectory is tracked with a zero-order hold only (--hold zoh)")
        sims: tuple = (_reference(args.trajectory, mech, args.rate),)
    else:
        sims = (1, 2) if args.sim in (None, "all") else (int(args.sim),)
    runs = computed_torque.tracking_runs(
        mech.params, sims, 1000.0 if args.rate is None else args.rate, holds=holds, omega=args.omega,
        plant_model=args.plant, substeps=args.substeps,
    )
    rows = [r.summary() for r in runs]
    figure, files = None, []
    if args.out:
        with writing_to(args.out):
            figure = os.path.join(args.out, "tracking.png")
            computed_torque.plot_tracking(runs, figure)
            files = _write_runs(args.out, runs, mech)
            with open(os.path.join(args.out, "tracking.json"), "w", encoding="utf-8") as fh:
                json.dump({"rows": rows, "runs": files}, fh, indent=2)
    if args.json:
        json.dump({"rows": rows, "figure": figure, "runs": files}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(computed_torque.markdown_table(rows))
        if figure:
            print(f"\nfigure: {figure}\nruns: {', '.join(files)}")
    return 0
