"""The compiled core (asymbot_rs) against the pure-numpy reference, and the binding's
handling of shapes, dtypes, memory orders, errors and threads."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any, Literal

import numpy as np
import pytest

import asymbot
import asymbot_rs
from asymbot import reference as ref
from conftest import random_params, random_states

MODELS: tuple[Literal["lumped", "distributed"], ...] = ("lumped", "distributed")


def max_rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest per-sample relative difference: max |a − b| over max |b| of each sample."""
    a2, b2 = np.atleast_2d(a).reshape(len(np.atleast_2d(a)), -1), np.atleast_2d(b).reshape(len(np.atleast_2d(b)), -1)
    scale = np.maximum(np.max(np.abs(b2), axis=1), 1e-300)
    return float(np.max(np.max(np.abs(a2 - b2), axis=1) / scale))


def test_asymbot_mechanism_is_the_rust_class() -> None:
    m = asymbot.Mechanism()
    assert isinstance(m, asymbot_rs.Mechanism)
    assert m.params == asymbot.Params.paper()
    assert m.singular_tol == asymbot_rs.DEFAULT_SINGULAR_TOL
    assert tuple(asymbot_rs.FIELD_NAMES) == asymbot.Params.field_names()


def test_home_pose() -> None:
    m = asymbot.Mechanism(asymbot.Params.paper())
    x = m.forward_kinematics([0.0, np.pi / 4, np.pi / 4])
    np.testing.assert_allclose(x, [0.0, 0.0, 0.319510], atol=5e-7)
    np.testing.assert_allclose(m.inverse_kinematics(x), [0.0, np.pi / 4, np.pi / 4], atol=1e-14)


@pytest.mark.parametrize("seed", range(8))
def test_rust_matches_numpy_on_random_params(seed: int) -> None:
    rng = np.random.default_rng(seed)
    p = asymbot.Params.paper() if seed == 0 else random_params(rng)
    while True:
        q, qd, qdd = random_states(rng, 400)
        ok = np.array([_ok(p, s) for s in q])
        if ok.sum() > 100:
            break
        p = random_params(rng)  # this draw reaches too few of the states: draw again
    q, qd, qdd = q[ok], qd[ok], qdd[ok]
    m = asymbot.Mechanism(p, singular_tol=1e-4)
    x = m.forward_kinematics(q)
    assert max_rel(x, ref.forward_kinematics(p, q)) < 1e-12
    assert max_rel(m.inverse_kinematics(x), ref.inverse_kinematics(p, x)) < 1e-12
    for mine, theirs in zip(m.forward_kinematics(q, qd, qdd), ref.forward_kinematics(p, q, qd, qdd)):
        assert max_rel(mine, theirs) < 1e-12
    for mine, theirs in zip(m.jacobians(q), ref.jacobians(p, q)):
        assert max_rel(mine, theirs) < 1e-12
    for model in MODELS:
        tau = m.inverse_dynamics(q, qd, qdd, model=model)
        assert max_rel(tau, ref.inverse_dynamics(p, q, qd, qdd, model=model)) < 1e-12
        assert max_rel(m.mass_matrix(q, model=model), ref.mass_matrix(p, q, model=model)) < 1e-12
        assert max_rel(m.bias_forces(q, qd, model=model), ref.bias_forces(p, q, qd, model=model)) < 1e-12


def test_constraint_residuals_at_any_q_and_x_match_numpy() -> None:
    """Eq. 1's residuals at any finite (q, x), q outside the workspace too, and zero (to
    round-off) on the mechanism."""
    rng = np.random.default_rng(5)
    m = asymbot.Mechanism()
    q, x = rng.uniform(-3, 3, (200, 3)), rng.uniform(-1, 1, (200, 3))
    assert max_rel(m.constraint_residuals(q, x), ref.constraint_residuals(m.params, q, x)) < 1e-12
    np.testing.assert_array_equal(m.constraint_residuals(q[7], x[7]), m.constraint_residuals(q, x)[7])
    q, _, _ = random_states(rng, 100)
    on = np.array([_ok(m.params, s) for s in q])
    assert on.sum() > 20
    assert np.max(np.abs(m.constraint_residuals(q[on], m.forward_kinematics(q[on])))) < 1e-15
    with pytest.raises(asymbot_rs.AsymbotError, match="x"):
        m.constraint_residuals(q[0], [0.0, np.nan, 0.0])


