"""Shared pieces of the bad-input audit (the ``test_errors_*.py`` files).

Bad input gets a clear error, never a crash, a panic across the binding or a silent NaN.
The audit covers, for the compiled core (``asymbot.Mechanism``) and the numpy reference
(``asymbot.reference``) alike, one file per kind of bad input:

* ``test_errors_nonfinite.py``: NaN / ±inf in q, q̇, q̈, x, τ and in every parameter;
* ``test_errors_workspace.py``: configurations outside the workspace (FK without a real
  solution, unreachable IK targets, the parallelogram asked for |x2| >= a5) and arbitrarily
  close approaches to those limits;
* ``test_errors_singular.py``: singular and near-singular configurations (det Jx -> 0,
  det Jq -> 0) and the user threshold;
* ``test_errors_params.py``: invalid parameters (lengths, masses, inertias, geometry that cannot
  be assembled);
* ``test_errors_arrays.py``: array shapes, dtypes and memory layouts;
* ``test_errors_keywords.py``: unknown keyword values (model, time step, controller gains);
* ``test_errors_cli.py``: unknown keys in parameter files (``Params``, the CLI);
* ``test_errors_batches.py``: batched calls (the first offending sample is named), concurrent
  calls from threads;
* ``test_errors_properties.py``: hypothesis property tests over random inputs, shapes and
  parameters.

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
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import asymbot
import asymbot_rs
from asymbot import reference as ref
from asymbot.errors import ParameterError, SingularityError, WorkspaceError
from asymbot.params import Params

#: every audit file sets ``pytestmark = QUIET``: bad input makes numpy warn, on purpose
QUIET = pytest.mark.filterwarnings("ignore::RuntimeWarning")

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


def parts(res: Any) -> tuple[Any, ...]:
    """A result as a tuple of its arrays (``jacobians`` and FK with rates return several)."""
    return res if isinstance(res, tuple) else (res,)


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
    return " or ".join(c.__name__ for c in parts(cls))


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

    def idd(self, q, qd, qdd, model="lumped"):
        return self.m.inverse_dynamics_derivatives(q, qd, qdd, model=model)

    def fdd(self, q, qd, tau, model="lumped"):
        return self.m.forward_dynamics_derivatives(q, qd, tau, model=model)

    def kd(self, q, qd, qdd):
        return self.m.kinematics_derivatives(q, qd, qdd)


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
    "idd": ("q", "qd", "qdd"),
    "fdd": ("q", "qd", "tau"),
    "kd": ("q", "qd", "qdd"),
}
MODEL_FNS = ("id", "mm", "bias", "fd", "idd", "fdd")
Q_FNS = ("fk", "fkm", "jac", "id", "mm", "bias", "fd", "idd", "fdd", "kd")
DYN_FNS = ("fkm", "id", "mm", "bias", "fd", "idd", "fdd", "kd")  # need Jx⁻¹ and the parallelogram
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


# --------------------------------------------------------------------------------------------
# configurations and markers that several files use
# --------------------------------------------------------------------------------------------


def q_at_x2(x2: float) -> np.ndarray:
    """q that puts the platform at x2 (q2 and q3 far apart), x1 = 0 and x3 = 0.3 m (0.2 m
    beyond a5, where x3 = 0.3 m is out of reach)."""
    return ref.inverse_kinematics(P0, [0.0, x2, 0.3 if abs(x2) <= P0.a5 * (1 + 1e-9) else 0.2])


DEFAULT_INERTIA_BUG = pytest.mark.regression(
    reason="was a BUG: Params computes the default slender-rod inertia with float(m1/a1/m2/a2/m5/a5) "
    "before checking the type, so a non-number there raises TypeError (None, list, complex) or "
    "ValueError('could not convert string to float') without naming the parameter")


REF_NAN_FIRST = pytest.mark.regression(
    reason="was a BUG: the reference checks every sample for NaN/inf before any workspace or "
    "singularity check, so it names a later non-finite sample instead of the first offending one")
