"""Minimum-effort rest-to-rest moves, optimised with the core's exact derivatives.

>>> res = min_effort(mech, x_start, x_goal, T=0.3, tau_max=(8.0, 3.0, 3.0))
>>> res.move.effort, res.quintic.effort, res.saved      # ∫ τᵀWτ dt of the optimum, of the quintic

The move is parameterised in joint space,

    q(t) = q_s + (q_g − q_s) s(t/T) + Σ_k c_k φ_k(t/T),   φ_k(u) = u³ (1 − u)³ P_k(2u − 1),

with q_s, q_g the inverse kinematics of ``x_start`` and ``x_goal``, s the quintic rest-to-rest
profile (:func:`asymbot.trajectories.quintic`) and P_k the Legendre polynomials: φ_k and its
first two derivatives vanish at both ends, so that every coefficient vector c ∈ R^{3K} is a
rest-to-rest move from x_start to x_goal in T, and c = 0 is the joint-space quintic.

The effort E(c) = ∫₀ᵀ τᵀ W τ dt (W = diag(weights)) is integrated by Simpson's rule over
``n_samples`` instants, at which the limits |τ_i| ≤ tau_max_i are imposed (SLSQP inequality
constraints, scaled by the limits). Its gradient and the constraints' Jacobian are exact:
∂τ/∂c = ∂τ/∂q φ + ∂τ/∂q̇ φ'/T + ∂τ/∂q̈ φ''/T², with ∂τ/∂(q, q̇, q̈) from
``Mechanism.inverse_dynamics_derivatives`` (one batched call per iterate). ``gradient=
"finite-difference"`` lets SLSQP difference E and the constraints instead, for comparison.

The result compares the optimum with the straight-line quintic of the same duration
(:func:`asymbot.trajectories.point_to_point`, the usual pick-and-place move) and with the
joint-space quintic the optimiser starts from. scipy is an optional dependency
(``pip install 'asymbot[optimize]'``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.polynomial import Legendre, Polynomial

from ..motion import trajectories
from ..robot.errors import AsymbotError
from ..robot.limits import limit_triple
from ..robot.types import Model

__all__ = ["GRADIENTS", "MinEffort", "Move", "min_effort", "plot"]

#: How the optimiser gets the effort's gradient and the constraints' Jacobian.
GRADIENTS = ("exact", "finite-difference")


@dataclass(frozen=True, eq=False)
class Move:
    """A rest-to-rest move sampled at ``t`` (N,): q, q̇, q̈, the end effector x and the actuator
    efforts τ (each (N, 3), SI units), and its effort ∫ τᵀWτ dt."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    effort: float

    @property
    def peak(self) -> np.ndarray:
        """max_t |τ_i(t)| of each actuator (N, N·m, N·m)."""
        return np.abs(self.tau).max(axis=0)


@dataclass(frozen=True, eq=False)
class MinEffort:
    """The result of :func:`min_effort`."""

    #: the optimum
    move: Move
    #: the straight-line quintic move of the same duration
    quintic: Move
    #: the joint-space quintic, where the optimiser starts (c = 0)
    start: Move
    #: c, (3, K): one row per joint
    coefficients: np.ndarray
    #: the effort limits imposed (inf: none)
    tau_max: np.ndarray
    #: "exact" or "finite-difference"
    gradient: str
    success: bool
    message: str
    iterations: int
    #: efforts of trial moves computed (one batched inverse dynamics each), differences included
    evaluations: int
    #: exact derivatives computed (one batched inverse_dynamics_derivatives each)
    derivative_evaluations: int
    #: wall time of the optimisation (s)
    seconds: float

    @property
    def saved(self) -> float:
        """The fraction of the straight-line quintic's effort that the optimum saves."""
        return 1.0 - self.move.effort / self.quintic.effort

    def summary(self) -> dict[str, Any]:
        """The numbers, JSON-ready."""
        moves = {"quintic": self.quintic, "start": self.start, "optimum": self.move}
        return {
            "gradient": self.gradient,
            "success": self.success,
            "message": self.message,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "derivative_evaluations": self.derivative_evaluations,
            "seconds": self.seconds,
            "saved": self.saved,
            "tau_max": [float(v) for v in self.tau_max],
            "moves": {k: {"effort": m.effort, "peak": m.peak.tolist()} for k, m in moves.items()},
        }


def _basis(k_max: int) -> list[Polynomial]:
    """φ_k(u) = u³ (1 − u)³ P_k(2u − 1), k < k_max, as polynomials in u."""
    bump = Polynomial([0.0, 0.0, 0.0, 1.0]) * Polynomial([1.0, -1.0]) ** 3
    return [bump * Legendre.basis(k).convert(kind=Polynomial)(Polynomial([-1.0, 2.0])) for k in range(k_max)]


def _simpson(n: int, duration: float) -> np.ndarray:
    w = np.ones(n)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return w * duration / (3.0 * (n - 1))


