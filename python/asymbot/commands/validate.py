"""``asymbot validate``: cross-check both mass models against Pinocchio (as the paper did with
ADAMS) over the paper's simulations 1 and 2 and random parameter sets and states; with
``--engine mujoco``, run the exported MJCF model in MuJoCo against the closed form instead."""

from __future__ import annotations

import argparse
import json
import time

from ._common import count

#: relative error the closed form must stay within
TOLERANCE = 1e-9


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="cross-check the inverse dynamics against Pinocchio",
        description="Compare the actuator efforts of both mass models with an independent "
        "Pinocchio multibody model (open tree + loop-closure constraints) over the paper's "
        "simulations 1 and 2 (sampled every 10 ms) and random parameter sets and states. "
        "Relative error per sample: max over the actuators of |tau - tau_pin| / max|tau_pin|. "
        "Exit code 1 if an error exceeds 1e-9. Needs Pinocchio: pip install 'asymbot[validate]'.",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--engine", choices=("pinocchio", "mujoco"), default="pinocchio",
        help="pinocchio (default): inverse dynamics of a multibody model; mujoco: the exported MJCF "
        "driven open loop by the closed-form torques of a 0.5 s quintic move, loop closure, gravity hold",
    )
    parser.add_argument(
        "--samples",
        type=count(0),
        metavar="N",
        help="random parameter sets and states, on top of the 602 simulation samples (default 1000; Pinocchio only)",
    )
    parser.add_argument("--seed", type=int, metavar="S", help="random seed (default 0; Pinocchio only)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis import validate
    from ..robot.types import MODELS
    from ._common import refuse

    if args.engine == "mujoco":
        refuse(args, "with --engine mujoco (one quintic move per model)", "samples", "seed")
        return run_mujoco(args)
    start = time.perf_counter()
    result = validate.run_validation(samples=1000 if args.samples is None else args.samples,
                                     seed=0 if args.seed is None else args.seed)
    elapsed = time.perf_counter() - start
    ok = all(result[m]["max_rel_err"] <= TOLERANCE for m in MODELS)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"engine:   {result['engine']}")
        print(f"compared: {validate.ours_name()}")
        for m in MODELS:
            r = result[m]
            print(f"{m:<12} max relative error {r['max_rel_err']:.3e} over {r['samples']} samples")
        print(f"{'OK' if ok else 'FAILED'} (tolerance {TOLERANCE:g}, {elapsed:.1f} s)")
    return 0 if ok else 1


def run_mujoco(args: argparse.Namespace) -> int:
    """``--engine mujoco``: :func:`asymbot.export.mujoco_check.run` for both mass models."""
    from ..export import mujoco_check
    from ..robot.types import MODELS

    results = {m: mujoco_check.run(model=m) for m in MODELS}
    ok = all(r.ok for r in results.values())
    if args.json:
        engine = next(iter(results.values())).mujoco
        print(json.dumps({"engine": engine, **{m: r.as_dict() for m, r in results.items()}}))
        return 0 if ok else 1
    first = next(iter(results.values()))
    tol = mujoco_check.TOLERANCES
    print(f"engine:   {first.mujoco}, the exported MJCF ({first.integrator}, timestep {first.timestep:g} s)")
    print(f"move:     home -> {[round(v, 4) for v in first.target]} in {first.duration:g} s (quintic), "
          "closed-form torques held over each step, no feedback")
    for m, r in results.items():
        print(f"{m:<12} tracking max |q - q_ref| = {max(r.tracking):.2e} (tolerance {tol['tracking']:g}; "
              f"against the move half a step late {max(r.tracking_half_step):.1e}), "
              f"loop closure {r.closure:.1e} m, parallelogram {r.parallelogram:.1e} rad, "
              f"softness R/A {r.softness:.1e}, gravity hold {r.hold_seconds:g} s: max deviation "
              f"{r.hold_deviation:.1e}{'' if r.ok else ' FAILED: ' + ', '.join(r.failures)}")
    seconds = sum(r.seconds for r in results.values())
    print(f"{'OK' if ok else 'FAILED'} ({sum(r.steps for r in results.values())} steps in {seconds:.1f} s)")
    return 0 if ok else 1
