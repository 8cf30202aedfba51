"""The cut-tree description (asymbot.multibody) and its Pinocchio model (asymbot.pinocchio_model)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from asymbot import Params, multibody, pinocchio_model
from asymbot import reference as ref
from asymbot import validate as V
from asymbot.types import MODELS


@pytest.fixture(scope="module")
def p() -> Params:
    return Params.paper().replace(M=0.3, I_AC=1e-3, I_CE=2e-3, I_par=3e-3)


def test_tree_is_well_formed(p):
    tree = multibody.cut_tree(p)
    names = [j.name for j in tree.joints]
    assert len(set(names)) == len(names)
    for i, j in enumerate(tree.joints):  # parents come first
        assert j.parent is None or j.parent in names[:i], j
        assert (j.axis is None) == (j.kind == "spherical"), j
    assert {b.joint for b in tree.bodies} <= set(names)
    assert {f.joint for f in tree.frames} <= set(names)
    frames = {f.name for f in tree.frames}
    assert all({c.a, c.b} <= frames for c in tree.points)
    assert all(c.frame in frames for c in tree.orientations)
    assert [c.name for c in tree.points] == ["E", "F"]
    assert tree.actuated == ("H", "A", "B") and tree.n_constraints == 7
    assert tree.platform in names and tree.gravity == (0.0, 0.0, p.g)
    with pytest.raises(KeyError):
        tree.joint("Z")


def test_masses_and_inertias(p):
    tree = multibody.cut_tree(p)
    total = 2 * p.m1 + 2 * p.m2 + p.m3 + p.M + p.m4 + p.m5 + p.m6
    for model in MODELS:
        assert sum(b.inertia(model).mass for b in tree.bodies) == pytest.approx(total, rel=1e-15)
    assert all(np.all(np.asarray(b.lumped.inertia) == 0.0) for b in tree.bodies)
    rotational = {b.name: np.diag(b.distributed.inertia) for b in tree.bodies}
    # rods: the same moment about both axes across the bar, none about its own axis
    np.testing.assert_array_equal(rotational["AC"], [p.I_AC, 0, p.I_AC])
    np.testing.assert_array_equal(rotational["DF"], [p.I_CE, p.I_CE, 0])
    np.testing.assert_array_equal(rotational["parallelogram"], [p.I_par, p.I_par, 0])
    assert all(not np.any(rotational[name]) for name in ("slider", "I", "platform"))
    assert all(b.lumped.com == b.distributed.com for b in tree.bodies)


def test_pinocchio_model_follows_the_tree(p):
    pin = pytest.importorskip("pinocchio")
    tree = multibody.cut_tree(p)
    for model in MODELS:
        m = pinocchio_model.build(tree, model)
        assert [m.names[i] for i in range(1, m.njoints)] == [j.name for j in tree.joints]
        assert m.nq == 14 and m.nv == 12  # two spherical joints (4 + 4 / 3 + 3), six one-dof
        np.testing.assert_array_equal(m.gravity.linear, tree.gravity)
        assert sum(i.mass for i in m.inertias) == pytest.approx(2 * p.m1 + 2 * p.m2 + p.m3 + p.M + p.m4 + p.m5 + p.m6)
    assert isinstance(m, pin.Model)


@pytest.mark.parametrize("q", [[0.0, math.pi / 4, math.pi / 4], [0.02, 0.7, 0.9], [-0.1, 1.1, 0.5]])
def test_points_are_those_of_the_conventions(p, q):
    """Pinocchio's joint origins and cut frames, once the loops are closed, are the points of
    docs/conventions.md at the closed-form x."""
    pytest.importorskip("pinocchio")
    mech = V.pinocchio_mechanism(p)
    qt = mech.solve_position(np.array(q))
    d, m = mech.data, mech.model
    mech._residual(qt)  # placements at qt
    q1, q2, q3 = q
    x = ref.forward_kinematics(p, q)
    h0 = multibody.H0
    s = math.sqrt(p.a5**2 - x[1] ** 2)
    want = {
        "A": [0, -p.L, 0], "B": [0, p.L, 0],
        "C": [0, -p.L - p.a1 * math.cos(q2), p.a1 * math.sin(q2)],
        "D": [0, p.L + p.a1 * math.cos(q3), p.a1 * math.sin(q3)],
        "H": [q1, 0, h0], "P": [q1, 0, h0], "I": [q1, x[1], h0 + s], "X": x,
    }
    for name, point in want.items():
        np.testing.assert_allclose(d.oMi[m.getJointId(name)].translation, point, atol=1e-13, err_msg=name)
    for frame, point in {"E_plat": x - [0, p.l, 0], "E_bar": x - [0, p.l, 0],
                         "F_plat": x + [0, p.l, 0], "F_bar": x + [0, p.l, 0]}.items():
        np.testing.assert_allclose(d.oMf[m.getFrameId(frame)].translation, point, atol=1e-13, err_msg=frame)


def test_point_realization_of_the_parallelogram(p):
    """The parallelogram's second bar: a massless joint hinged on the slider, one point contact
    instead of the orientation closure, one repeated row."""
    tree = multibody.cut_tree(p)
    full = tree.with_point_closures()
    assert [j.name for j in full.joints] == [j.name for j in tree.joints] + ["P2"]
    assert full.orientations == () and [c.name for c in full.points] == ["E", "F", "G"]
    assert (tree.n_constraints, tree.rank, full.n_constraints, full.rank) == (7, 7, 9, 8)
    assert full.body("P2") is None and full.bodies == tree.bodies
    with pytest.raises(ValueError, match="without a point realization"):
        dataclasses.replace(tree, realizations=()).with_point_closures()


def test_point_realization_has_the_same_dynamics(pin, p):
    """Pinocchio's model of the realized tree, closed by its 9 rows (rank 8), gives the closed
    form's torques as the cut tree does."""
    from asymbot import Mechanism

    full = multibody.cut_tree(p).with_point_closures()
    chain = V.ClosedChain(pin, {m: pinocchio_model.build(full, m) for m in MODELS},
                          [(c.a, c.b) for c in full.points], [], full.actuated, full.rank)
    mech = Mechanism(p)
    for qa, qd, qdd in ([0.02, 0.7, 0.9], [1, -2, 0.5], [10, 5, -20]), ([-0.05, 1.0, 0.6], [0.3, 1, 2], [-5, 8, 3]):
        q0 = np.zeros(chain.model.nq)
        for name, c in multibody.joint_coordinates(p, qa).items():
            j = chain.model.joints[chain.model.getJointId(name)]
            q0[j.idx_q : j.idx_q + j.nq] = pin.Quaternion(np.asarray(c)).coeffs() if np.ndim(c) == 2 else c
        assert np.max(np.abs(chain._residual(q0))) < 1e-15
        qt = chain.close(qa, q0, 1e-13)
        v, a, Jc = chain.motion(qt, qa, qd, qdd)
        for model in MODELS:
            tau, _, res = chain.actuator_forces(qt, v, a, Jc, model)
            ref = mech.inverse_dynamics(qa, qd, qdd, model=model)
            assert V.relative_errors(tau, ref)[0] < 1e-12 and res < 1e-12, model


