"""Task-space helpers of the core from Python: the task Jacobian, joint rates and
accelerations, gravity forces and (M, h): batched equals scalar, and the identities that tie
them to the forward maps and the inverse dynamics, on random parameters and states."""

from __future__ import annotations

import numpy as np
import pytest

import asymbot
import asymbot_rs
from conftest import random_params, random_states


@pytest.fixture
def case(rng):
    mech = asymbot.Mechanism(random_params(rng), singular_tol=1e-3)
    q, qd, qdd = random_states(rng, 64)
    return mech, q, qd, qdd


def _scalar(fn, *arrays):
    rows = [fn(*(a[i] for a in arrays)) for i in range(arrays[0].shape[0])]
    if isinstance(rows[0], tuple):
        return tuple(np.stack(parts) for parts in zip(*rows))
    return np.stack(rows)


@pytest.mark.parametrize("model", ["lumped", "distributed"])
def test_batched_equals_scalar(case, model: str) -> None:
    mech, q, qd, qdd = case
    x, xd, xdd = mech.forward_kinematics(q, qd, qdd)
    for fn, args in (
        (mech.task_jacobian, (q,)),
        (mech.joint_rates, (q, xd)),
        (mech.joint_accelerations, (q, qd, xdd)),
        (lambda *a: mech.gravity_forces(*a, model), (q,)),
        (lambda *a: mech.dynamics_terms(*a, model), (q, qd)),
    ):
        batched, scalar = fn(*args), _scalar(fn, *args)
        for b, s in zip(*((batched, scalar) if isinstance(batched, tuple) else ((batched,), (scalar,)))):
            np.testing.assert_array_equal(b, s)


@pytest.mark.parametrize("model", ["lumped", "distributed"])
def test_identities(case, model: str) -> None:
    mech, q, qd, qdd = case
    x, xd, xdd = mech.forward_kinematics(q, qd, qdd)
    J = mech.task_jacobian(q)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, qd), xd, rtol=1e-12, atol=1e-12)  # J q̇ = ẋ
    np.testing.assert_allclose(mech.joint_rates(q, np.einsum("nij,nj->ni", J, qd)), qd, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(mech.joint_accelerations(q, qd, xdd), qdd, rtol=1e-8, atol=1e-8)
    Jx, Jq = mech.jacobians(q)
    np.testing.assert_allclose(J, np.linalg.solve(Jx, Jq), rtol=1e-10, atol=1e-12)  # J = Jx⁻¹ Jq
    M, h = mech.dynamics_terms(q, qd, model)
    tau = mech.inverse_dynamics(q, qd, qdd, model)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", M, qdd) + h, tau, rtol=1e-10, atol=1e-10)  # M q̈ + h = τ
    np.testing.assert_array_equal(M, mech.mass_matrix(q, model))
    np.testing.assert_array_equal(h, mech.bias_forces(q, qd, model))
    z = np.zeros_like(q)
    # G = τ(q, 0, 0)
    np.testing.assert_array_equal(mech.gravity_forces(q, model), mech.inverse_dynamics(q, z, z, model))


def test_task_jacobian_is_the_derivative_of_the_forward_kinematics(case) -> None:
    mech, q, _, _ = case
    J = mech.task_jacobian(q)
    h = 1e-6
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        col = (mech.forward_kinematics(q + dq) - mech.forward_kinematics(q - dq)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], col, rtol=1e-6, atol=1e-7)


def test_task_space_maps_refuse_instead_of_returning_nan() -> None:
    mech = asymbot.Mechanism()
    home = np.array([0.0, np.pi / 4, np.pi / 4])
    nan = np.array([0.0, np.nan, 0.0])
    for call in (lambda: mech.bias_forces(home, nan), lambda: mech.joint_rates(home, nan),
                 lambda: mech.joint_accelerations(home, nan, np.zeros(3)), lambda: mech.dynamics_terms(home, nan)):
        with pytest.raises(asymbot.AsymbotError, match=r"\[1\] = NaN is not finite"):
            call()
    # the left arm nearly stretched (|J_q22|/(a1 a2) = 0.014): joint rates are refused there,
    # while the forward maps and the dynamics are not
    near = asymbot.Mechanism(singular_tol=0.05)
    q = np.array([[0.0, np.pi / 4, np.pi / 4], [0.0, -1.3, 0.9]])
    (_, ok, code) = near.joint_rates(q, np.zeros((2, 3)), errors="mask")
    assert ok.tolist() == [True, False] and asymbot_rs.ERROR_CODES[int(code[1])] == "singular_jq"
    with pytest.raises(asymbot.SingularityError, match=r"^sample 1: q = \(0, -1\.3, 0\.9\): .*J_q22"):
        near.joint_rates(q, np.zeros((2, 3)))
    near.inverse_dynamics(q, np.zeros((2, 3)), np.zeros((2, 3)))
