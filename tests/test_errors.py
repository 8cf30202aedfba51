"""Bad input gets a clear error, never a crash, a panic across the binding or a silent NaN.

Covers, for the compiled core (``asymbot.Mechanism``) and the numpy reference
(``asymbot.reference``) alike:

* NaN / ±inf in q, q̇, q̈, x, τ and in every parameter;
* configurations outside the workspace (FK without a real solution, unreachable IK targets,
  the parallelogram asked for |x2| >= a5) and arbitrarily close approaches to those limits;
* singular and near-singular configurations (det Jx -> 0, det Jq -> 0) and the user threshold;
* invalid parameters (lengths, masses, inertias, geometry that cannot be assembled);
* array shapes, dtypes and memory layouts;
* unknown keyword values and unknown keys in parameter files (``Params``, the CLI);
* batched calls (the first offending sample is named), concurrent calls from threads;
* hypothesis property tests over random inputs, shapes and parameters.

Rules checked: Python raises ``ValueError`` or a subclass (``WorkspaceError``,
``SingularityError``, ``ParameterError``, base ``AsymbotError``); in a batch the message starts
with ``"sample i: "`` and ``exc.index == i``; no pyo3 ``PanicException`` (a ``BaseException``)
ever crosses the binding; results are finite; both engines raise the same class.

Tests that exposed a library bug carry ``@pytest.mark.regression(reason="was a BUG: ...")``
saying what the bug was; all of those bugs are fixed and the tests pass. A newly found bug
gets an ``xfail(strict=True)`` marker until it is fixed.
"""

from __future__ import annotations

import math
import re
import threading
import types
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import asymbot
import asymbot_rs
from asymbot import reference as ref
from asymbot.errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from asymbot.params import Params

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

ComputedTorque = getattr(asymbot_rs, "ComputedTorque", None) or asymbot_rs._core.ComputedTorque

P0 = Params.paper()
MODELS = ("lumped", "distributed")
NAN, INF = math.nan, math.inf
HOME = np.array([0.0, math.pi / 4, math.pi / 4])
#: a generic, non-symmetric, well-conditioned state
Q_OK = np.array([0.02, 0.7, 0.9])
QD_OK = np.array([0.1, -0.2, 0.3])
QDD_OK = np.array([1.0, -2.0, 3.0])
TAU_OK = np.array([1.0, 0.5, -0.5])
X_OK = ref.forward_kinematics(P0, Q_OK)
#: a singular configuration: q2 = q3 -> 0 makes the circles of eq. 1 tangent (det Jx -> 0)
Q_SINGULAR = np.array([0.0, 1e-7, 1e-7])
#: outside the workspace: |q1| > a2
Q_OUTSIDE = np.array([0.5, math.pi / 4, math.pi / 4])
#: fully stretched RSS limbs at x = (0, 0, X3_REACH): J_q22 = J_q33 = 0 (det Jq = 0)
X3_REACH = math.sqrt((P0.a1 + P0.a2) ** 2 - (P0.L - P0.l) ** 2)

#: property tests: modest, reproducible, no deadline (the first call may compile numpy paths)
PROPERTY = settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large],
)
SMALL_PROPERTY = settings(PROPERTY, max_examples=100)


# ============================================================================================
# helpers
# ============================================================================================


def is_panic(exc: BaseException) -> bool:
    """A pyo3 ``PanicException`` (``pyo3_runtime.PanicException``, a BaseException)."""
    return any(c.__name__ == "PanicException" for c in type(exc).__mro__)


def all_finite(res: Any) -> bool:
    if isinstance(res, tuple):
        return all(all_finite(r) for r in res)
    return bool(np.all(np.isfinite(np.asarray(res, dtype=float))))


class Outcome:
    """The result of one call: ``ok`` with ``value``, or ``exc`` (a ValueError)."""

    def __init__(self, value: Any = None, exc: BaseException | None = None) -> None:
        self.value, self.exc = value, exc

    @property
    def ok(self) -> bool:
        return self.exc is None

    def __repr__(self) -> str:
        return f"ok({self.value!r})" if self.ok else f"{type(self.exc).__name__}({self.exc})"


def outcome(fn: Callable[[], Any], what: str = "") -> Outcome:
    """Call ``fn``: a finite result or a ValueError are fine; a panic, another exception
    type or a non-finite result fail the test."""
    try:
        res = fn()
    except ValueError as exc:
        return Outcome(exc=exc)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001 - a PanicException is a BaseException
        if is_panic(exc):
            pytest.fail(f"{what}: a Rust panic crossed the binding: {exc!r}")
        pytest.fail(f"{what}: raised {type(exc).__name__} (not a ValueError): {exc}")
    if not all_finite(res):
        pytest.fail(f"{what}: returned a non-finite result quietly: {res!r}")
    return Outcome(value=res)


def category(o: Outcome | BaseException) -> str:
    """"ok", the asymbot class (Workspace/Singularity/Parameter) or "ValueError" (generic)."""
    exc = o if isinstance(o, BaseException) else o.exc
    if exc is None:
        return "ok"
    for cls in (WorkspaceError, SingularityError, ParameterError):
        if isinstance(exc, cls):
            return cls.__name__
    return "ValueError" if isinstance(exc, ValueError) else type(exc).__name__


def raises_cleanly(fn: Callable[[], Any], cls: type = ValueError) -> BaseException:
    """``fn()`` raises ``cls``; any panic or other exception fails with a clear message."""
    try:
        res = fn()
    except cls as exc:
        return exc
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001
        if is_panic(exc):
            pytest.fail(f"a Rust panic crossed the binding: {exc!r}")
        pytest.fail(f"expected {_names(cls)}, got {type(exc).__name__}: {exc}")
    pytest.fail(f"expected {_names(cls)}, got a result: {res!r}")


def _names(cls) -> str:
    return " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))


def mentions(msg: str, name: str) -> bool:
    """``name`` occurs in ``msg`` as a whole identifier ('q' does not match 'qd')."""
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", msg) is not None


# --------------------------------------------------------------------------------------------
# the two engines behind one interface
# --------------------------------------------------------------------------------------------


class Rust:
    name = "rust"

    def __init__(self, p: Params = P0, tol: float | None = None) -> None:
        self.p = p
        self.m = asymbot.Mechanism(p) if tol is None else asymbot.Mechanism(p, singular_tol=tol)

    def fk(self, q):
        return self.m.forward_kinematics(q)

    def fkm(self, q, qd, qdd):
        return self.m.forward_kinematics(q, qd, qdd)

    def ik(self, x):
        return self.m.inverse_kinematics(x)

    def jac(self, q):
        return self.m.jacobians(q)

    def id(self, q, qd, qdd, model="lumped"):
        return self.m.inverse_dynamics(q, qd, qdd, model=model)

    def mm(self, q, model="lumped"):
        return self.m.mass_matrix(q, model=model)

    def bias(self, q, qd, model="lumped"):
        return self.m.bias_forces(q, qd, model=model)

    def fd(self, q, qd, tau, model="lumped"):
        return self.m.forward_dynamics(q, qd, tau, model=model)


