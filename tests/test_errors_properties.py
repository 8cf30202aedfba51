"""Bad-input audit: property tests (hypothesis). The rules are in bad_input.py."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import asymbot
from asymbot import reference as ref
from asymbot.errors import ParameterError, SingularityError, WorkspaceError
from asymbot.params import Params
from bad_input import (
    ARGS,
    ENGINES,
    HOME,
    INF,
    MODELS,
    NAN,
    P0,
    PROPERTY,
    Q_OK,
    Q_OUTSIDE,
    Q_SINGULAR,
    QD_OK,
    QDD_OK,
    QUIET,
    REF_NAN_FIRST,
    SMALL_PROPERTY,
    TAU_OK,
    X_OK,
    ComputedTorque,
    Outcome,
    Ref,
    Rust,
    call,
    category,
    engine_fns,
    has,
    make,
    outcome,
    parts,
    q_at_x2,
)

pytestmark = QUIET


SPECIAL = [0.0, -0.0, 5e-324, 1e-300, -1e-300, 1e-8, 1e154, 1e155, 1e300, -1e300,
           1.7976931348623157e308, -1.7976931348623157e308, NAN, INF, -INF]


def component(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Mostly in [lo, hi]; otherwise special values (0, subnormal, huge, nan, inf) or any double."""
    rng = st.floats(lo, hi)
    return st.one_of(rng, rng, rng, rng, st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))


def vec(lo: float, hi: float) -> st.SearchStrategy[np.ndarray]:
    c = component(lo, hi)
    return st.tuples(c, c, c).map(lambda t: np.array(t, dtype=float))


def q_vec():
    return st.tuples(component(-0.35, 0.35), component(-1.5, 3.5), component(-1.5, 3.5)).map(np.array)


def x_vec():
    return st.tuples(component(-0.35, 0.35), component(-0.5, 0.5), component(-0.3, 0.6)).map(np.array)


STATE = dict(q=q_vec(), qd=vec(-50, 50), qdd=vec(-500, 500), x=x_vec(), tau=vec(-50, 50),
             model=st.sampled_from(MODELS))
#: a state with rates of 1e300: overflow must be an error, never inf/NaN (see test ids)
HUGE = dict(q=HOME.copy(), qd=np.array([0.0, 1e300, 0.0]), qdd=np.array([0.0, 1e300, 0.0]),
            x=np.array([1e300, 0.0, 0.0]), tau=np.array([1e300, 0.0, 0.0]), model="lumped")


def _check(o: Outcome) -> None:
    assert o.ok or isinstance(o.exc, ValueError)


RUST_CALLS: dict[str, Callable[..., Any]] = {
    "fk": lambda m, q, qd, qdd, x, tau, model: m.forward_kinematics(q),
    "fkm": lambda m, q, qd, qdd, x, tau, model: m.forward_kinematics(q, qd, qdd),
    "ik": lambda m, q, qd, qdd, x, tau, model: m.inverse_kinematics(x),
    "jac": lambda m, q, qd, qdd, x, tau, model: m.jacobians(q),
    "id": lambda m, q, qd, qdd, x, tau, model: m.inverse_dynamics(q, qd, qdd, model=model),
    "mm": lambda m, q, qd, qdd, x, tau, model: m.mass_matrix(q, model=model),
    "bias": lambda m, q, qd, qdd, x, tau, model: m.bias_forces(q, qd, model=model),
    "fd": lambda m, q, qd, qdd, x, tau, model: m.forward_dynamics(q, qd, tau, model=model),
    "simulate": lambda m, q, qd, qdd, x, tau, model: m.simulate(q, qd, np.array([tau, qdd]), 1e-3, model=model),
    "ct-step": lambda m, q, qd, qdd, x, tau, model: ComputedTorque(m, model).step(q, qd, HOME, tau, qdd),
    "ct-track": lambda m, q, qd, qdd, x, tau, model: ComputedTorque(m, model).track(
        m, np.array([q, HOME]), np.array([qd, tau]), np.array([qdd, tau]), 1e-3, plant_model=model),
}


