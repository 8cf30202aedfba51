"""``asymbot min-effort``: the minimum-effort rest-to-rest move between two points with the
core's exact derivatives, against the straight-line quintic, and the same optimisation with
finite-difference gradients (see ``asymbot.optimize``)."""

from __future__ import annotations

import argparse
import json
import os
import sys

from ..motion.trajectories import DEFAULT_PICK, DEFAULT_PLACE
from ..robot.types import MODELS
from ._common import count, limit, option_text, position, positive

#: The command's default effort limits (N, N·m, N·m): below the peaks of the straight-line
#: quintic between the default points in 0.3 s with Table 1, which therefore violates them.
DEFAULT_TAU_MAX = (6.0, 2.5, 2.5)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "min-effort",
        help="minimum-effort rest-to-rest move with exact derivatives, against the straight-line quintic",
        description="Minimise the integral of tau^T W tau over a rest-to-rest move between two points "
        "under effort limits (scipy SLSQP on a joint-space polynomial move, gradients from the core's "
        "exact inverse-dynamics derivatives), compare it with the straight-line quintic of the same "
        "duration, and solve the same problem with finite-difference gradients. Prints markdown tables "
        "(or JSON).",
    )
    parser.add_argument("--start", type=position, default=DEFAULT_PICK, metavar="X1,X2,X3",
                        help=f"start point in m (default {option_text(DEFAULT_PICK)})")
    parser.add_argument("--goal", type=position, default=DEFAULT_PLACE, metavar="X1,X2,X3",
                        help=f"goal point in m (default {option_text(DEFAULT_PLACE)})")
    parser.add_argument("--duration", type=positive, default=0.3, metavar="S", help="duration in s (default 0.3)")
    parser.add_argument("--tau-max", type=limit, default=DEFAULT_TAU_MAX, metavar="T1,T2,T3",
                        help=f"effort limits in N, N m, N m, one for all or three, inf for none "
                        f"(default {option_text(DEFAULT_TAU_MAX)})")
    parser.add_argument("--model", choices=MODELS, default="distributed",
                        help="mass model (default distributed; asymbot.optimize.min_effort's is lumped)")
    parser.add_argument("--basis", type=count(1), default=5, help="basis functions per joint (default 5)")
    parser.add_argument("--samples", type=count(3, odd=True), default=61, help="time samples, odd (default 61)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--out", metavar="DIR", help="write min_effort.png and min_effort.json to DIR")
    parser.add_argument("--json", action="store_true", help="print JSON instead of markdown tables")
    parser.set_defaults(func=run)


def tables(exact, fd) -> str:
    """The moves and the two optimisations as markdown tables."""
    rows = ["| move | ∫τᵀWτ dt | peak τ1 (N) | peak τ2 (N·m) | peak τ3 (N·m) |", "|---|---|---|---|---|"]
    for name, mv in (("straight-line quintic", exact.quintic), ("joint-space quintic (start)", exact.start),
                     ("minimum effort", exact.move)):
        rows.append(f"| {name} | {mv.effort:.5g} | " + " | ".join(f"{v:.4g}" for v in mv.peak) + " |")
    rows += ["", f"effort saved against the straight-line quintic: {100 * exact.saved:.1f} %", "",
             "| gradients | converged | iterations | effort evaluations | derivative evaluations | time (s) |",
             "|---|---|---|---|---|---|"]
    for r in (exact, fd):
        rows.append(f"| {r.gradient} | {r.success} | {r.iterations} | {r.evaluations} | "
                    f"{r.derivative_evaluations} | {r.seconds:.3f} |")
    return "\n".join(rows)


def run(args: argparse.Namespace) -> int:
    from ..planning import optimize
    from ..robot.mechanism import Mechanism
    from ._common import load_params, writing_to

    mech = Mechanism(load_params(args.params))
    runs = [
        optimize.min_effort(mech, args.start, args.goal, args.duration, tau_max=args.tau_max, model=args.model,
                            n_basis=args.basis, n_samples=args.samples, gradient=g)
        for g in optimize.GRADIENTS
    ]
    exact, fd = runs
    figure = None
    if args.out:
        with writing_to(args.out):
            figure = os.path.join(args.out, "min_effort.png")
            optimize.plot(exact, figure, finite_difference=fd)
            with open(os.path.join(args.out, "min_effort.json"), "w", encoding="utf-8") as fh:
                json.dump({"runs": [r.summary() for r in runs]}, fh, indent=2)
    if args.json:
        json.dump({"runs": [r.summary() for r in runs], "figure": figure}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(tables(exact, fd))
        if figure:
            print(f"\nfigure: {figure}")
    if not all(r.success for r in runs):
        print(f"asymbot min-effort: the optimiser did not converge: {exact.message} / {fd.message}", file=sys.stderr)
        return 1
    return 0