class Ref:
    name = "ref"

    def __init__(self, p: Params = P0) -> None:
        self.p = p

    def fk(self, q):
        return ref.forward_kinematics(self.p, q)

    def fkm(self, q, qd, qdd):
        return ref.forward_kinematics(self.p, q, qd, qdd)

    def ik(self, x):
        return ref.inverse_kinematics(self.p, x)

    def jac(self, q):
        return ref.jacobians(self.p, q)

    def id(self, q, qd, qdd, model="lumped"):
        return ref.inverse_dynamics(self.p, q, qd, qdd, model=model)

    def mm(self, q, model="lumped"):
        return ref.mass_matrix(self.p, q, model=model)

    def bias(self, q, qd, model="lumped"):
        return ref.bias_forces(self.p, q, qd, model=model)


ENGINES = {"rust": Rust, "ref": Ref}
#: arguments of each function, by name
ARGS = {
    "fk": ("q",),
    "fkm": ("q", "qd", "qdd"),
    "ik": ("x",),
    "jac": ("q",),
    "id": ("q", "qd", "qdd"),
    "mm": ("q",),
    "bias": ("q", "qd"),
    "fd": ("q", "qd", "tau"),
}
MODEL_FNS = ("id", "mm", "bias", "fd")
Q_FNS = ("fk", "fkm", "jac", "id", "mm", "bias", "fd")
DYN_FNS = ("fkm", "id", "mm", "bias", "fd")  # need Jx⁻¹ and the parallelogram
GOOD = {"q": Q_OK, "qd": QD_OK, "qdd": QDD_OK, "x": X_OK, "tau": TAU_OK}


def has(engine: str, fn: str) -> bool:
    return hasattr(ENGINES[engine], fn)


def engine_fns(fns=tuple(ARGS)) -> list:
    return [pytest.param(e, f, id=f"{e}-{f}") for e in ENGINES for f in fns if has(e, f)]


def call(eng, fn: str, args: dict, model: str | None = None):
    a = [args[n] for n in ARGS[fn]]
    if model is not None and fn in MODEL_FNS:
        return getattr(eng, fn)(*a, model=model)
    return getattr(eng, fn)(*a)


def make(engine: str, p: Params = P0, tol: float | None = None):
    return Rust(p, tol) if engine == "rust" else Ref(p)


# ============================================================================================
# 1. NaN and ±inf in q, q̇, q̈, x, τ and in the parameters
# ============================================================================================

NONFINITE_CASES = [
    pytest.param(e, f, a, id=f"{e}-{f}-{a}") for e in ENGINES for f in ARGS if has(e, f) for a in ARGS[f]
]