def _ok(p, q) -> bool:
    try:
        asymbot.Mechanism(p, singular_tol=1e-4).inverse_dynamics(q, [0, 0, 0], [0, 0, 0])
        return True
    except ValueError:
        return False


def test_scalar_equals_batched_row() -> None:
    m = asymbot.Mechanism()
    rng = np.random.default_rng(1)
    q, qd, qdd = random_states(rng, 5)
    batch = m.inverse_dynamics(q, qd, qdd, model="distributed")
    for k in range(5):
        single = m.inverse_dynamics(q[k], qd[k], qdd[k], model="distributed")
        assert single.shape == (3,)
        np.testing.assert_array_equal(single, batch[k])


def test_large_batch_uses_the_parallel_path_and_agrees() -> None:
    m = asymbot.Mechanism()
    rng = np.random.default_rng(2)
    q, qd, qdd = random_states(rng, 20_000)
    tau = m.inverse_dynamics(q, qd, qdd)
    assert max_rel(tau, ref.inverse_dynamics(m.params, q, qd, qdd)) < 1e-12


def _column_strided(a: np.ndarray) -> np.ndarray:
    big = np.zeros((a.shape[0], 2 * a.shape[1]))
    big[:, ::2] = a
    return big[:, ::2]


@pytest.mark.parametrize(
    "convert",
    [
        lambda a: a.tolist(),
        lambda a: a.astype(np.float32),
        lambda a: np.asfortranarray(a),
        lambda a: np.repeat(a, 2, axis=0)[::2],
        lambda a: _column_strided(a),
        lambda a: np.ascontiguousarray(a[::-1])[::-1],
    ],
    ids=["list", "float32", "fortran", "row-strided", "column-strided", "negative-strides"],
)
def test_any_layout_and_dtype_gives_the_same_answer(convert) -> None:
    m = asymbot.Mechanism()
    q = np.array([[0.01, 0.7, 0.9], [-0.02, 0.8, 0.75], [0.03, 0.9, 0.6]])
    want = m.forward_kinematics(q)
    qc = convert(q)
    got = m.forward_kinematics(qc)
    tol = 1e-6 if getattr(qc, "dtype", None) == np.float32 else 0
    np.testing.assert_allclose(got, m.forward_kinematics(np.asarray(qc, dtype=float)), atol=0)
    np.testing.assert_allclose(got, want, atol=tol)


@pytest.mark.parametrize(
    "convert",
    [
        lambda a: a.tolist(),
        lambda a: a.astype(">f8"),
        lambda a: np.repeat(a, 2)[::2],
        lambda a: np.ascontiguousarray(a[::-1])[::-1],
        lambda a: np.frombuffer(b"x" + a.tobytes(), offset=1),
        lambda a: np.frombuffer(a.tobytes()),
        lambda a: a.astype(np.float32).astype(float),
    ],
    ids=["list", "big-endian", "strided", "negative-stride", "misaligned", "read-only", "from-float32"],
)
def test_any_layout_of_one_sample_gives_the_same_answer(convert) -> None:
    """A float64 (3,) array takes the scalar calls' fast path, whatever its memory layout."""
    m = asymbot.Mechanism()
    q, qd, qdd = np.array([0.01, 0.7, 0.9]), np.array([0.3, -1.0, 2.0]), np.array([4.0, 5.0, -6.0])
    args = [convert(v) for v in (q, qd, qdd)]
    as_lists = [np.asarray(a, dtype=float).tolist() for a in args]
    np.testing.assert_array_equal(m.inverse_dynamics(*args), m.inverse_dynamics(*as_lists))
    x = m.forward_kinematics(args[0])
    np.testing.assert_array_equal(x, m.forward_kinematics(as_lists[0]))
    assert x.flags.c_contiguous and x.flags.writeable and x.dtype == np.float64


def test_integer_input_is_converted() -> None:
    m = asymbot.Mechanism()
    np.testing.assert_array_equal(m.inverse_dynamics([0, 1, 1], [0, 0, 0], [0, 0, 0]),
                                  m.inverse_dynamics([0.0, 1.0, 1.0], [0.0] * 3, [0.0] * 3))


