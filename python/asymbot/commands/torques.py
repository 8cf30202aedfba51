"""``asymbot torques``: actuator efforts of one of the paper's simulations, or of your own
trajectory from a CSV file, as CSV; optionally checked against actuator limits."""

from __future__ import annotations

import argparse
import math
import sys

from ..motion.trajectory_csv import HEADER
from ..robot.types import MODELS
from ._common import limit, positive

__all__ = ["HEADER", "register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "torques",
        help="actuator force and torques of the paper's simulation 1 or 2, or of your own trajectory, as CSV",
        description="Sample the paper's simulation (eq. 16-18), or read your own trajectory from a CSV file "
        "(--trajectory: any trajectory file of asymbot, docs/file-formats.md: t and q1..q3, or x1..x3 in task "
        "space; the derivatives qd, qdd (xd, xdd) used when present, else from local polynomials of degree 6; "
        "q used when both q and x are given; tau ignored, the efforts are recomputed), and write t, q, qd, "
        "qdd, x and the actuator efforts of one mass model to a CSV file (15 significant digits). With "
        "--tau-max or --qd-max, the peaks are checked and reported (exit code 1 if a limit is exceeded).",
    )
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--sim", type=int, choices=(1, 2), default=None, help="simulation (default 1)")
    source.add_argument("--trajectory", metavar="FILE.csv", help="your own trajectory (see above)")
    parser.add_argument(
        "--model", choices=MODELS, default="distributed", help="mass model (default distributed)"
    )
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="CSV file to write ('-' for stdout)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--dt", type=positive, help="time step of --sim in s (default 0.001)")
    parser.add_argument("--tau-max", type=limit, metavar="F[,T2,T3]",
                        help="effort limits |tau_i| in N, N m, N m (one value for all, or three; inf for none)")
    parser.add_argument("--qd-max", type=limit, metavar="V[,W2,W3]",
                        help="speed limits |qd_i| in m/s, rad/s, rad/s (one value for all, or three; inf for none)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..motion.paper import simulation
    from ..motion.trajectory_csv import write
    from ..robot import limits
    from ..robot.mechanism import Mechanism
    from ._common import load_params, read_trajectory, refuse, writing

    params = load_params(args.params)
    if args.trajectory:
        refuse(args, "with --trajectory (the file's times are used)", "dt")
        mech = Mechanism(params)
        samples, traj = read_trajectory(args.trajectory, mech)
        t, q, x, qd, qdd = traj.t, traj.q, traj.x, traj.qd, traj.qdd
        tau = samples.inverse_dynamics(mech, traj, args.model)
    else:
        sim = simulation(args.sim or 1, params, dt=1e-3 if args.dt is None else args.dt)
        t, q, x, qd, qdd, tau = sim.t, sim.q, sim.x, sim.qd, sim.qdd, sim.tau(args.model)
    report = None
    if args.tau_max or args.qd_max:
        unlimited = (math.inf, math.inf, math.inf)
        lim = limits.ActuatorLimits(effort=args.tau_max or unlimited, speed=args.qd_max or unlimited)
        report = limits.check(lim, qd, tau, t=t)
    with writing(args.out):
        write(args.out, t, q, x, tau, qd, qdd)
    if report is None:
        return 0
    print(report, file=sys.stderr if args.out == "-" else sys.stdout)
    return 0 if report.ok else 1
