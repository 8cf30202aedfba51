"""The exported MJCF checked in MuJoCo against the closed form, with no feedback.

:func:`run` loads :func:`asymbot.export.mjcf` into MuJoCo and, with the timestep and solver
options written in the file:

* **tracking**: from the ``home`` keyframe at rest, applies as motor controls the closed-form
  torques (``asymbot.Mechanism.inverse_dynamics``) of a rest-to-rest joint-space quintic move,
  the torque at the start of each step held over the step (a zero-order hold, as a controller
  drives a robot), and compares MuJoCo's actuated joints with the move; it also reports the
  error against the move delayed by half a step, the zero-order hold's mean delay, which
  shows what remains once the hold is accounted for;
* **loop closure**: the largest distance between the two sites of each cut point (E, F) and
  the largest rotation of body I (the parallelogram's coupling) along the move;
* **softness**: MuJoCo derives each constraint's regularization R from the reference pose
  qpos0; R / A_ii, with A_ii the constraint's actual inverse inertia J M⁻¹ Jᵀ, is how much of
  the constraint is given up, about (1 − d)/d = 1e-4 when qpos0 is a regular pose. The exported
  qpos0 is the home pose (the parallelogram's R / A_ii is 1.4e-4 there); were the platform
  joint at 0 in qpos0, as in the tree's neutral pose, the platform would sit on body I's hinge
  axis, where the inertia about that hinge vanishes, and MuJoCo would soften the
  parallelogram's coupling about 3e6 times (R / A_ii = 400: the coupling given up);
* **hold**: from ``home``, the gravity torques held for ``hold`` s must keep every joint still.

Needs MuJoCo (``pip install 'asymbot[mujoco]'``).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..motion.trajectories import joint_point_to_point, quintic
from ..robot.mechanism import Mechanism
from ..robot.params import Params
from ..robot.types import Model
from .mujoco_model import HOME, TIMESTEP, mjcf

#: The move of the tracking check: from home to this q (m, rad, rad) in :data:`DURATION` s.
TARGET = (0.08, math.pi / 4 + 0.3, math.pi / 4 - 0.2)
DURATION = 0.5
#: What the check requires: tracking (m and rad), loop closure (m and rad), hold (m, rad and
#: quaternion components) and softness (R / A_ii).
TOLERANCES = {"tracking": 1e-4, "closure": 1e-6, "hold": 1e-6, "softness": 1e-3}


class MujocoMissingError(ImportError):
    """MuJoCo (PyPI package ``mujoco``) is needed to run the exported model."""


def load() -> Any:
    """The ``mujoco`` module, or :class:`MujocoMissingError` saying how to install it."""
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - exercised only without mujoco
        raise MujocoMissingError("MuJoCo is not installed: pip install 'asymbot[mujoco]'") from exc
    return mujoco


@dataclass(frozen=True)
class MujocoCheck:
    """What :func:`run` measured. Errors are maxima over the move (tracking: per actuated
    joint, m, rad, rad) or over the hold; ``softness`` is the largest R / A_ii of the equality
    rows along the move; ``seconds`` the wall time of the simulation."""

    mujoco: str
    model: str
    timestep: float
    integrator: str
    target: tuple[float, float, float]
    duration: float
    steps: int
    tracking: tuple[float, float, float]
    tracking_half_step: tuple[float, float, float]
    end_error: tuple[float, float, float]
    closure: float
    parallelogram: float
    softness: float
    hold_seconds: float
    hold_deviation: float
    hold_speed: float
    hold_closure: float
    seconds: float

    @property
    def failures(self) -> list[str]:
        """The requirements of :data:`TOLERANCES` that are not met (empty when all are)."""
        tol = TOLERANCES
        checks = {
            "tracking": max(self.tracking) <= tol["tracking"],
            "closure": max(self.closure, self.parallelogram, self.hold_closure) <= tol["closure"],
            "hold": self.hold_deviation <= tol["hold"],
            "softness": self.softness <= tol["softness"],
        }
        return [name for name, ok in checks.items() if not ok]

    @property
    def ok(self) -> bool:
        return not self.failures

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "ok": self.ok, "tolerances": dict(TOLERANCES)}


def _softness(mj: Any, m: Any, d: Any) -> float:
    """Largest R / (J M⁻¹ Jᵀ)_ii over the active constraint rows at the current state."""
    J = d.efc_J.reshape(d.nefc, m.nv)
    MinvJ = np.zeros_like(J)
    mj.mj_solveM(m, d, MinvJ, J)
    return float(np.max(d.efc_R / np.einsum("ij,ij->i", J, MinvJ)))


def run(
    params: Params | None = None,
    model: Model = "distributed",
    target=TARGET,
    duration: float = DURATION,
    hold: float = 1.0,
    timestep: float = TIMESTEP,
) -> MujocoCheck:
    """Run the checks of the module docstring on :func:`asymbot.export.mjcf` (``params``,
    ``model``, ``timestep``) for the move from home to ``target`` in ``duration`` s and a hold
    of ``hold`` s."""
    mj = load()
    p = Params.coerce(params)
    m = mj.MjModel.from_xml_string(mjcf(p, model, timestep))
    d = mj.MjData(m)
    dt = float(m.opt.timestep)
    move = joint_point_to_point(HOME, target, duration, dt)
    tau = np.asarray(Mechanism(p).inverse_dynamics(move.q, move.qd, move.qdd, model=model))
    act = np.array([m.jnt_qposadr[m.joint(f"q{k + 1}").id] for k in range(3)])
    pairs = [(m.site(f"{c}_bar").id, m.site(f"{c}_plat").id) for c in ("E", "F")]
    hinges = np.array([m.jnt_qposadr[m.joint(n).id] for n in ("P", "I")])

    def closure() -> float:
        return max(float(np.linalg.norm(d.site_xpos[a] - d.site_xpos[b])) for a, b in pairs)

    key = m.key("home").id
    mj.mj_resetDataKeyframe(m, d, key)
    mj.mj_forward(m, d)
    n = len(move.t) - 1
    err = np.zeros((n, 3))
    worst = [0.0, 0.0, _softness(mj, m, d)]
    start = time.perf_counter()
    for k in range(n):
        d.ctrl[:] = tau[k]
        mj.mj_step(m, d)
        err[k] = d.qpos[act] - move.q[k + 1]
        worst[0] = max(worst[0], closure())
        worst[1] = max(worst[1], abs(float(d.qpos[hinges].sum())))
        if k % 100 == 99:
            worst[2] = max(worst[2], _softness(mj, m, d))
    seconds = time.perf_counter() - start
    # against the move delayed by half a step: q(t − dt/2) at t = (k + 1) dt
    s, _, _ = quintic((move.t[1:] - dt / 2) / duration)
    delayed = np.asarray(HOME) + np.multiply.outer(s, np.asarray(target, dtype=float) - np.asarray(HOME))
    tracking_half = np.max(np.abs(err + move.q[1:] - delayed), axis=0)

    mj.mj_resetDataKeyframe(m, d, key)
    q_home = d.qpos.copy()
    steps_hold = int(round(hold / dt))
    dev = speed = hold_closure = 0.0
    t1 = time.perf_counter()
    for _ in range(steps_hold):
        mj.mj_step(m, d)
        dev = max(dev, float(np.max(np.abs(d.qpos - q_home))))
        speed = max(speed, float(np.max(np.abs(d.qvel))))
        hold_closure = max(hold_closure, closure())
    seconds += time.perf_counter() - t1

    def triple(v: np.ndarray) -> tuple[float, float, float]:
        return (float(v[0]), float(v[1]), float(v[2]))

    return MujocoCheck(
        mujoco=f"mujoco {mj.__version__}",
        model=model,
        timestep=dt,
        integrator=mj.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_"),
        target=triple(np.asarray(target, dtype=float)),
        duration=duration,
        steps=n + steps_hold,
        tracking=triple(np.max(np.abs(err), axis=0)),
        tracking_half_step=triple(tracking_half),
        end_error=triple(np.abs(err[-1])),
        closure=worst[0],
        parallelogram=worst[1],
        softness=worst[2],
        hold_seconds=hold,
        hold_deviation=dev,
        hold_speed=speed,
        hold_closure=hold_closure,
        seconds=seconds,
    )
