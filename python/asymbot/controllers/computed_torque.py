"""Computed-torque tracking of the paper's simulations: the paper's open question of how well a
controller built on the *lumped* model does on the *distributed* plant.

Controller (:func:`computed_torque`)::

    τ = M(q) (q̈_d + K_d ė + K_p e) + h(q, q̇),   e = q_d − q,

with M and h from ``Mechanism.mass_matrix`` / ``bias_forces`` of the controller's model, and
K_p = ω², K_d = 2ω per joint (critically damped error dynamics, ω = 2π·20 rad/s by default).

Plant: ``Mechanism.forward_dynamics`` of the plant's model (the distributed one by default),
integrated by the core's fixed-step RK4 (:data:`rk4_step`). Two ways of applying τ:

* ``hold="zoh"`` (the realistic one): τ is computed at the control instants t_k = k/rate and
  held constant over each period (zero-order hold); the plant is integrated over the period by
  ``substeps`` RK4 steps (default 1: the same step as the controller).
* ``hold="continuous"``: the control law is evaluated at every RK4 stage, with the reference
  at the stage's time: the ideal continuous-time computed torque, discretized only by RK4. With
  the controller's model equal to the plant's the error dynamics are then exactly
  ë + K_d ė + K_p e = 0 and the error stays at round-off / RK4 truncation level, so any larger
  error is the model mismatch; under ZOH the error also contains the sampling lag, whatever
  the models: the commanded acceleration is that of t_k while the reference's (and the plant's
  at constant τ) drift over the period, an error of order q⃛_d/(2 rate ω²) per joint.

The discrete loop needs ω/rate small (ω·dt ≲ 0.5): at 100 Hz the default ω = 2π·20 rad/s
diverges (reported as the WorkspaceError/SingularityError of the first state that fails).

The plant starts at the reference's initial state (q, q̇)(0). The control law and the
integrator step are plain functions passed in as ``law`` and ``step``, so that a compiled
implementation can replace either.

Reported per run (:meth:`TrackingRun.summary`): max and RMS of e per joint over the control
instants (m for q1, rad for q2, q3), the largest end-effector deviation |x − x_d| (m), and the
largest |residual| of eq. 1 at the integrated (q, x = FK(q)) (``Mechanism.constraint_residuals``;
FK solves eq. 1 in closed form, so this only checks that the integrated q stays assemblable:
the drift of q itself is the tracking error).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import asymbot_rs

from ..motion import paper
from ..motion.trajectories import off_grid
from ..robot.errors import AsymbotError
from ..robot.params import Params
from ..robot.types import MODELS, Model

__all__ = [
    "DEFAULT_OMEGA",
    "Gains",
    "Mpc",
    "TrackingRun",
    "computed_torque",
    "markdown_table",
    "paper_reference",
    "plot_tracking",
    "rk4_step",
    "track",
    "tracking_runs",
    "tracking_study",
]

#: Default bandwidth of the error dynamics, rad/s (20 Hz).
DEFAULT_OMEGA = 2.0 * math.pi * 20.0
HOLDS = ("zoh", "continuous")

#: Model predictive control under the effort limits (``asymbot_rs.Mpc``; docs/mpc.md).
Mpc = asymbot_rs.Mpc

Reference = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Gains:
    """Diagonal PD gains of the error dynamics: ``kp`` (1/s²) and ``kd`` (1/s), each (3,)."""

    kp: tuple[float, float, float]
    kd: tuple[float, float, float]

    @classmethod
    def critically_damped(cls, omega: float | Sequence[float] = DEFAULT_OMEGA) -> Gains:
        """K_p = ω², K_d = 2ω (ω in rad/s, one value or one per joint)."""
        w = np.broadcast_to(np.asarray(omega, dtype=float), (3,))
        if not np.all(np.isfinite(w)) or np.any(w <= 0.0):
            raise ValueError(f"omega must be finite and > 0, got {omega}")
        return cls(tuple(float(v) for v in w * w), tuple(float(v) for v in 2.0 * w))  # type: ignore[arg-type]

    @property
    def omega(self) -> tuple[float, ...]:
        return tuple(math.sqrt(k) for k in self.kp)


# --------------------------------------------------------------------------------------------
# the two pieces a compiled implementation may replace


def computed_torque(mech, model: Model, q, qd, q_ref, qd_ref, qdd_ref, gains: Gains) -> np.ndarray:
    """τ = M(q)(q̈_d + K_d (q̇_d − q̇) + K_p (q_d − q)) + h(q, q̇) with ``model``'s M and h
    (the Rust controller ``asymbot_rs.ComputedTorque``)."""
    ctrl = asymbot_rs.ComputedTorque(mech, model, kp=np.asarray(gains.kp), kd=np.asarray(gains.kd))
    return ctrl.step(q, qd, q_ref, qd_ref, qdd_ref)


#: One classical Runge–Kutta step of q̈ = accel(t, q, q̇) from t to t + dt: the core's RK4
#: (``asymbot_rs.rk4_step``), the plant's integrator everywhere.
rk4_step = asymbot_rs.rk4_step


# --------------------------------------------------------------------------------------------
# references


def paper_reference(n: int) -> tuple[Reference, float, str]:
    """(reference(t) -> (q_d, q̇_d, q̈_d), duration, name) of the paper's simulation ``n``."""
    spec = paper.spec(n)
    k = np.asarray(spec.k)

    def ref(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return paper.joint_trajectory(t, k)

    return ref, spec.duration, f"simulation {spec.number}"


def _sampled(traj) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    t, q, qd, qdd = (np.asarray(a, float) for a in (traj.t, traj.q, traj.qd, traj.qdd))
    return t, q, qd, qdd


# --------------------------------------------------------------------------------------------
# one tracking run


@dataclass(frozen=True, eq=False)
class TrackingRun:
    """A closed-loop run sampled at the control instants ``t`` (N,): plant state q, q̇, the
    applied τ (held from t_k to t_{k+1} under ZOH; under "continuous" the value at t_k), the
    reference q_d, q̇_d, end effector x = FK(q) and x_d = FK(q_d), each (N, 3)."""

    name: str
    controller_model: Model
    plant_model: Model
    hold: str
    rate_hz: float
    substeps: int
    gains: Gains
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    constraint_residual: np.ndarray  # (N, 3): eq. 1 at (q, x) [m, m², m²]
    runtime_s: float = field(default=0.0)

    @property
    def error(self) -> np.ndarray:
        """e = q_d − q (N, 3), m and rad."""
        return self.q_ref - self.q

    def summary(self) -> dict[str, Any]:
        e = self.error
        return {
            "sim": self.name,
            "hold": self.hold,
            "controller_model": self.controller_model,
            "plant_model": self.plant_model,
            "rate_hz": self.rate_hz,
            "substeps": self.substeps,
            "omega": list(self.gains.omega),
            "steps": int(self.t.size - 1),
            "max_error": [float(v) for v in np.max(np.abs(e), axis=0)],
            "rms_error": [float(v) for v in np.sqrt(np.mean(e * e, axis=0))],
            "final_error": [float(v) for v in e[-1]],
            "max_ee_error": float(np.max(np.linalg.norm(self.x - self.x_ref, axis=1))),
            "max_constraint_residual": float(np.max(np.abs(self.constraint_residual))),
            "peak_tau": [float(v) for v in np.max(np.abs(self.tau), axis=0)],
            "runtime_s": self.runtime_s,
            "units": {"error": ["m", "rad", "rad"], "ee_error": "m", "tau": ["N", "N m", "N m"]},
        }


def _reraise(exc: AsymbotError, t: float, hint: str) -> None:
    err = type(exc)(f"closed loop at t = {t:.6g} s: {exc}{hint}")
    err.index = None
    raise err from exc


def track(
    reference: int | Any = 1,
    controller_model: Model = "lumped",
    plant_model: Model = "distributed",
    *,
    params: Params | None = None,
    mech=None,
    rate_hz: float = 1000.0,
    gains: Gains | None = None,
    hold: str = "zoh",
    substeps: int = 1,
    law: Callable[..., np.ndarray] = computed_torque,
    step: Callable[..., tuple[np.ndarray, np.ndarray]] = rk4_step,
) -> TrackingRun:
    """Track ``reference`` (the paper's simulation 1 or 2, or a sampled trajectory with ``t``,
    ``q``, ``qd``, ``qdd`` on a uniform grid — ZOH only — such as
    :func:`asymbot.trajectories.to_joint_space` returns) with the computed-torque law on
    ``controller_model`` while the plant follows ``plant_model``; see the module docstring."""
    if controller_model not in MODELS or plant_model not in MODELS:
        raise ValueError(f"models must be 'lumped' or 'distributed', got {controller_model!r}, {plant_model!r}")
    if hold not in HOLDS:
        raise ValueError(f"unknown hold {hold!r} (expected 'zoh' or 'continuous')")
    substeps = int(substeps)
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    if mech is None:
        from ..robot.mechanism import Mechanism

        mech = Mechanism(params)
    gains = Gains.critically_damped() if gains is None else gains

    ref_fn: Reference | None
    if isinstance(reference, (int, np.integer)):
        ref_fn, duration, name = paper_reference(int(reference))
        if not (math.isfinite(rate_hz) and rate_hz > 0.0):
            raise ValueError(f"rate must be finite and > 0, got {rate_hz}")
        t = paper.time_grid(duration, 1.0 / rate_hz)
        q_ref, qd_ref, qdd_ref = paper.joint_trajectory(t, paper.SIMULATIONS[int(reference)].k)
    else:
        ref_fn = None
        if hold == "continuous":
            raise ValueError("hold='continuous' needs the reference at any time: pass a simulation number")
        t, q_ref, qd_ref, qdd_ref = _sampled(reference)
        name = getattr(reference, "name", "") or "trajectory"
        if t.size < 2:
            raise ValueError(f"a sampled reference needs at least 2 samples, got {t.size}")
        off = off_grid(t)
        if off is not None:
            raise ValueError(f"a sampled reference must be on a uniform time grid: sample {off} (t = {t[off]:.9g} s) "
                             f"is {t[off] - t[off - 1]:.6g} s after the one before, sample 1 {t[1] - t[0]:.6g} s "
                             "(asymbot.trajectories.resample puts it on one)")
        rate_hz = 1.0 / float(np.mean(np.diff(t)))
    dt = float(t[1] - t[0])
    n = t.size

    qs = np.empty((n, 3))
    qds = np.empty((n, 3))
    taus = np.empty((n, 3))
    q = q_ref[0].copy()
    qd = qd_ref[0].copy()
    fd = mech.forward_dynamics
    h = dt / substeps
    tau_k = np.zeros(3)

    def held(_t: float, q_: np.ndarray, qd_: np.ndarray) -> np.ndarray:  # ZOH: τ = τ_k
        return fd(q_, qd_, tau_k, plant_model)

    def closed(t_: float, q_: np.ndarray, qd_: np.ndarray) -> np.ndarray:  # law at every stage
        assert ref_fn is not None
        r = ref_fn(t_)
        return fd(q_, qd_, law(mech, controller_model, q_, qd_, r[0], r[1], r[2], gains), plant_model)

    accel = held if hold == "zoh" else closed
    t_start = time.perf_counter()
    tk = 0.0
    compiled = hold == "zoh" and substeps == 1 and law is computed_torque and step is rk4_step
    try:
        if compiled:  # the whole loop in Rust (same law, RK4 and zero-order hold)
            ctrl = asymbot_rs.ComputedTorque(mech, controller_model, kp=np.asarray(gains.kp), kd=np.asarray(gains.kd))
            qs, qds, taus, _ = ctrl.track(mech, q_ref, qd_ref, qdd_ref, dt, plant_model)
        for k in range(0 if not compiled else n, n):
            tk = float(t[k])
            qs[k], qds[k] = q, qd
            taus[k] = law(mech, controller_model, q, qd, q_ref[k], qd_ref[k], qdd_ref[k], gains)
            if not np.all(np.isfinite(taus[k])):
                raise AsymbotError(f"tau = {taus[k].tolist()} is not finite")
            if k == n - 1:
                break
            tau_k = taus[k]
            for j in range(substeps):
                q, qd = step(accel, tk + j * h, q, qd, h)
    except AsymbotError as exc:
        if compiled and exc.index is not None:  # the compiled loop names its sample
            tk = float(t[exc.index])
        wdt = max(gains.omega) * dt
        _reraise(exc, tk, f" (the loop has probably diverged: omega*dt = {wdt:.3g})" if wdt > 0.5 else "")
    runtime = time.perf_counter() - t_start

    x = np.asarray(mech.forward_kinematics(qs))
    x_ref = np.asarray(mech.forward_kinematics(q_ref))
    resid = np.asarray(mech.constraint_residuals(qs, x))
    arrays = (t, qs, qds, taus, q_ref, qd_ref, x, x_ref, resid)
    for a in arrays:
        a.setflags(write=False)
    return TrackingRun(name, controller_model, plant_model, hold, float(rate_hz), substeps, gains, *arrays,
                       runtime_s=runtime)


# --------------------------------------------------------------------------------------------
# the study


def tracking_runs(
    params: Params | None = None,
    sims: Sequence[int | Any] = (1, 2),
    rate_hz: float = 1000.0,
    *,
    controller_models: Sequence[Model] = MODELS,
    plant_model: Model = "distributed",
    holds: Sequence[str] = HOLDS,
    omega: float | Sequence[float] = DEFAULT_OMEGA,
    substeps: int = 1,
) -> list[TrackingRun]:
    """One :func:`track` run per simulation, hold and controller model (that order); a
    simulation is a number (1 or 2) or a sampled trajectory (see :func:`track`)."""
    from ..robot.mechanism import Mechanism

    mech = Mechanism(params)
    gains = Gains.critically_damped(omega)
    return [
        track(s if hasattr(s, "t") else int(s), cm, plant_model, mech=mech, rate_hz=rate_hz, gains=gains, hold=hold,
              substeps=substeps)
        for s in sims
        for hold in holds
        for cm in controller_models
    ]


def tracking_study(
    params: Params | None = None,
    sims: Sequence[int] = (1, 2),
    rate_hz: float = 1000.0,
    **kw: Any,
) -> list[dict[str, Any]]:
    """The table of :meth:`TrackingRun.summary` of :func:`tracking_runs` (same arguments)."""
    return [r.summary() for r in tracking_runs(params, sims, rate_hz, **kw)]


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """``rows`` of :func:`tracking_study` as a markdown table (errors in mm and mrad)."""
    head = (
        "| sim | hold | controller | plant | rate (Hz) | max e1 (mm) | max e2 (mrad) | max e3 (mrad) "
        "| RMS e1 (mm) | RMS e2 (mrad) | RMS e3 (mrad) | max abs(x - x_d) (mm) | max eq.1 residual |"
    )
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]

    def g(v: float) -> str:
        return f"{1e3 * v:.3g}"

    for r in rows:
        me, re_ = r["max_error"], r["rms_error"]
        lines.append(
            f"| {r['sim']} | {r['hold']} | {r['controller_model']} | {r['plant_model']} | {r['rate_hz']:g} "
            f"| {g(me[0])} | {g(me[1])} | {g(me[2])} | {g(re_[0])} | {g(re_[1])} | {g(re_[2])} "
            f"| {g(r['max_ee_error'])} | {r['max_constraint_residual']:.2g} |"
        )
    return "\n".join(lines)