class _Problem:
    """E(c), the limits and their derivatives, caching the last trial move."""

    def __init__(self, mech: Any, model: Model, q_s: np.ndarray, q_g: np.ndarray, duration: float, n_basis: int,
                 n_samples: int, weights: np.ndarray) -> None:
        self.mech, self.model, self.duration = mech, model, duration
        self.u = np.linspace(0.0, 1.0, n_samples)
        s, ds, dds = trajectories.quintic(self.u)
        step = q_g - q_s
        # the joint-space quintic and the basis with their time derivatives: (3, N, 3) and (3, N, K)
        self.base = np.stack([q_s + s[:, None] * step, ds[:, None] * step / duration,
                              dds[:, None] * step / duration**2])
        phis = _basis(n_basis)
        self.phi = np.stack([np.stack([f.deriv(d)(self.u) for f in phis], axis=1) / duration**d for d in range(3)])
        self.w = _simpson(n_samples, duration)[:, None] * weights
        self.evaluations = self.derivative_evaluations = 0
        self._key: bytes | None = None
        self._dkey: bytes | None = None

    def motion(self, c: np.ndarray) -> np.ndarray:
        """(q, q̇, q̈) of the move c, (3, N, 3)."""
        return self.base + self.phi @ c.reshape(3, -1).T

    def _at(self, c: np.ndarray) -> np.ndarray:
        if self._key != c.tobytes():
            q, qd, qdd = self.motion(c)
            try:
                self._tau = np.asarray(self.mech.inverse_dynamics(q, qd, qdd, model=self.model))
            except AsymbotError as exc:
                raise type(exc)(f"a trial move of the optimiser leaves the workspace or nears a singularity "
                                f"(shorten the move or use fewer basis functions): {exc}") from exc
            self._key = c.tobytes()
            self.evaluations += 1
        return self._tau

    def _dtau(self, c: np.ndarray) -> np.ndarray:
        """∂τ/∂c, (N, 3, 3K): entry [n, a, i K + k] = ∂τ_a(t_n)/∂c_ik."""
        if self._dkey != c.tobytes():
            dq, dqd, dqdd = self.mech.inverse_dynamics_derivatives(*self.motion(c), model=self.model)
            terms = [d[..., None] * self.phi[j][:, None, None, :] for j, d in enumerate((dq, dqd, dqdd))]
            g = terms[0] + terms[1] + terms[2]
            self._dtau_dc = g.reshape(g.shape[0], 3, -1)
            self._dkey = c.tobytes()
            self.derivative_evaluations += 1
        return self._dtau_dc

    def effort(self, c: np.ndarray) -> float:
        return float(np.sum(self.w * self._at(c) ** 2))

    def effort_gradient(self, c: np.ndarray) -> np.ndarray:
        return 2.0 * np.einsum("na,nak->k", self.w * self._at(c), self._dtau(c))

    def limits(self, c: np.ndarray, lim: np.ndarray, which: np.ndarray) -> np.ndarray:
        """1 − τ/τ_max ≥ 0 and 1 + τ/τ_max ≥ 0 for the limited actuators."""
        r = self._at(c)[:, which] / lim[which]
        return np.concatenate([1.0 - r, 1.0 + r]).ravel()

    def limits_jacobian(self, c: np.ndarray, lim: np.ndarray, which: np.ndarray) -> np.ndarray:
        d = self._dtau(c)[:, which] / lim[which][None, :, None]
        return np.concatenate([-d, d]).reshape(-1, d.shape[-1])

    def move(self, c: np.ndarray) -> Move:
        q, qd, qdd = self.motion(c)
        x = np.asarray(self.mech.forward_kinematics(q))
        return Move(self.duration * self.u, q, qd, qdd, x, self._at(c).copy(), self.effort(c))


def _joints(mech: Any, x: np.ndarray, which: str) -> np.ndarray:
    """q of the end point ``x``; an error says which point (the core's message gives its x)."""
    try:
        return np.asarray(mech.inverse_kinematics(x))
    except AsymbotError as exc:
        err = type(exc)(f"the {which} point: {exc}")
        err.index = None
        raise err from exc


