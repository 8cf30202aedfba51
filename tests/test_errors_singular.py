"""Bad-input audit: singular and near-singular configurations; the user threshold.

The rules are in bad_input.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import asymbot
import asymbot_rs
from asymbot import reference as ref
from asymbot.errors import ParameterError, SingularityError
from asymbot.params import Params
from bad_input import (
    DYN_FNS,
    GOOD,
    INF,
    NAN,
    P0,
    Q_FNS,
    Q_SINGULAR,
    QUIET,
    Ref,
    Rust,
    call,
    engine_fns,
    has,
    make,
    outcome,
    q_at_x2,
    raises_cleanly,
)

pytestmark = QUIET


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
    configs = [[0.0, e, e] for e in (1e-2, 1e-4, 1e-5)] + [q_at_x2(P0.a5 * (1 - e)) for e in (1e-4, 1e-8)]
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
    # the reference's counterpart: inverse dynamics where it has no such function
    assert isinstance(outcome(lambda: call(Ref(p), fn if has("ref", fn) else "id", dict(GOOD, q=q))).exc,
                      SingularityError)
    o = outcome(lambda: call(Rust(p, tol=0.0), fn, dict(GOOD, q=q)), f"rust.{fn} at det Jx = 0")
    assert isinstance(o.exc, SingularityError), o