def plot_tracking(runs: Sequence[TrackingRun], path: str | None = None):
    """Tracking error per joint against time: one row per simulation, one column per joint,
    one line per (hold, controller model). Returns the matplotlib Figure; writes it to ``path``
    (format from the extension) when given. Uses no pyplot state (renders with Agg)."""
    from matplotlib.figure import Figure

    names = list(dict.fromkeys(r.name for r in runs))
    fig = Figure(figsize=(12.0, 3.2 * max(1, len(names))), layout="constrained")
    axes = fig.subplots(max(1, len(names)), 3, squeeze=False)
    scale = (1e3, 1e3, 1e3)
    units = ("e1 = q1_d − q1 (mm)", "e2 = q2_d − q2 (mrad)", "e3 = q3_d − q3 (mrad)")
    styles = {"zoh": "-", "continuous": "--"}
    colors = {"lumped": "tab:red", "distributed": "tab:blue"}
    for row, name in enumerate(names):
        for r in (r for r in runs if r.name == name):
            e = r.error
            for j in range(3):
                axes[row, j].plot(
                    r.t, scale[j] * e[:, j], styles.get(r.hold, "-"), color=colors.get(r.controller_model),
                    lw=1.0, label=f"{r.controller_model} controller, {r.hold}",
                )
        for j in range(3):
            ax = axes[row, j]
            ax.set_title(f"{name}: joint {j + 1}", fontsize=10)
            ax.set_xlabel("t (s)")
            ax.set_ylabel(units[j])
            ax.grid(True, alpha=0.3)
        axes[row, 0].legend(fontsize=8)
    plant = ", ".join(sorted({r.plant_model for r in runs}))
    rate = ", ".join(f"{v:g}" for v in sorted({r.rate_hz for r in runs}))
    fig.suptitle(f"Computed-torque tracking error, {plant} plant, control at {rate} Hz", fontsize=11)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
