"""Pure-numpy reference implementation of the kinematics and inverse dynamics.

This module is the *second formulation* against which the Rust core is checked: the core
implements the appendix (K1..K6, errata fixed), this module writes the virtual work of eq. 4
body by body,

    τ = Σ_b m_b (∂p_b/∂q)ᵀ (p̈_b − g e3)                                   (lumped, eq. 4–6)

plus the rotational-inertia terms of section 3.2 for the distributed model. Kinetic and
potential energy are written independently (Σ ½ m |v|² + rotational terms, V = −Σ m g p3) so
that the tests can check τ against Lagrange's equations and the energy balance.

Conventions (``docs/conventions.md``): SI units; x3 points down and gravity is ``+g e3``;
A = (0, −L, 0), B = (0, L, 0), C = (0, −L − a1 cos q2, a1 sin q2),
D = (0, L + a1 cos q3, a1 sin q3), E = x − (0, l, 0), F = x + (0, l, 0), x1 = q1,
H = (q1, 0, h0), I = (q1, x2, h0 + s), s = √(a5² − x2²), h0 = 0. Working mode: the assembly
mode with det Jx > 0, as at the home pose (the platform hangs below the base; this is the
larger-x3 root of eq. 1 only while the left circle's centre lies left of the right one's).
m5 is the total mass of the parallelogram bars.

Shapes: every state argument (q, q̇, q̈, x) is a 3-vector (3,) or a batch (N, 3); outputs match
(vectors (3,) or (N, 3), 3×3 matrices (3, 3) or (N, 3, 3), scalars () or (N,)).
q = (q1 [m], q2 [rad], q3 [rad]); q̇ in m/s, rad/s; q̈ in m/s², rad/s²; x in m;
τ = (τ1 [N], τ2 [N·m], τ3 [N·m]).

Errors: :class:`~asymbot.errors.WorkspaceError` (no real solution of eq. 1, or IK target not
reachable in the working mode, or |x2| ≥ a5 where the parallelogram is needed),
:class:`~asymbot.errors.SingularityError` (|det Jx|/a2² < 1e-6, or sin θ_H = s/a5 < 1e-6, or
coincident circles in FK), ``ValueError`` for non-finite values, wrong shapes or an unknown
model. In a batch the message starts with ``"sample i: "``, i the first offending sample.
Which checks apply where matches the Rust core: position FK and IK check only eq. 1;
anything that needs Jx⁻¹ or the parallelogram (FK with rates, dynamics, energies) also checks
|x2| < a5, det Jx and sin θ_H.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ParamSpec, TypeVar

import numpy as np

from .errors import AsymbotError, SingularityError, WorkspaceError
from .params import Params
from .types import MODELS as _MODELS
from .types import check_model

__all__ = [
    "DET_TOL",
    "PAR_TOL",
    "MODELS",
    "HOME_Q",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobians",
    "constraint_residuals",
    "inverse_dynamics",
    "inverse_dynamics_appendix_literal",
    "mass_matrix",
    "bias_forces",
    "kinetic_energy",
    "potential_energy",
    "friction",
    "distal_bar_angular_velocities",
    "distal_bar_angular_jacobians",
    "parallelogram_angle",
]

#: |det Jx| / a2² below which a configuration counts as singular (same default as the core).
DET_TOL = 1e-6
#: sin θ_H = s / a5 below which the parallelogram counts as singular (flat).
PAR_TOL = 1e-6
#: FK refuses circle centres closer than this times a2 (the Rust core's COINCIDENT_TOL)
COINCIDENT_TOL = 1e-9
#: The two mass models (the names are the core's; the mathematics here is independent).
MODELS = _MODELS
#: Home pose q = (0 m, π/4 rad, π/4 rad).
HOME_Q = (0.0, math.pi / 4.0, math.pi / 4.0)

_E3 = np.array([0.0, 0.0, 1.0])


# --------------------------------------------------------------------------------------------
# argument handling and error reporting
# --------------------------------------------------------------------------------------------


def _check_params(p: Any) -> Params:
    if not isinstance(p, Params):
        raise TypeError(f"p must be an asymbot.Params, got {type(p).__name__}")
    return p


def _states(name: str, v: Any, like: tuple[int, ...] | None = None) -> tuple[np.ndarray, bool]:
    """``v`` as a C-contiguous float64 (N, 3) array and whether it was a single (3,) vector."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers: {exc}") from None
    if like is not None and a.shape != like:
        raise ValueError(f"{name} must have the same shape as q, {like}, got {a.shape}")
    if a.ndim == 1 and a.shape[0] == 3:
        single = True
    elif a.ndim == 2 and a.shape[1] == 3:
        single = False
    else:
        raise ValueError(f"{name} must have shape (3,) or (N, 3), got {a.shape}")
    a2 = np.ascontiguousarray(a.reshape(-1, 3))
    bad = ~np.isfinite(a2).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        prefix = "" if single else f"sample {i}: "
        err = AsymbotError(f"{prefix}{name} = {a2[i].tolist()} is not finite")
        err.nonfinite_input = True  # type: ignore[attr-defined]  # see _checked
        if not single:
            err.index = i
        raise err
    return a2, single


