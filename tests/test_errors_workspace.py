"""Bad-input audit: outside the workspace, and arbitrarily close approaches to its boundary.

The rules are in bad_input.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asymbot import reference as ref
from asymbot.errors import SingularityError, WorkspaceError
from bad_input import (
    DYN_FNS,
    ENGINES,
    GOOD,
    P0,
    Q_FNS,
    QUIET,
    X3_REACH,
    Outcome,
    Rust,
    call,
    category,
    engine_fns,
    has,
    make,
    outcome,
    q_at_x2,
    raises_cleanly,
)

pytestmark = QUIET


OUTSIDE_Q = {
    # (Table 1 has a1 + L - l = a2: at q = 0 the two circles of eq. 1 touch, a singularity
    # that round-off no longer puts outside; see test_approach_fk_boundary_tangent_circles)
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
# above the base, where the home elbow branch assembles the platform with det Jx < 0 (further up,
# x3 <= -0.15, the arms fold over and det Jx > 0 again: the working mode, see
# test_arms_folded_over_the_base_are_the_working_mode)
OTHER_MODE_X = [[0.0, 0.0, -0.05], [0.0, 0.0, -0.1], [0.01, 0.02, -0.1]]


@pytest.mark.parametrize("x", OTHER_MODE_X, ids=["x3=-0.05", "x3=-0.1", "off-axis"])
@pytest.mark.parametrize("engine", list(ENGINES))
def test_inverse_kinematics_of_the_other_assembly_mode(engine, x) -> None:
    eng = make(engine)
    o = outcome(lambda: eng.ik(x), "ik")
    if o.ok:  # if it answers, the answer must be right
        np.testing.assert_allclose(eng.fk(o.value), x, atol=1e-9, err_msg="FK(IK(x)) != x")
    assert isinstance(o.exc, WorkspaceError), o


@pytest.mark.parametrize("engine", list(ENGINES))
def test_arms_folded_over_the_base_are_the_working_mode(engine) -> None:
    """x = (0, 0, -0.3): the arms folded up over the base carry the platform above it with
    det Jx > 0, so the working mode (det Jx > 0, not "the larger-x3 root") reaches it."""
    eng = make(engine)
    x = np.array([0.0, 0.0, -0.3])
    o = outcome(lambda: eng.ik(x), "ik")
    assert o.ok, o
    np.testing.assert_allclose(eng.fk(o.value), x, atol=1e-12)
    det_jx = np.linalg.det(ref.jacobians(P0, o.value)[0])
    assert det_jx > 0.5 * P0.a2**2


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("engine,fn", engine_fns(Q_FNS))
def test_parallelogram_asked_for_x2_beyond_a5(engine, fn, sign) -> None:
    q = q_at_x2(sign * 0.3)  # |x2| = 0.3 m > a5 = 0.25 m, reachable by the RSS limbs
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
    """Table 1 near q = 0, where a1 + L - l = a2: the two circles of eq. 1 are nearly tangent
    and det Jx -> 0. At the tangent itself (eps = 0, and eps <= 1e-8 where cos eps rounds to
    1) the position is the touching point, and the calls that need velocities report the
    singularity: round-off (h² ≈ -1.4e-17 m²) does not put it outside the workspace."""
    q = [0.0, eps, eps]
    res = _check_configuration(q)
    _assert_engines_agree(res)
    assert res["rust"]["fk"].ok and res["ref"]["fk"].ok
    if abs(eps) <= 1e-8:
        assert isinstance(res["rust"]["id"].exc, SingularityError), res["rust"]["id"]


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
    q = q_at_x2(sign * P0.a5 * (1 - eps))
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