@pytest.mark.parametrize("value,component", [(NAN, 1), (INF, 2), (-INF, 0)], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("engine,fn,arg", NONFINITE_CASES)
def test_nonfinite_state_is_rejected(engine, fn, arg, value, component) -> None:
    args = dict(GOOD)
    bad = np.array(args[arg], dtype=float)
    bad[component] = value
    args[arg] = bad
    exc = raises_cleanly(lambda: call(make(engine), fn, args, "distributed"))
    assert category(exc) == "ValueError", f"non-finite input reported as {type(exc).__name__}: {exc}"
    msg = str(exc)
    assert mentions(msg, arg) and "finite" in msg, f"message does not say that {arg} is not finite: {msg}"
    assert getattr(exc, "index", None) is None and not msg.startswith("sample")


@pytest.mark.regression(
    reason="was a BUG: for NaN input the core raises asymbot.AsymbotError, the reference a plain ValueError",
)
@pytest.mark.parametrize("fn", ["fk", "id"])
def test_nonfinite_error_class_is_the_same_in_both_engines(fn) -> None:
    args = dict(GOOD, q=np.array([NAN, 0.7, 0.9]))
    a = raises_cleanly(lambda: call(Rust(), fn, args))
    b = raises_cleanly(lambda: call(Ref(), fn, args))
    assert type(a) is type(b), f"rust raises {type(a).__name__}, reference {type(b).__name__}"


@pytest.mark.regression(reason="was a BUG: the checks run in a different order: for q outside the "
                   "workspace (or singular) and a non-finite q̇ the core raises WorkspaceError/SingularityError, "
                   "the reference ValueError('qd ... is not finite')")
@pytest.mark.parametrize("q", [Q_OUTSIDE, Q_SINGULAR], ids=["outside", "singular"])
@pytest.mark.parametrize("fn", ["fkm", "id", "bias"])
def test_bad_q_and_bad_rate_same_class_in_both_engines(fn, q) -> None:
    args = dict(GOOD, q=q, qd=np.array([0.0, NAN, 0.0]))
    a = raises_cleanly(lambda: call(Rust(), fn, args))
    b = raises_cleanly(lambda: call(Ref(), fn, args))
    assert category(a) == category(b), (a, b)


@pytest.mark.parametrize("engine,fn", engine_fns())
def test_nonfinite_sample_in_a_batch_is_named(engine, fn) -> None:
    n, bad = 6, 4
    args = {k: np.tile(v, (n, 1)) for k, v in GOOD.items()}
    arg = ARGS[fn][-1]  # the last argument: q, qd, qdd, x or tau
    args[arg][bad, 1] = NAN
    args[arg][5, 0] = INF  # a later bad sample must not be the one reported
    exc = raises_cleanly(lambda: call(make(engine), fn, args))
    assert str(exc).startswith(f"sample {bad}: "), str(exc)
    assert getattr(exc, "index", None) == bad
    assert mentions(str(exc), arg)


_HUGE = [1e155, 1e300, 1.7976931348623157e308]
HUGE_CASES = [
    pytest.param(e, f, a, v, id=f"{e}-{f}-{a}={v:g}",
                 marks=[pytest.mark.regression(reason="was a BUG: the reference squares q̇ without an "
                                          "overflow check: q̇ = 1e155..1e308 gives inf/NaN quietly (the core "
                                          "raises AsymbotError 'xdd/tau/h is not finite')")]
                 if e == "ref" and a == "qd" else [])
    for e in ENGINES for f in DYN_FNS if has(e, f) for a in ARGS[f][1:] for v in _HUGE
]


@pytest.mark.parametrize("engine,fn,arg,value", HUGE_CASES)
def test_huge_finite_rates_never_overflow_quietly(engine, fn, arg, value) -> None:
    """q̇, q̈, τ of 1e155 … 1.8e308: a finite result or an error, never inf/NaN."""
    args = dict(GOOD)
    args[arg] = np.array([0.0, value, -value])
    for model in MODELS:
        o = outcome(lambda: call(make(engine), fn, args, model), f"{engine}.{fn}({arg}={value:g})")
        if not o.ok:
            assert "finite" in str(o.exc), o


@pytest.mark.parametrize("field", Params.field_names())
def test_nonfinite_parameter_is_rejected(field) -> None:
    for value in (NAN, INF, -INF):
        for build in (
            lambda: Params(**{field: value}),
            lambda: P0.replace(**{field: value}),
            lambda: asymbot.Mechanism({field: value}),
        ):
            exc = raises_cleanly(build, ParameterError)
            assert field in str(exc) and "finite" in str(exc), str(exc)


# ============================================================================================
# 2. outside the workspace, and arbitrarily close approaches to its boundary
# ============================================================================================

OUTSIDE_Q = {
    # Table 1 has a1 + L - l = a2: at q = 0 the two circles of eq. 1 touch; round-off puts
    # the touching point just outside (a shortfall of 2.8e-17 m²)
    "tangent-q0": [0.0, 0.0, 0.0],
    "q1=a2": [P0.a2, 2 * math.pi / 3, 2 * math.pi / 3],
    "q1=-a2": [-P0.a2, 2 * math.pi / 3, 2 * math.pi / 3],
    "|q1|>a2": [0.5, math.pi / 4, math.pi / 4],
    "q1 huge": [-1e300, 0.7, 0.7],
    "circles apart": [0.1, 0.0, 0.0],
}


@pytest.mark.parametrize("case", list(OUTSIDE_Q))
@pytest.mark.parametrize("engine,fn", engine_fns(Q_FNS))
def test_forward_kinematics_without_real_solution(engine, fn, case) -> None:
    args = dict(GOOD, q=np.array(OUTSIDE_Q[case]))
    exc = raises_cleanly(lambda: call(make(engine), fn, args), WorkspaceError)
    assert "workspace" in str(exc)


OUTSIDE_X = {
    "far below": [0.0, 0.0, 10.0],
    "x1 > a2": [0.31, 0.0, 0.3],
    "x1 = a2": [0.3, 0.0, 0.3],
    "beyond reach": [0.0, 0.0, X3_REACH * (1 + 1e-9)],
    "far sideways": [0.0, 1.0, 0.3],
    "x2 huge": [0.0, 1e300, 0.3],
}


@pytest.mark.parametrize("case", list(OUTSIDE_X))
@pytest.mark.parametrize("engine", list(ENGINES))
def test_inverse_kinematics_of_unreachable_point(engine, case) -> None:
    exc = raises_cleanly(lambda: make(engine).ik(np.array(OUTSIDE_X[case])), WorkspaceError)
    assert "workspace" in str(exc)


#: points in the other assembly mode of eq. 1 (platform above the line of the circle centres)
OTHER_MODE_X = [[0.0, 0.0, -0.05], [0.0, 0.0, -0.3], [0.01, 0.02, -0.1]]


@pytest.mark.parametrize("x", OTHER_MODE_X, ids=["x3=-0.05", "x3=-0.3", "off-axis"])
@pytest.mark.parametrize("engine", list(ENGINES))
def test_inverse_kinematics_of_the_other_assembly_mode(engine, x) -> None:
    eng = make(engine)
    o = outcome(lambda: eng.ik(x), "ik")
    if o.ok:  # if it answers, the answer must be right
        np.testing.assert_allclose(eng.fk(o.value), x, atol=1e-9, err_msg="FK(IK(x)) != x")
    assert isinstance(o.exc, WorkspaceError), o


def _q_at_x2(x2: float) -> np.ndarray:
    """q that puts the platform at x2 (q2 and q3 far apart), x1 = 0 and x3 = 0.3 m (0.2 m
    beyond a5, where x3 = 0.3 m is out of reach)."""
    return ref.inverse_kinematics(P0, [0.0, x2, 0.3 if abs(x2) <= P0.a5 * (1 + 1e-9) else 0.2])


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("engine,fn", engine_fns(Q_FNS))
def test_parallelogram_asked_for_x2_beyond_a5(engine, fn, sign) -> None:
    q = _q_at_x2(sign * 0.3)  # |x2| = 0.3 m > a5 = 0.25 m, reachable by the RSS limbs
    args = dict(GOOD, q=q)
    if fn in ("fk", "jac"):  # documented: position level checks eq. 1 only
        o = outcome(lambda: call(make(engine), fn, args), fn)
        assert o.ok, o
        return
    exc = raises_cleanly(lambda: call(make(engine), fn, args), WorkspaceError)
    assert "a5" in str(exc), str(exc)


def _check_configuration(q, tol: float = 1e-6) -> dict[str, dict[str, Outcome]]:
    """Every q-taking function of both engines at q: finite or a documented error, the core
    and the reference agreeing; successes respect eq. 1 and the singularity threshold."""
    res: dict[str, dict[str, Outcome]] = {}
    for e in ENGINES:
        eng = make(e, tol=tol if e == "rust" else None)
        res[e] = {}
        for fn in Q_FNS:
            if has(e, fn):
                args = dict(GOOD, q=np.asarray(q, dtype=float))
                res[e][fn] = o = outcome(lambda: call(eng, fn, args, "distributed"), f"{e}.{fn}({q})")
                if not o.ok:
                    assert isinstance(o.exc, (WorkspaceError, SingularityError)), o
        fk, jac = res[e]["fk"], res[e]["jac"]
        assert category(fk) == category(jac), (fk, jac)
        if fk.ok:
            r = ref.constraint_residuals(P0, q, fk.value)
            assert np.max(np.abs(r)) < 1e-12, f"FK({q}) does not satisfy eq. 1: {r}"
            jx = jac.value[0]
            rel_det = abs(np.linalg.det(jx)) / P0.a2**2
            sin_h = math.sqrt(max(P0.a5**2 - fk.value[1] ** 2, 0.0)) / P0.a5
            for fn in DYN_FNS:
                if fn in res[e] and res[e][fn].ok:
                    # a success must not hide a singular configuration (huge, meaningless output)
                    assert rel_det >= tol * 0.999 and sin_h >= tol * 0.999, (fn, rel_det, sin_h)
        else:
            for fn in DYN_FNS:
                if fn in res[e]:
                    assert category(res[e][fn]) == category(fk), (fn, res[e][fn], fk)
    return res


def _assert_engines_agree(res, allow_boundary: bool = False) -> None:
    for fn, o in res["ref"].items():
        a, b = category(res["rust"][fn]), category(o)
        if allow_boundary and {a, b} == {"WorkspaceError", "SingularityError"}:
            continue  # at the boundary itself, one ulp decides which check fires first
        assert a == b, f"{fn}: rust {res['rust'][fn]!r} vs reference {o!r}"


APPROACH = [1e-1, 1e-3, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10, 1e-14, 1e-300, 0.0, -1e-12, -1e-3]


@pytest.mark.parametrize("eps", APPROACH)
def test_approach_fk_boundary_tangent_circles(eps) -> None:
    """Table 1 near q = 0, where a1 + L - l = a2: the two circles of eq. 1 are nearly tangent,
    det Jx -> 0, and the position FK loses its real solution."""
    q = [0.0, eps, eps]
    res = _check_configuration(q)
    _assert_engines_agree(res)
    if 1e-6 <= abs(eps) <= 1e-1:
        assert res["rust"]["fk"].ok


@pytest.mark.parametrize("eps", [1e-1, 1e-3, 1e-6, 1e-9, 1e-12, 1e-15, 0.0, -1e-12])
@pytest.mark.parametrize("sign", [1, -1])
def test_approach_q1_to_a2(eps, sign) -> None:
    """|q1| -> a2: the circles of eq. 1 shrink to points (their centres kept one radius
    apart); at |q1| = a2 and beyond there is no solution."""
    a1, a2, dl = P0.a1, P0.a2, P0.L - P0.l
    q1 = sign * a2 * (1 - eps)
    r = math.sqrt(max(a2 * a2 - q1 * q1, 0.0))
    th = math.acos((r / 2 - dl) / a1)
    res = _check_configuration([q1, th, th])
    _assert_engines_agree(res)
    if eps > 0:
        assert res["rust"]["fk"].ok and res["ref"]["fk"].ok
    else:
        assert isinstance(res["rust"]["fk"].exc, WorkspaceError)


@pytest.mark.parametrize("eps", [1e-1, 1e-3, 1e-6, 1e-9, 1e-12, 1e-13, 1e-14, 1e-15, 1e-16, 0.0, -1e-16, -1e-9])
@pytest.mark.parametrize("sign", [1, -1])
def test_approach_parallelogram_x2_to_a5(eps, sign) -> None:
    """|x2| -> a5 (q2 and q3 far apart): the parallelogram goes flat, sin θ_H -> 0."""
    q = _q_at_x2(sign * P0.a5 * (1 - eps))
    res = _check_configuration(q)
    _assert_engines_agree(res, allow_boundary=abs(eps) <= 1e-15)
    assert res["rust"]["fk"].ok  # position FK does not need the parallelogram
    if eps >= 1e-12:
        assert res["rust"]["id"].ok
    else:
        assert not res["rust"]["id"].ok


@pytest.mark.parametrize("eps", [1e-1, 1e-3, 1e-6, 1e-9, 1e-12, 1e-15, 1e-16, 0.0, -1e-16, -1e-15, -1e-9])
def test_approach_reach_boundary_det_jq_to_zero(eps) -> None:
    """IK at the reach boundary (both RSS limbs stretched): det Jq -> 0. IK gives finite q
    with FK(IK(x)) = x, or WorkspaceError just beyond; everything at q stays finite."""
    x = np.array([0.0, 0.0, X3_REACH * (1 - eps)])
    outs = {e: outcome(lambda: make(e).ik(x), f"{e}.ik") for e in ENGINES}
    assert category(outs["rust"]) == category(outs["ref"]), outs
    o = outs["rust"]
    if not o.ok:
        assert isinstance(o.exc, WorkspaceError) and eps < 0, o
        return
    np.testing.assert_allclose(outs["ref"].value, o.value, atol=1e-7)
    q = o.value
    np.testing.assert_allclose(Rust().fk(q), x, atol=1e-9)
    _, jq = Rust().jac(q)
    if abs(eps) <= 1e-12:
        assert abs(np.linalg.det(jq)) < 1e-12  # the reach singularity itself
    _assert_engines_agree(_check_configuration(q))


@pytest.mark.regression(
    reason="was a BUG: position FK with (nearly) coincident circles of eq. 1 (any point of the circle "
    "solves eq. 1) returns a point chosen by round-off instead of raising SingularityError; only "
    "exact d2 == 0 is checked (core and reference)",
)
@pytest.mark.parametrize("engine", list(ENGINES))
def test_fk_with_coincident_circles_is_singular(engine) -> None:
    # Table 1, q2 = q3 = 2π/3: L - l + a1 cos q = 0, both circles have the same centre
    eng = make(engine)
    t = 2 * math.pi / 3
    xs = [outcome(lambda: eng.fk([0.0, t + d, t]), "fk") for d in (0.0, 3e-16, 1e-15)]
    if all(o.ok for o in xs):
        spread = np.ptp([o.value for o in xs], axis=0).max()
        pytest.fail(f"FK returned points {spread:.3f} m apart for q changed by 1e-15 rad")
    assert all(isinstance(o.exc, SingularityError) for o in xs[:2]), xs


# ============================================================================================
# 3. singular and near-singular configurations; the user threshold
# ============================================================================================


@pytest.mark.parametrize("engine,fn", engine_fns(Q_FNS))
def test_det_jx_singularity_raises(engine, fn) -> None:
    args = dict(GOOD, q=Q_SINGULAR)
    if fn in ("fk", "jac"):  # documented: defined up to and including singular configurations
        o = outcome(lambda: call(make(engine), fn, args), fn)
        assert o.ok
        if fn == "jac":
            assert abs(np.linalg.det(o.value[0])) / P0.a2**2 < 1e-6
        return
    exc = raises_cleanly(lambda: call(make(engine), fn, args, "distributed"), SingularityError)
    assert "det Jx" in str(exc)


def test_singular_threshold_is_documented_and_settable() -> None:
    assert asymbot_rs.DEFAULT_SINGULAR_TOL == ref.DET_TOL == ref.PAR_TOL == asymbot.Mechanism().singular_tol
    configs = [[0.0, e, e] for e in (1e-2, 1e-4, 1e-5)] + [_q_at_x2(P0.a5 * (1 - e)) for e in (1e-4, 1e-8)]
    for q in configs:
        jx, _ = Rust().jac(q)
        x2 = Rust().fk(q)[1]
        v = min(abs(np.linalg.det(jx)) / P0.a2**2, math.sqrt(P0.a5**2 - x2**2) / P0.a5)
        for fn in DYN_FNS:
            args = dict(GOOD, q=np.asarray(q))
            assert outcome(lambda: call(Rust(tol=v / 2), fn, args), fn).ok
            exc = raises_cleanly(lambda: call(Rust(tol=v * 2), fn, args), SingularityError)
            assert f"{v * 2:e}"[:4] in str(exc) or "tol" in str(exc), str(exc)


@pytest.mark.parametrize("tol", [NAN, INF, -INF, -1e-12])
def test_singular_tol_must_be_finite_and_non_negative(tol) -> None:
    exc = raises_cleanly(lambda: asymbot.Mechanism(singular_tol=tol), ParameterError)
    assert "singular_tol" in str(exc)


@pytest.mark.parametrize(
    "fn",
    [
        pytest.param(f, marks=[] if f == "fd" else pytest.mark.regression(
            reason="was a BUG: with singular_tol=0 an exactly singular q (det Jx = 0) is not refused: "
            "mass_matrix returns NaN quietly, the others raise a plain AsymbotError "
            "'... too large for double precision' instead of SingularityError",
        ))
        for f in DYN_FNS
    ],
)
def test_exact_singularity_with_zero_threshold(fn) -> None:
    # powers of two: at q = 0 the circles of eq. 1 are exactly tangent, det Jx = 0 exactly
    p = Params(L=0.5, l=0.25, a1=0.25, a2=0.5)
    q = np.zeros(3)
    np.testing.assert_array_equal(Rust(p, tol=0.0).fk(q), [0.0, 0.0, 0.0])
    assert isinstance(outcome(lambda: call(Ref(p), fn if fn != "fd" else "id", dict(GOOD, q=q))).exc,
                      SingularityError)
    o = outcome(lambda: call(Rust(p, tol=0.0), fn, dict(GOOD, q=q)), f"rust.{fn} at det Jx = 0")
    assert isinstance(o.exc, SingularityError), o


# ============================================================================================
# 4. invalid parameters
# ============================================================================================

POSITIVE = ("L", "l", "a1", "a2", "a4", "a5", "a6", "m1", "m2", "m3", "m4", "m5", "m6")
NON_NEGATIVE = ("M", "I_AC", "I_CE", "I_par", "fv1", "fv2", "fv3", "fc1", "fc2", "fc3", "v_eps")

INVALID = [pytest.param(f, v, id=f"{f}={v}") for f in POSITIVE for v in (0.0, -0.0, -1e-300, -1.0)] + [
    pytest.param(f, v, id=f"{f}={v}") for f in NON_NEGATIVE for v in (-1e-300, -1.0)
]


@pytest.mark.parametrize("field,value", INVALID)
def test_invalid_parameter_value(field, value) -> None:
    for build in (
        lambda: Params(**{field: value}),
        lambda: P0.replace(**{field: value}),
        lambda: asymbot.Mechanism({field: value}),
    ):
        exc = raises_cleanly(build, ParameterError)
        assert field in str(exc), str(exc)


@pytest.mark.parametrize(
    "changes",
    [
        {"M": 0.0},
        {"I_AC": 0.0, "I_CE": 0.0, "I_par": 0.0},
        {"g": 0.0},
        {"g": -9.81},
        {"M": 1e3, "g": 1e3},
        {"m1": 1e-12, "m2": 1e-12, "m3": 1e-12, "m4": 1e-12, "m5": 1e-12, "m6": 1e-12},
        {"I_AC": 1e3, "I_CE": 1e3, "I_par": 1e3},
        {"fv1": 1.0, "fc2": 2.0, "v_eps": 1e-300},
    ],
    ids=["M=0", "I=0", "g=0", "g<0", "big M,g", "tiny masses", "big I", "friction"],
)
@pytest.mark.parametrize("engine,fn", engine_fns(Q_FNS))
def test_valid_edge_parameters_give_finite_results(engine, fn, changes) -> None:
    p = P0.replace(**changes)
    for model in MODELS:
        o = outcome(lambda: call(make(engine, p), fn, GOOD, model), f"{engine}.{fn}")
        assert o.ok, o
        if engine == "rust" and has("ref", fn):
            want = call(Ref(p), fn, GOOD, model)
            for a, b in zip(o.value if isinstance(o.value, tuple) else (o.value,),
                            want if isinstance(want, tuple) else (want,)):
                np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * max(1.0, np.abs(b).max()))


