"""asymbot.plan: time-optimal motion on the Adept cycle under the actuators' limits.

Verification: the efforts recomputed by the model at the sampled states stay
within the limits; the distributed plant, driven by the planned efforts and a light PD,
follows the path; the time is within 0.5 % of a brute-force reference on a 10 times finer
grid and at most 0.9 of the best stop-at-each-corner plan; toppra agrees on the same problem.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import asymbot
from asymbot import paths, plan
from asymbot.errors import ParameterError, SingularityError, WorkspaceError
from asymbot.trajectories import Tolerances

MECH = asymbot.Mechanism()
TAU = (60.0, 15.0, 15.0)
X1_CYCLE = paths.adept_cycle((-0.1525, 0.0, 0.32), "x1")
X2_CYCLE = paths.adept_cycle((0.0, -0.1525, 0.32), "x2")


@pytest.fixture(scope="module")
def x1_plan() -> plan.Plan:
    return plan.time_optimal(MECH, X1_CYCLE, TAU)


def ratios(p: plan.Plan, st: plan.PlanSamples) -> tuple[float, float, float]:
    return (float(np.max(np.abs(st.tau) / p.tau_max)), float(np.max(np.abs(st.qd) / p.qd_max)),
            float(np.max(np.abs(st.qdd) / p.qdd_max)))


FRICTION = {
    "coulomb": asymbot.Mechanism(asymbot.Params(fc1=3.0, fc2=0.3, fc3=0.3)),
    "smooth-coulomb": asymbot.Mechanism(asymbot.Params(fc1=3.0, fc2=0.3, fc3=0.3, v_eps=0.05)),
    "viscous": asymbot.Mechanism(asymbot.Params(fv1=8.0, fv2=0.4, fv3=0.4)),
}


@pytest.mark.parametrize(
    "path,kwargs,mech",
    [
        (X1_CYCLE, {}, MECH),
        (X2_CYCLE, {}, MECH),
        (X1_CYCLE, dict(model="lumped"), MECH),
        (X1_CYCLE, dict(qd_max=(1.5, 10.0, 10.0)), MECH),
        (X2_CYCLE, dict(qdd_max=(40.0, 300.0, 300.0)), MECH),
        (paths.adept_cycle((-0.1525, 0.0, 0.32), "x1", radius=0.002), dict(grid=400), MECH),
        *((X1_CYCLE, {}, m) for m in FRICTION.values()),
    ],
    ids=["x1", "x2", "lumped", "rate-limits", "acceleration-limits", "tight-corners-coarse-grid", *FRICTION],
)
def test_the_recomputed_efforts_stay_within_the_limits(path: paths.Path, kwargs: dict, mech) -> None:
    """Sampled every 20 µs, τ = ID(q, q̇, q̈) of the model (friction included) stays within
    1e-3 of the limits (exact at the grid points; in between, the interpolation
    discretisation leaves O(Δ²)), and some limit is met (bang-bang)."""
    p = plan.time_optimal(mech, path, TAU, **kwargs)
    st = p.sample(2e-5)
    tau, qd, qdd = ratios(p, st)
    assert max(tau, qd, qdd) <= 1.0 + 1e-3, (tau, qd, qdd)
    assert max(tau, qd, qdd) > 1.0 - 1e-3
    if "qd_max" in kwargs:
        assert qd > 1.0 - 1e-9  # the rate limit binds on the traverse
    assert p.gap == 0.0 and p.window == 0.0


def test_friction_slows_the_cycle_down(x1_plan: plan.Plan) -> None:
    times = {name: plan.time_optimal(m, X1_CYCLE, TAU).duration for name, m in FRICTION.items()}
    assert x1_plan.duration < times["coulomb"] < times["smooth-coulomb"]
    assert x1_plan.duration < times["viscous"]


def test_a_plan_and_its_path_pickle_and_sample_alike(x1_plan: plan.Plan) -> None:
    """The core's twin of the path (Path.core(), made by sampling) is made again after
    unpickling; the samples are the same to the bit."""
    import pickle

    before = x1_plan.sample(1e-3)
    again = pickle.loads(pickle.dumps(x1_plan))
    for a, b in zip(before, again.sample(1e-3)):
        np.testing.assert_array_equal(a, b)
    assert again.path.core() is not x1_plan.path.core()


def test_sampling_gives_the_states_at_1_khz_and_the_final_instant(x1_plan: plan.Plan) -> None:
    st = x1_plan.sample(1e-3)
    n = st.t.size
    assert n == math.floor(x1_plan.duration / 1e-3) + 2 and st.t[-1] == x1_plan.duration
    np.testing.assert_allclose(np.diff(st.t[:-1]), 1e-3, rtol=1e-9)
    for a in (st.q, st.qd, st.qdd, st.x, st.tau):
        assert a.shape == (n, 3) and np.all(np.isfinite(a))
    # from rest at the pick point, to rest at it again, through the place point
    np.testing.assert_allclose(st.x[[0, -1]], [X1_CYCLE.start] * 2, atol=1e-12)
    np.testing.assert_allclose(st.qd[[0, -1]], 0.0, atol=1e-12)
    assert np.max(st.x[:, 0]) == pytest.approx(0.1525, abs=1e-6)
    # q̇ and x agree with the time derivatives of q (the sampled states are one motion)
    fine = x1_plan.sample(1e-5)
    dq = np.gradient(fine.q, fine.t, axis=0)
    assert np.max(np.abs(dq[5:-5] - fine.qd[5:-5])) < 1e-3 * np.max(np.abs(fine.qd))
    # the grid arrays: the time grows, ṡ stays under the maximum-velocity curve
    assert np.all(np.diff(x1_plan.t) >= 0.0) and np.all(x1_plan.sd <= x1_plan.sd_max * (1 + 1e-12))
    assert x1_plan.active_names.count("tau1") > 900 and x1_plan.active_names[499] == ""
    assert x1_plan.stroke_durations.sum() == pytest.approx(x1_plan.duration, rel=1e-14)


def test_the_distributed_plant_follows_the_path(x1_plan: plan.Plan) -> None:
    """RK4 at 20 kHz under the planned efforts plus a light PD on the joint error (10 Hz,
    critically damped on the diagonal of M): within 0.1 mm of the path. Each step holds the
    plan's effort at its midpoint: the bang-bang efforts jump at the plan's switching
    instants, which a hold from the step's start would lag by half a step."""
    dt = 5e-5
    st = x1_plan.sample(dt)
    mid = x1_plan.states(st.t[:-1] + 0.5 * dt).tau
    m = np.diag(np.asarray(MECH.mass_matrix(st.q[0], "distributed")))
    w = 2.0 * math.pi * 10.0
    kp, kd = m * w * w, 2.0 * m * w
    q, qd = st.q[0].copy(), st.qd[0].copy()
    worst = 0.0
    for i in range(st.t.size - 1):
        tau = mid[i] + kp * (st.q[i] - q) + kd * (st.qd[i] - qd)
        qs, qds, _ = MECH.simulate(q, qd, tau[None, :], dt, "distributed")
        q, qd = qs[1], qds[1]
        worst = max(worst, float(np.linalg.norm(np.asarray(MECH.forward_kinematics(q)) - st.x[i + 1])))
    assert worst < 1e-4, worst


