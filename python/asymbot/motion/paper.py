"""The paper's two simulations (section 4, eq. 16–18) and the numbers it reports.

The actuated joints follow

    q1(t) = K1 sin(k1 t),   q2(t) = π/4 + K2 sin(k2 t),   q3(t) = π/4 + K3 sin(k3 t)

with K1 = 0.1 m and K2 = K3 = π/12 rad; simulation 1 uses k = (2, 5, 5) rad/s for 5 s and
simulation 2 k = (10, 25, 35) rad/s for 1 s (Table 1 for everything else). Joint velocities and
accelerations are the analytic derivatives; the end-effector motion and both torque models come
from the Rust core (:class:`asymbot.Mechanism`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..robot.params import Params
from ..robot.types import Model

#: Amplitudes of eq. 16–18: K1 in m, K2 and K3 in rad.
AMPLITUDES = (0.1, math.pi / 12.0, math.pi / 12.0)
#: Offsets of eq. 16–18 (q1 in m, q2 and q3 in rad).
OFFSETS = (0.0, math.pi / 4.0, math.pi / 4.0)
# as arrays once: the controller evaluates eq. 16–18 at every Runge-Kutta stage
_AMPLITUDES, _OFFSETS = np.array(AMPLITUDES), np.array(OFFSETS)
_AMPLITUDES.setflags(write=False)
_OFFSETS.setflags(write=False)


@dataclass(frozen=True)
class SimulationSpec:
    """Angular frequencies ``k`` (rad/s) and duration (s) of one of the paper's simulations."""

    number: int
    k: tuple[float, float, float]
    duration: float


#: The paper's simulations, by number.
SIMULATIONS: Mapping[int, SimulationSpec] = {
    1: SimulationSpec(1, (2.0, 5.0, 5.0), 5.0),
    2: SimulationSpec(2, (10.0, 25.0, 35.0), 1.0),
}


def spec(n: Any) -> SimulationSpec:
    """The paper's simulation ``n`` (1 or 2); ``ValueError`` for anything else."""
    try:
        return SIMULATIONS[int(n)]
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"unknown simulation {n!r} (expected 1 or 2)") from None

#: What the paper reports: peak end-effector speed (m/s) and acceleration (m/s²),
#: relative error of the closed form against ADAMS on [0.1 s, end], relative difference between
#: the lumped and distributed models, and the cost per sample (s) of its Scilab implementation.
PAPER_REPORTS: Mapping[str, Any] = {
    "sim1": {"peak_speed": 0.6, "peak_accel": 3.9},
    "sim2": {"peak_speed": 2.9, "peak_accel": 97.5},
    "adams_max_rel_err": {"lumped": 1e-3, "distributed": 2e-2},
    "lumped_vs_distributed_max_rel": 0.05,
    "cost_per_sample": {"lumped": 6.2e-6, "distributed": 703e-6},
    "machine": "AMD Sempron 1.8 GHz, 1 GB RAM, Scilab",
    "relative_error_window": (0.1, None),  # [0.1 s, end of the simulation]
}


def _engine(p: Params):
    """The kinematics/dynamics engine for ``p``: the Rust core."""
    from ..robot.mechanism import Mechanism

    return Mechanism(p)


def joint_trajectory(
    t: float | np.ndarray, k: tuple[float, float, float] | np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ of eq. 16–18 at times ``t`` (s) for angular frequencies ``k`` (rad/s): each (N, 3)
    for ``t`` of shape (N,), (3,) for a scalar ``t``."""
    K = _AMPLITUDES
    k_ = np.asarray(k, dtype=float)
    phase = np.multiply.outer(np.asarray(t, dtype=float), k_)
    q = _OFFSETS + K * np.sin(phase)
    qd = K * k_ * np.cos(phase)
    qdd = -K * k_ * k_ * np.sin(phase)
    return q, qd, qdd


def time_grid(duration: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, …, duration (both end points included); ``duration/dt`` must be whole."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"time step must be finite and > 0, got {dt}")
    steps = duration / dt
    n = round(steps)
    if n < 1 or abs(steps - n) > 1e-9 * max(1.0, steps):
        raise ValueError(f"time step {dt} s does not divide the duration {duration} s")
    return np.linspace(0.0, duration, n + 1)


@dataclass(frozen=True, eq=False)
class Simulation:
    """One simulation sampled on ``t`` (N,): joints q, q̇, q̈ (N, 3; m and rad), end effector
    x, ẋ, ẍ (N, 3; m, m/s, m/s²) and actuator efforts τ (N, 3; N for τ1, N·m for τ2 and τ3) of
    both mass models."""

    number: int
    params: Params
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray
    tau_lumped: np.ndarray
    tau_distributed: np.ndarray

    def tau(self, model: Model) -> np.ndarray:
        """The torques of ``model`` ("lumped" or "distributed")."""
        if model == "lumped":
            return self.tau_lumped
        if model == "distributed":
            return self.tau_distributed
        raise ValueError(f"unknown model {model!r} (expected 'lumped' or 'distributed')")

    @property
    def speed(self) -> np.ndarray:
        """|ẋ| (m/s), (N,)."""
        return np.linalg.norm(self.xd, axis=1)

    @property
    def accel(self) -> np.ndarray:
        """|ẍ| (m/s²), (N,)."""
        return np.linalg.norm(self.xdd, axis=1)


def simulation(n: int, params: Params | None = None, dt: float = 1e-3) -> Simulation:
    """Run the paper's simulation ``n`` (1 or 2) with ``params`` (Table 1 if ``None``).

    Samples every ``dt`` seconds from 0 to the end, both included (5001 samples for simulation 1
    at the default 1 ms).
    """
    s = spec(n)
    p = Params.paper() if params is None else params
    t = time_grid(s.duration, dt)
    q, qd, qdd = joint_trajectory(t, s.k)
    eng = _engine(p)
    x, xd, xdd = (np.asarray(a) for a in eng.forward_kinematics(q, qd, qdd))
    tau_l = np.asarray(eng.inverse_dynamics(q, qd, qdd, model="lumped"))
    tau_d = np.asarray(eng.inverse_dynamics(q, qd, qdd, model="distributed"))
    arrays = (t, q, qd, qdd, x, xd, xdd, tau_l, tau_d)
    for a in arrays:
        a.setflags(write=False)
    return Simulation(s.number, p, *arrays)


def relative_difference(a: np.ndarray, b: np.ndarray, t: np.ndarray, t_from: float = 0.1) -> np.ndarray:
    """Per column, max |a − b| over t ≥ ``t_from`` divided by max |b| over the same samples."""
    sel = np.asarray(t) >= t_from - 1e-12
    num = np.max(np.abs(a[sel] - b[sel]), axis=0)
    den = np.max(np.abs(b[sel]), axis=0)
    return num / den


def reported(sim: Simulation) -> dict[str, Any]:
    """What the paper reports for a simulation (:data:`PAPER_REPORTS`), computed for ``sim``:
    peak |ẋ| and |ẍ| over the whole interval and the lumped-vs-distributed relative difference
    r_i (see :func:`relative_difference`)."""
    return {
        "peak_speed": float(sim.speed.max()),
        "peak_accel": float(sim.accel.max()),
        "lumped_vs_distributed_max_rel": [
            float(v) for v in relative_difference(sim.tau_lumped, sim.tau_distributed, sim.t)
        ],
    }
