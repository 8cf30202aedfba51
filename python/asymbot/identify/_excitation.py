"""Excitation trajectories: finite Fourier series (Swevers et al.) optimised for the condition
number of the base regressor.

Each joint follows

    q_i(t) = q0_i + Σ_l [a_il/(ω l) sin(ω l t) − b_il/(ω l) cos(ω l t)],   ω = 2π f0, l = 1..H

so that q̇_i = Σ a_il cos(ω l t) + b_il sin(ω l t): periodic with period 1/f0 (a whole number
of periods per run: averaging, and the filters see no jump). It starts and ends at rest at
``start``: Σ_l a_il = 0 (q̇ = 0), Σ_l l b_il = 0 (q̈ = 0) and q0 chosen so that q(0) = start;
a_i1 and b_i1 follow from the others, which are the optimisation variables.

The coefficients minimise log cond(W), W the base regressor over one period with the rows of
each joint divided by the nominal robot's torque RMS on that joint (the weighting of a fit
whose noise scales with the torque) and unit-norm columns, subject to: the singularity margins
of :class:`~asymbot.trajectories.Tolerances` (working mode, |det Jx|, the arms, and sin θ_H,
which keeps |x2| < a5 with a margin), and the joint speed, acceleration and torque limits of
:class:`ExcitationLimits` (torques of the nominal robot), all on a grid of 20 points a period
of the top harmonic, and checked again on the output grid (shrinking the motion towards
``start`` until they hold there). SLSQP from several random starts (``seed``), each scaled
inside the constraints, the best kept (the criterion has many local minima). Unit-norm
columns make the criterion independent of the units of the base parameters (with SI
columns, expressing an inertia in g·cm² would change it); both condition numbers are
reported.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..motion.trajectories import JointTrajectory, Tolerances
from ..robot.errors import AsymbotError
from ..robot.limits import ExcitationLimits
from ..robot.mechanism import Mechanism
from ..robot.types import Model, check_model
from ._base import Base, base_parameters

__all__ = ["HOME", "Excitation", "ExcitationLimits", "excitation"]

#: The home pose (m, rad, rad): where the default excitation starts and ends.
HOME = (0.0, math.pi / 4, math.pi / 4)

#: The default duration (s) and fundamental frequency (Hz) of an excitation trajectory.
DURATION = 10.0
BASE_FREQUENCY = 0.5

#: Points of the optimiser's grid per period of the top harmonic.
GRID = 20

#: The optimiser keeps its limits this much inside the true ones (the grid between samples).
SAFETY = 0.98


@dataclass(frozen=True, eq=False)
class Excitation(JointTrajectory):
    """A :class:`~asymbot.trajectories.JointTrajectory` with how it was made: the Fourier
    ``coefficients`` (3, 2, H) (a, b of q̇ per joint and harmonic), ``base_frequency`` (Hz),
    the ``condition_number`` of its base regressor over one period (rows weighted by the
    nominal torque RMS of each joint, SI columns) and the ``scaled_condition_number`` (unit
    columns, what was minimised), for ``model``."""

    coefficients: np.ndarray | None = None
    base_frequency: float = math.nan
    condition_number: float = math.nan
    scaled_condition_number: float = math.nan
    model: str = "distributed"

    @property
    def harmonics(self) -> int:
        return 0 if self.coefficients is None else int(self.coefficients.shape[2])


def _series(coef: np.ndarray, start: np.ndarray, w: float, t: np.ndarray, trig=None):
    """q, q̇, q̈ (len(t), 3) of the Fourier coefficients (3, 2, H); ``trig`` the sines and
    cosines of ω l t if precomputed."""
    wl = w * np.arange(1, coef.shape[2] + 1)
    s, c = trig if trig is not None else _trig(w, coef.shape[2], t)
    a, b = coef[:, 0, :], coef[:, 1, :]
    q0 = start + np.sum(b / wl, axis=1)
    q = q0 + s @ (a / wl).T - c @ (b / wl).T
    qd = c @ a.T + s @ b.T
    qdd = -s @ (a * wl).T + c @ (b * wl).T
    return q, qd, qdd


def _trig(w: float, harmonics: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    phase = np.multiply.outer(t, w * np.arange(1, harmonics + 1))
    return np.sin(phase), np.cos(phase)


def _coefficients(theta: np.ndarray, scale: np.ndarray, harmonics: int) -> np.ndarray:
    """The full coefficients from the free ones (3, 2, H − 1): a_1 = −Σ a_l, b_1 = −Σ l b_l / 1."""
    free = theta.reshape(3, 2, harmonics - 1) * scale[:, None, None]
    h = np.arange(2, harmonics + 1)
    a1 = -free[:, 0, :].sum(axis=1)
    b1 = -(free[:, 1, :] * h).sum(axis=1)
    return np.concatenate([np.stack([a1, b1], axis=1)[:, :, None], free], axis=2)


def _conditions(base: Base, y: np.ndarray, tau: np.ndarray, si: bool) -> tuple[float, float]:
    """cond of W (SI columns; nan unless ``si``) and of W with unit-norm columns, rows
    weighted by 1/RMS(τ_j)."""
    rms = np.sqrt(np.mean(tau**2, axis=0))
    w = (y / np.maximum(rms, 1e-300)[None, :, None]).reshape(-1, len(base))
    norms = np.linalg.norm(w, axis=0)
    ss = np.linalg.svd(w / np.maximum(norms, 1e-300), compute_uv=False)
    cond = math.nan
    if si:
        s = np.linalg.svd(w, compute_uv=False)
        cond = float(s[0] / s[-1])
    return cond, float(ss[0] / ss[-1])


class _Problem:
    """The constraints and the criterion on a grid, one evaluation per point (memoised)."""

    def __init__(
        self,
        mech: Mechanism,
        base: Base,
        model: Model,
        limits: ExcitationLimits,
        tol: Tolerances,
        start: np.ndarray,
        w: float,
        harmonics: int,
        scale: np.ndarray,
        grid: np.ndarray,
    ) -> None:
        self.mech, self.base, self.model, self.limits, self.tol = mech, base, model, limits, tol
        self.start, self.w, self.harmonics, self.scale, self.grid = start, w, harmonics, scale, grid
        self.trig = _trig(w, harmonics, grid)
        self.memo: dict[bytes, tuple[float, np.ndarray]] = {}

    def evaluate(
        self, theta: np.ndarray, safety: float = SAFETY, si: bool = False
    ) -> tuple[float, np.ndarray, tuple[float, float]]:
        """log cond (unit columns), the constraints (≥ 0 where met) at every grid point (M,
        13): the four margins over their tolerances, speed, acceleration and effort under
        ``safety`` times their limits; and the condition numbers (SI ones if ``si``)."""
        coef = _coefficients(theta, self.scale, self.harmonics)
        q, qd, qdd = _series(coef, self.start, self.w, self.grid, self.trig)
        m, ok_, _ = self.mech.margins(q, errors="mask")
        ok = np.asarray(ok_)
        tol = np.array(self.tol.limits())
        margin = np.where(ok[:, None], np.abs(np.nan_to_num(m)) / tol - 1.0, -1.0)
        lim = self.limits
        speed = safety - np.abs(qd) / np.array(lim.speed)
        accel = safety - np.abs(qdd) / np.array(lim.acceleration)
        effort = np.full_like(speed, -1.0)
        crit, conds = math.inf, (math.inf, math.inf)
        if ok.all():
            tau, tok_, _ = self.mech.inverse_dynamics(q, qd, qdd, model=self.model, errors="mask")
            tok = np.asarray(tok_)
            effort = np.where(tok[:, None], safety - np.abs(np.nan_to_num(tau)) / np.array(lim.effort), -1.0)
            if tok.all():
                conds = _conditions(self.base, self.base.regressor(q, qd, qdd), tau, si)
                crit = math.log(conds[1])
        return crit, np.concatenate([margin, speed, accel, effort], axis=1), conds

    def _cached(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        key = theta.tobytes()
        if key not in self.memo:
            crit, g, _ = self.evaluate(theta)
            # an infeasible point still needs a finite criterion for the line search
            self.memo[key] = (crit if math.isfinite(crit) else 50.0, g.ravel())
        return self.memo[key]

    def criterion(self, theta: np.ndarray) -> float:
        return self._cached(theta)[0]

    def constraints(self, theta: np.ndarray) -> np.ndarray:
        return self._cached(theta)[1]


def _optimise(prob: _Problem, direction: np.ndarray, maxiter: int) -> np.ndarray | None:
    """SLSQP from ``direction`` scaled to 0.8 of the largest feasible scale; None if no
    scale of it is feasible."""

    def feasible(s: float) -> bool:
        return bool(np.all(prob.constraints(s * direction) >= 0.0))

    lo, hi = 0.0, 1.0
    while feasible(hi) and hi < 1e3:
        lo, hi = hi, 2.0 * hi
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    if lo == 0.0:
        return None
    x0 = 0.8 * lo * direction
    res = scipy.optimize.minimize(
        prob.criterion, x0, method="SLSQP",
        constraints=[{"type": "ineq", "fun": prob.constraints}],
        options={"maxiter": maxiter, "ftol": 1e-7},
    )
    return res.x if np.all(prob.constraints(res.x) >= 0.0) else x0


def excitation(
    mech: Mechanism | None = None,
    *,
    duration: float = DURATION,
    harmonics: int = 5,
    base_frequency: float = BASE_FREQUENCY,
    limits: ExcitationLimits | None = None,
    tolerances: Tolerances | None = None,
    start: Sequence[float] = HOME,
    model: Model = "distributed",
    dt: float = 1e-3,
    seed: int = 0,
    starts: int = 3,
    maxiter: int = 150,
) -> Excitation:
    """An excitation trajectory for identifying ``mech``'s base parameters (Table 1 if
    ``None``; its masses give the nominal torques of the effort limit and the weighting).

    ``duration`` (s) must be a whole number of periods 1/``base_frequency`` (Hz); ``harmonics``
    H ≥ 2; sampled every ``dt`` s, both ends included. See the module docstring for the
    series, the criterion and the constraints (``limits``: :class:`ExcitationLimits`;
    ``tolerances``: :class:`~asymbot.trajectories.Tolerances`). The optimiser runs from
    ``starts`` random starts (``seed``) and keeps the best; ``maxiter`` bounds each run.
    Raises ``AsymbotError`` if ``start`` violates them, or if no feasible trajectory was found.
    """
    from ..motion.trajectories import check_margins

    mech = Mechanism() if mech is None else mech
    limits = ExcitationLimits() if limits is None else limits
    tol = Tolerances() if tolerances is None else tolerances
    model = check_model(model)
    if not (isinstance(starts, int) and starts >= 1):
        raise ValueError(f"starts must be an integer >= 1, got {starts!r}")
    if not (isinstance(harmonics, int) and harmonics >= 2):
        raise ValueError(f"harmonics must be an integer >= 2, got {harmonics!r}")
    if not (math.isfinite(base_frequency) and base_frequency > 0.0):
        raise ValueError(f"base_frequency must be finite and > 0 Hz, got {base_frequency}")
    period = 1.0 / base_frequency
    periods = duration / period if math.isfinite(duration) and duration > 0 else math.nan
    if not (periods >= 1.0 - 1e-9 and abs(periods - round(periods)) <= 1e-9 * max(1.0, periods)):
        raise ValueError(
            f"duration must be a whole number of periods of {period:g} s (the base frequency is {base_frequency:g} "
            f"Hz), got {duration:g} s"
        )
    if not (math.isfinite(dt) and 0.0 < dt <= period / (8 * harmonics)):
        raise ValueError(f"dt must be in (0, {period / (8 * harmonics):g}] s (8 samples a period of the top "
                         f"harmonic), got {dt}")
    start_q = np.asarray(start, dtype=float)
    if start_q.shape != (3,) or not np.all(np.isfinite(start_q)):
        raise ValueError(f"start must be 3 finite joint values, got {start!r}")
    check_margins(mech, start_q[None, :], tol=tol)
    g0 = np.abs(np.asarray(mech.gravity_forces(start_q, model=model)))
    if np.any(g0 >= np.array(limits.effort)):
        raise AsymbotError(f"holding still at start = ({', '.join(f'{v:g}' for v in start_q)}) needs |tau| = "
                           f"({', '.join(f'{v:.4g}' for v in g0)}), over the effort limits "
                           f"({', '.join(f'{v:g}' for v in limits.effort)})")
    base = base_parameters(mech, model)
    w = 2.0 * math.pi * base_frequency
    scale = np.array([v if math.isfinite(v) else d for v, d in zip(limits.speed, (0.5, 3.0, 3.0))])
    grid = np.arange(GRID * harmonics) * (period / (GRID * harmonics))
    prob = _Problem(mech, base, model, limits, tol, start_q, w, harmonics, scale, grid)

    # the output grid over one period, against the true limits
    dense = _Problem(mech, base, model, limits, tol, start_q, w, harmonics, scale,
                     np.arange(int(round(period / dt))) * dt)
    rng = np.random.default_rng(seed)
    best: tuple[float, np.ndarray, tuple] | None = None
    for _ in range(starts):
        direction = (rng.normal(size=(3, 2, harmonics - 1)) / np.arange(2, harmonics + 1)).ravel()
        theta = _optimise(prob, direction, maxiter)
        if theta is None:
            continue
        # shrink towards the start where the optimiser's grid missed a peak
        for _ in range(50):
            crit, g, conds = dense.evaluate(theta, safety=1.0, si=True)
            if np.all(g >= 0.0):
                break
            theta = theta * 0.98
        else:
            continue
        if best is None or crit < best[0]:
            best = (crit, theta, conds)
    if best is None:
        raise AsymbotError("no feasible excitation around the start pose: loosen the limits or the tolerances")
    _, theta, conds = best
    coef = _coefficients(theta, scale, harmonics)
    n = int(round(duration / dt))
    t = np.arange(n + 1) * dt
    q, qd, qdd = _series(coef, start_q, w, t)
    # the series is exactly periodic: pin the ends to rest at start against round-off
    for end in (0, -1):
        q[end], qd[end], qdd[end] = start_q, 0.0, 0.0
    x = np.asarray(mech.forward_kinematics(q))
    for a in (t, q, qd, qdd, x, coef):
        a.setflags(write=False)
    return Excitation(
        t=t, q=q, qd=qd, qdd=qdd, x=x, name="excitation", coefficients=coef, base_frequency=base_frequency,
        condition_number=conds[0], scaled_condition_number=conds[1], model=model,
    )
