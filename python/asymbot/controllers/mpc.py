"""Torque-limited tracking of the time-optimal Adept cycle by model predictive control, against
computed torque clipped to the same limits (``asymbot mpc``; docs/mpc.md).

The controller is ``asymbot_rs.Mpc`` (also ``asymbot.control.Mpc``): box-constrained iLQR on
the exact derivatives of the RK4 step. :func:`closed_loop` runs the study of docs/mpc.md:

* the reference: the time-optimal Adept cycle from ``at`` planned at ``plan_fraction`` × the
  limits for the nominal robot (``asymbot.plan.time_optimal`` on the controller's model),
  sampled on the control grid (``1/rate``), its τ the feed-forward, its last sample held
  after it ends (for the horizon);
* the plant: the robot carrying ``payload`` kg the controllers do not know, on the project's
  RK4 plant (``"lumped"`` or ``"distributed"``) or on the MuJoCo model that ``asymbot export``
  writes (``"mujoco"``, integrated at its own timestep), each control held over its period
  (zero-order hold), starting at the reference's first sample, at rest;
* the controllers, each applying at most the full limits: the MPC with its default weights;
  computed torque clipped to the limits at each ω of ``omegas`` (K_p = ω², K_d = 2ω), the
  best of them by RMS end-effector error reported; and as bounds, computed torque unclipped
  (at its best ω) and the MPC that knows the payload.

Each :class:`Run` reports the RMS and largest end-effector error (mm), the largest
|τ_i|/tau_max,i, and for the MPC the time of each ``step`` call from Python.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import asymbot_rs

from ..robot.errors import AsymbotError, ParameterError
from ..robot.params import Params
from ..robot.types import Model, check_model

__all__ = ["OMEGAS", "PLANTS", "Run", "Study", "closed_loop", "plot_effort", "plot_tracking"]

#: The bandwidths of computed torque tried, rad/s.
OMEGAS = (30.0, 45.0, 60.0, 70.0, 80.0, 100.0, 120.0)
#: The plants of :func:`closed_loop`.
PLANTS = ("lumped", "distributed", "mujoco")


@dataclass(frozen=True, eq=False)
class Run:
    """One controller on the closed loop, at the control instants ``t`` (N,): the plant's q,
    q̇ and end effector x, the applied τ (each (N, 3)); ``step_us``: the time of each MPC
    ``step`` call (µs, None for computed torque); ``failure``: why the loop stopped early
    (the arrays then end there), else ''."""

    name: str
    omega: float | None
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    x_ref: np.ndarray
    tau_max: np.ndarray
    step_us: np.ndarray | None = None
    failure: str = ""

    @property
    def ee_error(self) -> np.ndarray:
        """|x − x_ref| at each instant (m)."""
        return np.linalg.norm(self.x - self.x_ref[: len(self.x)], axis=1)

    def summary(self) -> dict[str, Any]:
        e = self.ee_error
        out: dict[str, Any] = {
            "controller": self.name,
            "omega": self.omega,
            "rms_error_mm": math.inf if self.failure else 1e3 * float(np.sqrt(np.mean(e * e))),
            "max_error_mm": math.inf if self.failure else 1e3 * float(np.max(e)),
            "max_tau_ratio": float(np.max(np.abs(self.tau) / self.tau_max)),
        }
        if self.step_us is not None:
            out["step_us_p50"] = float(np.percentile(self.step_us, 50))
            out["step_us_p99"] = float(np.percentile(self.step_us, 99))
        if self.failure:
            out["failure"] = self.failure
        return out


@dataclass(frozen=True, eq=False)
class Study:
    """The runs of :func:`closed_loop` and its settings: ``mpc``, ``computed_torque`` (the
    clipped one at its best ω), ``sweep`` (clipped computed torque at every ω), and the
    bounds ``unclipped`` and ``mpc_known_payload``."""

    settings: dict[str, Any]
    mpc: Run
    computed_torque: Run
    sweep: tuple[Run, ...]
    unclipped: Run
    mpc_known_payload: Run

    @property
    def runs(self) -> tuple[Run, ...]:
        """The four compared: MPC, clipped computed torque, and the two bounds."""
        return (self.mpc, self.computed_torque, self.unclipped, self.mpc_known_payload)

    def summary(self) -> dict[str, Any]:
        mpc = self.mpc.summary()
        return {
            **self.settings,
            "controllers": {r.name: r.summary() for r in self.runs},
            "computed_torque_sweep": [r.summary() for r in self.sweep],
            "step_us_p50": mpc["step_us_p50"],
            "step_us_p99": mpc["step_us_p99"],
            "units": {"error": "mm", "tau_ratio": "|tau_i| / tau_max_i", "step": "us"},
        }


class _Rk4Plant:
    """The project's plant: the core's RK4 of ``model``'s forward dynamics
    (``Mechanism.simulate``), one step a control period."""

    def __init__(self, mech, model: Model, dt: float) -> None:
        self.mech, self.model, self.dt = mech, model, dt

    def reset(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.q, self.qd = np.array(q, dtype=float), np.zeros(3)
        return self.q, self.qd

    def step(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q, qd, _ = self.mech.simulate(self.q, self.qd, np.asarray(tau, dtype=float)[None, :], self.dt, self.model)
        self.q, self.qd = q[-1], qd[-1]
        return self.q, self.qd


class _MujocoPlant:
    """The MJCF of ``asymbot export`` (distributed masses) in MuJoCo, at its own timestep,
    ``dt`` / timestep steps a control period."""

    def __init__(self, params: Params, dt: float) -> None:
        from ..export.mujoco_check import load
        from ..export.mujoco_model import mjcf, mujoco_qpos

        self.mj = load()
        self.params, self.qpos = params, mujoco_qpos
        self.m = self.mj.MjModel.from_xml_string(mjcf(params, "distributed"))
        self.d = self.mj.MjData(self.m)
        self.substeps = round(dt / float(self.m.opt.timestep))
        if self.substeps < 1 or abs(self.substeps * float(self.m.opt.timestep) - dt) > 1e-9 * dt:
            raise ParameterError(f"the control period {dt:g} s must be a multiple of MuJoCo's timestep "
                                 f"{float(self.m.opt.timestep):g} s")
        joints = [self.m.joint(f"q{k + 1}").id for k in range(3)]
        self.act = np.array([self.m.jnt_qposadr[j] for j in joints])
        self.dof = np.array([self.m.jnt_dofadr[j] for j in joints])

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.d.qpos[self.act].copy(), self.d.qvel[self.dof].copy()

    def reset(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.mj.mj_resetDataKeyframe(self.m, self.d, self.m.key("home").id)
        self.d.qpos[:] = self.qpos(self.params, q)
        self.d.qvel[:] = 0.0
        self.mj.mj_forward(self.m, self.d)
        return self._state()

    def step(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.d.ctrl[:] = tau
        for _ in range(self.substeps):
            self.mj.mj_step(self.m, self.d)
        return self._state()


def _loop(name: str, omega: float | None, plant, mech, t, x_ref, tau_max, control) -> Run:
    """The closed loop of ``control(k, q, qd) -> tau`` on ``plant`` over the instants ``t``."""
    n = len(t)
    qs, qds, taus = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    q, qd = plant.reset(control.start)
    failure = ""
    for k in range(n):
        qs[k], qds[k] = q, qd
        try:
            taus[k] = control(k, q, qd)
            if k + 1 < n:
                q, qd = plant.step(taus[k])
                if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
                    raise AsymbotError(f"the plant's state is not finite: q = {q.tolist()}")
        except AsymbotError as exc:
            failure = f"stopped at t = {t[k]:.4g} s: {exc}"
            n = k
            break
    x = np.asarray(mech.forward_kinematics(qs[:n])).reshape(-1, 3)
    return Run(name, omega, t[:n], qs[:n], qds[:n], x, taus[:n], x_ref, tau_max,
               getattr(control, "times", None), failure)


class _Mpc:
    """``Mpc.step`` on the window of the reference from sample k, timed."""

    def __init__(self, mpc, q_ref, qd_ref, tau_ref) -> None:
        self.mpc, self.h = mpc, mpc.horizon
        self.q_ref, self.qd_ref, self.tau_ref = q_ref, qd_ref, tau_ref
        self.start = q_ref[0]
        self.times: list[float] = []

    def __call__(self, k: int, q, qd) -> np.ndarray:
        h = self.h
        args = (q, qd, self.q_ref[k:k + h + 1], self.qd_ref[k:k + h + 1], self.tau_ref[k:k + h])
        start = time.perf_counter_ns()
        tau = self.mpc.step(*args)
        self.times.append(1e-3 * (time.perf_counter_ns() - start))
        return tau


class _ComputedTorque:
    """``ComputedTorque.step`` at sample k, clipped to ``tau_max`` unless it is None."""

    times = None

    def __init__(self, ctrl, q_ref, qd_ref, qdd_ref, tau_max) -> None:
        self.ctrl, self.tau_max = ctrl, tau_max
        self.q_ref, self.qd_ref, self.qdd_ref = q_ref, qd_ref, qdd_ref
        self.start = q_ref[0]

    def __call__(self, k: int, q, qd) -> np.ndarray:
        tau = self.ctrl.step(q, qd, self.q_ref[k], self.qd_ref[k], self.qdd_ref[k])
        return tau if self.tau_max is None else np.clip(tau, -self.tau_max, self.tau_max)


def closed_loop(
    at: Sequence[float] = (-0.1525, 0.0, 0.32),
    tau_max: Sequence[float] = (60.0, 15.0, 15.0),
    *,
    plan_fraction: float = 0.9,
    payload: float = 0.1,
    rate: float = 1000.0,
    horizon: int = 20,
    plant: str = "distributed",
    controller_model: Model = "distributed",
    params: Params | None = None,
    omegas: Sequence[float] = OMEGAS,
    duration: float | None = None,
) -> Study:
    """The study of the module docstring; ``duration`` (s) cuts the run short (the whole
    cycle when ``None``)."""
    from ..planning import paths, plan
    from ..robot.mechanism import Mechanism

    controller_model = check_model(controller_model)
    if plant not in PLANTS:
        raise ParameterError(f"plant must be one of {', '.join(PLANTS)}, got {plant!r}")
    limits = np.asarray(tau_max, dtype=float).reshape(-1)
    if limits.shape != (3,) or not np.all(np.isfinite(limits) & (limits > 0.0)):
        raise ParameterError(f"tau_max must be three finite limits > 0, got {tau_max!r}")
    if not (math.isfinite(plan_fraction) and 0.0 < plan_fraction <= 1.0):
        raise ParameterError(f"plan_fraction must be > 0 and at most 1, got {plan_fraction}")
    if not (math.isfinite(payload) and payload >= 0.0):
        raise ParameterError(f"payload must be finite and >= 0 kg, got {payload}")
    if not (math.isfinite(rate) and rate > 0.0):
        raise ParameterError(f"rate must be finite and > 0 Hz, got {rate}")
    nominal = Params.coerce(params)
    mech = Mechanism(nominal)
    loaded = nominal.replace(M=nominal.M + payload)
    heavy = Mechanism(loaded)
    dt = 1.0 / rate

    path = paths.adept_cycle(at, mech=mech)
    planned = plan.time_optimal(mech, path, plan_fraction * limits, model=controller_model)
    end = planned.duration if duration is None else min(planned.duration, float(duration))
    n = int(math.ceil(end / dt - 1e-9)) + 1
    ref = planned.states(np.arange(n + horizon) * dt)  # clipped to the plan's end: held
    t = ref.t[:n]
    x_ref = ref.x[:n]

    if plant == "mujoco":
        sim: Any = _MujocoPlant(loaded, dt)
    else:
        sim = _Rk4Plant(heavy, check_model(plant), dt)

    def mpc(m) -> _Mpc:
        return _Mpc(asymbot_rs.Mpc(m, controller_model, dt=dt, horizon=horizon, tau_max=limits),
                    ref.q, ref.qd, ref.tau)

    def ct(omega: float, clip: bool) -> Run:
        ctrl = asymbot_rs.ComputedTorque(mech, controller_model, kp=omega * omega, kd=2.0 * omega)
        law = _ComputedTorque(ctrl, ref.q, ref.qd, ref.qdd, limits if clip else None)
        return _loop("computed torque, clipped" if clip else "computed torque, unclipped", omega, sim, heavy, t,
                     x_ref, limits, law)

    def best(runs: Sequence[Run]) -> Run:
        return min(runs, key=lambda r: r.summary()["rms_error_mm"])

    sweep = tuple(ct(w, True) for w in omegas)
    settings = {
        "cycle": "adept", "at": [float(v) for v in at], "tau_max": limits.tolist(), "plan_fraction": plan_fraction,
        "cycle_time": planned.duration, "duration": float(t[-1]), "payload": payload, "rate": rate,
        "horizon": horizon, "plant": plant, "controller_model": controller_model, "omegas": list(omegas),
    }  # fmt: skip
    return Study(
        settings,
        _loop("mpc", None, sim, heavy, t, x_ref, limits, mpc(mech)),
        best(sweep),
        sweep,
        best([ct(w, False) for w in omegas]),
        _loop("mpc, payload known", None, sim, heavy, t, x_ref, limits, mpc(heavy)),
    )


def _figure(title: str, rows: int):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 2.6 * rows + 0.6), layout="constrained")
    fig.suptitle(title, fontsize=11)
    return fig, fig.subplots(rows, 1, squeeze=False)[:, 0]


_STYLES = {"mpc": "tab:blue", "computed torque, clipped": "tab:red", "computed torque, unclipped": "tab:gray",
           "mpc, payload known": "tab:green"}  # fmt: skip


def _label(r: Run) -> str:
    return r.name + (f" (omega = {r.omega:g} rad/s)" if r.omega is not None else "")


def plot_tracking(study: Study, path: str | None = None):
    """The end-effector error of each compared controller against time (mm). Returns the
    matplotlib Figure; writes it to ``path`` when given."""
    s = study.settings
    fig, (ax,) = _figure(f"Adept cycle, {s['payload']:g} kg unknown payload, {s['plant']} plant, "
                         f"{s['rate']:g} Hz", 1)
    for r in study.runs:
        ax.plot(r.t, 1e3 * r.ee_error, color=_STYLES[r.name], lw=1.0, label=_label(r))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|x - x_ref| (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def plot_effort(study: Study, path: str | None = None):
    """Each actuator's effort over its limit against time, for the MPC and clipped computed
    torque. Returns the matplotlib Figure; writes it to ``path`` when given."""
    fig, axes = _figure("Efforts over their limits", 3)
    for j, ax in enumerate(axes):
        for r in (study.mpc, study.computed_torque):
            ax.plot(r.t, r.tau[:, j] / r.tau_max[j], color=_STYLES[r.name], lw=1.0, label=_label(r))
        ax.axhline(1.0, color="k", lw=0.6, ls="--")
        ax.axhline(-1.0, color="k", lw=0.6, ls="--")
        ax.set_ylabel(f"tau{j + 1} / tau_max{j + 1}")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(fontsize=8)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