def _head(v: Any, i: int) -> Any:
    """The first i samples of a batched argument; anything else unchanged."""
    if isinstance(v, (np.ndarray, list, tuple)):
        a = np.asarray(v, dtype=float)
        if a.ndim == 2:
            return a[:i]
    return v


_P = ParamSpec("_P")
_R = TypeVar("_R")


def _checked(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """Makes a public function report the first offending sample of a batch, whatever the
    check (input NaNs are found before the per-sample checks, so a batch is re-run on the
    samples before the first NaN), and refuse non-finite results (overflow from huge finite
    inputs). The wrapper has ``fn``'s signature, for type checkers and ``inspect.signature``."""

    @functools.wraps(fn)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        try:
            out = fn(*args, **kwargs)
        except AsymbotError as exc:
            i = exc.index
            if getattr(exc, "nonfinite_input", False) and i:  # an earlier sample may fail otherwise
                rerun: Callable[..., object] = wrapper  # on the samples before i (p passes unchanged)
                try:
                    rerun(*[_head(a, i) for a in args], **{k: _head(v, i) for k, v in kwargs.items()})
                except AsymbotError as earlier:
                    raise earlier from None
            raise
        parts = out if isinstance(out, tuple) else (out,)
        for part in parts:
            a = np.asarray(part)
            if a.dtype.kind == "f" and not np.isfinite(a).all():
                flat = a.reshape(a.shape[0], -1) if a.ndim >= 2 else a.reshape(1, -1)
                i = int(np.flatnonzero(~np.isfinite(flat).all(axis=1))[0]) if a.ndim >= 2 else None
                err = AsymbotError(
                    ("" if i is None else f"sample {i}: ")
                    + f"{fn.__name__}: the result is not finite: the inputs are too large for double precision"
                )
                err.index = i
                raise err
        return out

    return wrapper


def _model(model: Any) -> str:
    return "lumped" if model is None else check_model(model)  # None: the default, as in the Rust core


class _Checks:
    """Collects per-sample failure masks and raises for the first offending sample."""

    def __init__(self, single: bool) -> None:
        self.single = single
        self.items: list[tuple[np.ndarray, type, Callable[[int], str]]] = []

    def add(self, bad: np.ndarray, exc: type, message: Callable[[int], str]) -> None:
        self.items.append((np.asarray(bad, dtype=bool), exc, message))

    def raise_first(self) -> None:
        first = None
        for bad, _, _ in self.items:
            idx = np.flatnonzero(bad)
            if idx.size and (first is None or idx[0] < first):
                first = int(idx[0])
        if first is None:
            return
        for bad, exc, message in self.items:  # the first check, in order, that this sample fails
            if bad[first]:
                prefix = "" if self.single else f"sample {first}: "
                err = exc(prefix + message(first))
                if not self.single:
                    err.index = first
                raise err


def _out(a: np.ndarray, single: bool) -> np.ndarray:
    return a[0] if single else a


# --------------------------------------------------------------------------------------------
# position level
# --------------------------------------------------------------------------------------------


@dataclass
class _Pose:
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


def _fk_position(p: Params, q: np.ndarray, checks: _Checks) -> np.ndarray:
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


def _assemble(p: Params, q: np.ndarray, x: np.ndarray) -> _Pose:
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
    return _Pose(q, x, c2, s2, c3, s3, C, D, u, w, jq, det, s, TC, TD)


def _configuration(p: Params, q: np.ndarray, single: bool) -> _Pose:
    """FK plus the checks the dynamics needs (workspace, |x2| < a5, det Jx, sin θ_H)."""
    checks = _Checks(single)
    x = _fk_position(p, q, checks)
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


def _jx(pose: _Pose) -> np.ndarray:
    n = pose.x.shape[0]
    J = np.zeros((n, 3, 3), dtype=pose.x.dtype)
    J[:, 0, 0] = 1.0
    J[:, 1, :] = pose.u
    J[:, 2, :] = pose.w
    return J


def _jx_inv(pose: _Pose) -> np.ndarray:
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
class _Motion:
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


def _motion(p: Params, pose: _Pose, qd: np.ndarray, qdd: np.ndarray) -> _Motion:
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
    return _Motion(jxi, jxq, qd, qdd, xd, xdd, Cd, Cdd, Dd, Ddd)


def _central_limb(pose: _Pose, mo: _Motion):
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


def _lumped_bodies(p: Params, pose: _Pose, mo: _Motion) -> list[_Body]:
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


def _skew(r: np.ndarray) -> np.ndarray:
    n = r.shape[0]
    S = np.zeros((n, 3, 3), dtype=r.dtype)
    S[:, 0, 1], S[:, 0, 2] = -r[:, 2], r[:, 1]
    S[:, 1, 0], S[:, 1, 2] = r[:, 2], -r[:, 0]
    S[:, 2, 0], S[:, 2, 1] = -r[:, 1], r[:, 0]
    return S


def _distal_omega_jacobians(p: Params, pose: _Pose, mo: _Motion) -> tuple[np.ndarray, np.ndarray]:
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


def _distal_omegas(p: Params, pose: _Pose, mo: _Motion):
    """ω and ω̇ of CE and DF: ω = r × ṙ / a2², ω̇ = r × r̈ / a2² (since ṙ × ṙ = 0)."""
    k = 1.0 / (p.a2 * p.a2)
    w_ce = k * np.cross(pose.u, mo.xd - mo.Cd)
    w_df = k * np.cross(pose.w, mo.xd - mo.Dd)
    wd_ce = k * np.cross(pose.u, mo.xdd - mo.Cdd)
    wd_df = k * np.cross(pose.w, mo.xdd - mo.Ddd)
    return w_ce, w_df, wd_ce, wd_df


def _tau(p: Params, pose: _Pose, mo: _Motion, model: str) -> np.ndarray:
    g = p.g * _E3
    tau = np.zeros_like(pose.x)
    for _, m, _, J, _, a in _lumped_bodies(p, pose, mo):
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
        Jw_ce, Jw_df = _distal_omega_jacobians(p, pose, mo)
        _, _, wd_ce, wd_df = _distal_omegas(p, pose, mo)
        tau += p.I_CE * (np.einsum("nji,nj->ni", Jw_ce, wd_ce) + np.einsum("nji,nj->ni", Jw_df, wd_df))
    return tau + _friction(p, mo.qd)


# --------------------------------------------------------------------------------------------
# public API: kinematics
# --------------------------------------------------------------------------------------------


@_checked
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
    p = _check_params(p)
    q2d, single = _states("q", q)
    if qd is None:
        if qdd is not None:
            raise ValueError("qdd given without qd")
        checks = _Checks(single)
        x = _fk_position(p, q2d, checks)
        checks.raise_first()
        return _out(x, single)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    qdd2d = np.zeros_like(q2d) if qdd is None else _states("qdd", qdd, like=np.shape(q))[0]
    pose = _configuration(p, q2d, single)
    mo = _motion(p, pose, qd2d, qdd2d)
    if qdd is None:
        return _out(pose.x, single), _out(mo.xd, single)
    return _out(pose.x, single), _out(mo.xd, single), _out(mo.xdd, single)


def _unreachable(x: np.ndarray, limb: str, k: np.ndarray, R: np.ndarray) -> Callable[[int], str]:
    def message(i: int) -> str:
        return (
            f"x = {x[i].tolist()} is outside the workspace: the {limb} RSS limb cannot "
            f"reach it (|k| - R = {abs(k[i]) - R[i]:.6g} m > 0)"
        )

    return message


@_checked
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
    p = _check_params(p)
    x2d, single = _states("x", x)
    checks = _Checks(single)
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
    return _out(q, single)


@_checked
def jacobians(p: Params, q) -> tuple[np.ndarray, np.ndarray]:
    """(Jx, Jq) of eq. 2 at q: Jx ẋ = Jq q̇, each (3, 3) or (N, 3, 3).

    Jx = [[1, 0, 0], u, w] with u = E − C [m], w = F − D [m]; Jq = diag(1, J_q22, J_q33) with
    J_q22 = u·∂C/∂q2 = (x2 − l + L + a1 cos q2) a1 sin q2 + (x3 − a1 sin q2) a1 cos q2 [m²] and
    J_q33 = w·∂D/∂q3 = −(x2 + l − L − a1 cos q3) a1 sin q3 + (x3 − a1 sin q3) a1 cos q3 [m²]
    (erratum 2: the paper prints + for the first term). Rows 2 and 3 are eq. 1 differentiated
    and halved. Defined up to and including singular configurations; raises WorkspaceError
    where FK does.
    """
    p = _check_params(p)
    q2d, single = _states("q", q)
    checks = _Checks(single)
    x = _fk_position(p, q2d, checks)
    checks.raise_first()
    pose = _assemble(p, q2d, x)
    Jq = np.zeros((q2d.shape[0], 3, 3))
    idx = np.arange(3)
    Jq[:, idx, idx] = pose.jq
    return _out(_jx(pose), single), _out(Jq, single)


@_checked
def constraint_residuals(p: Params, q, x) -> np.ndarray:
    """Residuals of eq. 1 at (q, x): [x1 − q1 (m), |E − C|² − a2² (m²), |F − D|² − a2² (m²)].

    q, x: (3,) or (N, 3) of the same shape; zero on the mechanism. No workspace checks.
    """
    p = _check_params(p)
    q2d, single = _states("q", q)
    x2d, _ = _states("x", x, like=np.shape(q))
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
    return _out(r, single)


@_checked
def parallelogram_angle(p: Params, q, qd=None, qdd=None):
    """θ_H [rad] of the parallelogram bars (x2 = −a5 cos θ_H, s = a5 sin θ_H, θ_H ∈ (0, π)).

    With qd (and qdd) also returns θ̇_H = ẋ2/s [rad/s] (and θ̈_H = ẍ2/s + x2 ẋ2²/s³ [rad/s²]).
    Shapes () or (N,).
    """
    p = _check_params(p)
    q2d, single = _states("q", q)
    qd2d = np.zeros_like(q2d) if qd is None else _states("qd", qd, like=np.shape(q))[0]
    qdd2d = np.zeros_like(q2d) if qdd is None else _states("qdd", qdd, like=np.shape(q))[0]
    pose = _configuration(p, q2d, single)
    mo = _motion(p, pose, qd2d, qdd2d)
    x2, s = pose.x[:, 1], pose.s
    th = np.arctan2(s, -x2)
    if qd is None:
        return _out(th, single)
    thd = mo.xd[:, 1] / s
    if qdd is None:
        return _out(th, single), _out(thd, single)
    thdd = mo.xdd[:, 1] / s + x2 * mo.xd[:, 1] ** 2 / s**3
    return _out(th, single), _out(thd, single), _out(thdd, single)


@_checked
def distal_bar_angular_velocities(p: Params, q, qd, qdd=None):
    """Angular velocities ω_CE, ω_DF [rad/s] of the distal bars (and ω̇ [rad/s²] with qdd).

    ω = r × ṙ / a2² with r = E − C (resp. F − D): the angular velocity orthogonal to the bar
    (no spin about its own axis), eq. 9 divided by a2² (eq. 9 as printed omits the 1/a2²
    that eq. 11–12 carry). ω̇ = r × r̈ / a2². Returns (ω_CE, ω_DF) or
    (ω_CE, ω_DF, ω̇_CE, ω̇_DF), each (3,) or (N, 3).
    """
    p = _check_params(p)
    q2d, single = _states("q", q)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    qdd2d = np.zeros_like(q2d) if qdd is None else _states("qdd", qdd, like=np.shape(q))[0]
    pose = _configuration(p, q2d, single)
    mo = _motion(p, pose, qd2d, qdd2d)
    res = _distal_omegas(p, pose, mo)
    res = res if qdd is not None else res[:2]
    return tuple(_out(r, single) for r in res)


@_checked
def distal_bar_angular_jacobians(p: Params, q) -> tuple[np.ndarray, np.ndarray]:
    """J_ω = ∂ω/∂q̇ of bars CE and DF (eq. 13: J_ωq + J_ωx Jx⁻¹ Jq), each (3, 3) or (N, 3, 3)."""
    p = _check_params(p)
    q2d, single = _states("q", q)
    pose = _configuration(p, q2d, single)
    z = np.zeros_like(q2d)
    mo = _motion(p, pose, z, z)
    a, b = _distal_omega_jacobians(p, pose, mo)
    return _out(a, single), _out(b, single)


# --------------------------------------------------------------------------------------------
# public API: dynamics
# --------------------------------------------------------------------------------------------


@_checked
def friction(p: Params, qd) -> np.ndarray:
    """Actuator friction τ_f = fv ∘ q̇ + fc ∘ sign(q̇) (sign(0) = 0), or fc ∘ tanh(q̇ / v_eps)
    when v_eps > 0 [N, N·m, N·m]; not in the paper, zero by default. Added by both models to
    τ (hence to h, not to M). qd: (3,) or (N, 3)."""
    p = _check_params(p)
    qd2d, single = _states("qd", qd)
    return _out(_friction(p, qd2d), single)


def _friction(p: Params, qd: np.ndarray) -> np.ndarray:
    """:func:`friction` of an (N, 3) array; complex-safe for complex-step derivatives (the
    sign law takes the sign of the real part: its derivative is zero)."""
    fv = np.array([p.fv1, p.fv2, p.fv3])
    fc = np.array([p.fc1, p.fc2, p.fc3])
    coulomb = np.tanh(qd / p.v_eps) if p.v_eps > 0.0 else np.sign(qd.real)
    return fv * qd + fc * coulomb



@_checked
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
    p = _check_params(p)
    model = _model(model)
    q2d, single = _states("q", q)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    qdd2d, _ = _states("qdd", qdd, like=np.shape(q))
    pose = _configuration(p, q2d, single)
    mo = _motion(p, pose, qd2d, qdd2d)
    return _out(_tau(p, pose, mo, model), single)


@_checked
def mass_matrix(p: Params, q, model: str = "lumped") -> np.ndarray:
    """M(q) with τ = M(q) q̈ + h(q, q̇), from inverse_dynamics (linear in q̈): column j is
    τ(q, 0, e_j) with gravity left out (exact for any g). Units: kg, kg·m/rad, kg·m²/rad² by
    block. (3, 3) or (N, 3, 3)."""
    p = _check_params(p)
    model = _model(model)
    q2d, single = _states("q", q)
    pose = _configuration(p, q2d, single)
    z = np.zeros_like(q2d)
    p0 = p.replace(g=0.0)  # without gravity (and no friction at rest) τ(q, 0, e_j) is column j
    M = np.empty((q2d.shape[0], 3, 3))
    for j in range(3):
        e = np.zeros_like(q2d)
        e[:, j] = 1.0
        M[:, :, j] = _tau(p0, pose, _motion(p0, pose, z, e), model)
    return _out(M, single)


@_checked
def bias_forces(p: Params, q, qd, model: str = "lumped") -> np.ndarray:
    """h(q, q̇) = τ(q, q̇, 0): Coriolis, centrifugal, gravity and friction terms [N, N·m, N·m]."""
    p = _check_params(p)
    model = _model(model)
    q2d, single = _states("q", q)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    pose = _configuration(p, q2d, single)
    return _out(_tau(p, pose, _motion(p, pose, qd2d, np.zeros_like(q2d)), model), single)


@_checked
def kinetic_energy(p: Params, q, qd, model: str = "lumped"):
    """Kinetic energy T [J], written independently of the virtual-work formulas.

    T = ½ m1 (|Ċ|² + |Ḋ|²)/4 + ½ m2 (|Ċ + ẋ|² + |Ḋ + ẋ|²)/4 + ½ (m3 + M)|ẋ|² + ½ m4 q̇1²
        + ½ m5 |(Ḣ + İ)/2|² + ½ m6 |İ|²,  with İ = (q̇1, ẋ2, −x2 ẋ2/s);
    distributed adds ½ I_AC (q̇2² + q̇3²) + ½ I_par (ẋ2/s)² + ½ I_CE (|ω_CE|² + |ω_DF|²),
    ω = (E − C) × (Ė − Ċ)/a2² (resp. F − D). Shape () or (N,).
    """
    p = _check_params(p)
    model = _model(model)
    q2d, single = _states("q", q)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    pose = _configuration(p, q2d, single)
    a1 = p.a1
    q1d, q2dot, q3dot = qd2d.T
    # elbow velocities straight from C(q2), D(q3)
    zero = np.zeros_like(q1d)
    Cd = np.stack([zero, a1 * pose.s2 * q2dot, a1 * pose.c2 * q2dot], axis=1)
    Dd = np.stack([zero, -a1 * pose.s3 * q3dot, a1 * pose.c3 * q3dot], axis=1)
    xd = np.linalg.solve(_jx(pose), (pose.jq * qd2d)[..., None])[..., 0]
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
    return _out(T, single)


@_checked
def potential_energy(p: Params, q):
    """Gravitational potential V = −g Σ_b m_b p_b3 [J] (x3 down; zero at x3 = 0, h0 = 0).

    V = −g [m1 (C3 + D3)/2 + m2 (C3 + D3 + 2 x3)/2 + (m3 + M) x3 + m5 s/2 + m6 s],
    s = √(a5² − x2²) (H moves horizontally). Shape () or (N,). Raises WorkspaceError where
    FK fails or |x2| ≥ a5.
    """
    p = _check_params(p)
    q2d, single = _states("q", q)
    checks = _Checks(single)
    x = _fk_position(p, q2d, checks)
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
    return _out(V, single)


# --------------------------------------------------------------------------------------------
# the appendix of the paper
# --------------------------------------------------------------------------------------------

#: Fixes that turn the printed appendix into the correct lumped model (docs/errata.md):
#: "Jq33" erratum 2, "K1" erratum 3 (m2/2), "f2" erratum 4 (K6·J_xq32), "K3" erratum 5.
APPENDIX_FIXES = frozenset({"Jq33", "K1", "f2", "K3"})


def _appendix(p: Params, q, qd, qdd, fixes: frozenset = APPENDIX_FIXES) -> np.ndarray:
    """Appendix f1–f3 with the given subset of ``APPENDIX_FIXES`` applied; τ = −f (the
    paper's lumped model: no friction term).

    The motion (x, ẋ, ẍ) is the true one (correct Jq33); only the projection J_xq uses the
    printed J_q33 when "Jq33" is not fixed. Without "K3", the second definition printed as
    "K2" overwrites the first (a sequential reading), so f2 and f3 both use leg 3's term.
    """
    p = _check_params(p)
    unknown = set(fixes) - APPENDIX_FIXES
    if unknown:
        raise ValueError(f"unknown appendix fixes: {sorted(unknown)}")
    q2d, single = _states("q", q)
    qd2d, _ = _states("qd", qd, like=np.shape(q))
    qdd2d, _ = _states("qdd", qdd, like=np.shape(q))
    pose = _configuration(p, q2d, single)
    mo = _motion(p, pose, qd2d, qdd2d)
    if "Jq33" in fixes:
        jxq = mo.jxq
    else:
        jq = pose.jq.copy()
        w = pose.w
        jq[:, 2] = w[:, 1] * p.a1 * pose.s3 + w[:, 2] * p.a1 * pose.c3  # printed sign
        jxq = mo.jxi * jq[:, None, :]
    m1, m2, m3, m4, m5, m6, M, g, a1 = p.m1, p.m2, p.m3, p.m4, p.m5, p.m6, p.M, p.g, p.a1
    s2, c2, s3, c3 = pose.s2, pose.c2, pose.s3, pose.c3
    q1dd, q2dd, q3dd = mo.qdd.T
    _, q2d_, q3d_ = mo.qd.T
    x2 = pose.x[:, 1]
    x2d, x2dd = mo.xd[:, 1], mo.xdd[:, 1]
    x3dd = mo.xdd[:, 2]
    root = np.sqrt(p.a5**2 - x2**2)
    K1 = ((m2 / 2.0 if "K1" in fixes else m2 / 4.0) + m3 + m4 + m5 + m6 + M) * q1dd
    K2 = (m1 + m2) * (a1**2 * q2dd / 4.0 - g * a1 * c2 / 2.0) + m2 * a1 / 4.0 * (x2dd * s2 + x3dd * c2)
    K3 = (m1 + m2) * (a1**2 * q3dd / 4.0 - g * a1 * c3 / 2.0) + m2 * a1 / 4.0 * (-x2dd * s3 + x3dd * c3)
    if "K3" not in fixes:
        K2 = K3
    K4 = m2 * a1 / 4.0 * (q2dd * s2 + q2d_**2 * c2 - q3dd * s3 - q3d_**2 * c3) + (
        m2 / 2.0 + m3 + m5 / 4.0 + m6 + M
    ) * x2dd
    K5 = (
        (m5 / 4.0 + m6) * ((x2d**2 + x2 * x2dd) / root + (x2 * x2d) ** 2 / root**3) + (m5 / 2.0 + m6) * g
    ) * x2 / root
    K6 = m2 * a1 / 4.0 * (q2dd * c2 - q2d_**2 * s2 + q3dd * c3 - q3d_**2 * s3) + (m2 / 2.0 + m3 + M) * x3dd - (
        m2 + m3 + M
    ) * g
    J = jxq
    f1 = -K1 - (K4 + K5) * J[:, 1, 0] - K6 * J[:, 2, 0]
    f2 = -K2 - (K4 + K5) * J[:, 1, 1] - K6 * (J[:, 2, 1] if "f2" in fixes else J[:, 2, 2])
    f3 = -K3 - (K4 + K5) * J[:, 1, 2] - K6 * J[:, 2, 2]
    return _out(-np.stack([f1, f2, f3], axis=1), single)


@_checked
def inverse_dynamics_appendix_literal(p: Params, q, qd, qdd) -> np.ndarray:
    """τ = −f with the appendix's f1–f3 exactly as printed (lumped model) [N, N·m, N·m].

    As printed: K1 with m2/4, f2 ending in K6·J_xq33, J_q33 with the printed sign in
    J_xq = Jx⁻¹ Jq; the second definition printed as "K2" is read as K3 (f3 needs it). The
    motion x, ẋ, ẍ is the true one. Kept to document errata 2–4: it violates the energy
    balance (tests/test_reference.py::test_literal_appendix_breaks_energy_balance).
    """
    return _appendix(p, q, qd, qdd, fixes=frozenset({"K3"}))
