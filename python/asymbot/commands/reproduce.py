"""``asymbot reproduce``: the paper's figures, ``report.md`` and ``summary.json`` in one go."""

from __future__ import annotations

import argparse

from ._common import positive


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's figures and numbers into a directory",
        description="Run the paper's simulations, cross-check the torques with Pinocchio (when "
        "installed), map the workspace and singularities, time both torque models and write the "
        "figures, report.md and summary.json into DIR.",
    )
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory (created if needed)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--sim", choices=("1", "2", "all"), default="all", help="simulation(s) to run (default all)")
    parser.add_argument("--no-plots", action="store_true", help="skip the figures (report.md and summary.json only)")
    parser.add_argument("--format", choices=("png", "svg", "pdf"), help="figure format (default png)")
    parser.add_argument("--dt", type=positive, default=1e-3, help="time step in s (default 0.001)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..reports.reproduce import reproduce
    from ._common import load_params, refuse, writing_to

    if args.no_plots:
        refuse(args, "with --no-plots", "format")
    params = load_params(args.params)
    sims = (1, 2) if args.sim == "all" else (int(args.sim),)
    with writing_to(args.out):
        summary = reproduce(args.out, params, sims=sims, plots=not args.no_plots, fmt=args.format or "png",
                            dt=args.dt)
    print(f"wrote {args.out}/report.md and summary.json in {summary['runtime_s']:.1f} s")
    return 0
