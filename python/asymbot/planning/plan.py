"""Time-optimal motion along a task-space path under the actuators' limits.

:func:`time_optimal` samples an :class:`asymbot.paths.Path` on a grid of s and hands it to the
Rust core (``Mechanism.time_optimal``), which converts it to joint space (closed-form inverse
kinematics, q′ and q″ from the Jacobians), writes the efforts as τ = a s̈ + b ṡ² + c (plus
friction) from three inverse-dynamics evaluations per grid point and runs TOPP-RA
(reachability analysis, Pham & Pham 2018) with every one-step problem in closed form. The
result, a :class:`Plan`, is the bang-bang optimum: on all but the switching intervals some
limit is met. ``sample(dt)`` gives t, q, q̇, q̈, x, τ recomputed by the model, in one call of
the core (``asymbot_rs.TimeLaw.states``) that evaluates the time law, the core's twin of the
path (:meth:`asymbot.paths.Path.core`) and the model.

``tau_rate_max=`` or ``jerk_max=`` give a smooth plan instead: the time law s(t) of a bang-bang
plan is passed through a moving average over a window W in time (the FIR smoothing of
Biagiotti & Melchiorri), which makes s̈ continuous and s⃛ bounded, at the cost of W per
stroke; where the smoothed plan, checked every 10 µs, exceeds a limit, the bang-bang plan
under it gets a local cap on ṡ and is planned again, until every limit holds (in the core,
``asymbot::plan::Planner::plan_smooth``, in one call). The bang-bang
time is a lower bound on any plan under the extra limit, so ``Plan.gap`` bounds the smooth
plan's distance from the optimum.

:func:`durations` plans many translated copies of one path in one Rust call (a map of the
cycle time over the workspace, a design study); :func:`stop_at_corners` is the baseline of a
planner that stops at every corner, each straight segment a quintic profile as fast as the
limits allow. docs/planning.md has the method, the discretisation error and the numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from asymbot_rs import Mechanism as _Core
from asymbot_rs import TimeLaw as _TimeLaw
from asymbot_rs import check_limits

from ..motion.trajectories import Tolerances, quintic
from ..robot.errors import ParameterError
from ..robot.types import Model, check_model
from .paths import Grid, Path

__all__ = [
    "ACTIVE",
    "CycleMap",
    "Plan",
    "PlanSamples",
    "StopAtCorners",
    "cycle_map",
    "durations",
    "stop_at_corners",
    "time_optimal",
]

#: Names of the constraint codes of :attr:`Plan.active` (255: a stroke's last point).
ACTIVE = ("tau1", "tau2", "tau3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3")


# The functional form keeps the field types objects: the class form's string annotations
# (from __future__ import annotations) are evaluated by pdoc in namedtuple's own namespace,
# where np is unknown, and the API reference build fails.
PlanSamples = NamedTuple("PlanSamples", [("t", np.ndarray), ("q", np.ndarray), ("qd", np.ndarray),  # noqa: UP014
                                          ("qdd", np.ndarray), ("x", np.ndarray), ("tau", np.ndarray)])
PlanSamples.__doc__ = """A plan sampled in time: ``t`` (N,) and q, q̇, q̈, x, τ (N, 3 each)."""


def _mechanism(mech: _Core | None) -> _Core:
    if mech is None:
        from ..robot.mechanism import Mechanism

        return Mechanism()
    return mech


def _margins(tol: Tolerances | None) -> tuple[float, float, float]:
    return (Tolerances() if tol is None else tol).core_margins()


@dataclass(frozen=True, eq=False)
class Plan:
    """A timed motion along a path. The grid arrays (N,) describe the bang-bang plan the
    motion is built on: ``s``, its ``stroke``, the time ``t``, ṡ ``sd``, s̈ ``sdd`` on the
    interval from each point, the maximum-velocity curve ``sd_max`` (the largest ṡ the limits
    allow at each point), the ``active`` constraint on each interval (codes of
    :data:`ACTIVE`; 255 at a stroke's last point) and its ``usage`` (value/limit).

    ``duration`` is the time of the whole path (s); for a smooth plan it includes the window
    ``window`` per stroke, and the bang-bang plan it smooths ran under caps on ṡ (in
    ``sd_max``); ``optimum`` is the bang-bang time without them, a lower bound on any plan
    under the extra limits (``gap`` = duration/optimum − 1). :attr:`law` is the time law
    s(t), which samples the plan in the core.
    """

    mech: _Core
    path: Path
    model: Model
    tau_max: np.ndarray
    qd_max: np.ndarray
    qdd_max: np.ndarray
    s: np.ndarray
    stroke: np.ndarray
    t: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    sd_max: np.ndarray
    active: np.ndarray
    usage: np.ndarray
    duration: float
    optimum: float
    window: float = 0.0
    tau_rate_max: np.ndarray | None = None
    jerk_max: np.ndarray | None = None

    @property
    def grid(self) -> int:
        return int(self.s.size)

    @property
    def gap(self) -> float:
        """duration / optimum − 1: 0 for the bang-bang plan, an upper bound on the distance
        from the optimum for a smooth one."""
        return self.duration / self.optimum - 1.0

    @property
    def active_names(self) -> list[str]:
        """The active constraint of each interval by name ("" at a stroke's last point)."""
        return [ACTIVE[c] if c < len(ACTIVE) else "" for c in self.active]

    @property
    def law(self) -> _TimeLaw:
        """The time law s(t) (``asymbot_rs.TimeLaw``) of the grid arrays and the window."""
        pieces = np.bincount(self.stroke).tolist()
        return _TimeLaw(self.s, pieces, self.t, self.sd, self.sdd, self.window, self.duration)

    @property
    def stroke_durations(self) -> np.ndarray:
        return self.law.stroke_durations

    def timing(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(stroke, s, ṡ, s̈) at times ``t`` (N,) in [0, duration] (clipped)."""
        return self.law.at(np.atleast_1d(np.asarray(t, dtype=float)))

    def states(self, t) -> PlanSamples:
        """q, q̇, q̈, x and τ (recomputed by the model) at times ``t``, in one call of the core
        that evaluates the time law, the path and the model."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, qd, qdd, x, tau = self.law.states(self.mech, self.path.core(), t, self.model)
        return PlanSamples(t, q, qd, qdd, x, tau)

    def sample(self, dt: float = 1e-3) -> PlanSamples:
        """The plan every ``dt`` s from 0, plus the final instant: t (N,) and q, q̇, q̈, x, τ
        (N, 3), τ recomputed by the model at the sampled states; ``dt`` finite and > 0."""
        return self.states(self.law.sample_times(dt))


def _plan(mech, path: Path, g: Grid, limits, model: Model, out, rate=None, jerk=None) -> Plan:
    """The :class:`Plan` of the core's (duration, t, sd, sdd, sd_max, active, usage[, window,
    optimum])."""
    duration, t, sd, sdd, sd_max, active, usage, *smooth = out
    window, optimum = smooth if smooth else (0.0, duration)
    tau, qd, qdd = (np.asarray(v, float) for v in limits)
    return Plan(mech, path, model, tau, qd, qdd, g.s, g.stroke, t, sd, sdd, sd_max, active, usage, float(duration),
                float(optimum), float(window), rate, jerk)


def time_optimal(
    mech,
    path: Path,
    tau_max,
    qd_max=None,
    qdd_max=None,
    model: Model = "distributed",
    grid: int = 1000,
    *,
    tau_rate_max=None,
    jerk_max=None,
    tolerances: Tolerances | None = None,
) -> Plan:
    """The fastest motion along ``path`` within |τ_i| ≤ tau_max[i] (N, N·m, N·m), and
    |q̇_i| ≤ qd_max[i], |q̈_i| ≤ qdd_max[i] when given (a scalar applies to all three; inf is
    no limit for that actuator, but some effort or acceleration limit must be finite), on the
    mass ``model`` of ``mech`` (an :class:`asymbot.Mechanism`, Table 1 if ``None``), on
    ``grid`` points. The path must stay ``tolerances`` away from the singularities.

    ``tau_rate_max`` (N/s, N·m/s) or ``jerk_max`` (m/s³, rad/s³) ask for a smooth plan that
    also keeps |τ̇_i| or the joint jerk |q⃛_i| within them (see the module docstring), planned
    by the core in one call (``Mechanism.time_optimal_smooth``).

    Raises ``WorkspaceError``/``SingularityError`` where the path leaves the usable workspace
    and ``ParameterError`` for limits that are not > 0, that cannot hold the robot still
    somewhere on the path, or a grid too coarse for the corner radius; each names the grid
    point (``index``), its s and x.
    """
    mech = _mechanism(mech)
    model = check_model(model)
    tau, qd, qdd, rate, jerk = check_limits(tau_max, qd_max, qdd_max, tau_rate_max, jerk_max)
    limits = (tau, qd, qdd)
    g = path.grid(grid)
    path.check_grid(g)
    # a path that check_path accepted for this mech and these tolerances is not checked
    # again: the planner then checks only what it must, its grid points' working mode
    margins = (0.0, 0.0, 0.0) if path.checked_for(mech, tolerances) else _margins(tolerances)
    if tau_rate_max is None and jerk_max is None:
        out = mech.time_optimal(g.s, g.x, g.xp, g.xpp, list(g.pieces), tau, qd_max=qd, qdd_max=qdd, model=model,
                                margins=margins)
        return _plan(mech, path, g, limits, model, out)
    out = mech.time_optimal_smooth(path.core(), g.s, g.x, g.xp, g.xpp, list(g.pieces), tau, qd_max=qd, qdd_max=qdd,
                                   tau_rate_max=rate, jerk_max=jerk, model=model, margins=margins)
    return _plan(mech, path, g, limits, model, out, rate, jerk)


def durations(
    mech,
    path: Path,
    offsets,
    tau_max,
    qd_max=None,
    qdd_max=None,
    model: Model = "distributed",
    grid: int = 1000,
    *,
    tolerances: Tolerances | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bang-bang time of ``path`` translated by each row of ``offsets`` (K, 3), in one
    Rust call over all cores: (durations (K,), ok (K,), code (K,)) with NaN and the error code
    (``asymbot_rs.ERROR_CODES``) where a copy leaves the usable workspace (or code 10 where
    the limits cannot move the robot there)."""
    mech = _mechanism(mech)
    g = path.grid(grid)
    path.check_grid(g)
    tau, qd, qdd, _, _ = check_limits(tau_max, qd_max, qdd_max)
    off = np.ascontiguousarray(np.asarray(offsets, dtype=float).reshape(-1, 3))
    times, ok, code = mech.time_optimal_durations(g.s, g.x, g.xp, g.xpp, list(g.pieces), off, tau, qd_max=qd,
                                                  qdd_max=qdd, model=model, margins=_margins(tolerances),
                                                  errors="mask")
    return np.asarray(times), np.asarray(ok), np.asarray(code)


@dataclass(frozen=True, eq=False)
class CycleMap:
    """Cycle time (s) of one path over a grid of positions: ``times[i, j]`` for the path
    moved so that its reference point is at (``u[j]``, ``v[i]``) along the two axes of the
    slice (NaN where it does not fit), with the error ``code`` of each cell."""

    axes: tuple[str, str]
    u: np.ndarray
    v: np.ndarray
    times: np.ndarray
    code: np.ndarray

    def best(self) -> tuple[float, float, float]:
        """(u, v, time) of the fastest cell."""
        if not np.any(np.isfinite(self.times)):
            raise ParameterError("the path fits nowhere on the map")
        i, j = np.unravel_index(np.nanargmin(self.times), self.times.shape)
        return float(self.u[j]), float(self.v[i]), float(self.times[i, j])


def cycle_map(
    mech,
    path: Path,
    reference: npt.ArrayLike,
    u: np.ndarray,
    v: np.ndarray,
    tau_max,
    qd_max=None,
    qdd_max=None,
    model: Model = "distributed",
    grid: int = 1000,
    axes: tuple[str, str] = ("x1", "x2"),
    tolerances: Tolerances | None = None,
) -> CycleMap:
    """The time of ``path`` moved so that its point ``reference`` (m) goes to every (u, v) of
    a grid on two axes ("x1", "x2", "x3"), the third coordinate kept: a map of where in the
    workspace a cycle is fastest, computed by :func:`durations` in one batch."""
    index = {"x1": 0, "x2": 1, "x3": 2}
    ref = np.asarray(reference, dtype=float).reshape(3)
    uu, vv = np.meshgrid(np.asarray(u, float), np.asarray(v, float))
    target = np.broadcast_to(ref, uu.shape + (3,)).copy()
    target[..., index[axes[0]]] = uu
    target[..., index[axes[1]]] = vv
    times, _, code = durations(mech, path, (target - ref).reshape(-1, 3), tau_max, qd_max, qdd_max, model, grid,
                               tolerances=tolerances)
    return CycleMap(axes, np.asarray(u, float), np.asarray(v, float), times.reshape(uu.shape), code.reshape(uu.shape))


StopAtCorners = NamedTuple("StopAtCorners", [("duration", float), ("segments", np.ndarray)])  # noqa: UP014 (above)
StopAtCorners.__doc__ = """The stop-at-each-corner baseline: total time (s) and the time of each straight segment."""


def stop_at_corners(
    mech,
    path: Path,
    tau_max,
    qd_max=None,
    qdd_max=None,
    model: Model = "distributed",
    samples: int = 400,
) -> StopAtCorners:
    """The plan that stops at every waypoint of ``path`` (blends ignored): each straight
    segment a rest-to-rest quintic x(t) = A + (B − A)·p(t/T), with the shortest T (bisection
    to 1e-9 relative) for which every limit holds at ``samples`` points of the segment."""
    mech = _mechanism(mech)
    tau, qd, qdd, _, _ = check_limits(tau_max, qd_max, qdd_max)
    sigma = np.linspace(0.0, 1.0, samples)
    p, dp, ddp = quintic(sigma)
    times = []
    for st in path.strokes:
        for a, b in zip(st.points[:-1], st.points[1:]):
            x = a + np.multiply.outer(p, b - a)
            q = np.asarray(mech.inverse_kinematics(x))

            def ok(T: float, a=a, b=b, x=x, q=q) -> bool:
                xd, xdd = np.multiply.outer(dp / T, b - a), np.multiply.outer(ddp / T**2, b - a)
                qdot = np.asarray(mech.joint_rates(q, xd))
                qddot = np.asarray(mech.joint_accelerations(q, qdot, xdd))
                t = np.asarray(mech.inverse_dynamics(q, qdot, qddot, model))
                return bool(np.all(np.abs(t) <= tau) and np.all(np.abs(qdot) <= qd) and np.all(np.abs(qddot) <= qdd))

            lo, hi = 0.0, 1e-3
            while not ok(hi):
                lo, hi = hi, 2.0 * hi
                if hi > 1e3:
                    raise ParameterError(f"the limits cannot move the robot from {a.tolist()} to {b.tolist()}")
            while hi - lo > 1e-9 * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if ok(mid) else (mid, hi)
            times.append(hi)
    seg = np.array(times)
    return StopAtCorners(float(seg.sum()), seg)
