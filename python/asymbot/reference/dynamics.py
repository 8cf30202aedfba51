"""The reference's dynamics: the virtual work of eq. 4 body by body (lumped, eq. 3–6; distributed,
section 3.2), friction, the mass matrix, bias forces and the energies."""

from __future__ import annotations

import numpy as np

from ..robot.errors import WorkspaceError
from ..robot.params import Params
from .checks import E3, Checks, check_params, model_name, shaped, states, validated
from .kinematics import (
    Motion,
    Pose,
    configuration_pose,
    distal_omega_jacobians,
    distal_omegas,
    fk_position,
    jx_matrix,
    motion_rates,
)


def _central_limb(pose: Pose, mo: Motion):
    """I, its Jacobian ∂I/∂q (N, 3, 3), velocity and acceleration; s, ṡ, s̈."""
    x2, s = pose.x[:, 1], pose.s
    x2d, x2dd = mo.xd[:, 1], mo.xdd[:, 1]
    sd = -x2 * x2d / s
    sdd = -(x2d**2 + x2 * x2dd) / s - (x2 * x2d) ** 2 / s**3
    n = s.shape[0]
    JI = np.zeros((n, 3, 3), dtype=mo.jxq.dtype)
    JI[:, 0, 0] = 1.0
    JI[:, 1, :] = mo.jxq[:, 1, :]
    JI[:, 2, :] = (-x2 / s)[:, None] * mo.jxq[:, 1, :]  # eq. 5f
    I = np.stack([pose.q[:, 0], x2, s], axis=1)
    Id = np.stack([mo.qd[:, 0], x2d, sd], axis=1)
    Idd = np.stack([mo.qdd[:, 0], x2dd, sdd], axis=1)
    return I, JI, Id, Idd