def _reference_time(path: paths.Path, grid: int) -> float:
    """Brute force on ``grid`` points, independent of the planner: the coefficients from the
    core's inverse dynamics, the constraints at each grid point only, the largest speed from
    which the end can still be reached found by bisection (40 halvings) at each point going
    backwards, then the greatest acceleration forwards under it."""
    g = path.grid(grid)
    q = np.asarray(MECH.inverse_kinematics(g.x))
    qp = np.asarray(MECH.joint_rates(q, g.xp))
    qpp = np.asarray(MECH.joint_accelerations(q, qp, g.xpp))
    z = np.zeros_like(q)
    c = np.asarray(MECH.inverse_dynamics(q, z, z, "distributed"))
    a = np.asarray(MECH.inverse_dynamics(q, z, qp, "distributed")) - c
    b = np.asarray(MECH.inverse_dynamics(q, qp, qpp, "distributed")) - c
    # per point and joint (a, b, c, tau) as plain floats: the loops below are scalar Python
    coef = [list(zip(a[i].tolist(), b[i].tolist(), c[i].tolist(), TAU)) for i in range(len(g.s))]

    def bounds(i: int, x: float) -> tuple[float, float]:
        """lo(x) <= s̈ <= hi(x) from |a s̈ + b x + c| <= tau at point i."""
        lo, hi = -math.inf, math.inf
        for aj, bj, cj, tj in coef[i]:
            rest = bj * x + cj
            if aj == 0.0:
                if abs(rest) > tj:
                    return math.inf, -math.inf
                continue
            u1, u2 = (-tj - rest) / aj, (tj - rest) / aj
            lo, hi = max(lo, min(u1, u2)), min(hi, max(u1, u2))
        return lo, hi

    total = 0.0
    end = np.cumsum(g.pieces)
    for n, e in zip(g.pieces, end):
        idx = range(e - n, e)
        s = g.s[e - n:e]
        top = np.zeros(n)
        for k in range(n - 2, -1, -1):
            i, two_delta = idx[k], 2.0 * (s[k + 1] - s[k])

            def ok(x: float, i: int = i, two_delta: float = two_delta, nxt: float = top[k + 1]) -> bool:
                lo, hi = bounds(i, x)
                return lo <= hi and x + two_delta * lo <= nxt

            x_lo, x_hi = 0.0, 1.0
            while ok(x_hi):
                x_lo, x_hi = x_hi, 2.0 * x_hi
            for _ in range(40):
                mid = 0.5 * (x_lo + x_hi)
                x_lo, x_hi = (mid, x_hi) if ok(mid) else (x_lo, mid)
            top[k] = x_lo
        x = 0.0
        for k in range(n - 1):
            two_delta = 2.0 * (s[k + 1] - s[k])
            nxt = min(top[k + 1], x + two_delta * bounds(idx[k], x)[1])
            total += two_delta / (math.sqrt(x) + math.sqrt(max(nxt, 0.0)))
            x = max(nxt, 0.0)
    return total


