"""``asymbot identify``: the robot's masses, inertias and friction from a log of its motion
and torques (see ``asymbot.identify.fit``)."""

from __future__ import annotations

import argparse
import json
import os

from ..robot.types import MODELS


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "identify",
        help="identify the base parameters (masses, inertias, friction) from a log of q and tau",
        description="Read a log (a trajectory file, docs/file-formats.md) with the columns t, q1..q3, tau1..tau3 "
        "(optionally qd1..qd3 and qdd1..qdd3, both or neither, which are then used instead of derivatives of q; "
        "x1..x3 are ignored: the encoders' q is what is measured; units in brackets allowed, SI units) and fit "
        "the base parameters by weighted least squares after "
        "the IDIM-LS filtering and decimation, every mass, inertia and friction coefficient >= 0. Prints the "
        "estimates with their standard deviations and a note for each parameter held at its bound; with "
        "--out writes report.md, torque.png, residuals.png and identified.toml (for --params of the other "
        "commands). The geometry and g come from --params; what the log cannot identify (M, and in the "
        "distributed model I_CE and I_par, which regroup onto the masses) comes from --prior, by default the "
        "--params file (Table 1). A log that cannot identify the robot (nothing moves, an actuator stands "
        "still, too short, base parameters it cannot tell apart) is refused with the cause, exit code 2, "
        "with or without --out.",
    )
    parser.add_argument("--data", required=True, metavar="LOG.csv", help="the measured log")
    parser.add_argument("--params", metavar="FILE.toml", help="geometry and g (SI units); Table 1 if omitted")
    parser.add_argument("--model", choices=MODELS, default="distributed", help="mass model (default distributed)")
    parser.add_argument("--no-friction", action="store_true", help="fit no friction")
    parser.add_argument("--prior", metavar="FILE.toml",
                        help="values of what the data cannot identify (default: the --params file)")
    parser.add_argument("--method", choices=("wls", "ols"), default="wls",
                        help="weighted (per-joint noise) or ordinary least squares (default wls)")
    parser.add_argument("--no-bounds", action="store_true",
                        help="fit without the physical bounds (masses, inertias, friction >= 0); an estimate that "
                        "is not physical is then refused")
    parser.add_argument("--cutoff", type=float, metavar="HZ", help="cut-off of the derivative filter (default 4 x the "
                        "bandwidth of q)")
    parser.add_argument("--decimate", type=int, metavar="N", help="decimation factor (default: sampling rate / "
                        "(5 cut-offs))")
    parser.add_argument("--cond-limit", type=float, default=1e6, metavar="C",
                        help="largest accepted condition number of the column-scaled regressor (default 1e6)")
    parser.add_argument("--out", metavar="DIR", help="write report.md, the figures and identified.toml to DIR")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..identify import fit, read_log, write_params, write_report
    from ..robot.errors import AsymbotError
    from ..robot.mechanism import Mechanism
    from ..robot.params import Params
    from ._common import load_params, writing_to

    params = load_params(args.params) or Params.paper()
    prior = load_params(args.prior) if args.prior else params
    prior_name = args.prior or args.params or "Table 1"
    log = read_log(args.data)
    # an error about one sample (outside the workspace, …) names its line of the file
    try:
        ident = log.locate(lambda: fit(
            log.t, log.arrays["q"], log.arrays["tau"], qd=log.arrays.get("qd"), qdd=log.arrays.get("qdd"),
            mech=Mechanism(params), model=args.model, friction=not args.no_friction, method=args.method,
            bounds=None if args.no_bounds else "physical", cutoff=args.cutoff, decimate=args.decimate,
            cond_limit=args.cond_limit, prior=prior,
        ))
    except AsymbotError as exc:
        if getattr(exc, "index", None) is not None:
            raise
        raise type(exc)(f"{args.data}: {exc}") from None  # what the log as a whole lacks
    # the verdict: the physical robot, or the reason there is none, whatever is printed or written
    identified = ident.params()
    if args.out:
        with writing_to(args.out):
            report = write_report(args.out, ident, args.data, prior_name, params_written=True)
            toml = os.path.join(args.out, "identified.toml")
            write_params(toml, identified, [
                f"identified by asymbot identify from {args.data} ({ident.model} model, {ident.samples} samples)",
                f"{', '.join(ident.needs_prior())} from the prior ({prior_name}); geometry and g from "
                f"{args.params or 'Table 1'}",
                *(f"note: {n}" for n in ident.notes()),
            ])
    if args.json:
        print(json.dumps(ident.as_dict()))
    else:
        print(ident.table())
        print(f"\ncondition number {ident.condition_number:.4g} (SI), {ident.scaled_condition_number:.4g} "
              f"(unit-norm columns); residual RMS {', '.join(f'{r:.4g}' for r in ident.rms)}")
        for note in ident.notes():
            print(f"note: {note}")
        if args.out:
            print(f"wrote {report}, {toml}")
    return 0