#: One lumped mass: (name, mass, position, ∂p/∂q, ṗ, p̈), batched.
_Body = tuple[str, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def lumped_bodies(p: Params, pose: Pose, mo: Motion) -> list[_Body]:
    """The lumped masses of eq. 3–4: (name, mass, position, ∂p/∂q, ṗ, p̈) per body, batched."""
    n = pose.x.shape[0]
    JC = np.zeros((n, 3, 3), dtype=pose.TC.dtype)
    JC[:, :, 1] = pose.TC  # eq. 5b
    JD = np.zeros((n, 3, 3), dtype=pose.TD.dtype)
    JD[:, :, 2] = pose.TD  # eq. 5c
    JH = np.zeros((n, 3, 3))
    JH[:, 0, 0] = 1.0  # eq. 5e
    A = np.array([0.0, -p.L, 0.0])
    B = np.array([0.0, p.L, 0.0])
    H = np.stack([pose.q[:, 0], np.zeros(n), np.zeros(n)], axis=1)
    Hd = np.stack([mo.qd[:, 0], np.zeros(n), np.zeros(n)], axis=1)
    Hdd = np.stack([mo.qdd[:, 0], np.zeros(n), np.zeros(n)], axis=1)
    I, JI, Id, Idd = _central_limb(pose, mo)
    x, J, xd, xdd = pose.x, mo.jxq, mo.xd, mo.xdd
    return [
        ("AC", p.m1, (A + pose.C) / 2, JC / 2, mo.Cd / 2, mo.Cdd / 2),
        ("BD", p.m1, (B + pose.D) / 2, JD / 2, mo.Dd / 2, mo.Ddd / 2),
        ("CE", p.m2, (pose.C + pose.u / 2), (JC + J) / 2, (mo.Cd + xd) / 2, (mo.Cdd + xdd) / 2),
        ("DF", p.m2, (pose.D + pose.w / 2), (JD + J) / 2, (mo.Dd + xd) / 2, (mo.Ddd + xdd) / 2),
        ("platform", p.m3 + p.M, x, J, xd, xdd),
        ("H", p.m4, H, JH, Hd, Hdd),
        ("parallelogram", p.m5, (H + I) / 2, (JH + JI) / 2, (Hd + Id) / 2, (Hdd + Idd) / 2),
        ("I", p.m6, I, JI, Id, Idd),
    ]


def tau_virtual_work(p: Params, pose: Pose, mo: Motion, model: str) -> np.ndarray:
    g = p.g * E3
    tau = np.zeros_like(pose.x)
    for _, m, _, J, _, a in lumped_bodies(p, pose, mo):
        tau += m * np.einsum("nji,nj->ni", J, a - g)  # m Jᵀ (p̈ − g e3)
    if model == "distributed":
        # bars AC and BD: rotation about an axis ∥ x1 through A (B), angle q2 (q3)
        tau[:, 1] += p.I_AC * mo.qdd[:, 1]
        tau[:, 2] += p.I_AC * mo.qdd[:, 2]
        # parallelogram bars: x2 = −a5 cos θ_H, s = a5 sin θ_H, so θ̇_H = ẋ2 / s
        x2, s = pose.x[:, 1], pose.s
        x2d, x2dd = mo.xd[:, 1], mo.xdd[:, 1]
        thdd = x2dd / s + x2 * x2d**2 / s**3
        tau += (p.I_par * thdd / s)[:, None] * mo.jxq[:, 1, :]
        # distal bars: Euler torque I_CE ω̇ (the gyroscopic term ω × (I ω) is zero: ω ⊥ r)
        Jw_ce, Jw_df = distal_omega_jacobians(p, pose, mo)
        _, _, wd_ce, wd_df = distal_omegas(p, pose, mo)
        tau += p.I_CE * (np.einsum("nji,nj->ni", Jw_ce, wd_ce) + np.einsum("nji,nj->ni", Jw_df, wd_df))
    return tau + _friction(p, mo.qd)




# --------------------------------------------------------------------------------------------
# public API: dynamics
# --------------------------------------------------------------------------------------------


@validated
def friction(p: Params, qd) -> np.ndarray:
    """Actuator friction τ_f = fv ∘ q̇ + fc ∘ sign(q̇) (sign(0) = 0), or fc ∘ tanh(q̇ / v_eps)
    when v_eps > 0 [N, N·m, N·m]; not in the paper, zero by default. Added by both models to
    τ (hence to h, not to M). qd: (3,) or (N, 3)."""
    p = check_params(p)
    qd2d, single = states("qd", qd)
    return shaped(_friction(p, qd2d), single)


def _friction(p: Params, qd: np.ndarray) -> np.ndarray:
    """:func:`friction` of an (N, 3) array; complex-safe for complex-step derivatives (the
    sign law takes the sign of the real part: its derivative is zero)."""
    fv = np.array([p.fv1, p.fv2, p.fv3])
    fc = np.array([p.fc1, p.fc2, p.fc3])
    coulomb = np.tanh(qd / p.v_eps) if p.v_eps > 0.0 else np.sign(qd.real)
    return fv * qd + fc * coulomb



@validated
def inverse_dynamics(p: Params, q, qd, qdd, model: str = "lumped") -> np.ndarray:
    """Actuator efforts τ = [τ1 N, τ2 N·m, τ3 N·m] for the motion (q, q̇, q̈).

    ``model="lumped"``: eq. 4–6 written body by body, τ = Σ_b m_b (∂p_b/∂q)ᵀ (p̈_b − g e3)
    over m1 at (A+C)/2 and (B+D)/2, m2 at (C+E)/2 and (D+F)/2, m3 + M at x, m4 at H, m5 (total)
    at (H+I)/2, m6 at I, with ∂x/∂q = Jx⁻¹ Jq.
    ``model="distributed"`` (section 3.2) adds I_AC q̈2, I_AC q̈3 (bars AC, BD),
    I_par θ̈_H ∂θ_H/∂q with ∂θ_H/∂q = (row 2 of Jx⁻¹Jq)/s (parallelogram), and
    I_CE J_ωᵀ ω̇ for each distal bar (eq. 13–15; the gyroscopic term vanishes since ω ⊥ bar).
    Both models add the actuator friction of :func:`friction` (zero by default).
    q, qd, qdd: (3,) or (N, 3) of one shape; returns that shape.
    """
    p = check_params(p)
    model = model_name(model)
    q2d, single = states("q", q)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    qdd2d, _ = states("qdd", qdd, like=np.shape(q))
    pose = configuration_pose(p, q2d, single)
    mo = motion_rates(p, pose, qd2d, qdd2d)
    return shaped(tau_virtual_work(p, pose, mo, model), single)


@validated
def mass_matrix(p: Params, q, model: str = "lumped") -> np.ndarray:
    """M(q) with τ = M(q) q̈ + h(q, q̇), from inverse_dynamics (linear in q̈): column j is
    τ(q, 0, e_j) with gravity left out (exact for any g). Units: kg, kg·m/rad, kg·m²/rad² by
    block. (3, 3) or (N, 3, 3)."""
    p = check_params(p)
    model = model_name(model)
    q2d, single = states("q", q)
    pose = configuration_pose(p, q2d, single)
    z = np.zeros_like(q2d)
    p0 = p.replace(g=0.0)  # without gravity (and no friction at rest) τ(q, 0, e_j) is column j
    M = np.empty((q2d.shape[0], 3, 3))
    for j in range(3):
        e = np.zeros_like(q2d)
        e[:, j] = 1.0
        M[:, :, j] = tau_virtual_work(p0, pose, motion_rates(p0, pose, z, e), model)
    return shaped(M, single)


@validated
def bias_forces(p: Params, q, qd, model: str = "lumped") -> np.ndarray:
    """h(q, q̇) = τ(q, q̇, 0): Coriolis, centrifugal, gravity and friction terms [N, N·m, N·m]."""
    p = check_params(p)
    model = model_name(model)
    q2d, single = states("q", q)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    pose = configuration_pose(p, q2d, single)
    return shaped(tau_virtual_work(p, pose, motion_rates(p, pose, qd2d, np.zeros_like(q2d)), model), single)


@validated
def kinetic_energy(p: Params, q, qd, model: str = "lumped"):
    """Kinetic energy T [J], written independently of the virtual-work formulas.

    T = ½ m1 (|Ċ|² + |Ḋ|²)/4 + ½ m2 (|Ċ + ẋ|² + |Ḋ + ẋ|²)/4 + ½ (m3 + M)|ẋ|² + ½ m4 q̇1²
        + ½ m5 |(Ḣ + İ)/2|² + ½ m6 |İ|²,  with İ = (q̇1, ẋ2, −x2 ẋ2/s);
    distributed adds ½ I_AC (q̇2² + q̇3²) + ½ I_par (ẋ2/s)² + ½ I_CE (|ω_CE|² + |ω_DF|²),
    ω = (E − C) × (Ė − Ċ)/a2² (resp. F − D). Shape () or (N,).
    """
    p = check_params(p)
    model = model_name(model)
    q2d, single = states("q", q)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    pose = configuration_pose(p, q2d, single)
    a1 = p.a1
    q1d, q2dot, q3dot = qd2d.T
    # elbow velocities straight from C(q2), D(q3)
    zero = np.zeros_like(q1d)
    Cd = np.stack([zero, a1 * pose.s2 * q2dot, a1 * pose.c2 * q2dot], axis=1)
    Dd = np.stack([zero, -a1 * pose.s3 * q3dot, a1 * pose.c3 * q3dot], axis=1)
    xd = np.linalg.solve(jx_matrix(pose), (pose.jq * qd2d)[..., None])[..., 0]
    x2, s = pose.x[:, 1], pose.s
    Hd = np.stack([q1d, zero, zero], axis=1)
    Id = np.stack([q1d, xd[:, 1], -x2 * xd[:, 1] / s], axis=1)

    def sq(v):
        return np.einsum("ni,ni->n", v, v)

    T = 0.5 * (
        p.m1 * (sq(Cd) + sq(Dd)) / 4.0
        + p.m2 * (sq(Cd + xd) + sq(Dd + xd)) / 4.0
        + (p.m3 + p.M) * sq(xd)
        + p.m4 * q1d**2
        + p.m5 * sq(Hd + Id) / 4.0
        + p.m6 * sq(Id)
    )
    if model == "distributed":
        k = 1.0 / p.a2**2
        w_ce = k * np.cross(pose.u, xd - Cd)
        w_df = k * np.cross(pose.w, xd - Dd)
        T = T + 0.5 * (
            p.I_AC * (q2dot**2 + q3dot**2) + p.I_par * (xd[:, 1] / s) ** 2 + p.I_CE * (sq(w_ce) + sq(w_df))
        )
    return shaped(T, single)


@validated
def potential_energy(p: Params, q):
    """Gravitational potential V = −g Σ_b m_b p_b3 [J] (x3 down; zero at x3 = 0, h0 = 0).

    V = −g [m1 (C3 + D3)/2 + m2 (C3 + D3 + 2 x3)/2 + (m3 + M) x3 + m5 s/2 + m6 s],
    s = √(a5² − x2²) (H moves horizontally). Shape () or (N,). Raises WorkspaceError where
    FK fails or |x2| ≥ a5.
    """
    p = check_params(p)
    q2d, single = states("q", q)
    checks = Checks(single)
    x = fk_position(p, q2d, checks)
    with np.errstate(invalid="ignore"):
        checks.add(
            ~(np.abs(x[:, 1]) < p.a5),
            WorkspaceError,
            lambda i: f"q = {q2d[i].tolist()}: the central (PPaP) limb cannot reach x2 = {x[i, 1]:.6g} m",
        )
    checks.raise_first()
    C3 = p.a1 * np.sin(q2d[:, 1])
    D3 = p.a1 * np.sin(q2d[:, 2])
    x3 = x[:, 2]
    s = np.sqrt(p.a5**2 - x[:, 1] ** 2)
    V = -p.g * (
        p.m1 * (C3 + D3) / 2.0 + p.m2 * (C3 + D3 + 2.0 * x3) / 2.0 + (p.m3 + p.M) * x3 + p.m5 * s / 2.0 + p.m6 * s
    )
    return shaped(V, single)
