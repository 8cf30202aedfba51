"""Benchmarks of the time-optimal planner from Python, against toppra on the same problem: the
Adept cycle of README.md (Table 1, tau_max = (60 N, 15 N m, 15 N m), distributed model).

    python benches/bench_plan.py [--quick]

Medians over repeats, in one run (the machine is shared: quote ratios, not absolutes). toppra
(``pip install toppra``) plans each stroke with the same grid, the interpolation scheme and
its seidel solver; its constraint coefficients come from the core's inverse dynamics called
once per grid point and term, as its JointTorqueConstraint does.
"""

from __future__ import annotations

import argparse
import json
import timeit

import numpy as np

import asymbot
from asymbot import paths, plan

TAU = (60.0, 15.0, 15.0)


def median(fn, number: int, repeat: int) -> float:
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat)) / number)


def toppra_times(mech, path: paths.Path, grid: int, repeat: int) -> dict | None:
    """(coefficients, solve) seconds of toppra on every stroke of ``path``, and its time."""
    try:
        import toppra
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:
        return None
    g = path.grid(grid)

    class StrokePath(toppra.interpolator.AbstractGeometricPath):
        def __init__(self, k: int) -> None:
            self.k = k

        def __call__(self, s, order=0):
            x, xp, xpp = path.strokes[self.k].evaluate(np.atleast_1d(s))
            q = np.asarray(mech.inverse_kinematics(x))
            qp = np.asarray(mech.joint_rates(q, xp))
            return [q, qp, np.asarray(mech.joint_accelerations(q, qp, xpp))][order]

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self):
            return np.array([0.0, path.strokes[self.k].length])

    def inv_dyn(q, qd, qdd):
        return np.asarray(mech.inverse_dynamics(q, qd, qdd, "distributed"))

    def build(k: int):
        torque = constraint.JointTorqueConstraint(inv_dyn, np.column_stack([-np.array(TAU), TAU]), np.zeros(3),
                                                  discretization_scheme=constraint.DiscretizationType.Interpolation)
        s = g.s[g.stroke == k] - path.starts[k]
        return algo.TOPPRA([torque], StrokePath(k), gridpoints=s, solver_wrapper="seidel"), s

    setup = sum(median(lambda k=k: build(k), 1, repeat) for k in range(len(path.strokes)))
    solve, duration = 0.0, 0.0
    for k in range(len(path.strokes)):
        inst, s = build(k)
        solve += median(lambda inst=inst: inst.compute_parameterization(0.0, 0.0), 1, repeat)
        _, sd, _ = inst.compute_parameterization(0.0, 0.0)
        duration += float(np.sum(2.0 * np.diff(s) / (sd[1:] + sd[:-1])))
    return {"coefficients_s": setup, "solve_s": solve, "duration_s": duration}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeat = 5 if args.quick else 21
    mech = asymbot.Mechanism()
    cycle = paths.adept_cycle((-0.1525, 0.0, 0.32), "x1")
    rows = {}
    for grid in (200, 1000):  # 200: toppra's published size (too coarse for asymbot.plan's corner check)
        g = cycle.grid(grid)
        pieces = list(g.pieces)
        row = {"binding_s": median(lambda: mech.time_optimal(g.s, g.x, g.xp, g.xpp, pieces, TAU), 20, repeat)}
        if grid == 1000:
            row["time_optimal_s"] = median(lambda: plan.time_optimal(mech, cycle, TAU, grid=grid), 5, repeat)
            p = plan.time_optimal(mech, cycle, TAU, grid=grid)
            row["sample_1khz_s"] = median(lambda: p.sample(1e-3), 5, repeat)
        row["toppra"] = toppra_times(mech, cycle, grid, max(3, repeat // 4))
        rows[grid] = row
    offsets = np.zeros((1024, 3))
    offsets[:, 1] = np.linspace(0.0, 0.1, 1024)
    g = cycle.grid(1000)
    batch = median(lambda: mech.time_optimal_durations(g.s, g.x, g.xp, g.xpp, list(g.pieces), offsets, TAU), 1,
                   max(3, repeat // 4))
    print(json.dumps({"grids": rows, "durations_1024_per_path_s": batch / 1024}, indent=2))


if __name__ == "__main__":
    main()