@pytest.mark.parametrize(
    "geometry",
    [
        {"L": 1.0},  # |L - l| - a1 = 0.7 >= a2
        {"L": 0.6, "l": 0.1, "a1": 0.2, "a2": 0.3},  # gap = a2 exactly: the circles only touch
        {"L": 0.1, "l": 1.0},  # l > L: |L - l| counts
        {"a1": 0.01, "a2": 0.05},
    ],
    ids=["L big", "gap = a2", "l > L", "short bars"],
)
def test_geometry_that_cannot_be_assembled(geometry) -> None:
    for build in (lambda: Params(**geometry), lambda: P0.replace(**geometry), lambda: asymbot.Mechanism(geometry)):
        exc = raises_cleanly(build, ParameterError)
        assert "assembled" in str(exc), str(exc)


def test_geometry_just_assemblable_is_usable() -> None:
    # gap = a2 (1 - 1e-12): a sliver of workspace; results finite or documented errors
    p = Params(L=0.6 - 0.3e-12, l=0.1, a1=0.2, a2=0.3)
    for q in ([0.0, 0.0, 0.0], [0.0, 1e-7, 1e-7], [0.0, math.pi / 4, math.pi / 4], [0.0, -1e-7, -1e-7]):
        for e in ENGINES:
            for fn in Q_FNS:
                if has(e, fn):
                    o = outcome(lambda: call(make(e, p), fn, dict(GOOD, q=np.array(q))), f"{e}.{fn}")
                    assert o.ok or isinstance(o.exc, (WorkspaceError, SingularityError)), o


