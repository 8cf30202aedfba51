"""The exact derivatives of the core (inverse_dynamics_derivatives, forward_dynamics_derivatives,
kinematics_derivatives) against

- central finite differences (fourth order) of the core's own inverse_dynamics, forward_dynamics and
  forward_kinematics (relative agreement <= 1e-7), and
- complex-step derivatives of the numpy reference (<= 1e-12): a second formulation of the
  model (body by body, asymbot.reference) differentiated by a second exact method,

on random parameters with friction and random states, both models; batched results equal the
scalar ones exactly. The bad-input behaviour (the same errors as inverse_dynamics) is covered
by tests/test_errors_*.py, which run every engine function of tests/bad_input.py.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import asymbot
from asymbot.reference.dynamics import tau_virtual_work
from asymbot.reference.kinematics import configuration_pose, motion_rates

MODELS = ("lumped", "distributed")
H_CS = 1e-30  # complex step
FD_TOL, EXACT_TOL = 1e-7, 1e-12


def random_params(rng: np.random.Generator, sign_law: bool = False) -> asymbot.Params:
    """Table 1 with lengths within ±10 %, masses and inertias ×0.3…2, a load, and friction
    (the smooth tanh law, or the exact sign law)."""
    base = asymbot.Params()
    values = {}
    for name in ("L", "l", "a1", "a2", "a5"):
        values[name] = getattr(base, name) * rng.uniform(0.9, 1.1)
    for name in ("m1", "m2", "m3", "m4", "m5", "m6", "I_AC", "I_CE", "I_par"):
        values[name] = getattr(base, name) * rng.uniform(0.3, 2.0)
    values.update(M=rng.uniform(0.0, 0.5), fv1=rng.uniform(0, 2), fv2=rng.uniform(0, 0.5), fv3=rng.uniform(0, 0.5),
                  fc1=rng.uniform(0, 3), fc2=rng.uniform(0, 1), fc3=rng.uniform(0, 1),
                  v_eps=0.0 if sign_law else rng.uniform(0.05, 0.5))
    return asymbot.Params(**values)


def random_states(rng: np.random.Generator, m: asymbot.Mechanism, n: int) -> tuple[np.ndarray, ...]:
    """n states (q, qd, qdd, tau) inside the workspace and away from its singularities: nearer
    (det Jx / a2² = 0.06) the two formulations' τ themselves differ by 7e-13, and their
    derivatives by 1.2e-12, the conditioning of the kinematics."""
    q = np.empty((0, 3))
    while len(q) < n:
        cand = np.column_stack([rng.uniform(-0.08, 0.08, 4 * n), rng.uniform(0.3, 1.3, (4 * n, 2))])
        margins, ok, _ = m.margins(cand, errors="mask")
        keep = ok & (margins[:, 0] > 0.1) & (margins[:, 3] > 0.2)
        q = np.vstack([q, cand[keep]])
    q = q[:n]
    qd, qdd, tau = rng.uniform(-3, 3, (n, 3)), rng.uniform(-30, 30, (n, 3)), rng.uniform(-5, 5, (n, 3))
    return q, qd, qdd, tau


# ---------------------------------------------------------------------------------------------
# the reference on complex arrays (its internals, without the public functions' float casts)
# ---------------------------------------------------------------------------------------------


def ref_tau(p: asymbot.Params, model: str, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    pose = configuration_pose(p, q, False)
    return tau_virtual_work(p, pose, motion_rates(p, pose, qd, qdd), model)


def ref_qdd(p: asymbot.Params, model: str, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """q̈ = M⁻¹(τ − h), M column by column from τ(q, 0, e_j) without gravity."""
    pose = configuration_pose(p, q, False)
    z, p0 = np.zeros_like(q), p.replace(g=0.0)
    unit = [np.broadcast_to(e, q.shape).astype(q.dtype) for e in np.eye(3)]
    mm = np.stack([tau_virtual_work(p0, pose, motion_rates(p0, pose, z, e), model) for e in unit], axis=-1)
    h = tau_virtual_work(p, pose, motion_rates(p, pose, qd, z), model)
    return np.linalg.solve(mm, (tau - h)[..., None])[..., 0]


def ref_motion(p: asymbot.Params, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """(x, ẋ, ẍ) side by side, (N, 9)."""
    pose = configuration_pose(p, q, False)
    mo = motion_rates(p, pose, qd, qdd)
    return np.hstack([pose.x, mo.xd, mo.xdd])


def complex_step(f: Callable[..., np.ndarray], args: tuple[np.ndarray, ...], k: int) -> np.ndarray:
    """∂f/∂args[k] for f of (N, 3) arrays: (N, len(f), 3), exact to round-off."""
    cols = []
    for j in range(3):
        a = [np.array(x, dtype=complex) for x in args]
        a[k][:, j] += 1j * H_CS
        cols.append(f(*a).imag / H_CS)
    return np.stack(cols, axis=-1)


#: central-difference steps of q, q̇ and the third input (q̈ or τ, in which the outputs are linear)
STEPS = (1e-5, 1e-4, 1e-2)


def central(f: Callable[..., np.ndarray], args: tuple[np.ndarray, ...], k: int) -> np.ndarray:
    """∂f/∂args[k] by fourth-order central differences of step h = STEPS[k],
    (8 (f(x + h) − f(x − h)) − (f(x + 2h) − f(x − 2h))) / 12h: near the singularity margins the
    second-order ones' h² truncation error and 1/h round-off leave no step that agrees to 1e-7
    for every sample."""
    h = STEPS[k]
    cols = []
    for j in range(3):
        def at(step: float, j: int = j) -> np.ndarray:
            a = [x.copy() for x in args]
            a[k][:, j] += step
            return f(*a)
        cols.append((8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h))
    return np.stack(cols, axis=-1)


def worst(a: np.ndarray, b: np.ndarray) -> float:
    """The largest relative difference of two batches of matrices, sample by sample (Frobenius)."""
    a, b = a.reshape(len(a), -1), b.reshape(len(b), -1)
    return float(np.max(np.linalg.norm(a - b, axis=1) / np.linalg.norm(b, axis=1)))


#: the derivatives of each dynamics: (the core's derivatives, the core's function, the
#: reference's, which of random_states is its third input: qdd or tau)
DYNAMICS = {
    "inverse": ("inverse_dynamics_derivatives", "inverse_dynamics", ref_tau, 2),
    "forward": ("forward_dynamics_derivatives", "forward_dynamics", ref_qdd, 3),
}
CASES = [pytest.param(which, seed, model, id=f"{which}-seed{seed}-{model}")
         for which in DYNAMICS for seed in range(3) for model in MODELS]


@pytest.mark.parametrize("which,seed,model", CASES)
def test_dynamics_derivatives(which: str, seed: int, model: str) -> None:
    derivatives, value, reference, third = DYNAMICS[which]
    rng = np.random.default_rng(seed)
    p = random_params(rng)
    m = asymbot.Mechanism(p)
    states = random_states(rng, m, 30)
    args = (states[0], states[1], states[third])
    exact = getattr(m, derivatives)(*args, model=model)
    for k, d in enumerate(exact):
        fd = central(lambda *a: getattr(m, value)(*a, model=model), args, k)
        cs = complex_step(lambda *a: reference(p, model, *a), args, k)
        assert worst(d, fd) < FD_TOL, f"input {k}"
        assert worst(d, cs) < EXACT_TOL, f"input {k}"
    mm = m.mass_matrix(args[0], model=model)
    if which == "inverse":  # τ is linear in q̈: its derivative is M(q), the same computation
        np.testing.assert_array_equal(exact[2], mm)
    else:
        np.testing.assert_allclose(exact[2] @ mm, np.broadcast_to(np.eye(3), mm.shape), atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_kinematics_derivatives(seed: int) -> None:
    rng = np.random.default_rng(20 + seed)
    p = random_params(rng)
    m = asymbot.Mechanism(p)
    q, qd, qdd, _ = random_states(rng, m, 30)
    exact = m.kinematics_derivatives(q, qd, qdd)
    args = (q, qd, qdd)
    # (output, input) of each of the six
    which = [(0, 0), (1, 0), (1, 1), (2, 0), (2, 1), (2, 2)]
    for d, (out, k) in zip(exact, which, strict=True):
        fd = central(lambda *a: np.hstack(m.forward_kinematics(*a))[:, 3 * out:3 * out + 3], args, k)
        cs = complex_step(lambda *a: ref_motion(p, *a)[:, 3 * out:3 * out + 3], args, k)
        assert worst(d, fd) < FD_TOL, f"d(out {out})/d(in {k})"
        assert worst(d, cs) < EXACT_TOL, f"d(out {out})/d(in {k})"
    jac = m.task_jacobian(q)
    for d in (exact[0], exact[2], exact[5]):
        np.testing.assert_allclose(d, jac, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(exact[4], 2 * exact[1])  # ∂ẍ/∂q̇ = 2 J̇ = 2 ∂ẋ/∂q


def test_sign_law_friction() -> None:
    """The exact Coulomb law: away from q̇_i = 0 the derivative is the viscous one (central
    differences agree); at q̇_i = 0, where it is undefined, zero Coulomb part, no NaN."""
    rng = np.random.default_rng(30)
    p = random_params(rng, sign_law=True)
    m = asymbot.Mechanism(p)
    q, qd, qdd, _ = random_states(rng, m, 30)
    qd = np.where(np.abs(qd) < 0.1, 0.1, qd)  # away from 0 by more than the step
    for model in MODELS:
        _, dqd, _ = m.inverse_dynamics_derivatives(q, qd, qdd, model=model)
        fd = central(lambda *a: m.inverse_dynamics(*a, model=model), (q, qd, qdd), 1)
        assert worst(dqd, fd) < FD_TOL
        cs = complex_step(lambda *a: ref_tau(p, model, *a), (q, qd, qdd), 1)
        assert worst(dqd, cs) < EXACT_TOL
        # at rest the Coulomb part contributes nothing: the same as with fc = 0
        at_rest = m.inverse_dynamics_derivatives(q, np.zeros_like(qd), qdd, model=model)[1]
        no_coulomb = asymbot.Mechanism(p.replace(fc1=0.0, fc2=0.0, fc3=0.0))
        assert np.isfinite(at_rest).all()
        np.testing.assert_array_equal(
            at_rest, no_coulomb.inverse_dynamics_derivatives(q, np.zeros_like(qd), qdd, model=model)[1])


@pytest.mark.parametrize("name", ["inverse_dynamics_derivatives", "forward_dynamics_derivatives",
                                  "kinematics_derivatives"])
def test_batched_equals_scalar(name: str) -> None:
    rng = np.random.default_rng(40)
    m = asymbot.Mechanism(random_params(rng))
    q, qd, qdd, _ = random_states(rng, m, 11)  # not a multiple of four: lanes and the scalar path
    batch = getattr(m, name)(q, qd, qdd)
    for i in range(len(q)):
        for b, s in zip(batch, getattr(m, name)(q[i], qd[i], qdd[i]), strict=True):
            np.testing.assert_array_equal(b[i], s)
