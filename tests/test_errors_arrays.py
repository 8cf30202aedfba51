"""Bad-input audit: array shapes, dtypes and memory layouts. The rules are in bad_input.py."""

from __future__ import annotations

import numpy as np
import pytest

import asymbot
from asymbot import reference as ref
from bad_input import (
    ARGS,
    ENGINES,
    GOOD,
    HOME,
    MODELS,
    NAN,
    P0,
    Q_OK,
    QUIET,
    ComputedTorque,
    call,
    category,
    engine_fns,
    has,
    make,
    outcome,
    parts,
    raises_cleanly,
)

pytestmark = QUIET


BAD_SHAPES = [(), (0,), (2,), (4,), (3, 1), (2, 2), (0, 2), (5, 4), (1, 1, 3), (2, 3, 3), (0, 0, 3)]


@pytest.mark.parametrize("shape", BAD_SHAPES, ids=str)
@pytest.mark.parametrize("engine,fn", engine_fns())
def test_wrong_shape_is_rejected(engine, fn, shape) -> None:
    for arg in ARGS[fn]:
        args = dict(GOOD)
        args[arg] = np.zeros(shape) + 0.5
        exc = raises_cleanly(lambda: call(make(engine), fn, args))
        assert "shape" in str(exc), str(exc)


@pytest.mark.parametrize("scalar", [1.0, 0, np.float64(0.5)], ids=["float", "int", "np.float64"])
@pytest.mark.parametrize("engine,fn", engine_fns())
def test_scalar_where_an_array_is_expected(engine, fn, scalar) -> None:
    args = dict(GOOD)
    args[ARGS[fn][0]] = scalar
    exc = raises_cleanly(lambda: call(make(engine), fn, args))
    assert "shape" in str(exc)


MULTI_ARG = [f for f in ARGS if len(ARGS[f]) > 1]


@pytest.mark.parametrize("engine,fn", engine_fns(MULTI_ARG))
def test_mismatched_batch_sizes(engine, fn) -> None:
    names = ARGS[fn]
    for k in range(1, len(names)):
        for n_q, n_other in ((4, 5), (4, 0), (1, None), (None, 1), (3, 1)):
            args = {}
            for i, name in enumerate(names):
                n = n_q if i != k else n_other
                args[name] = GOOD[name] if n is None else np.tile(GOOD[name], (n, 1))
            exc = raises_cleanly(lambda: call(make(engine), fn, args))
            assert "shape" in str(exc), str(exc)


EMPTY_SHAPES = {"fk": [(0, 3)], "fkm": [(0, 3)] * 3, "ik": [(0, 3)], "jac": [(0, 3, 3)] * 2,
                "id": [(0, 3)], "mm": [(0, 3, 3)], "bias": [(0, 3)], "fd": [(0, 3)],
                "idd": [(0, 3, 3)] * 3, "fdd": [(0, 3, 3)] * 3, "kd": [(0, 3, 3)] * 6}


@pytest.mark.parametrize("engine,fn", engine_fns())
def test_empty_batch_gives_empty_result(engine, fn) -> None:
    args = {k: np.zeros((0, 3)) for k in GOOD}
    for model in MODELS:
        res = outcome(lambda: call(make(engine), fn, args, model), fn).value
        assert [np.shape(r) for r in parts(res)] == EMPTY_SHAPES[fn]
        assert all(np.asarray(r).dtype == np.float64 for r in parts(res))


def test_empty_batch_in_simulate_and_tracking() -> None:
    m = asymbot.Mechanism()
    q, qd, res = m.simulate(HOME, np.zeros(3), np.zeros((0, 3)), 1e-3)
    assert q.shape == (1, 3) and qd.shape == (1, 3) and res.shape == (1,)


@pytest.mark.regression(reason="was a BUG: ComputedTorque.track with an empty reference (N = 0) raises "
                   "'the reference is empty' instead of returning empty (0, 3) / (0,) arrays, even "
                   "when q0 and qd0 are given")
def test_empty_reference_in_tracking() -> None:
    m = asymbot.Mechanism()
    e = np.zeros((0, 3))
    q, qd, tau, res = ComputedTorque(m).track(m, e, e, e, 1e-3, q0=HOME, qd0=np.zeros(3))
    assert q.shape == qd.shape == tau.shape == (0, 3) and res.shape == (0,)


def _rows():
    """Two in-workspace samples with exactly representable integer-friendly values."""
    return {"q": np.array([[0.0, 1.0, 1.0], [0.0, 1.0, 0.5]]), "qd": np.array([[1.0, -2.0, 3.0], [0.0, 1.0, 1.0]]),
            "qdd": np.array([[3.0, 2.0, -1.0], [1.0, 0.0, 2.0]]), "tau": np.array([[1.0, 0.0, -1.0], [2.0, 1.0, 0.0]]),
            "x": np.array([[0.0, 0.0, 0.3], [0.01, 0.02, 0.3]])}


CONVERSIONS = {
    "list": lambda a: a.tolist(),
    "tuple": lambda a: tuple(map(tuple, a)),
    "int64": lambda a: a.astype(np.int64),
    "int32": lambda a: a.astype(np.int32),
    "float32": lambda a: a.astype(np.float32),
    "float16": lambda a: a.astype(np.float16),
    "int16": lambda a: a.astype(np.int16),
}


