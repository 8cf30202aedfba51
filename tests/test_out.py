"""``out=`` of the batched calls: results written into the caller's arrays, the same bits as
new arrays, and clear errors for arrays that cannot take them."""

from __future__ import annotations

import inspect
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import asymbot
import asymbot_rs

M = asymbot_rs.Mechanism()
RNG = np.random.default_rng(11)
N = 70  # above the length from which the GIL is released
Q = np.column_stack([RNG.uniform(-0.1, 0.1, N), RNG.uniform(0.5, 1.1, N), RNG.uniform(0.5, 1.1, N)])
QD, QDD = RNG.uniform(-2, 2, (N, 3)), RNG.uniform(-20, 20, (N, 3))
X, XD, XDD = M.forward_kinematics(Q, QD, QDD)
TAU = M.inverse_dynamics(Q, QD, QDD)

#: every batched call with its arguments (batches of N), by name
CALLS: dict[str, tuple[str, tuple[np.ndarray, ...], dict[str, Any]]] = {
    "fk": ("forward_kinematics", (Q,), {}),
    "fk_motion": ("forward_kinematics", (Q, QD, QDD), {}),
    "ik": ("inverse_kinematics", (X,), {}),
    "branches": ("branches", (Q,), {}),
    "branches_at": ("branches", (Q, X), {}),
    "jacobians": ("jacobians", (Q,), {}),
    "margins": ("margins", (Q,), {}),
    "margins_at": ("margins", (Q, X), {}),
    "constraint_residuals": ("constraint_residuals", (Q, X), {}),
    "task_jacobian": ("task_jacobian", (Q,), {}),
    "joint_rates": ("joint_rates", (Q, XD), {}),
    "joint_accelerations": ("joint_accelerations", (Q, QD, XDD), {}),
    "dynamics_terms": ("dynamics_terms", (Q, QD), {}),
    "id_lumped": ("inverse_dynamics", (Q, QD, QDD), {}),
    "id_distributed": ("inverse_dynamics", (Q, QD, QDD), {"model": "distributed"}),
    "mass_matrix": ("mass_matrix", (Q,), {}),
    "bias_forces": ("bias_forces", (Q, QD), {}),
    "gravity_forces": ("gravity_forces", (Q,), {}),
    "forward_dynamics": ("forward_dynamics", (Q, QD, TAU), {"model": "distributed"}),
    "id_derivatives": ("inverse_dynamics_derivatives", (Q, QD, QDD), {}),
    "fd_derivatives": ("forward_dynamics_derivatives", (Q, QD, TAU), {}),
    "kinematics_derivatives": ("kinematics_derivatives", (Q, QD, QDD), {}),
    "regressor": ("regressor", (Q, QD, QDD), {"model": "distributed"}),
}


def results(r: Any) -> tuple[np.ndarray, ...]:
    """A call's result as a tuple of its arrays."""
    return r if isinstance(r, tuple) else (r,)


def run(key: str, rows: slice | int = slice(None), **kw: Any) -> Any:
    """The call `key` on the rows `rows` of its arguments."""
    name, args, extra = CALLS[key]
    return getattr(M, name)(*(a[rows] for a in args), **extra, **kw)