def min_effort(
    mech: Any,
    x_start: Sequence[float],
    x_goal: Sequence[float],
    T: float,
    tau_max: float | Sequence[float] | None = None,
    *,
    model: Model = "lumped",
    weights: Sequence[float] = (1.0, 1.0, 1.0),
    n_basis: int = 5,
    n_samples: int = 61,
    gradient: str = "exact",
    maxiter: int = 300,
    ftol: float = 1e-10,
) -> MinEffort:
    """The rest-to-rest move from ``x_start`` to ``x_goal`` (m) in ``T`` s of least
    ∫ τᵀ W τ dt, W = diag(``weights``), under |τ_i| ≤ ``tau_max`` (a scalar or three values in
    N, N·m, N·m; ``inf`` or None: no limit) at the ``n_samples`` instants (odd, Simpson's rule),
    with ``n_basis`` basis functions per joint (see the module docstring), by scipy's SLSQP
    with the exact gradient (``gradient="exact"``) or finite differences.

    Raises ValueError for bad arguments, the core's WorkspaceError / SingularityError when an
    end point or a trial move is unreachable or singular.
    """
    try:
        from scipy.optimize import minimize
    except ImportError as exc:  # pragma: no cover - exercised only without scipy
        raise ImportError("asymbot.optimize needs scipy: pip install 'asymbot[optimize]'") from exc
    if gradient not in GRADIENTS:
        raise ValueError(f"gradient must be one of {GRADIENTS}, got {gradient!r}")
    if not (math.isfinite(T) and T > 0.0):
        raise ValueError(f"T must be finite and > 0, got {T}")
    if n_samples < 3 or n_samples % 2 == 0:
        raise ValueError(f"n_samples must be odd and >= 3 (Simpson's rule), got {n_samples}")
    if n_basis < 1:
        raise ValueError(f"n_basis must be >= 1, got {n_basis}")
    w = np.asarray(weights, dtype=float)
    if w.shape != (3,) or not (np.isfinite(w).all() and (w >= 0.0).all() and w.any()):
        raise ValueError(f"weights must be three finite values >= 0, not all 0, got {list(weights)}")
    lim = np.array(limit_triple("tau_max", tau_max, required=False))
    which = np.flatnonzero(np.isfinite(lim))
    x_s, x_g = np.asarray(x_start, dtype=float), np.asarray(x_goal, dtype=float)
    prob = _Problem(mech, model, _joints(mech, x_s, "start"), _joints(mech, x_g, "goal"), float(T), n_basis,
                    n_samples, w)
    exact = gradient == "exact"
    constraints = []
    if which.size:
        constraints.append({"type": "ineq", "fun": prob.limits, "args": (lim, which),
                            "jac": prob.limits_jacobian if exact else None})
    c0 = np.zeros(3 * n_basis)
    start = prob.move(c0)
    t0 = time.perf_counter()
    res = minimize(prob.effort, c0, jac=prob.effort_gradient if exact else None, method="SLSQP",
                   constraints=constraints, options={"maxiter": maxiter, "ftol": ftol})
    seconds = time.perf_counter() - t0
    evaluations, derivative_evaluations = prob.evaluations, prob.derivative_evaluations

    straight = trajectories.point_to_point(x_s.tolist(), x_g.tolist(), float(T), dt=T / (n_samples - 1))
    line = trajectories.to_joint_space(straight, mech)
    tau_line = np.asarray(mech.inverse_dynamics(line.q, line.qd, line.qdd, model=model))
    quintic = Move(line.t, line.q, line.qd, line.qdd, np.asarray(line.x), tau_line,
                   float(np.sum(prob.w * tau_line**2)))
    return MinEffort(
        move=prob.move(res.x), quintic=quintic, start=start, coefficients=res.x.reshape(3, n_basis), tau_max=lim,
        gradient=gradient, success=bool(res.success), message=str(res.message), iterations=int(res.nit),
        evaluations=evaluations, derivative_evaluations=derivative_evaluations, seconds=seconds,
    )


def plot(result: MinEffort, path: str | None = None, finite_difference: MinEffort | None = None):
    """The efforts of the straight-line quintic, the joint-space quintic and the optimum against
    time, with the limits, and the end effector's path in the (x2, x3) plane; the title gives
    the effort saved and the evaluations the optimiser needed (and those of
    ``finite_difference``, the same problem solved with finite-difference gradients). Returns
    the matplotlib Figure; writes it to ``path`` when given. Uses no pyplot state."""
    from matplotlib.figure import Figure

    from ..robot.types import TAU_LABELS

    fig = Figure(figsize=(11.0, 6.5), layout="constrained")
    axes = fig.subplots(2, 2)
    styles = ((result.quintic, "straight-line quintic", "tab:gray", "-"),
              (result.start, "joint-space quintic (start)", "tab:blue", ":"),
              (result.move, "minimum effort", "tab:red", "-"))
    for j, ax in enumerate(axes.flat[:3]):
        for mv, label, color, ls in styles:
            ax.plot(mv.t, mv.tau[:, j], ls, color=color, lw=1.3, label=label)
        if math.isfinite(result.tau_max[j]):
            for sign in (1.0, -1.0):
                ax.axhline(sign * result.tau_max[j], color="k", ls="--", lw=0.8)
        name, unit = TAU_LABELS[j]
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    ax = axes[1, 1]
    for mv, label, color, ls in styles:
        ax.plot(1e3 * mv.x[:, 1], 1e3 * mv.x[:, 2], ls, color=color, lw=1.3, label=label)
    ax.invert_yaxis()  # x3 points down
    ax.set_xlabel("x2 (mm)")
    ax.set_ylabel("x3 (mm, down)")
    ax.set_title("end-effector path (x2, x3)", fontsize=10)
    ax.grid(True, alpha=0.3)
    runs = f"SLSQP with {result.gradient} gradients: {result.evaluations} evaluations"
    if finite_difference is not None:
        runs += f" ({finite_difference.evaluations} with finite differences)"
    fig.suptitle(
        f"Minimum ∫τᵀWτ dt in {result.move.t[-1]:g} s: {100 * result.saved:.1f} % less than the straight-line "
        f"quintic ({result.move.effort:.4g} vs {result.quintic.effort:.4g})\n{runs}", fontsize=10)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