def test_the_time_is_within_half_a_percent_of_a_brute_force_reference(x1_plan: plan.Plan) -> None:
    reference = _reference_time(X1_CYCLE, 10 * x1_plan.grid)
    assert abs(x1_plan.duration / reference - 1.0) < 5e-3, (x1_plan.duration, reference)


def test_it_beats_stopping_at_every_corner(x1_plan: plan.Plan) -> None:
    base = plan.stop_at_corners(MECH, X1_CYCLE, TAU)
    assert base.segments.shape == (6,)
    # up and down are the same 25 mm move
    assert base.segments[0] == pytest.approx(base.segments[5], rel=1e-6)
    assert x1_plan.duration <= 0.9 * base.duration, (x1_plan.duration, base.duration)
    # each segment's quintic is as fast as the limits allow: one actuator at its limit
    sigma = np.linspace(0.0, 1.0, 400)
    s, ds, dds = asymbot.trajectories.quintic(sigma)
    a, b = X1_CYCLE.strokes[0].points[1:3]
    T = base.segments[1]
    x = a + np.multiply.outer(s, b - a)
    q = MECH.inverse_kinematics(x)
    qd = MECH.joint_rates(q, np.multiply.outer(ds / T, b - a))
    qdd = MECH.joint_accelerations(q, qd, np.multiply.outer(dds / T**2, b - a))
    peak = np.max(np.abs(MECH.inverse_dynamics(q, qd, qdd, "distributed")) / TAU)
    assert 1.0 - 1e-6 < peak <= 1.0


def test_toppra_agrees_on_the_same_problem(x1_plan: plan.Plan) -> None:
    """toppra (TOPP-RA, interpolation scheme, seidel solver) on each stroke of the cycle,
    with the same grid and the core's inverse dynamics: the same time."""
    toppra = pytest.importorskip("toppra")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    g = X1_CYCLE.grid(x1_plan.grid)

    class StrokePath(toppra.interpolator.AbstractGeometricPath):
        def __init__(self, k: int) -> None:
            self.k, self.length = k, X1_CYCLE.strokes[k].length

        def __call__(self, s, order=0):
            x, xp, xpp = X1_CYCLE.strokes[self.k].evaluate(np.atleast_1d(s))
            q = np.asarray(MECH.inverse_kinematics(x))
            qp = np.asarray(MECH.joint_rates(q, xp))
            return [q, qp, np.asarray(MECH.joint_accelerations(q, qp, xpp))][order]

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self):
            return np.array([0.0, self.length])

    def inv_dyn(q, qd, qdd):
        return np.asarray(MECH.inverse_dynamics(q, qd, qdd, "distributed"))

    total = 0.0
    for k in range(2):
        s = g.s[g.stroke == k] - X1_CYCLE.starts[k]
        torque = constraint.JointTorqueConstraint(inv_dyn, np.column_stack([-np.array(TAU), TAU]), np.zeros(3),
                                                  discretization_scheme=constraint.DiscretizationType.Interpolation)
        inst = algo.TOPPRA([torque], StrokePath(k), gridpoints=s, solver_wrapper="seidel")
        _, sd, _ = inst.compute_parameterization(0.0, 0.0)
        total += float(np.sum(2.0 * np.diff(s) / (sd[1:] + sd[:-1])))
        np.testing.assert_allclose(sd, x1_plan.sd[g.stroke == k], atol=1e-6 * sd.max())
    assert total == pytest.approx(x1_plan.duration, rel=1e-6)


