"""Physics tests of the pure-numpy reference (python/asymbot/reference/).

Every check is against something the reference does not use to compute τ: finite differences
of its own kinematics, the energy balance τ·q̇ = d/dt(T + V) and Lagrange's equations with T
and V written independently, the static balance τ(q, 0, 0) = ∂V/∂q, and the paper's appendix
(errata fixed) as a second formulation. Several tests also show that a printed form of the
paper fails the same check (docs/errata.md lists which test covers which erratum).
"""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from asymbot import reference as ref
from asymbot.errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from asymbot.params import Params
from asymbot.reference.appendix import appendix_tau
from asymbot.reference.checks import states
from asymbot.reference.dynamics import lumped_bodies
from asymbot.reference.kinematics import configuration_pose, motion_rates

P0 = Params.paper()
HOME = np.array(ref.HOME_Q)
VECTORS = pathlib.Path(__file__).parent / "data" / "vectors.json"

SETTINGS = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow]
)

# ------------------------------------------------------------------------------------------
# finite differences (8th-order central stencils)
# ------------------------------------------------------------------------------------------

_D1 = np.array([4 / 5, -1 / 5, 4 / 105, -1 / 280])  # weights of f(+k h) − f(−k h), k = 1..4
_D2 = np.array([8 / 5, -1 / 5, 8 / 315, -1 / 560])  # weights of f(+k h) + f(−k h)
_D2_0 = -205 / 72
_K = np.arange(1, 5)


def d1(f, t, h):
    """df/dt at the points t (any shape) for f vectorised over its argument's leading axes."""
    t = np.asarray(t, dtype=float)
    plus = [f(t + k * h) for k in _K]
    minus = [f(t - k * h) for k in _K]
    return sum(w * (a - b) for w, a, b in zip(_D1, plus, minus)) / h


def jac_fd(f, z, h):
    """∂f/∂z (m, 3) at the point z (3,) for f mapping a batch (n, 3) to (n, m), by 8th-order
    central differences with step h along each coordinate (h scaled by a2 for z1 is left to
    the caller: the same h is used for all three)."""
    z = np.asarray(z, dtype=float)
    offsets = np.concatenate([_K, -_K]) * h
    cols = []
    for e in np.eye(3):
        vals = f(z + offsets[:, None] * e)
        plus, minus = vals[:4], vals[4:]
        cols.append(np.tensordot(_D1, plus - minus, axes=1) / h)
    return np.stack(cols, axis=-1)


def d2(f, t, h):
    t = np.asarray(t, dtype=float)
    acc = _D2_0 * f(t)
    for w, k in zip(_D2, _K):
        acc = acc + w * (f(t + k * h) + f(t - k * h))
    return acc / h**2


# ------------------------------------------------------------------------------------------
# trajectories: q(t) = q0 + A sin(ω t + φ) per actuator
# ------------------------------------------------------------------------------------------


class Trajectory:
    def __init__(self, q0, A, om, ph):
        self.q0, self.A, self.om, self.ph = (np.asarray(v, dtype=float) for v in (q0, A, om, ph))

    def __call__(self, t):
        t = np.asarray(t, dtype=float)[..., None]
        arg = self.om * t + self.ph
        return (
            self.q0 + self.A * np.sin(arg),
            self.A * self.om * np.cos(arg),
            -self.A * self.om**2 * np.sin(arg),
        )

    def q(self, t):
        return self(t)[0]

    @property
    def step(self):
        """A time step with ω_max h = 0.01: T + V holds harmonics up to a few ω_max, and the
        8th-order stencil's truncation error ~(n ω_max h)⁸ stays below ~1e-11."""
        return 0.01 / float(np.max(self.om))


def paper_simulation(number: int) -> tuple[Trajectory, float]:
    """Eq. 16-18 with Table 1: simulation 1 (k = 2, 5, 5; 5 s) or 2 (k = 10, 25, 35; 1 s)."""
    k, duration = {1: ((2.0, 5.0, 5.0), 5.0), 2: ((10.0, 25.0, 35.0), 1.0)}[number]
    return Trajectory(HOME, (0.1, math.pi / 12, math.pi / 12), k, (0.0, 0.0, 0.0)), duration


# ------------------------------------------------------------------------------------------
# random parameters and states (hypothesis)
# ------------------------------------------------------------------------------------------


@st.composite
def params_st(draw, inertia_scale=(0.0, 3.0)):
    """Random assemblable mechanisms around Table 1 (lengths in m, masses in kg)."""

    def f(lo, hi):
        return draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))

    L = f(0.1, 0.4)
    l = L * f(0.2, 0.8)  # noqa: E741
    a1 = L * f(0.6, 1.5)
    a2 = (L - l + a1 * math.sqrt(0.5)) * f(1.2, 2.2)  # the home pose assembles with margin
    a5 = a2 * f(0.6, 1.5)
    m1, m2, m3, m4, m5, m6 = (f(0.05, 2.0) for _ in range(6))
    lo, hi = inertia_scale
    return Params(
        L=L, l=l, a1=a1, a2=a2, a4=f(0.05, 0.2), a5=a5, a6=f(0.05, 0.2),
        m1=m1, m2=m2, m3=m3, m4=m4, m5=m5, m6=m6, M=f(0.0, 1.0), g=f(1.0, 20.0),
        I_AC=m1 * a1**2 / 12 * f(lo, hi), I_CE=m2 * a2**2 / 12 * f(lo, hi),
        I_par=m5 * a5**2 / 12 * f(lo, hi),
    )  # fmt: skip


def well_conditioned(p: Params, q) -> bool:
    """q (3,) or (N, 3) inside the workspace, on the home branch and away from singularities."""
    q = np.atleast_2d(q)
    try:
        Jx, Jq = ref.jacobians(p, q)
        x = ref.forward_kinematics(p, q)
    except AsymbotError:
        return False
    det = np.linalg.det(Jx) / p.a2**2
    jq = np.stack([Jq[:, 1, 1], Jq[:, 2, 2]], axis=1) / (p.a1 * p.a2)
    s = np.sqrt(np.maximum(p.a5**2 - x[:, 1] ** 2, 0.0)) / p.a5
    return bool(np.all(det > 0.05) and np.all(jq > 0.05) and np.all(s > 0.15))