@pytest.mark.parametrize("fn", list(RUST_CALLS))
@PROPERTY
@given(**STATE)
@example(**HUGE)
def test_property_core_single_samples(fn, q, qd, qdd, x, tau, model) -> None:
    """Any single sample: a finite result or a ValueError, never a panic or inf/NaN."""
    m = asymbot.Mechanism()
    o = outcome(lambda: RUST_CALLS[fn](m, q, qd, qdd, x, tau, model), f"Mechanism.{fn}")
    _check(o)
    if o.ok and fn in ("fk", "ik", "id", "bias", "fd", "ct-step"):
        assert np.shape(o.value) == (3,)


_REF_OVERFLOW = pytest.mark.regression(
    reason="was a BUG: the reference returns inf/NaN quietly when finite inputs overflow "
    "(e.g. q̇ = 1e300); the core raises AsymbotError('... not finite ...')")
REF_CALLS = {
    "fk": (lambda p, q, qd, qdd, x, model: ref.forward_kinematics(p, q), False),
    "fkm": (lambda p, q, qd, qdd, x, model: ref.forward_kinematics(p, q, qd, qdd), True),
    "ik": (lambda p, q, qd, qdd, x, model: ref.inverse_kinematics(p, x), False),
    "jac": (lambda p, q, qd, qdd, x, model: ref.jacobians(p, q), False),
    "residuals": (lambda p, q, qd, qdd, x, model: ref.constraint_residuals(p, q, x), True),
    "id": (lambda p, q, qd, qdd, x, model: ref.inverse_dynamics(p, q, qd, qdd, model=model), True),
    "appendix": (lambda p, q, qd, qdd, x, model: ref.inverse_dynamics_appendix_literal(p, q, qd, qdd), True),
    "mm": (lambda p, q, qd, qdd, x, model: ref.mass_matrix(p, q, model=model), False),
    "bias": (lambda p, q, qd, qdd, x, model: ref.bias_forces(p, q, qd, model=model), True),
    "kinetic": (lambda p, q, qd, qdd, x, model: ref.kinetic_energy(p, q, qd, model=model), True),
    "potential": (lambda p, q, qd, qdd, x, model: ref.potential_energy(p, q), False),
    "friction": (lambda p, q, qd, qdd, x, model: ref.friction(p, qd), False),
    "theta_H": (lambda p, q, qd, qdd, x, model: ref.parallelogram_angle(p, q, qd, qdd), True),
    "omega": (lambda p, q, qd, qdd, x, model: ref.distal_bar_angular_velocities(p, q, qd, qdd), True),
    "J_omega": (lambda p, q, qd, qdd, x, model: ref.distal_bar_angular_jacobians(p, q), False),
}


@pytest.mark.parametrize("fn", [pytest.param(k, marks=[_REF_OVERFLOW] if bug else [])
                                for k, (_, bug) in REF_CALLS.items()])
@SMALL_PROPERTY
@given(**STATE)
@example(**HUGE)
def test_property_reference_single_samples(fn, q, qd, qdd, x, tau, model) -> None:
    """Every public function of the reference: a finite result or a ValueError."""
    o = outcome(lambda: REF_CALLS[fn][0](P0, q, qd, qdd, x, model), f"reference.{fn}")
    _check(o)


def _field(lo: float, hi: float, zero_ok: bool = False) -> st.SearchStrategy:
    r = st.floats(lo, hi)
    extra = [0.0] if zero_ok else []
    return st.one_of(r, r, r, r, r, r, r, r, st.sampled_from(SPECIAL + [-1.0, -0.0] + extra),
                     st.floats(allow_nan=True, allow_infinity=True))