_NON_NUMBERS = {"str": "0.2", "word": "abc", "None": None, "bool": True, "list": [0.2], "complex": 1 + 0j}
_DEFAULT_INERTIA_BUG = pytest.mark.regression(
    reason="was a BUG: Params computes the default slender-rod inertia with float(m1/a1/m2/a2/m5/a5) "
    "before checking the type, so a non-number there raises TypeError (None, list, complex) or "
    "ValueError('could not convert string to float') without naming the parameter")


@pytest.mark.parametrize(
    "field,value",
    [pytest.param(f, v, id=f"{f}-{k}",
                  marks=[_DEFAULT_INERTIA_BUG] if f != "L" and k in ("word", "None", "list", "complex") else [])
     for f in ("L", "a2", "m5") for k, v in _NON_NUMBERS.items()],
)
def test_params_non_numbers_are_rejected(field, value) -> None:
    exc = raises_cleanly(lambda: Params(**{field: value}), ParameterError)
    assert field in str(exc), str(exc)


@pytest.mark.regression(reason="was a BUG: Params rejects numpy scalars other than float64 "
                   "(np.float32, np.int64) as 'not a real number'")
@pytest.mark.parametrize("value", [np.float32(0.2), np.int64(1), np.float16(0.5)], ids=["f32", "i64", "f16"])
def test_params_accept_numpy_scalars(value) -> None:
    p = Params(a4=value)
    assert p.a4 == float(value)


@pytest.mark.regression(reason="was a BUG: Mechanism(params=<not a Params/mapping>) raises "
                   "AttributeError ('int' object has no attribute 'L') instead of TypeError/ParameterError")
@pytest.mark.parametrize("obj", [42, "paper", object(), types.SimpleNamespace(L=0.2)], ids=["int", "str", "object", "partial"])
def test_mechanism_rejects_what_is_not_params(obj) -> None:
    raises_cleanly(lambda: asymbot.Mechanism(obj), (TypeError, ValueError))


@pytest.mark.regression(reason="was a BUG: Mechanism({'L': 'abc'}) raises TypeError where "
                   "Params(L='abc') raises ParameterError")
def test_mechanism_mapping_with_a_non_number() -> None:
    exc = raises_cleanly(lambda: asymbot.Mechanism({"L": "abc"}), ParameterError)
    assert "L" in str(exc)


@pytest.mark.regression(reason="was a BUG: Mechanism({'bogus': 1.0}) says 'parameter (unknown key) "
                   "= NaN must be a field name' without naming the key")
def test_mechanism_mapping_unknown_key_is_named() -> None:
    exc = raises_cleanly(lambda: asymbot.Mechanism({"M": 0.1, "bogus": 1.0}), ParameterError)
    assert "bogus" in str(exc), str(exc)


@pytest.mark.regression(reason="was a BUG: Mechanism(mapping) keeps Table 1's slender-rod inertias "
                   "when m1/a1/m2/a2/m5/a5 change, Params recomputes them: Mechanism({'m1': 1.0}) and "
                   "Mechanism(Params(m1=1.0)) give different distributed torques")
def test_mechanism_mapping_defaults_inertias_like_params() -> None:
    changes = {"m1": 1.0, "a5": 0.3}
    a = asymbot.Mechanism(changes).inverse_dynamics(Q_OK, QD_OK, QDD_OK, model="distributed")
    b = asymbot.Mechanism(Params(**changes)).inverse_dynamics(Q_OK, QD_OK, QDD_OK, model="distributed")
    np.testing.assert_allclose(a, b, rtol=1e-12)


@pytest.mark.parametrize(
    "g",
    [
        0.0,
        -9.81,
        1e3,
        pytest.param(1e10, marks=pytest.mark.regression(reason="was a BUG: M(q) is computed as "
                     "tau(q, 0, e_j) - tau(q, 0, 0), so gravity cancels catastrophically: 4e-7 relative "
                     "error at g = 1e10, 2 % at 1e15, M = 0 at 1e300 (core and reference)")),
        pytest.param(1e15, marks=pytest.mark.regression(reason="was a BUG: see g=1e10")),
        pytest.param(1e300, marks=pytest.mark.regression(reason="was a BUG: see g=1e10")),
    ],
)
@pytest.mark.parametrize("engine", list(ENGINES))
def test_mass_matrix_does_not_depend_on_gravity(engine, g) -> None:
    for model in MODELS:
        want = make(engine).mm(Q_OK, model)
        got = outcome(lambda: make(engine, P0.replace(g=g)).mm(Q_OK, model), "mm")
        assert got.ok, got
        np.testing.assert_allclose(got.value, want, rtol=1e-9, atol=1e-12)