@pytest.mark.parametrize("kwargs", [dict(tau_rate_max=(20000.0, 5000.0, 5000.0)),
                                    dict(jerk_max=(5000.0, 50000.0, 50000.0))], ids=["tau-rate", "jerk"])
def test_a_smooth_plan_meets_its_extra_limit_at_a_reported_cost(x1_plan: plan.Plan, kwargs: dict) -> None:
    p = plan.time_optimal(MECH, X1_CYCLE, TAU, **kwargs)
    assert p.optimum == x1_plan.duration and p.window > 0.0
    assert 0.0 < p.gap < 1.0 and p.duration == pytest.approx(p.optimum * (1.0 + p.gap), rel=1e-12)
    dt = 1e-5
    st = p.sample(dt)
    assert ratios(p, st)[0] <= 1.0
    if "tau_rate_max" in kwargs:
        rate = np.max(np.abs(np.diff(st.tau, axis=0)) / dt / kwargs["tau_rate_max"])
    else:
        rate = np.max(np.abs(np.diff(st.qdd, axis=0)) / dt / kwargs["jerk_max"])
    assert rate <= 1.0, rate
    # the bang-bang optimum is not smooth: its efforts jump
    bb = x1_plan.sample(dt)
    assert np.max(np.abs(np.diff(bb.tau, axis=0)) / dt / 20000.0) > 10.0
    # at rest at both ends, and along the same path
    np.testing.assert_allclose(st.qd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(st.x[-1], X1_CYCLE.start, atol=1e-12)


def test_durations_plan_translated_copies_in_one_call(x1_plan: plan.Plan) -> None:
    offsets = [[0.0, 0.0, 0.0], [0.0, 0.05, 0.0], [0.2, 0.0, 0.0]]
    times, ok, code = plan.durations(MECH, X1_CYCLE, offsets, TAU)
    assert times[0] == x1_plan.duration
    assert times[1] == plan.time_optimal(MECH, X1_CYCLE.translated(offsets[1]), TAU).duration
    assert ok.tolist() == [True, True, False] and math.isnan(times[2]) and code[2] == 3
    m = plan.cycle_map(MECH, X1_CYCLE, X1_CYCLE.start, [-0.1525, -0.15], [0.0, 0.3], TAU, grid=400)
    assert m.times.shape == (2, 2) and np.isnan(m.times[1]).all() and np.isfinite(m.times[0]).all()
    assert m.best()[1] == 0.0


# --------------------------------------------------------------------------------------------
# bad input: a clear error naming where, never a plan that violates a limit


@pytest.mark.parametrize("tau", [(60.0, 0.0, 15.0), (60.0, -15.0, 15.0), (math.nan, 15.0, 15.0), (60.0, 15.0)])
def test_limits_must_be_positive(tau) -> None:
    with pytest.raises(ParameterError, match="tau_max"):
        plan.time_optimal(MECH, X1_CYCLE, tau)


def test_inf_is_no_limit_for_that_actuator(x1_plan: plan.Plan) -> None:
    """Along x1 the slider's 60 N binds; without it the arms' limits do, and the cycle is
    faster. With no finite effort limit the plan would take no time: refused in one line,
    unless acceleration limits bound the motion."""
    free = plan.time_optimal(MECH, X1_CYCLE, (math.inf, 15.0, 15.0))
    assert 0.0 < free.duration < x1_plan.duration
    tau, _, _ = ratios(free, free.sample(2e-5))
    assert 1.0 - 1e-3 < tau <= 1.0 + 1e-3
    assert "tau1" not in free.active_names
    assert plan.stop_at_corners(MECH, X1_CYCLE, (math.inf, 15.0, 15.0)).duration > free.duration
    for call in (plan.time_optimal, plan.stop_at_corners):
        refused = "^parameter tau_max = inf must be finite for some actuator.*no time"
        with pytest.raises(ParameterError, match=refused) as info:
            call(MECH, X1_CYCLE, math.inf)
        assert "\n" not in str(info.value)
    # and from Rust, for a caller of the binding
    g = X1_CYCLE.grid(1000)
    with pytest.raises(ParameterError, match="takes no time"):
        MECH.time_optimal(g.s, g.x, g.xp, g.xpp, list(g.pieces), math.inf)
    kinematic = plan.time_optimal(MECH, X1_CYCLE, math.inf, qdd_max=(40.0, 300.0, 300.0))
    assert 0.0 < kinematic.duration and np.all(kinematic.usage <= 1.0 + 1e-9)


def test_rate_limits_must_be_positive() -> None:
    with pytest.raises(ParameterError, match=r"qd_max\[2\]"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, qd_max=(1.0, 1.0, 0.0))
    with pytest.raises(ParameterError, match=r"tau_rate_max\[0\]"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, tau_rate_max=(-1.0, 1.0, 1.0))


def test_every_limit_is_checked_by_one_rule() -> None:
    """The planner, the design tasks, the effort-optimal moves and ActuatorLimits share the
    core's check (asymbot_rs.check_limit, check_limits): the same message names the component
    at fault, by the planner's names (ActuatorLimits' speed is qd_max)."""
    from asymbot import design, optimize, trajectories
    from asymbot.limits import ActuatorLimits

    message = r"^parameter {}\[1\] = 0 must be > 0 \(inf for no limit\)$"
    with pytest.raises(ParameterError, match=message.format("qdd_max")):
        plan.time_optimal(MECH, X1_CYCLE, TAU, qdd_max=(1.0, 0.0, 1.0))
    with pytest.raises(ParameterError, match=message.format("tau_max")):
        optimize.min_effort(MECH, trajectories.DEFAULT_PICK, trajectories.DEFAULT_PLACE, 0.3, tau_max=(8.0, 0.0, 3.0))
    with pytest.raises(ParameterError, match=message.format("qd_max")):
        ActuatorLimits(speed=(1.0, 0.0, 1.0))
    assert ActuatorLimits(effort=3.0, speed=2.0).tau_max == (3.0,) * 3 == ActuatorLimits(effort=3.0).effort
    with pytest.raises(ParameterError, match=r"^qd_max must be a number or 3 numbers, got shape \[2\]$"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, qd_max=(1.0, 1.0))
    with pytest.raises(ParameterError, match="^tau_max is required$"):
        plan.time_optimal(MECH, X1_CYCLE, None, qdd_max=1.0)
    with pytest.raises(ParameterError, match=r"^parameter tau_max\[2\] = inf must be finite and > 0$"):
        design.Task.default(tau_max=(60.0, 15.0, math.inf))


def test_the_margins_defaults_are_the_cores() -> None:
    """One home for the singularity margins: asymbot.limits.Tolerances (re-exported by
    asymbot.trajectories) takes its defaults from the core."""
    import asymbot_rs
    from asymbot import limits, trajectories

    assert trajectories.Tolerances is limits.Tolerances is Tolerances
    t = Tolerances()
    assert (t.det_jx, t.jq, t.parallelogram) == asymbot_rs.DEFAULT_MARGINS == (0.05, 0.05, 0.3)


def test_the_margins_are_checked_by_the_core() -> None:
    """The trajectories' check, the path check and the design metrics ask the core which
    margin of each sample is the first below its limit (asymbot_rs.margins_below), in one
    call: the sample and the margin at fault are named."""
    from asymbot import design, limits, trajectories
    from asymbot.design import metrics

    m = np.array([[0.9, 0.9, 0.9, 1.0], [0.9, -0.9, 0.9, 0.2], [0.01, 0.9, 0.01, 0.1], [np.nan, 0.9, 0.9, 1.0]])
    assert limits.first_below(m).tolist() == [-1, 3, 0, 0]
    assert limits.first_below(m, Tolerances(parallelogram=0.1)).tolist() == [-1, -1, 0, 0]
    assert limits.first_below(m.reshape(2, 2, 4)).shape == (2, 2)
    with pytest.raises(ParameterError, match="jq"):
        limits.first_below(m, Tolerances(jq=-1.0))
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        limits.first_below(m[:, :3])
    ok = np.array([True, True, True, False])
    assert metrics.inside_margins(m, ok, design.Task.default(margin=0.1)).tolist() == [True, True, False, False]
    q = np.array(MECH.inverse_kinematics(np.array([[0.0, 0.0, 0.32], [0.0, 0.0, 0.32], [0.0, 0.1, 0.32]])))
    with pytest.raises(trajectories.SingularityError, match=r"^sample 2: .*sin theta_H = 0\.\d+ < 0\.99") as info:
        trajectories.check_margins(MECH, q, tol=Tolerances(parallelogram=0.99))
    assert info.value.index == 2


def test_limits_that_cannot_hold_the_robot_still_say_where() -> None:
    with pytest.raises(ParameterError) as info:
        plan.time_optimal(MECH, X1_CYCLE, (60.0, 1.0, 1.0))
    msg = str(info.value)
    assert "tau_max[1] = 1 N m cannot hold the robot still at grid point 0 (s = 0 m, x = (-0.1525, 0, 0.32) m)" in msg
    assert "need |tau2| = 1.51" in msg and info.value.index == 0
    # the slider: gravity pulls it only away from x1 = 0, so the far end is named
    with pytest.raises(ParameterError, match="tau_max.0. = 7.5 N cannot hold") as info:
        plan.time_optimal(MECH, X1_CYCLE, (7.5, 15.0, 15.0))
    assert info.value.index > 0


def test_a_path_leaving_the_workspace_says_where() -> None:
    out = paths.adept_cycle((0.0, 0.0, 0.32), "x1", check=False)
    # with the default margins the stretching arm is refused first (J_q22 -> 0 at the boundary)
    with pytest.raises(SingularityError, match="J_q22 / .a1 a2.. = 0.0.* < tol = 0.05"):
        plan.time_optimal(MECH, out, TAU)
    with pytest.raises(WorkspaceError) as info:
        plan.time_optimal(MECH, out, TAU, tolerances=Tolerances(0.0, 0.0, 0.0))
    msg = str(info.value)
    i = info.value.index
    g = out.grid(1000)
    assert i is not None and f"grid point {i} (s = {g.s[i]:.6g} m" in msg and "x = (0.27" in msg, msg
    assert "outside the workspace" in msg
    with pytest.raises(SingularityError, match="det Jx / a2.2. = 0.6.* < tol = 0.7"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, tolerances=Tolerances(det_jx=0.7))


def test_a_checked_path_is_not_checked_again_by_the_planner() -> None:
    # det Jx/a2^2 of the cycle is lowest between two of the check's samples (0.25 mm apart),
    # where a grid point of the planner falls: a margin between the two minima tells which
    # check ran
    tol = Tolerances(det_jx=0.6762887)
    checked = paths.adept_cycle(mech=MECH, tolerances=tol)
    assert checked.checked_for(MECH, tol) and not checked.checked_for(MECH)
    assert not checked.checked_for(asymbot.Mechanism(), tol)
    unchecked = paths.adept_cycle(check=False)
    assert not unchecked.checked_for(MECH, tol)
    with pytest.raises(SingularityError, match=r"grid point \d+ .*det Jx / a2\^2\| = 0.676288 < tol = 0.676289"):
        plan.time_optimal(MECH, unchecked, TAU, tolerances=tol)
    # the planner checks the checked path's grid points in the working mode only
    once = plan.time_optimal(MECH, checked, TAU, tolerances=tol)
    assert once.duration == plan.time_optimal(MECH, unchecked, TAU).duration


def test_a_grid_too_coarse_for_the_corners_is_refused() -> None:
    with pytest.raises(ParameterError, match="too coarse for the corner radius 0.01 m"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, grid=200)
    with pytest.raises(ParameterError, match="grid"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, grid=0)


def test_bad_keywords() -> None:
    with pytest.raises(ValueError, match="model"):
        plan.time_optimal(MECH, X1_CYCLE, TAU, model="heavy")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="dt"):
        plan.time_optimal(MECH, X1_CYCLE, TAU).sample(0.0)