PARAM_FIELDS = {
    "L": _field(0.05, 0.4), "l": _field(0.02, 0.2), "a1": _field(0.05, 0.4), "a2": _field(0.15, 0.6),
    "a5": _field(0.1, 0.5), "m1": _field(0.01, 2), "m2": _field(0.01, 2), "m3": _field(0.01, 2),
    "m4": _field(0.01, 2), "m5": _field(0.01, 2), "m6": _field(0.01, 2), "M": _field(0.0, 5, True),
    "g": _field(-20, 20, True), "I_AC": st.one_of(st.none(), _field(0.0, 1e-2, True)),
    "I_CE": st.one_of(st.none(), _field(0.0, 1e-2, True)), "I_par": st.one_of(st.none(), _field(0.0, 1e-2, True)),
    "fv2": st.one_of(st.just(0.0), _field(0.0, 2, True)), "fc3": st.one_of(st.just(0.0), _field(0.0, 2, True)),
    "v_eps": st.one_of(st.just(0.0), _field(0.0, 1, True)),
}
_PARAMS_BUG = pytest.mark.regression(
    reason="was a BUG: mass_matrix (and forward_dynamics through it) is not overflow-checked and "
    "loses M(q) to cancellation for huge g or masses: NaN returned quietly / spurious SingularityError")
HUGE_PARAMS = dict(Params.paper().as_dict(), m1=1e308, m2=1e308, m3=1e308, g=1e300, I_AC=None, I_CE=None, I_par=None)
HUGE_PARAMS = {k: v for k, v in HUGE_PARAMS.items() if k in PARAM_FIELDS}


@pytest.mark.parametrize(
    "engine,fn",
    [pytest.param(e, f, id=f"{e}-{f}",
                  marks=[_PARAMS_BUG] if f == "mm" else [_REF_OVERFLOW] if e == "ref" and f in ("id", "bias") else [])
     for e in ENGINES for f in ("fk", "ik", "jac", "id", "mm", "bias", "fd") if has(e, f)],
)
@SMALL_PROPERTY
@given(values=st.fixed_dictionaries(PARAM_FIELDS), q=q_vec(), qd=vec(-50, 50), model=st.sampled_from(MODELS))
@example(values=HUGE_PARAMS, q=Q_OK, qd=QD_OK, model="lumped")
def test_property_random_parameters(engine, fn, values, q, qd, model) -> None:
    """Random, partly invalid parameters: ParameterError at construction, or every call gives a
    finite result or a ValueError. Rust accepts what Params accepts."""
    try:
        p = Params(**values)
    except ParameterError:
        return
    except BaseException as exc:  # noqa: BLE001
        pytest.fail(f"Params({values}) raised {type(exc).__name__}: {exc}")
    eng = make(engine, p)
    for qq in (HOME, q):
        args = dict(q=qq, qd=qd, qdd=QDD_OK, tau=TAU_OK, x=X_OK)
        o = outcome(lambda: call(eng, fn, args, model), f"{engine}.{fn} with {p}")
        _check(o)


@SMALL_PROPERTY
@given(values=st.fixed_dictionaries({k: v for k, v in PARAM_FIELDS.items()
                                     if k not in ("I_AC", "I_CE", "I_par")}),
       inertias=st.fixed_dictionaries({k: _field(0.0, 1e-2, True) for k in ("I_AC", "I_CE", "I_par")}))
def test_property_python_and_rust_validate_parameters_alike(values, inertias) -> None:
    values = dict(values, **inertias)
    try:
        Params(**values)
        py = None
    except ParameterError as exc:
        py = exc
    try:
        asymbot.Mechanism(values)
        rs = None
    except ParameterError as exc:
        rs = exc
    except BaseException as exc:  # noqa: BLE001
        pytest.fail(f"Mechanism({values}) raised {type(exc).__name__}: {exc}")
    assert (py is None) == (rs is None), f"Params: {py!r}; Mechanism(mapping): {rs!r}"


AGREE_STATE = dict(q=q_vec(),
                   qd=st.tuples(*[st.one_of(st.floats(-100, 100), st.sampled_from([NAN, INF]))] * 3).map(np.array),
                   qdd=vec(-500, 500).filter(lambda v: not np.any(np.isfinite(v) & (np.abs(v) > 1e100))),
                   x=x_vec(), model=st.sampled_from(MODELS))


