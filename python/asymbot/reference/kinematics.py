"""The reference's kinematics: the assembly at the position level (eq. 1), the rates and
accelerations (Jx, Jq, eq. 5), the distal bars' angular velocities (eq. 13), and the public
kinematic functions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..robot.errors import SingularityError, WorkspaceError
from ..robot.params import Params
from .checks import COINCIDENT_TOL, DET_TOL, PAR_TOL, Checks, check_params, shaped, states, validated

# --------------------------------------------------------------------------------------------
# position level
# --------------------------------------------------------------------------------------------


@dataclass
class Pose:
    """Position-level quantities of a batch of N configurations (all arrays, SI units)."""

    q: np.ndarray  # (N, 3)
    x: np.ndarray  # (N, 3) end effector
    c2: np.ndarray  # cos q2 (N,)
    s2: np.ndarray
    c3: np.ndarray
    s3: np.ndarray
    C: np.ndarray  # (N, 3) elbow C
    D: np.ndarray  # (N, 3) elbow D
    u: np.ndarray  # (N, 3) E − C (row 2 of Jx)
    w: np.ndarray  # (N, 3) F − D (row 3 of Jx)
    jq: np.ndarray  # (N, 3) diagonal of Jq: (1, Jq22, Jq33)
    det: np.ndarray  # (N,) det Jx [m²]
    s: np.ndarray  # (N,) √(a5² − x2²) [m] (0 where |x2| ≥ a5)
    TC: np.ndarray  # (N, 3) ∂C/∂q2 [m/rad]
    TD: np.ndarray  # (N, 3) ∂D/∂q3 [m/rad]


def _elbows(p: Params, q: np.ndarray):
    c2, s2 = np.cos(q[:, 1]), np.sin(q[:, 1])
    c3, s3 = np.cos(q[:, 2]), np.sin(q[:, 2])
    zero = np.zeros_like(c2)
    C = np.stack([zero, -p.L - p.a1 * c2, p.a1 * s2], axis=1)
    D = np.stack([zero, p.L + p.a1 * c3, p.a1 * s3], axis=1)
    return c2, s2, c3, s3, C, D


def fk_position(p: Params, q: np.ndarray, checks: Checks) -> np.ndarray:
    """x (N, 3) from eq. 1 in closed form: the intersection of the two circles with det Jx > 0."""
    _, _, _, _, C, D = _elbows(p, q)
    q1 = q[:, 0]
    r2 = p.a2 * p.a2 - q1 * q1  # squared radius of both circles
    y2, z2 = C[:, 1] + p.l, C[:, 2]  # centre P2 = C + (0, l, 0)
    y3, z3 = D[:, 1] - p.l, D[:, 2]  # centre P3 = D − (0, l, 0)
    dy, dz = y3 - y2, z3 - z2
    d2 = dy * dy + dz * dz
    h2 = r2 - 0.25 * d2
    # a half chord negative by round-off only is the tangent pose (h = 0, det Jx = 0): a
    # singularity, not a point outside the workspace (the core's allowance, 16 ε (r² + d²/4))
    tangent_slack = 16.0 * np.finfo(float).eps * (r2 + 0.25 * d2)
    checks.add(
        ~((r2 > 0.0) & (h2 >= -tangent_slack)),
        WorkspaceError,
        lambda i: (
            f"q = {q[i].tolist()} is outside the workspace: eq. 1 has no real solution "
            f"(the two RSS limbs cannot meet; squared-reach shortfall {-min(h2[i], r2[i]):.6g} m²)"
        ),
    )
    checks.add(
        d2 <= (COINCIDENT_TOL * p.a2) ** 2,
        SingularityError,
        lambda i: f"q = {q[i].tolist()}: the two circles of eq. 1 (nearly) coincide (det Jx = 0)",
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        # the roots are M ± h n with n = (−dz, dy)/|d|; det Jx = ±h |d|, the working mode is +
        k = np.sqrt(np.maximum(h2, 0.0) / d2)
        x = np.stack([q1, 0.5 * (y2 + y3) - k * dz, 0.5 * (z2 + z3) + k * dy], axis=1)
    return x


def _assemble(p: Params, q: np.ndarray, x: np.ndarray) -> Pose:
    c2, s2, c3, s3, C, D = _elbows(p, q)
    E = x - np.array([0.0, p.l, 0.0])
    F = x + np.array([0.0, p.l, 0.0])
    u = E - C
    w = F - D
    zero = np.zeros_like(c2)
    TC = np.stack([zero, p.a1 * s2, p.a1 * c2], axis=1)
    TD = np.stack([zero, -p.a1 * s3, p.a1 * c3], axis=1)
    jq = np.stack([np.ones_like(c2), np.einsum("ni,ni->n", u, TC), np.einsum("ni,ni->n", w, TD)], axis=1)
    det = u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1]
    s = np.sqrt(np.maximum(p.a5 * p.a5 - x[:, 1] ** 2, 0.0))
    return Pose(q, x, c2, s2, c3, s3, C, D, u, w, jq, det, s, TC, TD)


def configuration_pose(p: Params, q: np.ndarray, single: bool) -> Pose:
    """FK plus the checks the dynamics needs (workspace, |x2| < a5, det Jx, sin θ_H)."""
    checks = Checks(single)
    x = fk_position(p, q, checks)
    a5 = p.a5
    with np.errstate(invalid="ignore"):
        checks.add(
            ~(np.abs(x[:, 1]) < a5),
            WorkspaceError,
            lambda i: (
                f"q = {q[i].tolist()}: the central (PPaP) limb cannot reach x2 = {x[i, 1]:.6g} m "
                f"(|x2| >= a5 = {a5} m)"
            ),
        )
        pose = _assemble(p, q, x)
        rel = pose.det / (p.a2 * p.a2)
        checks.add(
            ~((np.abs(rel) >= DET_TOL) & (rel != 0.0)),
            SingularityError,
            lambda i: f"q = {q[i].tolist()} is singular: |det Jx| / a2^2 = {abs(rel[i]):.3g} < {DET_TOL}",
        )
        checks.add(
            ~(pose.s / a5 >= PAR_TOL),
            SingularityError,
            lambda i: (
                f"q = {q[i].tolist()}: the parallelogram is flat, "
                f"sin(theta_H) = s/a5 = {pose.s[i] / a5:.3g} < {PAR_TOL}"
            ),
        )
    checks.raise_first()
    return pose


def jx_matrix(pose: Pose) -> np.ndarray:
    n = pose.x.shape[0]
    J = np.zeros((n, 3, 3), dtype=pose.x.dtype)
    J[:, 0, 0] = 1.0
    J[:, 1, :] = pose.u
    J[:, 2, :] = pose.w
    return J


def _jx_inv(pose: Pose) -> np.ndarray:
    """Jx⁻¹ in closed form (Jx = [[1, 0, 0], u, w])."""
    u, w, det = pose.u, pose.w, pose.det
    n = det.shape[0]
    k = 1.0 / det
    x1 = pose.x[:, 0]
    Ji = np.zeros((n, 3, 3), dtype=det.dtype)
    Ji[:, 0, 0] = 1.0
    Ji[:, 1, 0] = x1 * (u[:, 2] - w[:, 2]) * k
    Ji[:, 1, 1] = w[:, 2] * k
    Ji[:, 1, 2] = -u[:, 2] * k
    Ji[:, 2, 0] = x1 * (w[:, 1] - u[:, 1]) * k
    Ji[:, 2, 1] = -w[:, 1] * k
    Ji[:, 2, 2] = u[:, 1] * k
    return Ji



# --------------------------------------------------------------------------------------------
# velocity and acceleration level
# --------------------------------------------------------------------------------------------


@dataclass
class Motion:
    """Rates of a batch: Jxq = ∂x/∂q, and velocities/accelerations of x, C, D, I."""

    jxi: np.ndarray  # (N, 3, 3) Jx⁻¹
    jxq: np.ndarray  # (N, 3, 3) Jx⁻¹ Jq
    qd: np.ndarray
    qdd: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray
    Cd: np.ndarray
    Cdd: np.ndarray
    Dd: np.ndarray
    Ddd: np.ndarray


def motion_rates(p: Params, pose: Pose, qd: np.ndarray, qdd: np.ndarray) -> Motion:
    a1 = p.a1
    jxi = _jx_inv(pose)
    jxq = jxi * pose.jq[:, None, :]  # Jx⁻¹ diag(Jq)
    Cd = pose.TC * qd[:, 1:2]
    Dd = pose.TD * qd[:, 2:3]
    zero = np.zeros_like(pose.c2)
    Cdd = pose.TC * qdd[:, 1:2] + np.stack([zero, a1 * pose.c2, -a1 * pose.s2], axis=1) * qd[:, 1:2] ** 2
    Ddd = pose.TD * qdd[:, 2:3] + np.stack([zero, -a1 * pose.c3, -a1 * pose.s3], axis=1) * qd[:, 2:3] ** 2
    xd = np.einsum("nij,nj->ni", jxq, qd)
    # second time derivative of |E − C|² = a2²:  u·ẍ = u·C̈ − |ẋ − Ċ|²  (and likewise for w)
    rhs = np.stack(
        [
            qdd[:, 0],
            np.einsum("ni,ni->n", pose.u, Cdd) - np.einsum("ni,ni->n", xd - Cd, xd - Cd),
            np.einsum("ni,ni->n", pose.w, Ddd) - np.einsum("ni,ni->n", xd - Dd, xd - Dd),
        ],
        axis=1,
    )
    xdd = np.einsum("nij,nj->ni", jxi, rhs)
    return Motion(jxi, jxq, qd, qdd, xd, xdd, Cd, Cdd, Dd, Ddd)


def _skew(r: np.ndarray) -> np.ndarray:
    n = r.shape[0]
    S = np.zeros((n, 3, 3), dtype=r.dtype)
    S[:, 0, 1], S[:, 0, 2] = -r[:, 2], r[:, 1]
    S[:, 1, 0], S[:, 1, 2] = r[:, 2], -r[:, 0]
    S[:, 2, 0], S[:, 2, 1] = -r[:, 1], r[:, 0]
    return S


def distal_omega_jacobians(p: Params, pose: Pose, mo: Motion) -> tuple[np.ndarray, np.ndarray]:
    """J_ω = ∂ω/∂q̇ of bars CE and DF (eq. 13): ω = r × ṙ / a2², ṙ = (Jxq − ∂C/∂q) q̇."""
    n = pose.x.shape[0]
    JC = np.zeros((n, 3, 3), dtype=pose.TC.dtype)
    JC[:, :, 1] = pose.TC
    JD = np.zeros((n, 3, 3), dtype=pose.TD.dtype)
    JD[:, :, 2] = pose.TD
    k = 1.0 / (p.a2 * p.a2)
    Jw_ce = k * _skew(pose.u) @ (mo.jxq - JC)
    Jw_df = k * _skew(pose.w) @ (mo.jxq - JD)
    return Jw_ce, Jw_df


def distal_omegas(p: Params, pose: Pose, mo: Motion):
    """ω and ω̇ of CE and DF: ω = r × ṙ / a2², ω̇ = r × r̈ / a2² (since ṙ × ṙ = 0)."""
    k = 1.0 / (p.a2 * p.a2)
    w_ce = k * np.cross(pose.u, mo.xd - mo.Cd)
    w_df = k * np.cross(pose.w, mo.xd - mo.Dd)
    wd_ce = k * np.cross(pose.u, mo.xdd - mo.Cdd)
    wd_df = k * np.cross(pose.w, mo.xdd - mo.Ddd)
    return w_ce, w_df, wd_ce, wd_df



# --------------------------------------------------------------------------------------------
# public API: kinematics
# --------------------------------------------------------------------------------------------


@validated
def forward_kinematics(p: Params, q, qd=None, qdd=None):
    """Forward kinematics (eq. 1, working mode: det Jx > 0) and its rates (eq. 2).

    ``forward_kinematics(p, q)`` returns x [m]; ``forward_kinematics(p, q, qd)`` returns
    (x, ẋ); ``forward_kinematics(p, q, qd, qdd)`` returns (x, ẋ [m/s], ẍ [m/s²]).
    q, qd, qdd: (3,) or (N, 3), all of the same shape; outputs have that shape.

    x1 = q1, and (x2, x3) is the intersection with det Jx > 0 of the circles of radius
    √(a2² − q1²) centred at C + (0, l, 0) and D − (0, l, 0). ẋ = Jx⁻¹ Jq q̇ and
    Jx ẍ = [q̈1, u·C̈ − |ẋ − Ċ|², w·D̈ − |ẋ − Ḋ|²] with u = E − C, w = F − D.
    Raises WorkspaceError, SingularityError (only when rates are asked for: det Jx, the
    parallelogram) or ValueError.
    """
    p = check_params(p)
    q2d, single = states("q", q)
    if qd is None:
        if qdd is not None:
            raise ValueError("qdd given without qd")
        checks = Checks(single)
        x = fk_position(p, q2d, checks)
        checks.raise_first()
        return shaped(x, single)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    qdd2d = np.zeros_like(q2d) if qdd is None else states("qdd", qdd, like=np.shape(q))[0]
    pose = configuration_pose(p, q2d, single)
    mo = motion_rates(p, pose, qd2d, qdd2d)
    if qdd is None:
        return shaped(pose.x, single), shaped(mo.xd, single)
    return shaped(pose.x, single), shaped(mo.xd, single), shaped(mo.xdd, single)


def _unreachable(x: np.ndarray, limb: str, k: np.ndarray, R: np.ndarray) -> Callable[[int], str]:
    def message(i: int) -> str:
        return (
            f"x = {x[i].tolist()} is outside the workspace: the {limb} RSS limb cannot "
            f"reach it (|k| - R = {abs(k[i]) - R[i]:.6g} m > 0)"
        )

    return message


@validated
def inverse_kinematics(p: Params, x) -> np.ndarray:
    """Inverse kinematics q(x) (m, rad, rad) on the branch of the home pose.

    x: (3,) or (N, 3) [m]. q1 = x1; for limb 2, with α = x2 − l + L, β = x3,
    k = (a2² − x1² − α² − β² − a1²)/(2 a1): α cos q2 − β sin q2 = k, so
    q2 = acos(k/R) − atan2(β, α), R = √(α² + β²) (the branch with J_q22 > 0); q3 likewise
    with x2 → −x2 (mirror symmetry). The angles are wrapped into (−π, π], as the core's.
    Raises WorkspaceError when a limb cannot reach x (|k| > R) or when x is the other
    assembly mode of eq. 1 (platform above the line of the circle centres, so that
    FK(IK(x)) ≠ x); ValueError for bad input.
    """
    p = check_params(p)
    x2d, single = states("x", x)
    checks = Checks(single)
    a1, dl = p.a1, p.L - p.l
    rho2 = p.a2**2 - x2d[:, 0] ** 2
    qs = []
    with np.errstate(invalid="ignore", divide="ignore"):
        for limb, alpha in (("left (q2)", x2d[:, 1] + dl), ("right (q3)", -x2d[:, 1] + dl)):
            beta = x2d[:, 2]
            R = np.hypot(alpha, beta)
            k = (rho2 - alpha**2 - beta**2 - a1 * a1) / (2.0 * a1)
            ratio = k / R
            checks.add(~(np.abs(ratio) <= 1.0), WorkspaceError, _unreachable(x2d, limb, k, R))
            angle = np.arccos(np.clip(ratio, -1.0, 1.0)) - np.arctan2(beta, alpha)
            qs.append(np.where(angle > np.pi, angle - 2 * np.pi, np.where(angle <= -np.pi, angle + 2 * np.pi, angle)))
        q = np.stack([x2d[:, 0], qs[0], qs[1]], axis=1)
        # working mode: det Jx > 0 at (q, x); the angles found may assemble x in the other mode
        pose = _assemble(p, q, x2d)
        checks.add(
            pose.det / p.a2**2 < -1e-9,
            WorkspaceError,
            lambda i: (
                f"x = {x2d[i].tolist()} is in the other assembly mode of eq. 1 (det Jx < 0); "
                f"the working mode cannot reach it"
            ),
        )
    checks.raise_first()
    return shaped(q, single)


@validated
def jacobians(p: Params, q) -> tuple[np.ndarray, np.ndarray]:
    """(Jx, Jq) of eq. 2 at q: Jx ẋ = Jq q̇, each (3, 3) or (N, 3, 3).

    Jx = [[1, 0, 0], u, w] with u = E − C [m], w = F − D [m]; Jq = diag(1, J_q22, J_q33) with
    J_q22 = u·∂C/∂q2 = (x2 − l + L + a1 cos q2) a1 sin q2 + (x3 − a1 sin q2) a1 cos q2 [m²] and
    J_q33 = w·∂D/∂q3 = −(x2 + l − L − a1 cos q3) a1 sin q3 + (x3 − a1 sin q3) a1 cos q3 [m²]
    (erratum 2: the paper prints + for the first term). Rows 2 and 3 are eq. 1 differentiated
    and halved. Defined up to and including singular configurations; raises WorkspaceError
    where FK does.
    """
    p = check_params(p)
    q2d, single = states("q", q)
    checks = Checks(single)
    x = fk_position(p, q2d, checks)
    checks.raise_first()
    pose = _assemble(p, q2d, x)
    Jq = np.zeros((q2d.shape[0], 3, 3))
    idx = np.arange(3)
    Jq[:, idx, idx] = pose.jq
    return shaped(jx_matrix(pose), single), shaped(Jq, single)


@validated
def constraint_residuals(p: Params, q, x) -> np.ndarray:
    """Residuals of eq. 1 at (q, x): [x1 − q1 (m), |E − C|² − a2² (m²), |F − D|² − a2² (m²)].

    q, x: (3,) or (N, 3) of the same shape; zero on the mechanism. No workspace checks.
    """
    p = check_params(p)
    q2d, single = states("q", q)
    x2d, _ = states("x", x, like=np.shape(q))
    c2, s2, c3, s3 = np.cos(q2d[:, 1]), np.sin(q2d[:, 1]), np.cos(q2d[:, 2]), np.sin(q2d[:, 2])
    x1, x2, x3 = x2d.T
    a1, a2, L, l = p.a1, p.a2, p.L, p.l
    r = np.stack(
        [
            x1 - q2d[:, 0],
            x1**2 + (x2 - l + L + a1 * c2) ** 2 + (x3 - a1 * s2) ** 2 - a2**2,
            x1**2 + (x2 + l - L - a1 * c3) ** 2 + (x3 - a1 * s3) ** 2 - a2**2,
        ],
        axis=1,
    )
    return shaped(r, single)


@validated
def parallelogram_angle(p: Params, q, qd=None, qdd=None):
    """θ_H [rad] of the parallelogram bars (x2 = −a5 cos θ_H, s = a5 sin θ_H, θ_H ∈ (0, π)).

    With qd (and qdd) also returns θ̇_H = ẋ2/s [rad/s] (and θ̈_H = ẍ2/s + x2 ẋ2²/s³ [rad/s²]).
    Shapes () or (N,).
    """
    p = check_params(p)
    q2d, single = states("q", q)
    qd2d = np.zeros_like(q2d) if qd is None else states("qd", qd, like=np.shape(q))[0]
    qdd2d = np.zeros_like(q2d) if qdd is None else states("qdd", qdd, like=np.shape(q))[0]
    pose = configuration_pose(p, q2d, single)
    mo = motion_rates(p, pose, qd2d, qdd2d)
    x2, s = pose.x[:, 1], pose.s
    th = np.arctan2(s, -x2)
    if qd is None:
        return shaped(th, single)
    thd = mo.xd[:, 1] / s
    if qdd is None:
        return shaped(th, single), shaped(thd, single)
    thdd = mo.xdd[:, 1] / s + x2 * mo.xd[:, 1] ** 2 / s**3
    return shaped(th, single), shaped(thd, single), shaped(thdd, single)


@validated
def distal_bar_angular_velocities(p: Params, q, qd, qdd=None):
    """Angular velocities ω_CE, ω_DF [rad/s] of the distal bars (and ω̇ [rad/s²] with qdd).

    ω = r × ṙ / a2² with r = E − C (resp. F − D): the angular velocity orthogonal to the bar
    (no spin about its own axis), eq. 9 divided by a2² (eq. 9 as printed omits the 1/a2²
    that eq. 11–12 carry). ω̇ = r × r̈ / a2². Returns (ω_CE, ω_DF) or
    (ω_CE, ω_DF, ω̇_CE, ω̇_DF), each (3,) or (N, 3).
    """
    p = check_params(p)
    q2d, single = states("q", q)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    qdd2d = np.zeros_like(q2d) if qdd is None else states("qdd", qdd, like=np.shape(q))[0]
    pose = configuration_pose(p, q2d, single)
    mo = motion_rates(p, pose, qd2d, qdd2d)
    res = distal_omegas(p, pose, mo)
    res = res if qdd is not None else res[:2]
    return tuple(shaped(r, single) for r in res)


@validated
def distal_bar_angular_jacobians(p: Params, q) -> tuple[np.ndarray, np.ndarray]:
    """J_ω = ∂ω/∂q̇ of bars CE and DF (eq. 13: J_ωq + J_ωx Jx⁻¹ Jq), each (3, 3) or (N, 3, 3)."""
    p = check_params(p)
    q2d, single = states("q", q)
    pose = configuration_pose(p, q2d, single)
    z = np.zeros_like(q2d)
    mo = motion_rates(p, pose, z, z)
    a, b = distal_omega_jacobians(p, pose, mo)
    return shaped(a, single), shaped(b, single)
