"""``asymbot plan``: the time-optimal Adept cycle under the actuators' limits (see
``asymbot.plan``): cycle time, picks per minute, plan.csv and figures; ``--map`` draws the
cycle time over the positions of the cycle in a workspace slice."""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from ..robot.types import MODELS
from ._common import count, limit, position, positive


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "plan",
        help="time-optimal Adept cycle under the actuators' limits: cycle time, picks/min, plan.csv, figures",
        description="Plan the Adept cycle (HEIGHT up, LEN across along the axis, HEIGHT down, and back, corners "
        "blended with RADIUS) from --at in the least time the actuators allow (TOPP-RA on the closed-form "
        "dynamics), print the cycle time and picks per minute (60 / cycle time, a cycle being there and back) "
        "and, with --out, write plan.csv (a trajectory file, docs/file-formats.md: t, q, qd, qdd, x, tau at 1 kHz "
        "or finer, and the final instant) and the figures speed.png "
        "(ṡ(s) against the maximum-velocity curve), torques.png (τ(t) against the limits) and path.png. "
        "--map instead draws the cycle time over the positions of the cycle's centre in the slice x3 = X3 "
        "(map.png, map.csv).",
    )
    parser.add_argument("--cycle", choices=("adept",), default="adept", help="the cycle (default adept)")
    parser.add_argument("--at", type=position, default=(-0.1525, 0.0, 0.32), metavar="X1,X2,X3",
                        help="where the cycle starts and ends, m (default -0.1525,0,0.32)")
    parser.add_argument("--axis", choices=("x1", "x2"), default="x1", help="direction of the traverse (default x1)")
    parser.add_argument("--height", type=float, default=0.025, metavar="H", help="lift, m (default 0.025)")
    parser.add_argument("--length", type=float, default=0.305, metavar="LEN", help="traverse, m (default 0.305)")
    parser.add_argument("--radius", type=float, default=0.01, metavar="R",
                        help="smallest radius of curvature of the corner blends, m; 0 stops at the corners "
                        "(default 0.01)")
    parser.add_argument("--tau-max", type=limit, required=True, metavar="T1,T2,T3",
                        help="effort limits, N, N m, N m (one number: all three)")
    parser.add_argument("--qd-max", type=limit, metavar="V1,V2,V3", help="rate limits, m/s, rad/s, rad/s")
    parser.add_argument("--qdd-max", type=limit, metavar="A1,A2,A3", help="acceleration limits, m/s², rad/s²")
    parser.add_argument("--tau-rate-max", type=limit, metavar="R1,R2,R3",
                        help="effort-rate limits, N/s, N m/s: a smooth plan instead of the bang-bang optimum")
    parser.add_argument("--jerk-max", type=limit, metavar="J1,J2,J3",
                        help="joint jerk limits, m/s³, rad/s³: a smooth plan instead of the bang-bang optimum")
    parser.add_argument("--model", choices=MODELS, default="distributed", help="mass model (default distributed)")
    parser.add_argument("--grid", type=int, default=1000, metavar="N", help="grid points (default 1000)")
    parser.add_argument("--dt", type=positive, help="plan.csv time step, s, at most 0.001 (the default)")
    parser.add_argument("--params", metavar="FILE.toml", help="parameters (SI units); Table 1 if omitted")
    parser.add_argument("--out", metavar="DIR", help="write plan.csv and the figures (or the map) to DIR")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--map", action="store_true", help="map the cycle time over the slice x3 = X3 instead")
    parser.add_argument("--map-size", type=count(2), metavar="N", help="map cells per axis, with --map (default 41)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..robot.mechanism import Mechanism
    from ._common import CommandError, load_params, refuse

    if args.map:
        refuse(args, "with --map (the map plans the bang-bang optimum and writes no plan.csv)", "tau_rate_max",
               "jerk_max", "dt")
    else:
        refuse(args, "without --map", "map_size")
    if args.dt is not None and args.dt > 1e-3:
        raise CommandError(f"--dt must be at most 0.001 s (1 kHz or finer), got {args.dt:g}")
    mech = Mechanism(load_params(args.params))
    if args.map:
        return _map(args, mech)
    return _plan(args, mech)


def _limits(args: argparse.Namespace) -> dict:
    return dict(tau_max=args.tau_max, qd_max=args.qd_max, qdd_max=args.qdd_max, model=args.model, grid=args.grid)


def _plan(args: argparse.Namespace, mech) -> int:
    from ..planning import paths, plan
    from ._common import writing_to

    path = paths.adept_cycle(args.at, args.axis, args.height, args.length, args.radius, mech=mech)
    start = time.perf_counter()
    result = plan.time_optimal(mech, path, **_limits(args), tau_rate_max=args.tau_rate_max, jerk_max=args.jerk_max)
    elapsed = time.perf_counter() - start
    samples = result.sample(1e-3 if args.dt is None else args.dt)
    ratio = np.max(np.abs(samples.tau), axis=0) / result.tau_max
    summary = {
        "cycle_time": result.duration,
        "picks_per_minute": 60.0 / result.duration,
        "grid": result.grid,
        "max_tau_ratio": [float(r) for r in ratio],
        "path_length": path.arc_length(),
    }
    written: list[str] = []
    if args.out:
        with writing_to(args.out):
            written = _write(args.out, result, samples)
    if args.json:
        print(json.dumps(summary))
        return 0
    baseline = plan.stop_at_corners(mech, path, args.tau_max, args.qd_max, args.qdd_max, args.model)
    at = ", ".join(f"{v:g}" for v in args.at)
    print(f"Adept cycle from ({at}) m along {args.axis}: {1e3 * args.height:g} mm up, {1e3 * args.length:g} mm "
          f"across, corner radius {1e3 * args.radius:g} mm; {args.model} model")
    print("limits: tau_max = ({:g} N, {:g} N m, {:g} N m)".format(*args.tau_max))
    print(f"cycle time   {result.duration:.4f} s   ({summary['picks_per_minute']:.1f} picks/min)")
    if result.window > 0.0:
        print(f"  smooth plan: window {1e3 * result.window:.2f} ms, {100 * result.gap:.2f} % over the bang-bang "
              f"optimum {result.optimum:.4f} s")
    print(f"stop at every corner (quintic segments): {baseline.duration:.4f} s "
          f"(this plan: {result.duration / baseline.duration:.3f} of it)")
    print("peak |tau| / tau_max: " + ", ".join(f"{r:.4f}" for r in ratio))
    # for sizing the motors: their thermal load and top speed over the cycle
    sq = samples.tau**2
    rms = np.sqrt(np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(samples.t)[:, None], axis=0) / result.duration)
    peak_qd = np.max(np.abs(samples.qd), axis=0)
    print("RMS tau over the cycle: {:.4g} N, {:.4g} N m, {:.4g} N m; peak |qd|: {:.4g} m/s, {:.4g} rad/s, "
          "{:.4g} rad/s".format(*rms, *peak_qd))
    print(f"path length {summary['path_length']:.4f} m; planned on {result.grid} grid points in "
          f"{1e3 * elapsed:.1f} ms")
    if written:
        print("wrote " + ", ".join(written))
    return 0