@pytest.mark.parametrize("kind", list(CONVERSIONS))
@pytest.mark.parametrize("engine,fn", engine_fns())
def test_lists_ints_and_float32_are_converted(engine, fn, kind) -> None:
    base = _rows()
    if kind.startswith(("int", "uint")):
        base["x"] = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # only for IK (unreachable: error either way)
    conv = {k: CONVERSIONS[kind](v) for k, v in base.items()}
    as_f64 = {k: np.asarray(v, dtype=np.float64) for k, v in conv.items()}
    for batch in (True, False):
        a = conv if batch else {k: (v[0] if not isinstance(v, np.ndarray) else v[0]) for k, v in conv.items()}
        b = as_f64 if batch else {k: v[0] for k, v in as_f64.items()}
        got = outcome(lambda: call(make(engine), fn, a, "distributed"), fn)
        want = outcome(lambda: call(make(engine), fn, b, "distributed"), fn)
        assert category(got) == category(want), (got, want)
        if got.ok:
            for g, w in zip(parts(got.value), parts(want.value)):
                np.testing.assert_array_equal(g, w)
                assert np.asarray(g).dtype == np.float64


def _column_strided(a: np.ndarray) -> np.ndarray:
    big = np.full((a.shape[0], 2 * a.shape[1]), -777.0)
    big[:, ::2] = a
    return big[:, ::2]


def _unaligned(a: np.ndarray) -> np.ndarray:
    raw = bytearray(b"\0") + bytearray(np.ascontiguousarray(a).tobytes())
    return np.frombuffer(raw, dtype=np.float64, offset=1).reshape(a.shape)


LAYOUTS = {
    "fortran": np.asfortranarray,
    "row-strided": lambda a: np.repeat(a, 3, axis=0)[::3],
    "column-strided": _column_strided,
    "negative-rows": lambda a: np.ascontiguousarray(a[::-1])[::-1],
    "negative-both": lambda a: np.ascontiguousarray(a[::-1, ::-1])[::-1, ::-1],
    "transposed-view": lambda a: np.ascontiguousarray(a.T).T,
    "broadcast-stride0": None,  # handled below: every row the same
    "big-endian": lambda a: a.astype(">f8"),
    "unaligned": _unaligned,
    "read-only": lambda a: (lambda b: (b.setflags(write=False), b)[1])(a.copy()),
    "f32-fortran": lambda a: np.asfortranarray(a.astype(np.float32)),
}


@pytest.mark.parametrize("layout", list(LAYOUTS))
@pytest.mark.parametrize("engine,fn", engine_fns())
def test_any_memory_layout_gives_the_right_answer(engine, fn, layout) -> None:
    rng = np.random.default_rng(7)
    n = 5
    base = {"q": Q_OK + rng.uniform(-0.02, 0.02, (n, 3)), "qd": rng.normal(size=(n, 3)),
            "qdd": rng.normal(size=(n, 3)), "tau": rng.normal(size=(n, 3))}
    base["x"] = ref.forward_kinematics(P0, base["q"])
    if layout == "broadcast-stride0":
        conv = {k: np.broadcast_to(v[0], (n, 3)) for k, v in base.items()}
        base = {k: np.ascontiguousarray(v) for k, v in conv.items()}
    else:
        conv = {k: LAYOUTS[layout](v) for k, v in base.items()}
        if layout.startswith("f32"):
            base = {k: v.astype(np.float32).astype(np.float64) for k, v in base.items()}
    eng = make(engine)
    want = call(eng, fn, base, "distributed")
    got = outcome(lambda: call(eng, fn, conv, "distributed"), f"{fn} on a {layout} array")
    assert got.ok, got
    for g, w in zip(parts(got.value), parts(want)):
        np.testing.assert_array_equal(g, w)
    for k, v in conv.items():  # inputs are left alone
        if layout != "broadcast-stride0":
            np.testing.assert_array_equal(np.asarray(v, dtype=float), base[k])


@pytest.mark.parametrize(
    "engine,fn",
    [
        pytest.param(e, f, id=f"{e}-{f}", marks=[pytest.mark.regression(
            reason="was a BUG: a (1, 3) batch with a bad sample reports no index: the core "
            "treats N = 1 like a single (3,) sample (python.rs run(): `if n == 1`), so the message "
            "lacks 'sample 0: ' and exc.index is None")] if e == "rust" else [])
        for e in ENGINES for f in ARGS if has(e, f)
    ],
)
def test_batch_of_one_names_sample_zero(engine, fn) -> None:
    args = {k: np.array([v]) for k, v in GOOD.items()}
    args[ARGS[fn][0]] = np.array([[NAN, 0.7, 0.9]])
    exc = raises_cleanly(lambda: call(make(engine), fn, args))
    index = getattr(exc, "index", None)
    assert str(exc).startswith("sample 0: ") and index == 0, (str(exc), index)


@pytest.mark.parametrize("value", [{0: 1}, "abc", b"abc", object(), [[0.0, 0.7], [0.9]]],
                         ids=["dict", "str", "bytes", "object", "ragged"])
@pytest.mark.parametrize("engine", list(ENGINES))
def test_non_numeric_state_is_rejected(engine, value) -> None:
    exc = raises_cleanly(lambda: make(engine).fk(value), (ValueError, TypeError))
    assert str(exc)


