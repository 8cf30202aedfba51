"""``asymbot excite``: an excitation trajectory for identification, as CSV to run on the robot
(see ``asymbot.identify.excitation``)."""

from __future__ import annotations

import argparse
import sys

from ..limits import ExcitationLimits
from ._common import triple


def _text(v: tuple[float, float, float]) -> str:
    """``V1,V2,V3`` as the options take it."""
    return ",".join(f"{x:g}" for x in v)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "excite",
        help="an excitation trajectory for identifying the robot's masses, inertias and friction, as CSV",
        description="Optimise a periodic finite-Fourier-series joint trajectory, at rest at the home pose at both "
        "ends, for the condition number of the base regressor, within the singularity margins and the joint "
        "speed, acceleration and torque limits, and write t, q1..q3, qd1..qd3, qdd1..qdd3 (the columns "
        "'asymbot identify' reads, with tau1..tau3 added by the robot's logger).",
    )
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="CSV file to write")
    parser.add_argument("--duration", type=float, default=10.0, metavar="S",
                        help="seconds, a whole number of periods (default 10)")
    parser.add_argument("--base-frequency", type=float, default=0.5, metavar="HZ",
                        help="fundamental frequency in Hz (default 0.5)")
    parser.add_argument("--harmonics", type=int, default=5, metavar="H", help="harmonics per joint (default 5)")
    parser.add_argument("--seed", type=int, default=0, metavar="N", help="random start of the optimiser (default 0)")
    parser.add_argument("--params", metavar="FILE.toml", help="nominal parameters (SI units); Table 1 if omitted")
    parser.add_argument("--model", choices=("lumped", "distributed"), default="distributed",
                        help="model of the base regressor and the nominal torques (default distributed)")
    default = ExcitationLimits()
    parser.add_argument("--qd-max", type=triple, metavar="V1,V2,V3",
                        help=f"joint speed limits, m/s and rad/s (default {_text(default.speed)})")
    parser.add_argument("--qdd-max", type=triple, metavar="A1,A2,A3",
                        help=f"joint acceleration limits, m/s^2 and rad/s^2 (default {_text(default.acceleration)})")
    parser.add_argument("--tau-max", type=triple, metavar="T1,T2,T3",
                        help=f"torque limits of the nominal robot, N and N m (default {_text(default.effort)})")
    parser.add_argument("--dt", type=float, default=1e-3, help="time step in s (default 0.001)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        from ..identify import excitation
        from ..identify._files import write_trajectory
    except ImportError as exc:
        print(f"asymbot excite: error: {exc}", file=sys.stderr)
        return 2
    from ..mechanism import Mechanism
    from ._common import load_params

    mech = Mechanism(load_params(args.params))
    given = {"speed": args.qd_max, "acceleration": args.qdd_max, "effort": args.tau_max}
    limits = ExcitationLimits(**{k: v for k, v in given.items() if v is not None})
    ex = excitation(mech, duration=args.duration, harmonics=args.harmonics, base_frequency=args.base_frequency,
                    limits=limits, model=args.model, dt=args.dt, seed=args.seed)
    try:
        rows = write_trajectory(args.out, ex)
    except OSError as exc:
        print(f"asymbot excite: error: cannot write {args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}: {rows} samples over {ex.duration:g} s within |qd| <= {_text(limits.speed)}, "
          f"|qdd| <= {_text(limits.acceleration)}, |tau| <= {_text(limits.effort)}; condition number of the base "
          f"regressor {ex.scaled_condition_number:.3g} (unit-norm columns), {ex.condition_number:.3g} (SI units)")
    return 0