def garbage_like(results: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """Arrays shaped like `results`, full of a value no call returns everywhere."""
    return tuple(np.full_like(r, 7.25) for r in results)


def test_every_batched_call_takes_out() -> None:
    """Each method with errors= (a batched call) has out=, and CALLS covers them all."""
    batched = {
        name
        for name, f in inspect.getmembers(asymbot_rs.Mechanism, callable)
        if not name.startswith("_") and "errors" in inspect.signature(f).parameters
    }
    # the planner's batch returns one duration per path, not an array per sample
    batched.discard("time_optimal_durations")
    assert batched == {name for name, _, _ in CALLS.values()}
    for name in batched:
        param = inspect.signature(getattr(asymbot_rs.Mechanism, name)).parameters["out"]
        assert param.kind is inspect.Parameter.KEYWORD_ONLY and param.default is None, name


@pytest.mark.parametrize("rows", [slice(None), 3], ids=["batch", "sample"])
@pytest.mark.parametrize("key", CALLS)
def test_out_gets_the_same_bits_and_is_returned(key: str, rows: slice | int) -> None:
    fresh = results(run(key, rows))
    given = garbage_like(fresh)
    got = run(key, rows, out=given if len(given) > 1 else given[0])
    assert all(g is o for g, o in zip(results(got), given, strict=True))
    for g, f in zip(given, fresh, strict=True):
        np.testing.assert_array_equal(g, f, strict=True)
    # a call of one output takes a tuple of one array too
    if len(given) == 1:
        assert run(key, rows, out=(given[0],)) is given[0]


def test_none_in_the_tuple_gets_a_new_array() -> None:
    jx = np.empty((N, 3, 3))
    got_jx, got_jq = M.jacobians(Q, out=(jx, None))
    assert got_jx is jx
    np.testing.assert_array_equal(got_jq, M.jacobians(Q)[1])
    fresh = M.kinematics_derivatives(Q, QD, QDD)
    given = M.kinematics_derivatives(Q, QD, QDD, out=(None,) * 6)
    for g, f in zip(given, fresh, strict=True):
        np.testing.assert_array_equal(g, f)


def test_masked_call_fills_out_with_nan_rows() -> None:
    q = Q.copy()
    q[[4, 65]] = (0.29, 0.0, 0.0)  # out of reach
    tau = np.full((N, 3), 7.25)
    got, ok, code = M.inverse_dynamics(q, QD, QDD, errors="mask", out=tau)
    assert got is tau
    assert np.flatnonzero(~ok).tolist() == [4, 65] and set(code[[4, 65]]) == {3}
    assert np.isnan(tau[~ok]).all()
    np.testing.assert_array_equal(tau[ok], M.inverse_dynamics(q[ok], QD[ok], QDD[ok]))
    (jx, jq), ok2, _ = M.jacobians(q, errors="mask", out=(np.empty((N, 3, 3)), None))
    assert np.isnan(jx[~ok2]).all() and np.isnan(jq[~ok2]).all()


def test_a_raising_call_with_out_names_the_sample() -> None:
    q = Q.copy()
    q[65] = (0.29, 0.0, 0.0)
    with pytest.raises(asymbot_rs.WorkspaceError, match="^sample 65: ") as e:
        M.inverse_dynamics(q, QD, QDD, out=np.empty((N, 3)))
    assert e.value.index == 65


def test_the_python_mechanism_passes_out_through() -> None:
    tau = np.empty((N, 3))
    assert asymbot.Mechanism().inverse_dynamics(Q, QD, QDD, out=tau) is tau
    np.testing.assert_array_equal(tau, TAU)


def read_only(shape: tuple[int, ...]) -> np.ndarray:
    a = np.empty(shape)
    a.flags.writeable = False
    return a


#: (out for inverse_dynamics on (N, 3) batches, exception, message)
BAD_OUT: dict[str, tuple[Callable[[], Any], type[Exception], str]] = {
    "short": (lambda: np.empty((N - 1, 3)), ValueError, rf"^out must have shape \({N}, 3\), got \({N - 1}, 3\)$"),
    "flat": (lambda: np.empty(3 * N), ValueError, rf"^out must have shape \({N}, 3\), got \({3 * N},\)$"),
    "float32": (lambda: np.empty((N, 3), np.float32), TypeError, "^out must have dtype float64 .*, got float32$"),
    "int": (lambda: np.zeros((N, 3), int), TypeError, "^out must have dtype float64 .*, got int64$"),
    "big_endian": (lambda: np.empty((N, 3), ">f8"), TypeError,
                   r"^out must have dtype float64 \(native byte order\), got >f8$"),
    "list": (lambda: [[0.0] * 3] * N, TypeError, "^out must be a numpy array of float64, got list$"),
    "fortran": (lambda: np.empty((N, 3), order="F"), ValueError, "^out must be C-contiguous$"),
    "strided": (lambda: np.empty((N, 6))[:, ::2], ValueError, "^out must be C-contiguous$"),
    "reversed": (lambda: np.empty((N, 3))[::-1], ValueError, "^out must be C-contiguous$"),
    "misaligned": (lambda: np.frombuffer(bytearray(8 * 3 * N + 1), offset=1).reshape(N, 3), ValueError,
                   "^out must be aligned"),
    "read_only": (lambda: read_only((N, 3)), ValueError, "^out is read-only$"),
    "tuple_of_two": (lambda: (np.empty((N, 3)), None), ValueError,
                     r"^out must be an array or a tuple of 1 array \(or None\), one per output, got a tuple of 2$"),
    "the_input": (lambda: Q, ValueError, "^out shares memory with an input or another output"),
    "an_input_reshaped": (lambda: QD.reshape(N, 3)[:], ValueError, "^out shares memory with an input"),
}


@pytest.mark.parametrize("bad", BAD_OUT)
def test_bad_out_is_refused_clearly(bad: str) -> None:
    make, exc, message = BAD_OUT[bad]
    with pytest.raises(exc, match=message):
        M.inverse_dynamics(Q, QD, QDD, out=make())


def test_an_out_overlapping_an_input_is_refused_however_it_was_made() -> None:
    base = np.empty((N + 1, 3))
    base[:N] = Q
    with pytest.raises(ValueError, match="^out shares memory with an input"):
        M.forward_kinematics(base[:N], out=base[1:])  # one base object: rust-numpy's flags
    # two arrays over one buffer through different base objects: the address ranges
    buf = bytearray(base.tobytes())
    q = np.frombuffer(buf, count=3 * N).reshape(N, 3)
    shifted = np.frombuffer(buf, offset=24, count=3 * N).reshape(N, 3)
    with pytest.raises(ValueError, match="^out shares memory with an input or another output: give a separate"):
        M.inverse_dynamics(q, QD, QDD, out=shifted)
    with pytest.raises(ValueError, match=r"^out\[1\] shares memory with an input or another output"):
        M.forward_kinematics(Q, QD, QDD, out=(q, shifted, None))
    # and once refused, the arrays are free again
    np.testing.assert_array_equal(M.inverse_dynamics(Q, QD, QDD, out=shifted), TAU)
    np.testing.assert_array_equal(M.forward_kinematics(Q, out=q), X)


def test_a_single_sample_is_read_before_it_is_written() -> None:
    q = Q[3].copy()  # the (3,) fast path copies it first: in place is fine
    x = M.forward_kinematics(Q[3])
    assert M.forward_kinematics(q, out=q) is q
    np.testing.assert_array_equal(q, x)


def test_empty_batches_and_single_masked_samples_take_out() -> None:
    empty = np.empty((0, 3))
    assert M.inverse_dynamics(empty, empty, empty, out=np.empty((0, 3))).shape == (0, 3)
    x = np.full(3, 7.25)
    got, ok, code = M.forward_kinematics([0.29, 0.0, 0.0], errors="mask", out=x)
    assert got is x and not ok and int(code) == 3 and np.isnan(x).all()


def test_an_out_in_use_by_another_thread_is_refused_not_a_panic() -> None:
    """While one thread's long call writes `tau` with the GIL released, another thread's
    calls that read or write it get a ValueError (never pyo3's PanicException)."""
    n = 400_000
    q, qd, qdd = (np.repeat(a, n // N + 1, axis=0)[:n] for a in (Q, QD, QDD))
    tau = np.empty((n, 3))
    done, refused = threading.Event(), []
    def writer() -> None:
        deadline = time.monotonic() + 20.0
        while not refused and time.monotonic() < deadline:
            M.inverse_dynamics(q, qd, qdd, out=tau)
        done.set()
    thread = threading.Thread(target=writer)
    thread.start()
    try:
        while not done.is_set():
            for call in (lambda: M.forward_kinematics(tau[:10]), lambda: M.gravity_forces(Q[:10], out=tau[:10])):
                try:
                    call()
                except ValueError as e:
                    refused.append(str(e))
    finally:
        thread.join()
    assert refused, "the writer never overlapped a reader"
    assert all("another thread" in r for r in refused), refused[:3]


def test_bad_out_of_several_outputs_names_the_entry() -> None:
    good = np.empty((N, 3, 3))
    with pytest.raises(TypeError, match=r"^out must be a tuple of 2 arrays \(or None\), one per output, got ndarray$"):
        M.jacobians(Q, out=good)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="^out must be a tuple of 2 arrays .*got a tuple of 3$"):
        M.jacobians(Q, out=(good, None, None))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^out\[1\] must have shape \(70, 3, 3\), got \(70, 3\)$"):
        M.jacobians(Q, out=(good, np.empty((N, 3))))
    with pytest.raises(ValueError, match=r"^out\[1\] shares memory with an input or another output"):
        M.jacobians(Q, out=(good, good))
    with pytest.raises(ValueError, match=r"^out\[0\] must have shape \(3,\), got \(1, 3\)$"):
        M.forward_kinematics(Q[0], QD[0], QDD[0], out=(np.empty((1, 3)), None, None))