def _write(out: str, result, samples) -> list[str]:
    from ..motion.trajectory_csv import write
    from ..reports import plan_figures
    from ..reports.plots import save

    csv = os.path.join(out, "plan.csv")
    write(csv, samples.t, samples.q, samples.x, samples.tau, samples.qd, samples.qdd)
    files = [csv]
    for name, fig in (
        ("speed.png", plan_figures.speed(result, samples)),
        ("torques.png", plan_figures.torques(result, samples)),
        ("path.png", plan_figures.path3d(result, samples)),
    ):
        files.append(os.path.join(out, name))
        save(fig, files[-1])
    return files


def _map(args: argparse.Namespace, mech) -> int:
    from ..planning import paths, plan
    from ..reports import plan_figures
    from ..reports.plots import save
    from ._common import writing_to

    size = 41 if args.map_size is None else args.map_size
    p = mech.params
    centre = np.asarray(args.at, dtype=float)
    centre[0 if args.axis == "x1" else 1] += 0.5 * args.length
    template = paths.adept_cycle(args.at, args.axis, args.height, args.length, args.radius, check=False)
    u = np.linspace(-p.a2, p.a2, size)
    v = np.linspace(-p.a5, p.a5, size)
    start = time.perf_counter()
    m = plan.cycle_map(mech, template, centre, u, v, args.tau_max, args.qd_max, args.qdd_max, args.model, args.grid)
    elapsed = time.perf_counter() - start
    feasible = int(np.isfinite(m.times).sum())
    best = m.best() if feasible else None
    if args.out:
        with writing_to(args.out):
            uu, vv = np.meshgrid(m.u, m.v)
            with open(os.path.join(args.out, "map.csv"), "w", encoding="utf-8", newline="\n") as fh:
                np.savetxt(fh, np.column_stack([uu.ravel(), vv.ravel(), m.times.ravel(), m.code.ravel()]),
                           delimiter=",", header="x1 [m],x2 [m],cycle_time [s],code", comments="", fmt="%.15g")
            save(plan_figures.cycle_map(m, {"the cycle of --at": (float(centre[0]), float(centre[1]))}),
                 os.path.join(args.out, "map.png"))
    if args.json:
        print(json.dumps({"cells": int(m.times.size), "feasible": feasible,
                          "best_centre": None if best is None else [best[0], best[1], float(centre[2])],
                          "best_cycle_time": None if best is None else best[2], "seconds": elapsed}))
        return 0
    print(f"cycle time of the Adept cycle along {args.axis} over x1, x2 of its centre at x3 = {centre[2]:g} m: "
          f"{feasible} of {m.times.size} positions fit ({1e3 * elapsed:.0f} ms)")
    if best is not None:
        print(f"fastest: {best[2]:.4f} s ({60.0 / best[2]:.1f} picks/min) centred at ({best[0]:.4f}, {best[1]:.4f}, "
              f"{centre[2]:g}) m")
    if args.out:
        print(f"wrote {os.path.join(args.out, 'map.csv')}, {os.path.join(args.out, 'map.png')}")
    return 0
