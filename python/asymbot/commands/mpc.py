"""``asymbot mpc``: the time-optimal Adept cycle tracked under the effort limits with an
unknown payload, model predictive control against clipped computed torque (see
``asymbot.mpc``, docs/mpc.md)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from ..robot.types import MODELS
from ._common import count, limit, position, positive


def register(subparsers: argparse._SubParsersAction) -> None:
    from ..controllers.mpc import OMEGAS, PLANTS

    parser = subparsers.add_parser(
        "mpc",
        help="the time-optimal Adept cycle tracked within the effort limits with an unknown payload: "
        "MPC vs clipped computed torque",
        description="Plan the Adept cycle from --at in the least time at --plan-fraction of the limits for the "
        "nominal robot, sample it at --rate, and track it on the plant carrying --payload kg that the controllers "
        "do not know, each control held over its period, within the full limits: by model predictive control "
        "(box-constrained iLQR on the exact derivatives, horizon --horizon, default weights) and by computed "
        "torque clipped to the limits at its best gains among omega = "
        + ", ".join(f"{w:g}" for w in OMEGAS)
        + " rad/s. Unclipped computed torque and the MPC that knows the payload are reported as bounds. "
        "Prints, for each controller, the RMS and largest end-effector error (mm) and the largest |tau_i| / "
        "tau_max_i, and the MPC's step time (p50, p99, us, from Python); with --out writes tracking.png, "
        "effort.png, mpc.json and each controller's run as a trajectory file (docs/file-formats.md).",
    )
    parser.add_argument("--cycle", choices=("adept",), default="adept", help="the cycle (default adept)")
    parser.add_argument("--at", type=position, default=(-0.1525, 0.0, 0.32), metavar="X1,X2,X3",
                        help="where the cycle starts and ends, m (default -0.1525,0,0.32)")
    parser.add_argument("--tau-max", type=limit, required=True, metavar="T1,T2,T3",
                        help="effort limits, N, N m, N m (one number: all three; finite)")
    parser.add_argument("--plan-fraction", type=positive, default=0.9, metavar="F",
                        help="the cycle is planned at F times the limits, at most 1 (default 0.9)")
    parser.add_argument("--payload", type=float, default=0.1, metavar="KG",
                        help="load on the platform that the controllers do not know, kg (default 0.1)")
    parser.add_argument("--rate", type=positive, default=1000.0, metavar="HZ", help="control rate (default 1000)")
    parser.add_argument("--horizon", type=count(1), default=20, metavar="N", help="MPC horizon, steps (default 20)")
    parser.add_argument("--plant", choices=PLANTS, default="distributed",
                        help="the project's RK4 plant on either mass model, or the MuJoCo model of 'asymbot export' "
                        "(default distributed)")
    parser.add_argument("--controller-model", choices=MODELS, default="distributed",
                        help="the controllers' (and the plan's) mass model (default distributed)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--out", metavar="DIR", help="write the figures, mpc.json and the runs to DIR")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def _file(name: str) -> str:
    return name.replace(", ", "_").replace(" ", "_") + ".csv"


def run(args: argparse.Namespace) -> int:
    from ..controllers import mpc
    from ..motion.trajectory_csv import write
    from ._common import CommandError, load_params, writing_to

    if not all(math.isfinite(t) for t in args.tau_max):
        raise CommandError("--tau-max must be finite: the MPC keeps every effort within its limit")
    if args.plan_fraction > 1.0:
        raise CommandError(f"--plan-fraction must be at most 1, got {args.plan_fraction:g}")
    if not (math.isfinite(args.payload) and args.payload >= 0.0):
        raise CommandError(f"--payload must be finite and >= 0 kg, got {args.payload:g}")
    study = mpc.closed_loop(
        args.at, args.tau_max, plan_fraction=args.plan_fraction, payload=args.payload, rate=args.rate,
        horizon=args.horizon, plant=args.plant, controller_model=args.controller_model,
        params=load_params(args.params),
    )
    summary = study.summary()
    if args.out:
        with writing_to(args.out):
            files = {"tracking": os.path.join(args.out, "tracking.png"), "effort": os.path.join(args.out, "effort.png")}
            mpc.plot_tracking(study, files["tracking"])
            mpc.plot_effort(study, files["effort"])
            for r in study.runs:
                files[r.name] = os.path.join(args.out, _file(r.name))
                write(files[r.name], r.t, r.q, r.x, r.tau, r.qd)
            summary["files"] = files
            with open(os.path.join(args.out, "mpc.json"), "w", encoding="utf-8") as fh:
                json.dump(summary, fh, indent=2)
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    s = summary
    print(f"Adept cycle from ({', '.join(f'{v:g}' for v in s['at'])}) m, planned at {s['plan_fraction']:g} x "
          f"tau_max = ({', '.join(f'{v:g}' for v in s['tau_max'])}): {s['cycle_time']:.4f} s; {s['payload']:g} kg "
          f"unknown payload, {s['plant']} plant, {s['controller_model']} controllers, {s['rate']:g} Hz, "
          f"horizon {s['horizon']}")
    print("| controller | omega (rad/s) | RMS error (mm) | max error (mm) | max abs(tau)/tau_max |")
    print("| --- | --- | --- | --- | --- |")
    for name, r in s["controllers"].items():
        omega = "" if r["omega"] is None else f"{r['omega']:g}"
        print(f"| {name} | {omega} | {r['rms_error_mm']:.3f} | {r['max_error_mm']:.3f} | {r['max_tau_ratio']:.3f} |")
    sweep = ", ".join(f"{r['rms_error_mm']:.3g} mm at {r['omega']:g}" for r in s["computed_torque_sweep"])
    print(f"clipped computed torque, RMS error: {sweep}")
    print(f"MPC step from Python: p50 {s['step_us_p50']:.1f} us, p99 {s['step_us_p99']:.1f} us")
    if args.out:
        print(f"files: {', '.join(s['files'].values())}")
    return 0
