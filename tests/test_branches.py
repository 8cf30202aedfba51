"""Elbow branches and assembly modes: mech.branches(q) and the branch= of the inverse
kinematics, whose round trips hold on every branch (q = (0, -1.2, -1.2), both elbows in,
comes back as itself with branch="in", and as the home branch's (0, 0.133, 0.133) without it)."""

from __future__ import annotations

import numpy as np
import pytest

import asymbot

HOME = np.array([0.0, np.pi / 4, np.pi / 4])


def _wrapped(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_both_elbows_in_round_trip_on_their_branch() -> None:
    mech = asymbot.Mechanism()
    q = np.array([0.0, -1.2, -1.2])
    x = mech.forward_kinematics(q)
    np.testing.assert_array_equal(mech.branches(q), [-1, -1, 1])  # both elbows in, working mode
    np.testing.assert_allclose(mech.inverse_kinematics(x), [0, 0.1330686, 0.1330686], atol=1e-7)  # the home branch
    for branch in ("in", ("in", "in"), ["in", "in"], [-1, -1], mech.branches(q)[:2]):
        np.testing.assert_allclose(mech.inverse_kinematics(x, branch=branch), q, atol=1e-12)
    np.testing.assert_array_equal(mech.branches(HOME), [1, 1, 1])
    assert mech.inverse_kinematics(mech.forward_kinematics(HOME), branch="out") == pytest.approx(HOME, abs=1e-15)


def test_round_trips_on_every_branch(rng) -> None:
    mech = asymbot.Mechanism()
    q = np.column_stack([rng.uniform(-0.05, 0.05, 4000), rng.uniform(-np.pi, np.pi, (4000, 2))])
    x, ok, _ = mech.forward_kinematics(q, errors="mask")
    m = mech.margins(q[ok])
    keep = (np.min(np.abs(m[:, 1:3]), axis=1) > 1e-3) & (m[:, 0] > 1e-3)  # clear of the singularities
    q, x = q[ok][keep], x[ok][keep]
    signs = mech.branches(q)
    assert {tuple(s) for s in signs[:, :2]} == {(1, 1), (1, -1), (-1, 1), (-1, -1)}  # every branch is sampled
    back = mech.inverse_kinematics(x, branch=signs[:, :2])  # one branch per sample
    np.testing.assert_allclose(_wrapped(back - q), 0.0, atol=1e-9)  # IK∘FK
    assert np.all(np.abs(back[:, 1:]) <= np.pi)
    for branch in ("out", "in", ("out", "in"), ("in", "out")):
        qb, okb, code = mech.inverse_kinematics(x, branch=branch, errors="mask")
        np.testing.assert_allclose(mech.forward_kinematics(qb[okb]), x[okb], atol=1e-9)  # FK∘IK where it assembles
        assert set(np.unique(code[~okb])) <= {5}  # the others assemble only in the other mode
        want = [1 if b == "out" else -1 for b in ((branch, branch) if isinstance(branch, str) else branch)]
        assert okb.sum() > 100 and np.all(mech.branches(qb[okb])[:, :2] == want)  # on the branch asked for


def test_branches_at_a_given_assembly() -> None:
    mech = asymbot.Mechanism()
    x = mech.forward_kinematics(HOME)
    other = np.array([0.0, 0.0, 2 * 0.2 * np.sin(np.pi / 4) - x[2]])  # the det Jx < 0 root of the same q
    np.testing.assert_array_equal(mech.branches(HOME, x), [1, 1, 1])
    np.testing.assert_array_equal(mech.branches(HOME, other)[2], -1)
    with pytest.raises(asymbot.WorkspaceError, match="other assembly mode"):
        mech.inverse_kinematics(other)
    np.testing.assert_allclose(mech.inverse_kinematics(other, assembly="any"), HOME, atol=1e-12)


@pytest.mark.parametrize("branch", ["up", ("out",), ("out", "sideways"), [1, 0], [[1, 1]] * 3, 2, [0.5, 1]])
def test_bad_branches_are_value_errors(branch) -> None:
    mech = asymbot.Mechanism()
    with pytest.raises(ValueError, match="branch must be 'out', 'in'"):
        mech.inverse_kinematics(np.tile(mech.forward_kinematics(HOME), (2, 1)), branch=branch)