def state_st(draw, p: Params):
    def f(lo, hi):
        return draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))

    q = np.array([p.a2 * f(-0.35, 0.35), HOME[1] + f(-0.5, 0.5), HOME[2] + f(-0.5, 0.5)])
    assume(well_conditioned(p, q))
    qd = np.array([p.a2 * f(-5, 5), f(-5, 5), f(-5, 5)])
    qdd = np.array([p.a2 * f(-100, 100), f(-100, 100), f(-100, 100)])
    return q, qd, qdd


@st.composite
def mechanism_and_state(draw, params=None):
    p = draw(params_st()) if params is None else params
    return (p, *state_st(draw, p))


def trajectory_st(draw, p: Params, times) -> Trajectory:
    def f(lo, hi):
        return draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))

    q0 = np.array([p.a2 * f(-0.25, 0.25), HOME[1] + f(-0.35, 0.35), HOME[2] + f(-0.35, 0.35)])
    A = np.array([p.a2 * f(0.005, 0.1), f(0.01, 0.2), f(0.01, 0.2)])
    om = np.array([f(1.0, 40.0) for _ in range(3)])
    ph = np.array([f(0.0, 2 * math.pi) for _ in range(3)])
    tr = Trajectory(q0, A, om, ph)
    h = tr.step
    stencil = np.asarray(times)[:, None] + h * np.arange(-4, 5)
    assume(well_conditioned(p, tr.q(stencil).reshape(-1, 3)))
    return tr


TIMES = np.linspace(0.0, 1.0, 17)


@st.composite
def mechanism_and_trajectory(draw, inertia_scale=(0.0, 3.0)):
    p = draw(params_st(inertia_scale))
    return p, trajectory_st(draw, p, TIMES)


# ------------------------------------------------------------------------------------------
# the physical checks, as functions returning a relative error
# ------------------------------------------------------------------------------------------


def energy_balance_error(p, tr, times, model="lumped", tau_fn=None):
    """max |τ·q̇ − d/dt(T + V)| / max Σ|τ_i q̇_i| along the trajectory."""
    if tau_fn is None:

        def tau_fn(q, qd, qdd):
            return ref.inverse_dynamics(p, q, qd, qdd, model=model)

    def energy(t):
        q, qd, _ = tr(t)
        shape = q.shape[:-1]
        q2, qd2 = q.reshape(-1, 3), qd.reshape(-1, 3)
        E = ref.kinetic_energy(p, q2, qd2, model=model) + ref.potential_energy(p, q2)
        return E.reshape(shape)

    q, qd, qdd = tr(times)
    tau = tau_fn(q, qd, qdd)
    power = np.sum(tau * qd, axis=1)
    dE = d1(energy, times, tr.step)
    scale = np.max(np.sum(np.abs(tau * qd), axis=1))
    return float(np.max(np.abs(power - dE)) / scale)


def lagrange_torques(p, tr, times, model="lumped"):
    """τ = d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q from the independent T and V, by finite differences.

    T is exactly quadratic in q̇, so ∂T/∂q̇ by a unit central difference is exact to rounding.
    """
    eye = np.eye(3)

    def T(q, qd):
        sh = q.shape[:-1]
        return ref.kinetic_energy(p, q.reshape(-1, 3), qd.reshape(-1, 3), model=model).reshape(sh)

    def V(q):
        sh = q.shape[:-1]
        return ref.potential_energy(p, q.reshape(-1, 3)).reshape(sh)

    def momentum(t):
        q, qd, _ = tr(t)
        return np.stack([(T(q, qd + e) - T(q, qd - e)) / 2.0 for e in eye], axis=-1)

    q, qd, _ = tr(times)
    dp = d1(momentum, times, tr.step)
    hq = np.array([1e-3 * p.a2, 1e-3, 1e-3])
    dTdq = np.empty_like(q)
    dVdq = np.empty_like(q)
    for i in range(3):
        e = eye[i]
        dTdq[:, i] = d1(lambda s: T(q + s[..., None] * e, np.broadcast_to(qd, q.shape)), np.zeros(len(q)), hq[i])
        dVdq[:, i] = d1(lambda s: V(q + s[..., None] * e), np.zeros(len(q)), hq[i])
    return dp - dTdq + dVdq


def rel_max(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


# ==========================================================================================
# kinematics
# ==========================================================================================


def test_home_pose():
    x = ref.forward_kinematics(P0, HOME)
    c = math.sqrt(0.5)
    x3 = P0.a1 * c + math.sqrt(P0.a2**2 - (P0.L - P0.l + P0.a1 * c) ** 2)
    np.testing.assert_allclose(x, [0.0, 0.0, x3], rtol=0, atol=1e-15)
    assert abs(x[2] - 0.319510) < 1e-6
    np.testing.assert_allclose(ref.inverse_kinematics(P0, x), HOME, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ref.constraint_residuals(P0, HOME, x), 0.0, atol=1e-16)
    # the working mode: the platform hangs below the elbows
    assert x[2] > P0.a1 * c


@SETTINGS
@given(mechanism_and_state())
def test_ik_of_fk_is_identity(case):
    p, q, _, _ = case
    x = ref.forward_kinematics(p, q)
    np.testing.assert_allclose(ref.constraint_residuals(p, q, x), 0.0, atol=1e-14)
    np.testing.assert_allclose(ref.inverse_kinematics(p, x), q, rtol=0, atol=1e-12)


@SETTINGS
@given(st.data())
def test_fk_of_ik_is_identity(data):
    p = data.draw(params_st())
    x_home = ref.forward_kinematics(p, HOME)

    def f(lo, hi):
        return data.draw(st.floats(lo, hi))

    x = x_home + p.a2 * np.array([f(-0.3, 0.3), f(-0.3, 0.3), f(-0.2, 0.2)])
    try:
        q = ref.inverse_kinematics(p, x)
    except WorkspaceError:
        assume(False)
    assume(well_conditioned(p, q))
    np.testing.assert_allclose(ref.forward_kinematics(p, q), x, rtol=0, atol=1e-12)


def test_batch_matches_single_samples_and_input_types():
    rng = np.random.default_rng(1)
    q = HOME + rng.uniform(-0.2, 0.2, (7, 3)) * [0.3, 1, 1]
    qd = rng.normal(size=(7, 3))
    qdd = rng.normal(size=(7, 3)) * 10
    tau = ref.inverse_dynamics(P0, q, qd, qdd, model="distributed")
    assert tau.shape == (7, 3)
    # numpy's kernels may sum in another order for another shape or layout: equal to rounding
    def same(a, b):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * np.max(np.abs(tau)))

    for i in range(7):
        same(ref.inverse_dynamics(P0, q[i], qd[i], qdd[i], model="distributed"), tau[i])
    # lists, Fortran order, non-contiguous views and float32 are accepted
    same(ref.inverse_dynamics(P0, q.tolist(), qd.tolist(), qdd.tolist(), "distributed"), tau)
    same(ref.inverse_dynamics(P0, np.asfortranarray(q), np.asfortranarray(qd), qdd, "distributed"), tau)
    big = np.zeros((7, 6))
    big[:, ::2] = q
    same(ref.inverse_dynamics(P0, big[:, ::2], qd, qdd, "distributed"), tau)
    tau32 = ref.inverse_dynamics(P0, q.astype(np.float32), qd.astype(np.float32), qdd.astype(np.float32))
    assert tau32.dtype == np.float64
    np.testing.assert_allclose(tau32, ref.inverse_dynamics(P0, q, qd, qdd), rtol=1e-5)
    # shapes of every output
    assert ref.forward_kinematics(P0, q).shape == (7, 3)
    assert all(a.shape == (7, 3) for a in ref.forward_kinematics(P0, q, qd, qdd))
    assert all(a.shape == (7, 3, 3) for a in ref.jacobians(P0, q))
    assert ref.mass_matrix(P0, q).shape == (7, 3, 3)
    assert ref.mass_matrix(P0, q[0]).shape == (3, 3)
    assert ref.kinetic_energy(P0, q, qd).shape == (7,)
    assert np.shape(ref.kinetic_energy(P0, q[0], qd[0])) == ()
    assert np.shape(ref.potential_energy(P0, q[0])) == ()
    assert ref.forward_kinematics(P0, np.zeros((0, 3))).shape == (0, 3)


