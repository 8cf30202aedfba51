"""``asymbot torques``: actuator efforts of one of the paper's simulations, or of your own
trajectory from a CSV file, as CSV; optionally checked against actuator limits."""

from __future__ import annotations

import argparse
import math
import sys

from ..trajectory_csv import HEADER
from ..types import MODELS
from ._common import triple

__all__ = ["HEADER", "register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "torques",
        help="actuator force and torques of the paper's simulation 1 or 2, or of your own trajectory, as CSV",
        description="Sample the paper's simulation (eq. 16-18), or read your own trajectory from a CSV file "
        "(--trajectory: columns t and q1..q3, optionally qd1..qd3 and qdd1..qdd3, or x1..x3 in task space; "
        "units in brackets allowed, SI), and write t, q, x, the actuator efforts of one mass model, qd and qdd "
        "to a CSV file (15 significant digits). Missing derivatives come from local polynomials of degree 6 "
        "(asymbot.trajectories.derivatives). With --tau-max or --qd-max, the peaks are checked and reported "
        "(exit code 1 if a limit is exceeded).",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--sim", type=int, choices=(1, 2), default=None, help="simulation (default 1)")
    source.add_argument("--trajectory", metavar="FILE.csv", help="your own trajectory (see above)")
    parser.add_argument(
        "--model", choices=MODELS, default="lumped", help="mass model (default lumped)"
    )
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="CSV file to write ('-' for stdout)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--dt", type=float, default=1e-3, help="time step of --sim in s (default 0.001)")
    parser.add_argument("--tau-max", type=triple, metavar="F[,T2,T3]",
                        help="effort limits |tau_i| in N, N m, N m (one value for all, or three)")
    parser.add_argument("--qd-max", type=triple, metavar="V[,W2,W3]",
                        help="speed limits |qd_i| in m/s, rad/s, rad/s (one value for all, or three)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import limits
    from ..mechanism import Mechanism
    from ..paper import simulation
    from ..trajectory_csv import parse, write
    from ._common import load_params

    params = load_params(args.params)
    if args.trajectory:
        try:
            samples = parse(args.trajectory)
        except OSError as exc:
            print(f"asymbot torques: error: cannot read {args.trajectory}: {exc.strerror or exc}", file=sys.stderr)
            return 1
        mech = Mechanism(params)
        traj = samples.trajectory(mech)
        t, q, x, qd, qdd = traj.t, traj.q, traj.x, traj.qd, traj.qdd
        tau = samples.inverse_dynamics(mech, traj, args.model)
    else:
        sim = simulation(args.sim or 1, params, dt=args.dt)
        t, q, x, qd, qdd, tau = sim.t, sim.q, sim.x, sim.qd, sim.qdd, sim.tau(args.model)
    report = None
    if args.tau_max or args.qd_max:
        unlimited = (math.inf, math.inf, math.inf)
        lim = limits.ActuatorLimits(effort=args.tau_max or unlimited, speed=args.qd_max or unlimited)
        report = limits.check(lim, qd, tau, t=t)
    try:
        write(args.out, t, q, x, tau, qd, qdd)
    except OSError as exc:
        print(f"asymbot torques: error: cannot write {args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    if report is None:
        return 0
    print(report, file=sys.stderr if args.out == "-" else sys.stdout)
    return 0 if report.ok else 1