# --------------------------------------------------------------------------------------------
# the command line


def test_cli_json_has_exactly_the_keys_of_the_issue(capsys, x1_plan: plan.Plan) -> None:
    from asymbot.cli import main

    assert main(["plan", "--cycle", "adept", "--at=-0.1525,0,0.32", "--axis", "x1", "--tau-max", "60,15,15",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["cycle_time", "picks_per_minute", "grid", "max_tau_ratio", "path_length"]
    assert out["cycle_time"] == x1_plan.duration and out["grid"] == 1000
    assert out["picks_per_minute"] == pytest.approx(60.0 / x1_plan.duration)
    assert len(out["max_tau_ratio"]) == 3 and 0.999 < max(out["max_tau_ratio"]) <= 1.001
    assert out["path_length"] == pytest.approx(X1_CYCLE.arc_length())


def test_cli_writes_the_plan_and_the_figures(tmp_path, capsys) -> None:
    from asymbot.cli import main

    assert main(["plan", "--at=0,-0.1525,0.32", "--axis", "x2", "--tau-max", "60,15,15", "--qd-max", "2,20,20",
                 "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "picks/min" in text and "stop at every corner" in text
    for name in ("speed.png", "torques.png", "path.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    lines = (tmp_path / "plan.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "t [s]" and header[1:4] == ["q1 [m]", "q2 [rad]", "q3 [rad]"] and header[-1] == "tau3 [N m]"
    assert [h.split(" ")[0] for h in header] == ["t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3",
                                                 "x1", "x2", "x3", "tau1", "tau2", "tau3"]
    data = np.loadtxt(tmp_path / "plan.csv", delimiter=",", skiprows=1)
    assert np.all(np.diff(data[:-1, 0]) == pytest.approx(1e-3)) and data[-1, 0] - data[-2, 0] <= 1e-3
    # at least 12 significant digits: the final instant is the cycle time to 1e-12
    duration = plan.time_optimal(MECH, X2_CYCLE, TAU, qd_max=(2.0, 20.0, 20.0)).duration
    assert abs(data[-1, 0] - duration) < 1e-12 * duration
    assert len(lines[len(lines) // 2].split(",")[2].replace("-", "").replace(".", "").lstrip("0")) >= 12


def test_cli_map_plans_the_cycle_over_a_slice(tmp_path, capsys) -> None:
    from asymbot.cli import main

    assert main(["plan", "--map", "--map-size", "5", "--grid", "400", "--tau-max", "60,15,15", "--out", str(tmp_path),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["cells"] == 25 and 0 < out["feasible"] < 25 and out["best_cycle_time"] > 0.3
    rows = np.loadtxt(tmp_path / "map.csv", delimiter=",", skiprows=1)
    assert rows.shape == (25, 4) and np.sum(np.isfinite(rows[:, 2])) == out["feasible"]
    assert (tmp_path / "map.png").stat().st_size > 10_000


def test_cli_takes_inf_for_no_limit(capsys) -> None:
    from asymbot.cli import main

    assert main(["plan", "--tau-max", "inf,15,15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0.0 < out["cycle_time"] < 0.4231 and out["max_tau_ratio"][0] == 0.0
    assert main(["plan", "--tau-max", "inf"]) == 2
    err = capsys.readouterr().err
    assert "no time" in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize(
    "argv,word",
    [
        (["--tau-max", "60,0,15"], "argument --tau-max: a limit must be > 0"),
        (["--tau-max", "60,1,1"], "cannot hold the robot still"),
        (["--tau-max", "60,15,15", "--at=0,0,0.32"], "0.305"),
        (["--tau-max", "60,15,15", "--grid", "100"], "too coarse"),
        (["--tau-max", "60,15,15", "--dt", "0.01"], "--dt"),
        (["--tau-max", "60,15,15", "--radius", "0.05"], "smaller radius"),
    ],
)
def test_cli_bad_input_exits_2_with_the_reason(argv: list[str], word: str, capsys) -> None:
    from asymbot.cli import main

    try:
        code = main(["plan", *argv])
    except SystemExit as exc:  # refused by the option's parser
        code = exc.code
    assert code == 2
    assert word in capsys.readouterr().err