def test_lists_and_tuples_of_numbers_are_read_as_numpy_reads_them() -> None:
    """Lists and tuples of 3 Python floats or ints take the scalar calls' fast path; anything
    else in them (bools, numpy scalars, complex, huge ints) the general conversion,
    with numpy's answer."""
    m = asymbot.Mechanism()
    want = m.inverse_dynamics(np.array([0.01, 0.7, 1.0]), np.zeros(3), np.array([1.0, 0.0, 0.0]))
    qs: list[Any] = [[0.01, 0.7, 1.0], (0.01, 0.7, 1), [np.float64(0.01), 0.7, np.int64(1)], np.array([0.01, 0.7, 1.0])]
    qdds: list[Any] = [[1, 0, 0], (1.0, 0.0, 0.0), [True, False, False], [np.float32(1.0), 0, 0]]
    for q in qs:
        for qdd in qdds:
            np.testing.assert_array_equal(m.inverse_dynamics(q, [0, 0, 0], qdd), want)
    x = m.forward_kinematics((0.0, 1, 1.0))
    assert x.shape == (3,) and x.dtype == np.float64
    np.testing.assert_array_equal(x, m.forward_kinematics(np.array([0.0, 1.0, 1.0])))
    with pytest.raises(TypeError, match="complex"):
        m.forward_kinematics([0.0, 1.0, 1j])
    # beyond float64's range an int is what numpy makes of it: refused, never read as inf
    with pytest.raises((TypeError, ValueError, OverflowError)):
        m.forward_kinematics([0, 1, 10**400])
    with pytest.raises(ValueError, match="shape"):
        m.forward_kinematics([0.0, 1.0])


def test_empty_batch_gives_empty_result() -> None:
    m = asymbot.Mechanism()
    e = np.zeros((0, 3))
    assert m.inverse_dynamics(e, e, e).shape == (0, 3)
    assert m.forward_kinematics(e).shape == (0, 3)
    jx, jq = m.jacobians(e)
    assert jx.shape == (0, 3, 3) and jq.shape == (0, 3, 3)


@pytest.mark.parametrize("shape", [(2,), (4,), (2, 2), (2, 3, 3), (), (3, 1)])
def test_wrong_shapes_raise_value_error(shape) -> None:
    m = asymbot.Mechanism()
    with pytest.raises(ValueError, match="shape"):
        m.forward_kinematics(np.zeros(shape))


def test_mismatched_batches_raise() -> None:
    m = asymbot.Mechanism()
    with pytest.raises(ValueError, match="do not match"):
        m.inverse_dynamics(np.zeros((4, 3)) + [0, 0.8, 0.8], np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="do not match"):
        m.inverse_dynamics(np.zeros((1, 3)) + [0, 0.8, 0.8], np.zeros(3), np.zeros(3))


def test_unknown_model_raises() -> None:
    with pytest.raises(ValueError, match="lumped"):
        asymbot.Mechanism().inverse_dynamics([0, 0.8, 0.8], [0, 0, 0], [0, 0, 0], model="fancy")  # type: ignore[call-overload]


def test_batch_error_names_the_first_bad_sample() -> None:
    m = asymbot.Mechanism()
    q = np.tile([0.0, 0.8, 0.8], (10_000, 1))
    q[7321] = [0.5, 0.0, 0.0]  # |q1| > a2: outside the workspace
    q[9000] = [np.nan, 0.8, 0.8]
    with pytest.raises(asymbot.WorkspaceError, match="sample 7321") as info:
        m.forward_kinematics(q)
    assert info.value.index == 7321
    q[7321] = [0.0, 0.8, 0.8]
    with pytest.raises(ValueError, match="sample 9000: q\\[0\\] = NaN"):
        m.forward_kinematics(q)


def test_singular_configuration_raises_with_threshold() -> None:
    # Table 1 has a1 + L - l = a2: at q = (0, 0, 0) both distal bars are collinear
    # (det Jx = 0). Approaching it along q2 = q3 = eps, det Jx -> 0.
    q = [0.0, 1e-4, 1e-4]
    jx, _ = asymbot.Mechanism().jacobians(q)  # the Jacobians themselves are defined there
    rel = abs(np.linalg.det(jx)) / 0.3**2
    assert 0 < rel < 1e-3
    with pytest.raises(asymbot.SingularityError, match="det Jx"):
        asymbot.Mechanism(singular_tol=1e-3).inverse_dynamics(q, [0, 0, 0], [0, 0, 0])
    tau = asymbot.Mechanism(singular_tol=rel / 2).inverse_dynamics(q, [0, 0, 0], [0, 0, 0])
    assert np.all(np.isfinite(tau))


def test_invalid_params_raise_parameter_error() -> None:
    with pytest.raises(asymbot.ParameterError):
        asymbot.Mechanism({"a2": -1.0})
    with pytest.raises(asymbot.ParameterError):
        asymbot.Mechanism({"bogus": 1.0})
    with pytest.raises(ValueError):
        asymbot.Mechanism(singular_tol=-1.0)


