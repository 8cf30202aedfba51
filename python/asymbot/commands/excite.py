"""``asymbot excite``: an excitation trajectory for identification, as CSV to run on the robot
(see ``asymbot.identify.excitation``)."""

from __future__ import annotations

import argparse

from ..robot.limits import ExcitationLimits
from ._common import count, limit, option_text, positive


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "excite",
        help="an excitation trajectory for identifying the robot's masses, inertias and friction, as CSV",
        description="Optimise a periodic finite-Fourier-series joint trajectory, at rest at the home pose at both "
        "ends, for the condition number of the base regressor, within the singularity margins and the joint "
        "speed, acceleration and torque limits, and write it as a trajectory file (docs/file-formats.md): t, "
        "q1..q3, qd1..qd3, qdd1..qdd3 and x1..x3. Run it on the robot and log tau1..tau3 beside q: that log is "
        "what 'asymbot identify --data' reads ('asymbot torques --trajectory' on this file simulates one).",
    )
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="CSV file to write")
    parser.add_argument("--duration", type=positive, default=10.0, metavar="S",
                        help="seconds, a whole number of periods (default 10)")
    parser.add_argument("--base-frequency", type=positive, default=0.5, metavar="HZ",
                        help="fundamental frequency in Hz (default 0.5)")
    parser.add_argument("--harmonics", type=count(2), default=5, metavar="H", help="harmonics per joint (default 5)")
    parser.add_argument("--seed", type=int, default=0, metavar="N", help="random start of the optimiser (default 0)")
    parser.add_argument("--params", metavar="FILE.toml", help="nominal parameters (SI units); Table 1 if omitted")
    parser.add_argument("--model", choices=("lumped", "distributed"), default="distributed",
                        help="model of the base regressor and the nominal torques (default distributed)")
    default = ExcitationLimits()
    parser.add_argument("--qd-max", type=limit, metavar="V1,V2,V3",
                        help=f"joint speed limits, m/s and rad/s, one for all or three, inf for none "
                        f"(default {option_text(default.speed)})")
    parser.add_argument("--qdd-max", type=limit, metavar="A1,A2,A3",
                        help=f"joint acceleration limits, m/s^2 and rad/s^2, one for all or three, inf for none "
                        f"(default {option_text(default.acceleration)})")
    parser.add_argument("--tau-max", type=limit, metavar="T1,T2,T3",
                        help=f"torque limits of the nominal robot, N and N m, one for all or three, inf for none "
                        f"(default {option_text(default.effort)})")
    parser.add_argument("--dt", type=positive, default=1e-3, help="time step in s (default 0.001)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..identify import excitation
    from ..motion.trajectory_csv import write
    from ..robot.mechanism import Mechanism
    from ._common import load_params, writing

    mech = Mechanism(load_params(args.params))
    given = {"speed": args.qd_max, "acceleration": args.qdd_max, "effort": args.tau_max}
    limits = ExcitationLimits(**{k: v for k, v in given.items() if v is not None})
    ex = excitation(mech, duration=args.duration, harmonics=args.harmonics, base_frequency=args.base_frequency,
                    limits=limits, model=args.model, dt=args.dt, seed=args.seed)
    x = ex.x if ex.x is not None else mech.forward_kinematics(ex.q)
    with writing(args.out):
        rows = write(args.out, ex.t, ex.q, x, None, ex.qd, ex.qdd)
    print(f"wrote {args.out}: {rows} samples over {ex.duration:g} s within |qd| <= {option_text(limits.speed)}, "
          f"|qdd| <= {option_text(limits.acceleration)}, |tau| <= {option_text(limits.effort)}; condition number of "
          f"the base regressor {ex.scaled_condition_number:.3g} (unit-norm columns), {ex.condition_number:.3g} "
          "(SI units)")
    return 0