@pytest.mark.parametrize(
    "fn",
    ["fk", "fkm", "ik", "jac", "id", "mm", "bias"],
)
@SMALL_PROPERTY
@given(**AGREE_STATE)
@example(q=Q_OK, qd=QD_OK, qdd=QDD_OK, x=np.array([0.0, 0.0, -0.05]), model="lumped")
def test_property_core_and_reference_agree(fn, q, qd, qdd, x, model) -> None:
    """Same input: the same error class, or results that agree."""
    args = dict(q=q, qd=qd, qdd=qdd, x=x, tau=TAU_OK)
    a = outcome(lambda: call(Rust(), fn, args, model), f"rust.{fn}")
    b = outcome(lambda: call(Ref(), fn, args, model), f"ref.{fn}")
    rates_bad = any(not np.all(np.isfinite(args[n])) for n in ARGS[fn][1:])
    if rates_bad and np.all(np.isfinite(q)) and isinstance(a.exc, (WorkspaceError, SingularityError)):
        return  # a bad q *and* a bad rate: the order of the checks differs, pinned by
        # test_bad_q_and_bad_rate_same_class_in_both_engines (xfail)
    if fn == "ik" and category(a) != category(b) and {category(a), category(b)} == {"ok", "WorkspaceError"}:
        q_ik = (a if a.ok else b).value  # the two assembly modes meet where det Jx = 0: there the
        jx, _ = Rust().jac(q_ik)  # tolerances of the two mode checks decide; accept either
        if abs(np.linalg.det(jx)) / P0.a2**2 < 1e-6:
            return
    assert category(a) == category(b), f"rust {a!r} vs reference {b!r}"
    if a.ok:
        for u, v in zip(parts(a.value), parts(b.value)):
            scale = max(1.0, float(np.abs(v).max()))
            assert float(np.abs(u - v).max()) <= 1e-6 * scale, (fn, u, v)


GOOD_ROWS = [Q_OK, HOME, np.array([-0.05, 0.9, 0.6]), np.array([0.1, 0.5, 1.2])]
BAD_Q_ROWS = [Q_OUTSIDE, Q_SINGULAR, q_at_x2(0.3), np.array([NAN, 0.7, 0.7]), np.array([0.0, INF, 0.7]),
              np.array([0.0, 0.0, 0.0])]
row_q = st.one_of(st.sampled_from(GOOD_ROWS), st.sampled_from(GOOD_ROWS), st.sampled_from(BAD_Q_ROWS), q_vec())
row_rate = st.one_of(vec(-5, 5).filter(lambda v: not np.any(np.isfinite(v) & (np.abs(v) > 1e100))),
                     st.sampled_from([QD_OK, np.array([NAN, 0.0, 0.0])]))
#: N = 1 is left out here: test_batch_of_one_names_sample_zero pins the core's (1, 3) bug
batches = st.sampled_from([0, 2, 3, 4, 6]).flatmap(
    lambda n: st.tuples(st.lists(row_q, min_size=n, max_size=n), st.lists(row_rate, min_size=n, max_size=n),
                        st.lists(row_rate, min_size=n, max_size=n)))


def equal_for(engine: str, a, b) -> None:
    """a equals b: bit for bit from the Rust core, whose results do not depend on the batch's
    shape or layout; to rounding from the numpy reference, whose kernels may sum in another
    order for another shape or layout."""
    if engine == "rust":
        np.testing.assert_array_equal(a, b)
    else:
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(float(np.max(np.abs(b), initial=0.0)), 1e-300))


@pytest.mark.parametrize("engine", ["rust", pytest.param("ref", marks=REF_NAN_FIRST)])
@SMALL_PROPERTY
@given(batch=batches, model=st.sampled_from(MODELS))
@example(batch=([Q_OK, Q_OUTSIDE, np.array([NAN, 0.7, 0.7])], [QD_OK] * 3, [QD_OK] * 3), model="lumped")
def test_property_batch_is_its_single_samples(engine, batch, model) -> None:
    """A batch either equals its samples computed one by one, or raises for the first sample
    that fails alone, with the same class, "sample i: " and exc.index == i."""
    q, qd, qdd = (np.array(b, dtype=float).reshape(-1, 3) for b in batch)
    eng = make(engine)
    for fn in ("id", "fk", "mm", "bias"):
        args = dict(q=q, qd=qd, qdd=qdd)
        whole = outcome(lambda: call(eng, fn, args, model), f"{engine}.{fn} batch")
        singles = [outcome(lambda i=i: call(eng, fn, {k: v[i] for k, v in args.items()}, model), f"{fn} row")
                   for i in range(len(q))]
        bad = [i for i, s in enumerate(singles) if not s.ok]
        if not bad:
            assert whole.ok, whole
            want = np.array([s.value for s in singles]).reshape(np.shape(whole.value))
            equal_for(engine, whole.value, want)
        else:
            i = bad[0]
            assert not whole.ok, f"sample {i} fails alone ({singles[i]!r}) but the batch returned"
            assert getattr(whole.exc, "index", None) == i and str(whole.exc).startswith(f"sample {i}: "), whole
            assert category(whole) == category(singles[i]), (whole, singles[i])