def test_concurrent_calls_match_serial() -> None:
    m = asymbot.Mechanism()
    rng = np.random.default_rng(3)
    batches = [random_states(rng, 5000) for _ in range(8)]
    def run(b: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
        return m.inverse_dynamics(b[0], b[1], b[2], model="distributed")

    serial = [run(b) for b in batches]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(run, batches))
    for s, t in zip(serial, threaded):
        np.testing.assert_array_equal(s, t)


def test_simulate_holds_the_static_pose_and_matches_computed_torque() -> None:
    m = asymbot.Mechanism()
    q0 = np.array([0.0, np.pi / 4, np.pi / 4])
    hold = m.inverse_dynamics(q0, np.zeros(3), np.zeros(3))
    q, qd, res = m.simulate(q0, np.zeros(3), np.tile(hold, (500, 1)), 1e-3)
    assert q.shape == (501, 3) and qd.shape == (501, 3) and res.shape == (501,)
    np.testing.assert_allclose(q, np.tile(q0, (501, 1)), atol=1e-12)
    assert np.max(res) < 1e-14
    ctrl = asymbot_rs.ComputedTorque(m, "lumped", kp=100.0, kd=[20.0, 20.0, 20.0])
    assert ctrl.kp == [100.0] * 3
    np.testing.assert_allclose(ctrl.step(q0, np.zeros(3), q0, np.zeros(3), np.zeros(3)), hold, rtol=1e-15)


# -- the masked mode -------------------------------------------------------------------------------


def test_masked_batches_give_nan_rows_an_ok_mask_and_codes() -> None:
    m = asymbot.Mechanism()
    codes = {name: code for code, name in asymbot_rs.ERROR_CODES.items()}
    q = np.array([[0.0, 0.8, 0.8], [0.29, 0.0, 0.0], [np.nan, 0.8, 0.8], [0.0, 0.7, 0.9], [0.0, 2e-7, 2e-7]])
    z = np.zeros_like(q)
    tau, ok, code = m.inverse_dynamics(q, z, z, errors="mask")
    np.testing.assert_array_equal(ok, [True, False, False, True, False])
    assert ok.dtype == bool and code.dtype == np.uint8
    assert [asymbot_rs.ERROR_CODES[c] for c in code] == ["ok", "out_of_reach", "non_finite_input", "ok", "singular_jx"]
    assert np.isnan(tau[~ok]).all() and np.isfinite(tau[ok]).all()
    np.testing.assert_array_equal(tau[ok], m.inverse_dynamics(q[ok], z[ok], z[ok]))
    # each sample on its own raises what the mask reports
    for i in np.flatnonzero(~ok):
        with pytest.raises(ValueError):
            m.inverse_dynamics(q[i], z[i], z[i])
    # multi-output calls return their usual tuple first
    (jx, jq), ok2, code2 = m.jacobians(q, errors="mask")
    assert jx.shape == (5, 3, 3) and np.asarray(ok2).tolist() == [True, False, False, True, True]
    assert code2[1] == codes["out_of_reach"]
    x, ok3, code3 = m.inverse_kinematics([[0.0, 0.0, -0.05], [0.0, 0.0, 0.32]], errors="mask")
    assert list(code3) == [codes["other_assembly_mode"], 0] and np.isnan(x[0]).all()
    # a single sample: 0-d ok and code
    _, ok1, code1 = m.forward_kinematics([0.29, 0.0, 0.0], errors="mask")
    assert not ok1 and code1.shape == () and int(code1) == codes["out_of_reach"]
    with pytest.raises(ValueError, match="errors must be"):
        m.forward_kinematics(q, errors="ignore")  # type: ignore[call-overload]


def test_the_error_codes_are_the_documented_ones() -> None:
    assert asymbot_rs.ERROR_CODES == {
        0: "ok", 1: "non_finite_input", 2: "non_finite_result", 3: "out_of_reach", 4: "parallelogram_out_of_reach",
        5: "other_assembly_mode", 6: "singular_jx", 7: "singular_parallelogram", 8: "coincident_circles",
        9: "mass_matrix_not_positive_definite", 10: "invalid_parameter", 11: "singular_jq",
        # the kinds only a C caller meets (the statuses of the C API)
        12: "null_pointer", 13: "unknown_model", 14: "unknown_parameter", 15: "file_error", 16: "invalid_buffer",
        17: "internal_error",
    }