@pytest.mark.regression(reason="was a BUG: with g = 1e300 forward_dynamics raises SingularityError "
                   "'mass matrix (not positive definite)' because M(q) is lost to cancellation")
def test_forward_dynamics_with_huge_gravity() -> None:
    o = outcome(lambda: Rust(P0.replace(g=1e300)).fd(Q_OK, QD_OK, TAU_OK), "fd")
    assert o.ok or not isinstance(o.exc, SingularityError), o


@pytest.mark.parametrize(
    "engine",
    [
        pytest.param(e, marks=pytest.mark.regression(reason="was a BUG: mass_matrix returns NaN quietly "
                     "when the masses are huge (1e308): no overflow check (core and reference)"))
        for e in ENGINES
    ],
)
def test_huge_masses_give_finite_results_or_an_error(engine) -> None:
    p = P0.replace(m1=1e308, m2=1e308, m3=1e308)
    for fn in Q_FNS:
        if has(engine, fn):
            outcome(lambda: call(make(engine, p), fn, GOOD), f"{engine}.{fn}")


# ============================================================================================
# 5. array shapes, dtypes and memory layouts
# ============================================================================================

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
                "id": [(0, 3)], "mm": [(0, 3, 3)], "bias": [(0, 3)], "fd": [(0, 3)]}


@pytest.mark.parametrize("engine,fn", engine_fns())
def test_empty_batch_gives_empty_result(engine, fn) -> None:
    args = {k: np.zeros((0, 3)) for k in GOOD}
    for model in MODELS:
        res = outcome(lambda: call(make(engine), fn, args, model), fn).value
        res = res if isinstance(res, tuple) else (res,)
        assert [np.shape(r) for r in res] == EMPTY_SHAPES[fn]
        assert all(np.asarray(r).dtype == np.float64 for r in res)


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
            for g, w in zip(got.value if isinstance(got.value, tuple) else (got.value,),
                            want.value if isinstance(want.value, tuple) else (want.value,)):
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
    for g, w in zip(got.value if isinstance(got.value, tuple) else (got.value,), want if isinstance(want, tuple) else (want,)):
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
    assert str(exc).startswith("sample 0: ") and getattr(exc, "index", None) == 0, (str(exc), getattr(exc, "index", None))


@pytest.mark.parametrize("value", [{0: 1}, "abc", b"abc", object(), [[0.0, 0.7], [0.9]]],
                         ids=["dict", "str", "bytes", "object", "ragged"])
@pytest.mark.parametrize("engine", list(ENGINES))
def test_non_numeric_state_is_rejected(engine, value) -> None:
    exc = raises_cleanly(lambda: make(engine).fk(value), (ValueError, TypeError))
    assert str(exc)


# ============================================================================================
# 6. unknown keyword values
# ============================================================================================

BAD_MODELS = ["fancy", "", "Lumped", "lumped ", "DISTRIBUTED", "distributed\x00"]


@pytest.mark.parametrize("model", BAD_MODELS, ids=repr)
@pytest.mark.parametrize("engine,fn", engine_fns(MODEL_FNS))
def test_unknown_model(engine, fn, model) -> None:
    exc = raises_cleanly(lambda: call(make(engine), fn, GOOD, model))
    assert category(exc) == "ValueError"
    assert "lumped" in str(exc) and "distributed" in str(exc), str(exc)
    assert model.strip("\x00") in str(exc) or repr(model) in str(exc)


@pytest.mark.regression(reason="was a BUG: model=None/1 raises TypeError in the core but ValueError "
                   "in the reference")
@pytest.mark.parametrize("model", [1, b"lumped", 2.5], ids=["int", "bytes", "float"])
def test_non_string_model_same_class_in_both_engines(model) -> None:
    a = raises_cleanly(lambda: Rust().id(Q_OK, QD_OK, QDD_OK, model=model), BaseException)
    b = raises_cleanly(lambda: Ref().id(Q_OK, QD_OK, QDD_OK, model=model), BaseException)
    assert type(a) is type(b) and isinstance(a, ValueError), (type(a), type(b))


def test_model_none_means_the_default_in_both_engines() -> None:
    for eng in (Rust(), Ref()):
        np.testing.assert_array_equal(eng.id(Q_OK, QD_OK, QDD_OK, model=None), eng.id(Q_OK, QD_OK, QDD_OK, model="lumped"))


@pytest.mark.parametrize("model", ["fancy", ""])
def test_unknown_model_in_simulation_and_control(model) -> None:
    m = asymbot.Mechanism()
    tau = np.zeros((3, 3))
    for build in (
        lambda: m.simulate(HOME, np.zeros(3), tau, 1e-3, model=model),
        lambda: ComputedTorque(m, model),
        lambda: ComputedTorque(m).track(m, np.tile(HOME, (3, 1)), tau, tau, 1e-3, plant_model=model),
    ):
        exc = raises_cleanly(build)
        assert "lumped" in str(exc)


@pytest.mark.parametrize("dt", [NAN, INF, -INF])
@pytest.mark.regression(reason="was a BUG: a non-finite dt in simulate/track is reported as "
                   "'sample 0: q[0] = NaN is not finite' (blaming q) instead of naming dt")
def test_simulation_names_a_bad_time_step(dt) -> None:
    m = asymbot.Mechanism()
    tau = np.tile(m.inverse_dynamics(HOME, np.zeros(3), np.zeros(3)), (3, 1))
    for run in (lambda: m.simulate(HOME, np.zeros(3), tau, dt),
                lambda: ComputedTorque(m).track(m, np.tile(HOME, (3, 1)), tau * 0, tau * 0, dt)):
        exc = raises_cleanly(run)
        assert mentions(str(exc), "dt"), str(exc)


@pytest.mark.regression(reason="was a BUG: ComputedTorque accepts non-finite gains (kp=nan, kd=inf); "
                   "the failure surfaces later in step() as 'qdd[0] = NaN is not finite'")
@pytest.mark.parametrize("gains", [{"kp": NAN}, {"kd": [1.0, INF, 1.0]}], ids=["kp=nan", "kd=inf"])
def test_controller_gains_must_be_finite(gains) -> None:
    raises_cleanly(lambda: ComputedTorque(asymbot.Mechanism(), **gains))


@pytest.mark.regression(reason="was a BUG: ComputedTorque.step(q_des=[nan, ...]) blames 'qdd[0]', an "
                   "argument the caller did not pass")
def test_controller_step_names_the_bad_argument() -> None:
    c = ComputedTorque(asymbot.Mechanism())
    exc = raises_cleanly(lambda: c.step(HOME, np.zeros(3), [NAN, 0.7, 0.7], np.zeros(3), np.zeros(3)))
    assert mentions(str(exc), "q_des"), str(exc)