@st.composite
def arrays_any_layout(draw, valid_rows):
    """An array of a random shape (ndim 0-3), dtype and memory layout."""
    ndim = draw(st.integers(0, 3))
    shape = tuple(draw(st.lists(st.integers(0, 4), min_size=ndim, max_size=ndim)))
    if draw(st.booleans()):  # bias towards the shapes that are accepted
        shape = draw(st.sampled_from([(3,), (0, 3), (1, 3), (2, 3), (4, 3)]))
    n = int(np.prod(shape)) if shape else 1
    rows = draw(st.lists(st.sampled_from(valid_rows), min_size=(n + 2) // 3 + 1, max_size=(n + 2) // 3 + 1))
    flat = np.concatenate(rows)[:n]
    a = flat.reshape(shape)
    dtype = draw(st.sampled_from([np.float64, np.float32, np.int64, np.int32]))
    a = a.astype(dtype)
    layout = draw(st.sampled_from(["C", "F", "strided", "reversed", "list"]))
    if layout == "F":
        a = np.asfortranarray(a)
    elif layout == "strided" and a.ndim:
        big = np.repeat(a, 2, axis=-1)
        a = big[..., ::2]
    elif layout == "reversed" and a.ndim:
        a = np.ascontiguousarray(a[..., ::-1])[..., ::-1]
    elif layout == "list":
        return a.tolist()
    return a


@pytest.mark.parametrize("engine,fn", engine_fns(("fk", "ik", "jac", "id", "mm")))
@SMALL_PROPERTY
@given(data=st.data())
def test_property_random_shapes_dtypes_and_layouts(engine, fn, data) -> None:
    """(3,) and (N, 3) in any dtype/layout give exactly the float64 C-order answer; every
    other shape, or mismatched shapes, raise ValueError."""
    rows = [np.array([0.0, 1.0, 1.0]), np.array([0.0, 1.0, 0.5]), np.array([0.02, 0.7, 0.9])]
    if fn == "ik":
        rows = [np.array([0.0, 0.0, 0.3]), np.array([0.0, 0.0, 0.4])]
    names = ARGS[fn]
    first = data.draw(arrays_any_layout(rows), label=names[0])
    args = {names[0]: first}
    for name in names[1:]:
        same = data.draw(st.booleans(), label=f"{name} like {names[0]}")
        args[name] = (np.zeros(np.shape(first)) + 0.5) if same else data.draw(arrays_any_layout(rows), label=name)
    eng = make(engine)
    o = outcome(lambda: call(eng, fn, args, "lumped"), fn)
    shapes = [np.shape(v) for v in args.values()]
    valid = all(len(s) in (1, 2) and s[-1] == 3 for s in shapes) and len(set(shapes)) == 1
    if not valid:
        assert not o.ok and "shape" in str(o.exc), (shapes, o)
        return
    c_args = {k: np.ascontiguousarray(np.asarray(v), dtype=np.float64) for k, v in args.items()}
    want = outcome(lambda: call(eng, fn, c_args, "lumped"), fn)
    assert category(o) == category(want), (o, want)
    if o.ok:
        for u, v in zip(parts(o.value), parts(want.value)):
            equal_for(engine, u, v)
            assert np.asarray(u).dtype == np.float64
    else:
        assert str(o.exc) == str(want.exc)