@SETTINGS
@given(mechanism_and_state())
def test_jacobians_match_finite_differences(case):
    """Jx, Jq against eq. 1 differentiated numerically; J_xq = Jx⁻¹Jq against FK.

    Erratum 2: the printed J_q33 (+ on its first term) fails the same comparison.
    """
    p, q, _, _ = case
    x = ref.forward_kinematics(p, q)
    Jx, Jq = ref.jacobians(p, q)
    half = np.diag([1.0, 0.5, 0.5])  # rows 2 and 3 of eq. 2 are eq. 1 differentiated and halved
    h = 1e-3 * p.a2
    dphi_dx = jac_fd(lambda xx: ref.constraint_residuals(p, np.broadcast_to(q, xx.shape), xx), x, h)
    dphi_dq = jac_fd(lambda qq: ref.constraint_residuals(p, qq, np.broadcast_to(x, qq.shape)), q, h)
    np.testing.assert_allclose(half @ dphi_dx, Jx, rtol=1e-9, atol=1e-10 * p.a2)
    np.testing.assert_allclose(-half @ dphi_dq, Jq, rtol=1e-9, atol=1e-10 * p.a2**2)
    # ∂x/∂q from FK
    dx_dq = jac_fd(lambda qq: ref.forward_kinematics(p, qq), q, 1e-3)
    np.testing.assert_allclose(np.linalg.solve(Jx, Jq), dx_dq, rtol=1e-7, atol=1e-9)
    # the printed J_q33 = +(x2 + l − L − a1 cos q3) a1 sin q3 + (x3 − a1 sin q3) a1 cos q3
    w2, w3 = Jx[2, 1], Jx[2, 2]
    jq33_printed = w2 * p.a1 * math.sin(q[2]) + w3 * p.a1 * math.cos(q[2])
    assert abs(jq33_printed - (-half @ dphi_dq)[2, 2]) > 1e-3 * abs(w2 * p.a1 * math.sin(q[2]))


@SETTINGS
@given(mechanism_and_trajectory())
def test_velocities_and_accelerations_match_finite_differences(case):
    p, tr = case
    h = tr.step
    q, qd, qdd = tr(TIMES)
    x, xd, xdd = ref.forward_kinematics(p, q, qd, qdd)

    def fk(t):
        qq = tr.q(t)
        return ref.forward_kinematics(p, qq.reshape(-1, 3)).reshape(qq.shape)

    vscale = np.max(np.abs(xd)) + 1e-3 * p.a2 * float(np.max(tr.om))
    ascale = np.max(np.abs(xdd)) + 1e-3 * p.a2 * float(np.max(tr.om)) ** 2
    np.testing.assert_allclose(d1(fk, TIMES, h), xd, rtol=0, atol=1e-8 * vscale)
    np.testing.assert_allclose(d2(fk, TIMES, 5 * h), xdd, rtol=0, atol=1e-7 * ascale)
    # velocities of (x, ẋ) form, and ẍ linear in q̈ (used by the mass matrix)
    x2, xd2 = ref.forward_kinematics(p, q, qd)
    np.testing.assert_allclose(xd2, xd, rtol=0, atol=1e-13 * np.max(np.abs(xd)))


# ==========================================================================================
# dynamics: energy, Lagrange, statics
# ==========================================================================================


@pytest.mark.parametrize("model", ref.MODELS)
@SETTINGS
@given(case=mechanism_and_trajectory())
def test_energy_balance_random_mechanisms(model, case):
    """τ·q̇ = d/dt(T + V) along smooth trajectories, random parameters and inertias."""
    p, tr = case
    assert energy_balance_error(p, tr, TIMES, model) < 1e-9  # measured ≤ 1.5e-11 over 400 cases


@pytest.mark.parametrize("model", ref.MODELS)
@SETTINGS
@given(case=mechanism_and_trajectory())
def test_lagrange_equations_random_mechanisms(model, case):
    """Each component of τ equals d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q (T, V written independently).

    Stronger than the energy balance, which cannot see an error orthogonal to q̇.
    """
    p, tr = case
    q, qd, qdd = tr(TIMES)
    tau = ref.inverse_dynamics(p, q, qd, qdd, model=model)
    assert rel_max(lagrange_torques(p, tr, TIMES, model), tau) < 1e-9  # measured ≤ 5e-12