def test_controller_and_simulation_never_return_garbage() -> None:
    m = asymbot.Mechanism()
    c = ComputedTorque(m)
    z = np.zeros(3)
    for fn in (
        lambda: c.step(HOME, z, [1e300, 0.7, 0.7], [-1e300, 0, 0], z),
        lambda: c.step(HOME, [0, 1e300, 0], HOME, z, z),
        lambda: c.step(Q_OUTSIDE, z, HOME, z, z),
        lambda: c.step(Q_SINGULAR, z, HOME, z, z),
        lambda: m.simulate(HOME, [1e300, 0, 0], np.zeros((2, 3)), 1e-3),
        lambda: m.simulate(Q_OUTSIDE, z, np.zeros((2, 3)), 1e-3),
        lambda: m.simulate(HOME, z, np.array([[0, 0, 0], [1e300, 0, 0]]), 1e-3),
        lambda: m.simulate(HOME, z, np.tile([50.0, 0, 0], (400, 1)), 1e-3),  # drives out of the workspace
    ):
        o = outcome(fn, "controller/simulation")
        assert o.ok or isinstance(o.exc, AsymbotError), o


# ============================================================================================
# 7. parameter files and the command line
# ============================================================================================


@pytest.mark.parametrize(
    "text,key",
    [
        ("L = 0.2\nbogus = 1.0\n", "bogus"),
        ("[params]\nL = 0.2\nbogus = 1.0\n", "bogus"),
        ("[params]\nL = 0.2\n[other]\nx = 1\n", "other"),
        ("i_ac = 0.1\n", "i_ac"),  # names are case sensitive
    ],
    ids=["top-level", "params-table", "extra-table", "wrong-case"],
)
def test_from_toml_unknown_key(tmp_path, text, key) -> None:
    path = tmp_path / "p.toml"
    path.write_text(text)
    exc = raises_cleanly(lambda: Params.from_toml(str(path)), ParameterError)
    assert key in str(exc), str(exc)


@pytest.mark.parametrize(
    "text,word",
    [("L = -0.2\n", "L"), ('L = "x"\n', "L"), ("L = nan\n", "finite"), ("L = inf\n", "finite"),
     ("L = 1.0\n", "assembled"), ("m3 = 0\n", "m3"), ("I_CE = -1e-9\n", "I_CE")],
    ids=["negative", "string", "nan", "inf", "cannot-assemble", "zero-mass", "negative-inertia"],
)
def test_from_toml_bad_value(tmp_path, text, word) -> None:
    path = tmp_path / "p.toml"
    path.write_text(text)
    exc = raises_cleanly(lambda: Params.from_toml(str(path)), ParameterError)
    assert word in str(exc), str(exc)


def test_from_toml_good_file_and_mapping_and_replace(tmp_path) -> None:
    path = tmp_path / "p.toml"
    path.write_text("[params]\nM = 0.0\nI_AC = 0.0\ng = 9.81\na1 = 1\n")
    p = Params.from_toml(str(path))
    assert p.M == 0.0 and p.I_AC == 0.0 and p.a1 == 1.0
    assert raises_cleanly(lambda: Params.from_mapping({"bogus": 1}), ParameterError)
    assert "bogus" in str(raises_cleanly(lambda: P0.replace(bogus=1.0), ParameterError))


def _cli(argv, capsys) -> tuple[int, str]:
    from asymbot import cli

    try:
        rc = cli.main(argv)
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    except BaseException as exc:  # noqa: BLE001
        pytest.fail(f"the CLI crashed with {type(exc).__name__}: {exc}")
    return rc, capsys.readouterr().err


CLI_FILES = {
    "unknown-key": ("L = 0.2\nbogus = 1.0\n", "bogus"),
    "unknown-key-table": ("[params]\nbogus = 1.0\n", "bogus"),
    "negative": ("a2 = -0.3\n", "a2"),
    "string": ('L = "long"\n', "L"),
    "string-bar-length": ('a2 = "long"\n', "a2"),
    "nan": ("m1 = nan\n", "m1"),
    "cannot-assemble": ("L = 1.0\n", "assembled"),
    "leaves-workspace": ("a2 = 0.11\n", "workspace"),
    "missing": (None, "cannot read"),
    "directory": ("<dir>", "cannot read"),
}
CLI_UNPARSABLE = {"syntax": b"L = = 1\n", "binary": b"\xff\xfe\x00", "duplicate": b"L = 0.2\nL = 0.3\n"}


@pytest.mark.parametrize(
    "case",
    [pytest.param(c, marks=[_DEFAULT_INERTIA_BUG] if c == "string-bar-length" else []) for c in CLI_FILES],
)
def test_cli_bad_params_file(tmp_path, capsys, case) -> None:
    text, word = CLI_FILES[case]
    path = tmp_path / "p.toml"
    if text == "<dir>":
        path.mkdir()
    elif text is not None:
        path.write_text(text)
    out = tmp_path / "tau.csv"
    rc, err = _cli(["torques", "--sim", "1", "--dt", "0.01", "--out", str(out), "--params", str(path)], capsys)
    assert rc == 2, (rc, err)
    assert err.startswith("asymbot torques: error: ") and word in err, err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.regression(reason="was a BUG: an unparsable parameter file is reported by the bare "
                   "tomllib/codec message ('Invalid value (at line 1, column 5)') without naming the file")
@pytest.mark.parametrize("case", list(CLI_UNPARSABLE))
def test_cli_unparsable_params_file_is_named(tmp_path, capsys, case) -> None:
    path = tmp_path / "p.toml"
    path.write_bytes(CLI_UNPARSABLE[case])
    rc, err = _cli(["torques", "--out", str(tmp_path / "t.csv"), "--params", str(path)], capsys)
    assert rc == 2
    assert str(path) in err or "p.toml" in err, err


@pytest.mark.parametrize("command", [["reproduce", "--out", "{tmp}/rep", "--no-plots"], ["control", "--sim", "1"]],
                         ids=["reproduce", "control"])