@pytest.fixture(scope="module")
def pin():
    return pytest.importorskip("pinocchio")


@pytest.mark.parametrize("q", [[0.0, math.pi / 4, math.pi / 4], [0.05, 0.6, 1.0], [-0.1, 1.1, 0.5]])
def test_joint_coordinates_close_the_loops(pin, p, q):
    """The closed-form joint coordinates put every joint where Pinocchio's loop-closure solve
    puts it, close the cuts and keep body I from turning."""
    tree = multibody.cut_tree(p).with_point_closures()
    coords = multibody.joint_coordinates(p, q)
    assert set(coords) == {j.name for j in tree.joints}
    placed = multibody.placements(tree, coords)
    at = multibody.frame_positions(tree, placed)
    for c in tree.points:
        np.testing.assert_allclose(at[c.a], at[c.b], atol=1e-15, err_msg=c.name)
    np.testing.assert_allclose(placed["I"][0], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(placed["X"][1], ref.forward_kinematics(p, q), atol=1e-15)
    mech = V.pinocchio_mechanism(p)
    qt = mech.solve_position(np.array(q))
    mech._residual(qt)
    for j in multibody.cut_tree(p).joints:
        np.testing.assert_allclose(placed[j.name][1], mech.data.oMi[mech.model.getJointId(j.name)].translation,
                                   atol=1e-13, err_msg=j.name)
    with pytest.raises(ValueError, match="parallelogram cannot reach"):
        multibody.joint_coordinates(p, q, [0.0, 2 * p.a5, 0.3])


def test_rotation_and_placements_of_the_neutral_tree(p):
    np.testing.assert_allclose(multibody.rotation((1.0, 0.0, 0.0), math.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    tree = multibody.cut_tree(p)
    placed = multibody.placements(tree, {})
    assert all(np.array_equal(R, np.eye(3)) for R, _ in placed.values())
    np.testing.assert_array_equal(placed["C"][1], [0, -p.L - p.a1, 0])
    np.testing.assert_array_equal(placed["I"][1], [0, 0, multibody.H0 + p.a5])


@pytest.mark.parametrize("v", [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0.6, -0.8, 0), (0, 0.6, 0.8)])
def test_smallest_rotation(v):
    u = np.array([0.0, 0.0, 1.0])
    R = multibody.smallest_rotation(u, np.asarray(v, dtype=float))
    np.testing.assert_allclose(R @ u, v, atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0)