@pytest.mark.parametrize("model", ref.MODELS)
@pytest.mark.parametrize("sim", [1, 2])
def test_energy_balance_paper_simulations(model, sim):
    tr, duration = paper_simulation(sim)
    times = np.linspace(0.0, duration, 101)
    assert energy_balance_error(P0, tr, times, model) < 1e-9
    q, qd, qdd = tr(times)
    tau = ref.inverse_dynamics(P0, q, qd, qdd, model=model)
    assert rel_max(lagrange_torques(P0, tr, times, model), tau) < 1e-8


@pytest.mark.parametrize("model", ref.MODELS)
@SETTINGS
@given(case=mechanism_and_state())
def test_static_equilibrium_is_gradient_of_potential(model, case):
    """τ(q, 0, 0) = ∂V/∂q (gravity only, both models)."""
    p, q, _, _ = case
    z = np.zeros(3)
    tau = ref.inverse_dynamics(p, q, z, z, model=model)
    dV = jac_fd(lambda qq: ref.potential_energy(p, qq)[:, None], q, 1e-3)[0]
    np.testing.assert_allclose(tau, dV, rtol=0, atol=1e-8 * np.max(np.abs(dV)))
    np.testing.assert_allclose(ref.bias_forces(p, q, z, model=model), tau, rtol=0, atol=1e-13 * np.max(np.abs(tau)))


@pytest.mark.parametrize("model", ref.MODELS)
@SETTINGS
@given(case=mechanism_and_state())
def test_mass_matrix_properties(model, case):
    """M symmetric positive definite, T = ½ q̇ᵀ M q̇ (T written independently), τ = M q̈ + h."""
    p, q, qd, qdd = case
    M = ref.mass_matrix(p, q, model=model)
    scale = np.max(np.abs(M))
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12 * scale)
    np.linalg.cholesky(M)  # raises unless positive definite
    assert np.all(np.linalg.eigvalsh(M) > 0)
    T = ref.kinetic_energy(p, q, qd, model=model)
    assert abs(T - 0.5 * qd @ M @ qd) <= 1e-12 * (0.5 * np.abs(qd) @ np.abs(M) @ np.abs(qd))
    h = ref.bias_forces(p, q, qd, model=model)
    tau = ref.inverse_dynamics(p, q, qd, qdd, model=model)
    np.testing.assert_allclose(M @ qdd + h, tau, rtol=0, atol=1e-12 * np.max(np.abs(tau)) * 10)


def test_mass_matrix_batch_and_home_values():
    """At home (symmetric pose, x1 = x2 = 0) M is block diagonal: q1 decouples from q2, q3."""
    M = ref.mass_matrix(P0, HOME)
    np.testing.assert_allclose(M[0, 1:], 0.0, atol=1e-15)
    # τ1 of a pure q1 acceleration at home: every body but the elbows and AC, BD moves with q1
    p = P0
    assert M[0, 0] == pytest.approx(p.m2 / 2 + p.m3 + p.M + p.m4 + p.m5 + p.m6, rel=1e-14)
    q = np.stack([HOME, HOME + [0.02, 0.1, -0.1]])
    Mb = ref.mass_matrix(P0, q, model="distributed")
    np.testing.assert_allclose(Mb[1], ref.mass_matrix(P0, q[1], model="distributed"), rtol=0, atol=1e-13 * np.max(Mb))


@SETTINGS
@given(mechanism_and_state())
def test_zero_inertias_make_distributed_equal_lumped(case):
    p, q, qd, qdd = case
    p0 = p.replace(I_AC=0.0, I_CE=0.0, I_par=0.0)
    lumped = ref.inverse_dynamics(p0, q, qd, qdd, model="lumped")
    scale = 1e-13 * np.max(np.abs(lumped))
    np.testing.assert_allclose(ref.inverse_dynamics(p0, q, qd, qdd, model="distributed"), lumped, rtol=0, atol=scale)
    np.testing.assert_allclose(ref.inverse_dynamics(p, q, qd, qdd, model="lumped"), lumped, rtol=0, atol=scale)
    energy = ref.kinetic_energy(p0, q, qd, "lumped")
    assert ref.kinetic_energy(p0, q, qd, "distributed") == pytest.approx(energy, rel=1e-13, abs=1e-300)