def test_cli_other_commands_report_unknown_key(tmp_path, capsys, command) -> None:
    path = tmp_path / "p.toml"
    path.write_text("bogus = 1.0\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in command] + ["--params", str(path)]
    rc, err = _cli(argv, capsys)
    assert rc == 2 and "bogus" in err, (rc, err)


def test_cli_unknown_option_values(tmp_path, capsys) -> None:
    for argv in (["torques", "--model", "fancy", "--out", "-"], ["torques", "--sim", "3", "--out", "-"],
                 ["torques", "--dt", "nan", "--out", str(tmp_path / "t.csv")],
                 ["torques", "--dt", "-1", "--out", str(tmp_path / "t.csv")]):
        rc, err = _cli(argv, capsys)
        assert rc == 2 and "error" in err, (argv, rc, err)


# ============================================================================================
# 8. batches: the first offending sample, no partial garbage; threads
# ============================================================================================

BAD_ROWS = {
    "workspace": ("q", Q_OUTSIDE, WorkspaceError),
    "singular": ("q", Q_SINGULAR, SingularityError),
    "parallelogram": ("q", _q_at_x2(0.3), WorkspaceError),
    "nan-q": ("q", np.array([0.0, NAN, 0.7]), ValueError),
    "inf-qd": ("qd", np.array([0.0, INF, 0.0]), ValueError),
}
_REF_NAN_FIRST = pytest.mark.regression(
    reason="was a BUG: the reference checks every sample for NaN/inf before any workspace or "
    "singularity check, so it names a later non-finite sample instead of the first offending one")
FIRST_BAD = [
    pytest.param(e, a, b, id=f"{e}-{a}-then-{b}",
                 marks=[_REF_NAN_FIRST] if e == "ref" and b.startswith(("nan", "inf")) and not a.startswith(("nan", "inf")) else [])
    for e in ENGINES
    for a, b in [("workspace", "singular"), ("singular", "workspace"), ("workspace", "nan-q"),
                 ("singular", "inf-qd"), ("parallelogram", "nan-q"), ("nan-q", "workspace"), ("inf-qd", "singular")]
]


@pytest.mark.parametrize("engine,first,second", FIRST_BAD)
def test_batch_names_the_first_offending_sample(engine, first, second) -> None:
    n = 8
    args = {k: np.tile(v, (n, 1)) for k, v in GOOD.items()}
    for i, kind in ((2, first), (5, second)):
        arg, row, _ = BAD_ROWS[kind]
        args[arg][i] = row
    cls = BAD_ROWS[first][2]
    eng = make(engine)
    for fn in ("id", "bias", "mm", "fkm"):
        if not {BAD_ROWS[first][0], BAD_ROWS[second][0]} <= set(ARGS[fn]):
            continue
        exc = raises_cleanly(lambda: call(eng, fn, args, "distributed"), cls)
        assert str(exc).startswith("sample 2: ") and getattr(exc, "index", None) == 2, (fn, str(exc))
        assert category(exc) == category(raises_cleanly(lambda: call(eng, fn, {k: v[2] for k, v in args.items()})))


def test_large_batch_names_the_first_offending_sample() -> None:
    """Long batches run in parallel (rayon) with the GIL released: still the first sample."""
    m = asymbot.Mechanism()
    rng = np.random.default_rng(11)
    n = 50_000
    q = Q_OK + rng.uniform(-0.02, 0.02, (n, 3))
    qd, qdd = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    before = q.copy()
    q[41_000] = Q_OUTSIDE
    q[30_001] = Q_SINGULAR
    qd[17_777, 2] = NAN
    for fn in (lambda: m.inverse_dynamics(q, qd, qdd), lambda: m.bias_forces(q, qd),
               lambda: m.forward_kinematics(q, qd, qdd), lambda: m.forward_dynamics(q, qd, qdd)):
        exc = raises_cleanly(fn)
        assert exc.index == 17_777 and str(exc).startswith("sample 17777: qd"), str(exc)
    exc = raises_cleanly(lambda: m.mass_matrix(q), SingularityError)
    assert exc.index == 30_001
    exc = raises_cleanly(lambda: m.forward_kinematics(q), WorkspaceError)
    assert exc.index == 41_000
    q[[30_001, 41_000]] = before[[30_001, 41_000]]
    assert np.isnan(qd[17_777, 2]) and np.array_equal(q, before)  # inputs untouched
    qd[17_777, 2] = 0.0
    assert all_finite(m.inverse_dynamics(q, qd, qdd))  # the Mechanism still works afterwards


def test_concurrent_calls_match_serial_calls() -> None:
    m = asymbot.Mechanism()
    rng = np.random.default_rng(5)
    jobs: list[Callable[[], Any]] = []
    for n in (3, 70, 700, 6000):
        q = Q_OK + rng.uniform(-0.05, 0.05, (n, 3))
        qd, qdd = rng.normal(size=(n, 3)), 10 * rng.normal(size=(n, 3))
        x = ref.forward_kinematics(P0, q)
        bad = q.copy()
        bad[n // 2] = Q_SINGULAR
        jobs += [
            lambda q=q, qd=qd, qdd=qdd: m.inverse_dynamics(q, qd, qdd, model="distributed"),
            lambda q=q: m.mass_matrix(q),
            lambda q=q, qd=qd, qdd=qdd: m.forward_kinematics(q, qd, qdd),
            lambda x=x: m.inverse_kinematics(x),
            lambda q=q, qd=qd, qdd=qdd: m.forward_dynamics(q, qd, qdd),
            lambda bad=bad, qd=qd, qdd=qdd: m.inverse_dynamics(bad, qd, qdd),  # raises
        ]

    def run(job):
        try:
            return ("ok", job())
        except ValueError as exc:
            return ("err", type(exc), str(exc), exc.index)

    serial = [run(j) for j in jobs]
    for _ in range(3):
        start = threading.Event()

        def threaded(j):
            start.wait(timeout=10)  # all jobs queued first, then released together
            return run(j)

        with ThreadPoolExecutor(8) as pool:
            futures = [pool.submit(threaded, j) for j in jobs * 2]
            start.set()
            results = [f.result() for f in futures]
        for s, t in zip(serial * 2, results):
            assert s[0] == t[0]
            if s[0] == "ok":
                for a, b in zip(s[1] if isinstance(s[1], tuple) else (s[1],), t[1] if isinstance(t[1], tuple) else (t[1],)):
                    np.testing.assert_array_equal(a, b)
            else:
                assert s == t


# ============================================================================================
# 9. property tests (hypothesis)
# ============================================================================================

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


@pytest.mark.parametrize("fn", [pytest.param(k, marks=[_REF_OVERFLOW] if bug else []) for k, (_, bug) in REF_CALLS.items()])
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


AGREE_STATE = dict(q=q_vec(), qd=st.tuples(*[st.one_of(st.floats(-100, 100), st.sampled_from([NAN, INF]))] * 3).map(np.array),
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
        for u, v in zip(a.value if isinstance(a.value, tuple) else (a.value,), b.value if isinstance(b.value, tuple) else (b.value,)):
            scale = max(1.0, float(np.abs(v).max()))
            assert float(np.abs(u - v).max()) <= 1e-6 * scale, (fn, u, v)


GOOD_ROWS = [Q_OK, HOME, np.array([-0.05, 0.9, 0.6]), np.array([0.1, 0.5, 1.2])]
BAD_Q_ROWS = [Q_OUTSIDE, Q_SINGULAR, _q_at_x2(0.3), np.array([NAN, 0.7, 0.7]), np.array([0.0, INF, 0.7]),
              np.array([0.0, 0.0, 0.0])]
row_q = st.one_of(st.sampled_from(GOOD_ROWS), st.sampled_from(GOOD_ROWS), st.sampled_from(BAD_Q_ROWS), q_vec())
row_rate = st.one_of(vec(-5, 5).filter(lambda v: not np.any(np.isfinite(v) & (np.abs(v) > 1e100))),
                     st.sampled_from([QD_OK, np.array([NAN, 0.0, 0.0])]))
#: N = 1 is left out here: test_batch_of_one_names_sample_zero pins the core's (1, 3) bug
batches = st.sampled_from([0, 2, 3, 4, 6]).flatmap(
    lambda n: st.tuples(st.lists(row_q, min_size=n, max_size=n), st.lists(row_rate, min_size=n, max_size=n),
                        st.lists(row_rate, min_size=n, max_size=n)))


@pytest.mark.parametrize("engine", ["rust", pytest.param("ref", marks=_REF_NAN_FIRST)])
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
            np.testing.assert_array_equal(whole.value, want)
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
        for u, v in zip(o.value if isinstance(o.value, tuple) else (o.value,), want.value if isinstance(want.value, tuple) else (want.value,)):
            np.testing.assert_array_equal(u, v)
            assert np.asarray(u).dtype == np.float64
    else:
        assert str(o.exc) == str(want.exc)