@SETTINGS
@given(mechanism_and_state())
def test_each_inertia_enters_linearly(case):
    """τ_distributed − τ_lumped = I_AC·a + I_CE·b + I_par·c with a, b, c independent of p's inertias."""
    p, q, qd, qdd = case
    base = p.replace(I_AC=0.0, I_CE=0.0, I_par=0.0)
    tl = ref.inverse_dynamics(base, q, qd, qdd, "lumped")
    parts = {}
    for name in ("I_AC", "I_CE", "I_par"):
        parts[name] = ref.inverse_dynamics(base.replace(**{name: 1.0}), q, qd, qdd, "distributed") - tl
    expected = tl + sum(getattr(p, n) * parts[n] for n in parts)
    got = ref.inverse_dynamics(p, q, qd, qdd, "distributed")
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.max(np.abs(got)) * 10)
    # AC, BD: exactly I_AC q̈2, I_AC q̈3
    np.testing.assert_allclose(parts["I_AC"], [0.0, qdd[1], qdd[2]], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("v_eps", [0.0, 0.3])
@pytest.mark.parametrize("model", ref.MODELS)
def test_friction_is_additive_and_dissipative(model, v_eps):
    """τ = τ_frictionless + fv q̇ + fc sign(q̇) (or fc tanh(q̇/v_eps)); it enters h, not M,
    and τ·q̇ − d/dt(T + V) = τ_f·q̇ ≥ 0 (dissipated power)."""
    pf = P0.replace(fv1=2.0, fv2=0.3, fv3=0.5, fc1=1.5, fc2=0.2, fc3=0.1, v_eps=v_eps)
    tr, duration = paper_simulation(2)
    times = np.linspace(0.0, duration, 41)
    q, qd, qdd = tr(times)
    tau_f = ref.inverse_dynamics(pf, q, qd, qdd, model) - ref.inverse_dynamics(P0, q, qd, qdd, model)
    coulomb = np.tanh(qd / v_eps) if v_eps > 0 else np.sign(qd)
    expected = np.array([2.0, 0.3, 0.5]) * qd + np.array([1.5, 0.2, 0.1]) * coulomb
    np.testing.assert_allclose(tau_f, expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ref.friction(pf, qd), expected, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(ref.friction(pf, np.zeros(3)), 0.0)
    M = ref.mass_matrix(P0, q, model)
    np.testing.assert_allclose(ref.mass_matrix(pf, q, model), M, rtol=0, atol=1e-13 * np.max(np.abs(M)))
    dissipated = np.sum(expected * qd, axis=1)
    assert np.all(dissipated >= 0)

    def minus_friction(a, b, c):
        return ref.inverse_dynamics(pf, a, b, c, model) - ref.friction(pf, b)

    assert energy_balance_error(pf, tr, times, model, tau_fn=minus_friction) < 1e-9


# ==========================================================================================
# distal bars and the parallelogram (section 3.2)
# ==========================================================================================


def _bar_vectors(p, q):
    """r_CE = E − C and r_DF = F − D straight from the geometry, (..., 3) each."""
    sh = q.shape[:-1]
    q2 = q.reshape(-1, 3)
    x = ref.forward_kinematics(p, q2)
    c2, s2, c3, s3 = np.cos(q2[:, 1]), np.sin(q2[:, 1]), np.cos(q2[:, 2]), np.sin(q2[:, 2])
    z = np.zeros_like(c2)
    C = np.stack([z, -p.L - p.a1 * c2, p.a1 * s2], axis=1)
    D = np.stack([z, p.L + p.a1 * c3, p.a1 * s3], axis=1)
    E = x - [0, p.l, 0]
    F = x + [0, p.l, 0]
    return (E - C).reshape(sh + (3,)), (F - D).reshape(sh + (3,))


@SETTINGS
@given(mechanism_and_trajectory())
def test_distal_bar_omega_matches_rotation_of_bar(case):
    """d r̂/dt = ω × r̂ and ω ⊥ r for both distal bars; ω̇ equals the derivative of ω.

    Also checks that the gyroscopic term ω × (I ω) of eq. 14 vanishes for I = I_CE(1 − r̂r̂ᵀ)
    + I_axial r̂r̂ᵀ, whatever I_axial.
    """
    p, tr = case
    h = tr.step
    q, qd, qdd = tr(TIMES)
    w_ce, w_df, wd_ce, wd_df = ref.distal_bar_angular_velocities(p, q, qd, qdd)
    r_ce, r_df = _bar_vectors(p, q)
    for k, (w, wd, r) in enumerate(((w_ce, wd_ce, r_ce), (w_df, wd_df, r_df))):
        np.testing.assert_allclose(np.linalg.norm(r, axis=1), p.a2, rtol=1e-13)
        rhat_dot = d1(lambda t: _bar_vectors(p, tr.q(t))[k] / p.a2, TIMES, h)
        scale = np.max(np.abs(w)) + 1e-6
        np.testing.assert_allclose(np.cross(w, r / p.a2), rhat_dot, rtol=0, atol=1e-8 * scale)
        np.testing.assert_allclose(np.einsum("ni,ni->n", w, r), 0.0, atol=1e-14 * scale * p.a2)

        def omega(t, k=k):
            qq, qqd, _ = tr(t)
            sh = qq.shape
            return ref.distal_bar_angular_velocities(p, qq.reshape(-1, 3), qqd.reshape(-1, 3))[k].reshape(sh)

        np.testing.assert_allclose(d1(omega, TIMES, h), wd, rtol=0, atol=1e-8 * (np.max(np.abs(wd)) + 1e-6))
        # gyroscopic term
        rh = r / p.a2
        axial = rh * np.einsum("ni,ni->n", rh, w)[:, None]  # the part of ω along the bar
        Iw = p.I_CE * (w - axial) + 0.7 * axial
        np.testing.assert_allclose(np.cross(w, Iw), 0.0, atol=1e-13 * (p.I_CE + 1) * scale**2)


def _eq11_12(p, x, q):
    """J_ωq and J_ωx of eq. 11–12 (bar CE) transcribed as printed, and the DF analogue derived
    in docs/errata.md, (3, 3) each, for one configuration."""
    x1, x2, x3 = x
    a1, L, l, k = p.a1, p.L, p.l, 1.0 / p.a2**2
    c2, s2, c3, s3 = math.cos(q[1]), math.sin(q[1]), math.cos(q[2]), math.sin(q[2])
    Jwq_ce = k * np.array(
        [[0, -(x2 - l + L) * a1 * c2 + x3 * a1 * s2 - a1**2, 0], [0, a1 * x1 * c2, 0], [0, -a1 * x1 * s2, 0]]
    )
    u2, u3 = x2 - l + L + a1 * c2, x3 - a1 * s2
    Jwx_ce = k * np.array([[0, -u3, u2], [u3, 0, -x1], [-u2, x1, 0]])
    # DF (derived): r = F − D = (x1, x2 + l − L − a1 cos q3, x3 − a1 sin q3), ∂D/∂q3 = (0, −a1 s3, a1 c3)
    Jwq_df = k * np.array(
        [[0, 0, -(x2 + l - L) * a1 * c3 - x3 * a1 * s3 + a1**2], [0, 0, a1 * x1 * c3], [0, 0, a1 * x1 * s3]]
    )
    w2, w3 = x2 + l - L - a1 * c3, x3 - a1 * s3
    Jwx_df = k * np.array([[0, -w3, w2], [w3, 0, -x1], [-w2, x1, 0]])
    # "the same strategy" by naive substitution in eq. 11 (q2 → q3, x2 − l + L → x2 + l − L):
    Jwq_df_naive = k * np.array(
        [[0, 0, -(x2 + l - L) * a1 * c3 + x3 * a1 * s3 - a1**2], [0, 0, a1 * x1 * c3], [0, 0, -a1 * x1 * s3]]
    )
    return Jwq_ce, Jwx_ce, Jwq_df, Jwx_df, Jwq_df_naive


@SETTINGS
@given(mechanism_and_state())
def test_eq11_12_and_df_analogue(case):
    """Eq. 13 with eq. 11–12 as printed gives J_ω of bar CE; the DF analogue derived in
    docs/errata.md gives J_ω of DF."""
    p, q, qd, _ = case
    x = ref.forward_kinematics(p, q)
    Jx, Jq = ref.jacobians(p, q)
    Jxq = np.linalg.solve(Jx, Jq)
    Jw_ce, Jw_df = ref.distal_bar_angular_jacobians(p, q)
    Jwq_ce, Jwx_ce, Jwq_df, Jwx_df, naive = _eq11_12(p, x, q)
    scale = np.max(np.abs(Jw_ce)) + np.max(np.abs(Jw_df))
    np.testing.assert_allclose(Jwq_ce + Jwx_ce @ Jxq, Jw_ce, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(Jwq_df + Jwx_df @ Jxq, Jw_df, rtol=0, atol=1e-12 * scale)
    w_ce, w_df = ref.distal_bar_angular_velocities(p, q, qd)
    np.testing.assert_allclose(Jw_ce @ qd, w_ce, rtol=0, atol=1e-12 * scale * np.max(np.abs(qd)))
    np.testing.assert_allclose(Jw_df @ qd, w_df, rtol=0, atol=1e-12 * scale * np.max(np.abs(qd)))


def test_eq9_printed_lacks_one_over_a2_squared():
    """Erratum 7: eq. 9 as printed is r × ṙ, i.e. a2² ω (eq. 11–12 carry the 1/a2²); it fails
    d r̂/dt = ω × r̂ on simulation 2 (a2 = 0.3 m; the two agree only when a2 = 1 m)."""
    tr, duration = paper_simulation(2)
    times = np.linspace(0.0, duration, 41)
    q, qd, _ = tr(times)
    w_ce, w_df = ref.distal_bar_angular_velocities(P0, q, qd)
    for k, w in enumerate((w_ce, w_df)):
        r = _bar_vectors(P0, q)[k]
        rhat_dot = d1(lambda t: _bar_vectors(P0, tr.q(t))[k] / P0.a2, times, tr.step)
        ok = np.max(np.abs(np.cross(w, r / P0.a2) - rhat_dot)) / np.max(np.abs(rhat_dot))
        printed = np.max(np.abs(np.cross(P0.a2**2 * w, r / P0.a2) - rhat_dot)) / np.max(np.abs(rhat_dot))
        assert ok < 1e-9
        assert printed > 0.5


def test_df_analogue_is_not_the_naive_substitution():
    """Eq. 11 for DF is not eq. 11 with q2 → q3 and x2 − l + L → x2 + l − L: the signs of
    x3 a1 sin q3, a1² and a1 x1 sin q3 flip (∂D/∂q3 = (0, −a1 s3, a1 c3) vs ∂C/∂q2 = (0, a1 s2, a1 c2))."""
    q = np.array([0.05, 0.6, 1.0])
    x = ref.forward_kinematics(P0, q)
    Jx, Jq = ref.jacobians(P0, q)
    Jxq = np.linalg.solve(Jx, Jq)
    _, Jw_df = ref.distal_bar_angular_jacobians(P0, q)
    _, _, Jwq_df, Jwx_df, naive = _eq11_12(P0, x, q)
    np.testing.assert_allclose(Jwq_df + Jwx_df @ Jxq, Jw_df, rtol=0, atol=1e-12)
    assert np.max(np.abs(naive + Jwx_df @ Jxq - Jw_df)) > 0.1 * np.max(np.abs(Jw_df))


@SETTINGS
@given(mechanism_and_trajectory())
def test_parallelogram_angle_rates(case):
    """θ_H (x2 = −a5 cos θ_H): θ̇_H = ẋ2/s and θ̈_H = ẍ2/s + x2 ẋ2²/s³ against finite differences,
    and δθ_H = δx2/(a5 sin θ_H) as in section 3.2."""
    p, tr = case
    h = tr.step
    q, qd, qdd = tr(TIMES)
    th, thd, thdd = ref.parallelogram_angle(p, q, qd, qdd)
    x = ref.forward_kinematics(p, q)
    np.testing.assert_allclose(-p.a5 * np.cos(th), x[:, 1], rtol=0, atol=1e-15)

    def theta(t):
        qq = tr.q(t)
        return ref.parallelogram_angle(p, qq.reshape(-1, 3)).reshape(qq.shape[:-1])

    np.testing.assert_allclose(d1(theta, TIMES, h), thd, rtol=0, atol=1e-8 * (np.max(np.abs(thd)) + 1e-6))
    om2 = float(np.max(tr.om)) ** 2
    np.testing.assert_allclose(d2(theta, TIMES, 5 * h), thdd, rtol=0, atol=1e-7 * (np.max(np.abs(thdd)) + 1e-3 * om2))
    xd = ref.forward_kinematics(p, q, qd)[1]
    np.testing.assert_allclose(thd, xd[:, 1] / (p.a5 * np.sin(th)), rtol=1e-12)


# ==========================================================================================
# the appendix (second formulation) and the printed forms of the paper
# ==========================================================================================


@SETTINGS
@given(mechanism_and_state())
def test_appendix_corrected_equals_bodywise(case):
    """The appendix f1–f3 with errata 2–5 fixed equals the body-wise virtual work to round-off."""
    p, q, qd, qdd = case
    tau = ref.inverse_dynamics(p, q, qd, qdd, model="lumped")
    np.testing.assert_allclose(appendix_tau(p, q, qd, qdd), tau, rtol=0, atol=1e-12 * np.max(np.abs(tau)))


def test_literal_appendix_breaks_energy_balance():
    """The appendix as printed violates τ·q̇ = d/dt(T + V) on simulation 2; corrected, it holds."""
    tr, duration = paper_simulation(2)
    times = np.linspace(0.0, duration, 201)
    literal = energy_balance_error(
        P0, tr, times, tau_fn=lambda q, qd, qdd: ref.inverse_dynamics_appendix_literal(P0, q, qd, qdd)
    )
    corrected = energy_balance_error(P0, tr, times, tau_fn=lambda q, qd, qdd: appendix_tau(P0, q, qd, qdd))
    assert corrected < 1e-9
    assert literal > 1e-1  # measured: 2.3 (τ2, τ3 off by up to 122 %, 117 % of their peaks)
    q, qd, qdd = tr(times)
    tau = ref.inverse_dynamics(P0, q, qd, qdd)
    lit = ref.inverse_dynamics_appendix_literal(P0, q, qd, qdd)
    per_component = np.max(np.abs(lit - tau), axis=0) / np.max(np.abs(tau), axis=0)
    assert per_component[0] > 5e-3 and per_component[1] > 0.5 and per_component[2] > 0.5


@pytest.mark.parametrize("fix", sorted(ref.APPENDIX_FIXES))
def test_appendix_each_erratum_is_needed(fix):
    """Undoing any one of errata 2-5 alone breaks Lagrange's equations on simulation 2
    (K1: τ1; f2: τ2; K3: τ2; Jq33: τ3) while the fully corrected appendix satisfies them."""
    tr, duration = paper_simulation(2)
    times = np.linspace(0.0, duration, 101)
    q, qd, qdd = tr(times)
    lagrange = lagrange_torques(P0, tr, times)
    scale = np.max(np.abs(lagrange), axis=0)
    good = appendix_tau(P0, q, qd, qdd)
    assert np.all(np.max(np.abs(good - lagrange), axis=0) / scale < 1e-8)
    bad = appendix_tau(P0, q, qd, qdd, fixes=ref.APPENDIX_FIXES - {fix})
    err = np.max(np.abs(bad - lagrange), axis=0) / scale
    component = {"K1": 0, "f2": 1, "K3": 1, "Jq33": 2}[fix]
    assert err[component] > 5e-3
    fixes = ref.APPENDIX_FIXES - {fix}
    assert energy_balance_error(P0, tr, times, tau_fn=lambda a, b, c: appendix_tau(P0, a, b, c, fixes)) > 1e-3


def test_simulation_1_is_blind_to_errata_4_and_5():
    """On simulation 1 (k2 = k3, q2 = q3) the motion is mirror-symmetric, J_xq32 = J_xq33 and
    K2 = K3: errata 4 and 5 are invisible there, which is why simulation 2 is used above."""
    tr, duration = paper_simulation(1)
    times = np.linspace(0.0, duration, 51)
    q, qd, qdd = tr(times)
    good = appendix_tau(P0, q, qd, qdd)
    for fix in ("f2", "K3"):
        np.testing.assert_allclose(appendix_tau(P0, q, qd, qdd, ref.APPENDIX_FIXES - {fix}), good, atol=1e-12)


def _eq4_printed(p, q, qd, qdd, positions=False, two_m5=False):
    """Eq. 4 body by body, optionally as printed: positions instead of accelerations in the
    inertia terms (erratum 1) and/or 2·m5 in the parallelogram's inertia term with m5 in its
    gravity term (erratum 1b)."""
    q2d, _ = states("q", q)
    pose = configuration_pose(p, q2d, False)
    mo = motion_rates(p, pose, states("qd", qd)[0], states("qdd", qdd)[0])
    g = p.g * np.array([0.0, 0.0, 1.0])
    tau = np.zeros_like(q2d)
    for name, m, pos, J, _, acc in lumped_bodies(p, pose, mo):
        inertia = pos if positions else acc
        m_in = 2 * m if (two_m5 and name == "parallelogram") else m
        tau += np.einsum("nji,nj->ni", J, m_in * inertia - m * g)
    return tau


@pytest.mark.parametrize("variant", ["positions", "two_m5"])
def test_eq4_printed_forms_break_energy_balance(variant):
    """Erratum 1 (positions for accelerations in eq. 4) and 1b (2·m5 inertia vs m5 gravity)."""
    tr, duration = paper_simulation(2)
    times = np.linspace(0.0, duration, 101)
    kw = {variant: True}
    assert energy_balance_error(P0, tr, times, tau_fn=lambda a, b, c: _eq4_printed(P0, a, b, c)) < 1e-9
    assert energy_balance_error(P0, tr, times, tau_fn=lambda a, b, c: _eq4_printed(P0, a, b, c, **kw)) > 1e-3


def test_lumped_and_distributed_close_on_paper_simulations():
    """The paper: the two models differ by < 5 % (here measured against each component's peak)."""
    for sim in (1, 2):
        tr, duration = paper_simulation(sim)
        q, qd, qdd = tr(np.linspace(0.0, duration, 501))
        tl = ref.inverse_dynamics(P0, q, qd, qdd, "lumped")
        td = ref.inverse_dynamics(P0, q, qd, qdd, "distributed")
        rel = np.max(np.abs(td - tl), axis=0) / np.max(np.abs(tl), axis=0)
        assert np.all(rel < 0.1)
        assert np.all(rel > 1e-4)  # the inertias do matter


def test_paper_peak_speed_and_acceleration():
    """The end-effector peaks the paper reports: 0.6 m/s, 3.9 m/s² (sim. 1); 2.9 m/s, 97.5 m/s² (sim. 2)."""
    for sim, (v, a) in {1: (0.6, 3.9), 2: (2.9, 97.5)}.items():
        tr, duration = paper_simulation(sim)
        q, qd, qdd = tr(np.linspace(0.0, duration, 20001))
        _, xd, xdd = ref.forward_kinematics(P0, q, qd, qdd)
        assert np.max(np.linalg.norm(xd, axis=1)) == pytest.approx(v, abs=0.05)
        assert np.max(np.linalg.norm(xdd, axis=1)) == pytest.approx(a, abs=0.05)


# ==========================================================================================
# errors
# ==========================================================================================


def test_fk_outside_workspace_names_the_sample():
    q = np.tile(HOME, (30, 1))
    q[17, 0] = 1.5 * P0.a2  # |q1| > a2: no real solution
    q[23, 0] = 2.0 * P0.a2
    with pytest.raises(WorkspaceError, match=r"^sample 17: ") as info:
        ref.forward_kinematics(P0, q)
    assert info.value.index == 17
    with pytest.raises(WorkspaceError, match=r"^sample 17: "):
        ref.inverse_dynamics(P0, q, np.zeros_like(q), np.zeros_like(q))
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        ref.forward_kinematics(P0, q[17])
    # the two circles too far apart
    with pytest.raises(WorkspaceError):
        ref.forward_kinematics(P0, [0.1, 0.0, 0.0])


def test_first_offending_sample_across_different_checks():
    q = np.tile(HOME, (10, 1))
    q[3] = [0.0, 1e-7, 1e-7]  # det Jx ≈ 0 (the RSS circles are tangent)
    q[5, 0] = 2 * P0.a2  # outside
    with pytest.raises(SingularityError, match=r"^sample 3: .*det Jx"):
        ref.inverse_dynamics(P0, q, np.zeros_like(q), np.zeros_like(q), model="distributed")
    with pytest.raises(WorkspaceError, match=r"^sample 5: "):
        ref.forward_kinematics(P0, q)  # position FK is defined at the singular sample 3
    Jx, _ = ref.jacobians(P0, q[3])  # Jacobians are defined up to and including singularities
    assert abs(np.linalg.det(Jx)) / P0.a2**2 < 1e-6


def test_singularities_and_parallelogram():
    q = np.array([0.0, 1e-7, 1e-7])
    x = ref.forward_kinematics(P0, q)
    assert np.all(np.isfinite(x))
    for fn in (
        lambda: ref.forward_kinematics(P0, q, q, q),
        lambda: ref.inverse_dynamics(P0, q, q, q),
        lambda: ref.mass_matrix(P0, q),
        lambda: ref.bias_forces(P0, q, q),
        lambda: ref.kinetic_energy(P0, q, q),
    ):
        with pytest.raises(SingularityError, match="det Jx"):
            fn()
    q = np.array([0.0, 0.6, 1.0])
    x2 = ref.forward_kinematics(P0, q)[1]
    assert abs(x2) > 0.01
    short = P0.replace(a5=0.5 * abs(x2))
    with pytest.raises(WorkspaceError, match="PPaP"):
        ref.inverse_dynamics(short, q, q, q)
    with pytest.raises(WorkspaceError, match="PPaP"):
        ref.potential_energy(short, q)
    flat = P0.replace(a5=abs(x2) * (1 + 1e-13))
    with pytest.raises(SingularityError, match="parallelogram"):
        ref.inverse_dynamics(flat, q, q, q)


def test_jx_singularity_with_a1_below_a2():
    """Section 2 says det Jx = 0 "will occur only if a1 is larger than a2". With Table 1
    (a1 = 0.2 m < a2 = 0.3 m) it occurs anyway: at q2 = q3 = π/2 the two circles of eq. 1
    are tangent when q1 = √(a2² − (L − l)²) (both distal bars horizontal, Fig. 3b), and at
    q = (0, 0, 0) since a1 = a2 − (L − l) exactly."""
    q1 = math.sqrt(P0.a2**2 - (P0.L - P0.l) ** 2)
    for q in ([q1 * (1 - 1e-13), math.pi / 2, math.pi / 2], [0.0, 1e-7, 1e-7]):
        Jx, _ = ref.jacobians(P0, q)
        assert abs(np.linalg.det(Jx)) / P0.a2**2 < 1e-6
        with pytest.raises(SingularityError):
            ref.inverse_dynamics(P0, q, np.zeros(3), np.zeros(3))
    assert P0.a1 < P0.a2


def test_inverse_kinematics_errors():
    with pytest.raises(WorkspaceError, match="cannot reach"):
        ref.inverse_kinematics(P0, [0.0, 0.0, 2.0])
    xs = np.tile(ref.forward_kinematics(P0, HOME), (4, 1))
    xs[2, 2] = 5.0
    with pytest.raises(WorkspaceError, match=r"^sample 2: "):
        ref.inverse_kinematics(P0, xs)
    # the other assembly mode (mirror image of the home pose across the line of the centres)
    c = math.sqrt(0.5)
    x_other = [0.0, 0.0, P0.a1 * c - (ref.forward_kinematics(P0, HOME)[2] - P0.a1 * c)]
    np.testing.assert_allclose(ref.constraint_residuals(P0, HOME, x_other), 0.0, atol=1e-15)
    with pytest.raises(WorkspaceError, match="assembly mode"):
        ref.inverse_kinematics(P0, x_other)


def test_bad_arguments():
    with pytest.raises(ValueError, match="model"):
        ref.inverse_dynamics(P0, HOME, HOME, HOME, model="fancy")
    for fn in (ref.mass_matrix, ref.kinetic_energy):
        with pytest.raises(ValueError, match="model"):
            fn(P0, HOME, *(() if fn is ref.mass_matrix else (HOME,)), model="fancy")
    with pytest.raises(ValueError, match="model"):
        ref.bias_forces(P0, HOME, HOME, model="fancy")
    with pytest.raises(ValueError, match="not finite"):
        ref.forward_kinematics(P0, [0.0, math.nan, 0.7])
    q = np.tile(HOME, (5, 1))
    qd = np.zeros_like(q)
    qd[4, 1] = math.inf
    with pytest.raises(ValueError, match=r"^sample 4: qd"):
        ref.inverse_dynamics(P0, q, qd, np.zeros_like(qd))
    for bad in (np.zeros(2), np.zeros((3, 3, 1)), np.zeros((4, 2)), 1.0):
        with pytest.raises(ValueError, match="shape"):
            ref.forward_kinematics(P0, bad)
    with pytest.raises(ValueError, match="same shape"):
        ref.inverse_dynamics(P0, q, HOME, HOME)
    with pytest.raises(ValueError):
        ref.forward_kinematics(P0, HOME, qdd=HOME)
    with pytest.raises(TypeError):
        ref.forward_kinematics({"L": 0.2}, HOME)


def test_parameter_error_from_params():
    with pytest.raises(ParameterError):
        Params(L=-0.2)
    with pytest.raises(ParameterError, match="assembled"):
        Params(L=1.0, l=0.1, a1=0.1, a2=0.2)


# ==========================================================================================
# shared vectors
# ==========================================================================================


def test_shared_vectors_reproduce():
    """tests/data/vectors.json (written by tests/data/make_vectors.py) is what the reference
    computes now, each case assembles (eq. 1 residuals), and the file stays small."""
    assert VECTORS.stat().st_size < 200_000
    data = json.loads(VECTORS.read_text())
    assert len(data["cases"]) >= 40
    for case in data["cases"]:
        p = Params(**case["params"])
        assert p.as_dict() == case["params"]
        q, qd, qdd = (np.array(case[k]) for k in ("q", "qd", "qdd"))
        x, xd, xdd = ref.forward_kinematics(p, q, qd, qdd)
        Jx, Jq = ref.jacobians(p, q)
        np.testing.assert_allclose(ref.constraint_residuals(p, q, np.array(case["x"])), 0.0, atol=1e-14)
        for name, value in (("x", x), ("xd", xd), ("xdd", xdd), ("Jx", Jx), ("Jq", Jq)):
            np.testing.assert_allclose(np.array(case[name]), value, rtol=1e-12, atol=1e-13, err_msg=name)
        for model in ref.MODELS:
            tau = ref.inverse_dynamics(p, q, qd, qdd, model=model)
            np.testing.assert_allclose(np.array(case[f"tau_{model}"]), tau, rtol=1e-12, atol=1e-12, err_msg=model)
