"""asymbot.export: the MJCF model in MuJoCo and the URDF with its Extended-URDF side file in
Pinocchio's own parser, both against the closed form; ``asymbot export``."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from asymbot import Mechanism, Params, cli, export, multibody, paper
from asymbot import validate as V
from asymbot.export import mujoco_model as M
from asymbot.export import urdf_model as U
from asymbot.types import MODELS

HOME = np.array([0.0, math.pi / 4, math.pi / 4])


@pytest.fixture(scope="module")
def p() -> Params:
    return Params.paper().replace(M=0.2)


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


def _states(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack([rng.uniform(-0.08, 0.08, n), np.pi / 4 + rng.uniform(-0.4, 0.4, (n, 2))])


# -- MJCF ------------------------------------------------------------------------------------


@pytest.mark.parametrize("model", MODELS)
def test_mjcf_compiles_with_the_description(mujoco, p, model):
    m = mujoco.MjModel.from_xml_string(export.mjcf(p, model))
    tree = multibody.cut_tree(p)
    assert (m.nq, m.nv, m.nu, m.neq) == (14, 12, 3, 3)
    np.testing.assert_array_equal(m.opt.gravity, [0.0, 0.0, p.g])
    assert m.opt.timestep == M.TIMESTEP and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    # motors tau1..tau3, in that order, on q1..q3, gear 1, no control limits
    for k in range(3):
        assert m.actuator(k).name == f"tau{k + 1}"
        assert m.joint(int(m.actuator_trnid[k, 0])).name == f"q{k + 1}"
        assert m.actuator_gear[k, 0] == 1.0 and not m.actuator_ctrllimited[k]
    assert [m.joint(k).type for k in range(3)] and m.joint("q1").type == mujoco.mjtJoint.mjJNT_SLIDE
    assert m.joint("q2").type == m.joint("q3").type == mujoco.mjtJoint.mjJNT_HINGE
    # masses and inertias: the description's, principal moments raised to MIN_INERTIA
    for b in tree.bodies:
        i = b.inertia(model)
        body = m.body(b.name)
        assert body.mass[0] == pytest.approx(i.mass, rel=1e-15)
        moments = np.maximum(np.linalg.eigvalsh(np.asarray(i.inertia)), M.MIN_INERTIA)
        np.testing.assert_allclose(np.sort(body.inertia), np.sort(moments), rtol=1e-12, atol=1e-18)
    for k in range(m.neq):
        np.testing.assert_allclose(m.eq_solref[k], M.SOLREF)
        np.testing.assert_allclose(m.eq_solimp[k], M.SOLIMP)
    # capsules: the base line, the rail, the four RSS bars, the parallelogram, the platform's two
    # halves and its slide's rod
    assert sum(m.geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE) == 10
    assert not np.any(m.geom_contype) and not np.any(m.geom_conaffinity)


def test_home_keyframe_is_qpos0_at_rest_holding_gravity(mujoco, p):
    """qpos0 (the reference pose of the constraints' softness) is the assembled home pose, and
    the home keyframe is that pose at rest with the gravity torques as controls."""
    m = mujoco.MjModel.from_xml_string(export.mjcf(p))
    key = m.key("home")
    np.testing.assert_allclose(key.qpos, m.qpos0, atol=1e-15)
    np.testing.assert_array_equal(key.qvel, 0.0)
    np.testing.assert_allclose(key.ctrl, Mechanism(p).gravity_forces(HOME, model="distributed"), rtol=1e-15)
    np.testing.assert_allclose(key.qpos, export.mujoco_qpos(p, HOME), atol=1e-15)


def test_mujoco_qpos_closes_the_loops(mujoco, p, rng):
    m = mujoco.MjModel.from_xml_string(export.mjcf(p))
    d = mujoco.MjData(m)
    q = _states(rng, 20)
    full = export.mujoco_qpos(p, q)
    assert full.shape == (20, 14)
    x = Mechanism(p).forward_kinematics(q)
    act = [m.jnt_qposadr[m.joint(f"q{k + 1}").id] for k in range(3)]
    for qi, qpos, xi in zip(q, full, x):
        d.qpos[:] = qpos
        mujoco.mj_forward(m, d)
        np.testing.assert_array_equal(d.qpos[act], qi)
        for c in ("E", "F"):
            np.testing.assert_allclose(d.site(f"{c}_bar").xpos, d.site(f"{c}_plat").xpos, atol=1e-15)
        np.testing.assert_allclose(d.xmat[m.body("I").id].reshape(3, 3), np.eye(3), atol=1e-15)
        np.testing.assert_allclose(d.xpos[m.body("platform").id], xi, atol=1e-15)
        np.testing.assert_allclose(d.efc_pos, 0.0, atol=1e-13)  # every equality satisfied (MuJoCo's round-off)
    with pytest.raises(ValueError, match="shape"):
        export.mujoco_qpos(p, [0.0, 0.8])


@pytest.mark.parametrize("half_turn", [False, True])
def test_quaternion_of_rotations(rng, half_turn):
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = math.pi * (1 - 1e-9) if half_turn else rng.uniform(-3, 3)
        w, *v = M._quat(multibody.rotation(axis, angle))
        assert w >= 0
        np.testing.assert_allclose([w, *v], np.sign(math.cos(angle / 2)) * np.r_[math.cos(angle / 2),
                                   math.sin(angle / 2) * axis], atol=1e-14)


def test_mjcf_in_pinocchio_reproduces_the_closed_form(tmp_path, p):
    """Pinocchio's MJCF parser reads the same file into the same tree (its joint coordinates
    are MuJoCo's qpos, the ``ref`` offsets included: mujoco_qpos closes the loops there) and,
    closed by the description's constraints, gives the closed-form torques; the difference is
    MIN_INERTIA (1e-10 kg m²) on the point masses and the rods' own axes."""
    pin = pytest.importorskip("pinocchio")
    tree = multibody.cut_tree(p)
    rng = np.random.default_rng(3)
    q, qd, qdd = _states(rng, 8), rng.normal(0, 2, (8, 3)), rng.normal(0, 40, (8, 3))
    mech = Mechanism(p)
    for model, tol in (("lumped", 1e-8), ("distributed", 1e-9)):
        path = tmp_path / f"{model}.xml"
        path.write_text(export.mjcf(p, model), encoding="utf-8")
        m = pin.buildModelFromMJCF(str(path))
        m.gravity = pin.Motion(np.asarray(tree.gravity), np.zeros(3))  # MJCF's <option gravity> is MuJoCo's
        chain = V.ClosedChain(pin, {model: m}, [(c.a, c.b) for c in tree.points],
                              [(c.frame, c.axis) for c in tree.orientations], ["q1", "q2", "q3"])
        worst = 0.0
        for qi, qdi, qddi in zip(q, qd, qdd):
            qpos, guess, at = export.mujoco_qpos(p, qi), np.zeros(m.nq), 0
            for j in tree.joints:  # MuJoCo's qpos follows the description; Pinocchio's quaternions are (x, y, z, w)
                k = m.joints[m.getJointId(M.joint_name(j))].idx_q
                if j.kind == "spherical":
                    guess[k : k + 4] = np.roll(qpos[at : at + 4], -1)
                    at += 4
                else:
                    guess[k] = qpos[at]
                    at += 1
            assert np.max(np.abs(chain._residual(guess))) < 1e-14
            qt = chain.close(qi, guess, 1e-13)
            v, a, Jc = chain.motion(qt, qi, qdi, qddi)
            tau, _, _ = chain.actuator_forces(qt, v, a, Jc, model)
            worst = max(worst, float(V.relative_errors(tau, mech.inverse_dynamics(qi, qdi, qddi, model=model))[0]))
        assert worst < tol, (model, worst)


def test_mjcf_rejects_unknown_model(p):
    with pytest.raises(ValueError, match="model"):
        export.mjcf(p, "point")  # type: ignore[arg-type]


# -- URDF ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def urdf_files(tmp_path_factory, p):
    out = tmp_path_factory.mktemp("urdf")
    files = {}
    for model in MODELS:
        paths = export.write("urdf", str(out / f"robot_{model}.urdf"), p, model)
        assert paths == [str(out / f"robot_{model}.urdf"), str(out / f"robot_{model}.yaml")]
        files[model] = paths
    return files


def test_urdf_is_a_tree_with_the_description(urdf_files, p):
    root = ET.parse(urdf_files["distributed"][0]).getroot()
    joints = {j.get("name"): j for j in root.iter("joint")}
    assert {"q1", "q2", "q3", "C_rx", "C_ry", "C_rz", "D_rx", "D_ry", "D_rz", "P", "I", "X", "P2"} <= set(joints)
    children = [j.find("child").get("link") for j in root.iter("joint")]
    assert len(children) == len(set(children))  # every link has one parent: a tree
    links = {link.get("name") for link in root.iter("link")}
    assert set(children) | {U.BASE} == links
    masses = {link.get("name"): float(link.find("inertial/mass").get("value"))
              for link in root.iter("link") if link.find("inertial") is not None}
    assert masses == {b.name: b.distributed.mass for b in multibody.cut_tree(p).bodies}
    assert joints["q1"].get("type") == "prismatic" and joints["q2"].get("type") == "revolute"


def test_side_file_is_extended_urdf(urdf_files):
    yaml = pytest.importorskip("yaml")
    with open(urdf_files["lumped"][1], encoding="utf-8") as fh:
        side = yaml.safe_load(fh)
    assert side["closed_loop"] == [["E_bar", "E_plat"], ["F_bar", "F_plat"], ["G_bar", "G_plat"]]
    assert side["type"] == ["3d"] * 3 and side["name_mot"] == ["q1", "q2", "q3"]
    assert side["gravity"] == [0, 0, 9.81]


def test_cardan_angles_invert_the_joint_chain(rng):
    for _ in range(20):
        axis = rng.normal(size=3)
        R = multibody.rotation(axis / np.linalg.norm(axis), rng.uniform(-1.5, 1.5))
        a, b, c = U.cardan_angles(R)
        back = multibody.rotation((1, 0, 0), a) @ multibody.rotation((0, 1, 0), b) @ multibody.rotation((0, 0, 1), c)
        np.testing.assert_allclose(back, R, atol=1e-14)


def test_urdf_in_pinocchio_reproduces_the_closed_form(urdf_files, p):
    """Pinocchio's URDF parser reads the tree, the side file's closures close it, and its RNEA
    with the actuator-force solve of asymbot.validate gives the closed-form torques, on the
    paper's simulation 2 and on random states."""
    pin = pytest.importorskip("pinocchio")
    pytest.importorskip("yaml")
    mech = Mechanism(p)
    sim = paper.simulation(2, p, dt=0.05)
    rng = np.random.default_rng(7)
    q = np.vstack([sim.q, _states(rng, 10)])
    qd = np.vstack([sim.qd, rng.normal(0, 2, (10, 3))])
    qdd = np.vstack([sim.qdd, rng.normal(0, 40, (10, 3))])
    rank = multibody.cut_tree(p).with_point_closures().rank
    for model in MODELS:
        chain = U.load_urdf(*urdf_files[model], model=model, rank=rank)
        assert isinstance(chain.model, pin.Model) and chain.nc == 9
        np.testing.assert_array_equal(chain.model.gravity.linear, [0, 0, p.g])
        assert sum(i.mass for i in chain.model.inertias) == pytest.approx(2 * p.m1 + 2 * p.m2 + p.m3 + p.M + p.m4
                                                                          + p.m5 + p.m6, rel=1e-14)
        worst = 0.0
        for qi, qdi, qddi in zip(q, qd, qdd):
            guess = U.configuration(chain.model, export.joint_positions(p, qi))
            assert np.max(np.abs(chain._residual(guess))) < 1e-15  # the positions already close the loops
            qt = chain.close(qi, guess, 1e-13)
            v, a, Jc = chain.motion(qt, qi, qdi, qddi)
            tau, _, res = chain.actuator_forces(qt, v, a, Jc, model)
            assert res < 1e-12
            worst = max(worst, float(V.relative_errors(tau, mech.inverse_dynamics(qi, qdi, qddi, model=model))[0]))
        assert worst < 1e-12, model


def test_load_refuses_other_closure_types(urdf_files, tmp_path):
    pytest.importorskip("pinocchio")
    pytest.importorskip("yaml")
    side = tmp_path / "six.yaml"
    side.write_text("closed_loop: [[E_bar, E_plat]]\ntype: [6d]\nname_mot: [q1, q2, q3]\n", encoding="utf-8")
    with pytest.raises(ValueError, match="only 3d"):
        U.load_urdf(urdf_files["lumped"][0], str(side))


# -- the command line ------------------------------------------------------------------------


def test_export_command(tmp_path, capsys, p):
    assert cli.main(["export", "--out", str(tmp_path / "robot.xml")]) == 0
    assert (tmp_path / "robot.xml").read_text(encoding="utf-8") == export.mjcf(None, "distributed")
    toml = tmp_path / "p.toml"
    toml.write_text("M = 0.2\n", encoding="utf-8")
    assert cli.main(["export", "--format", "urdf", "--out", str(tmp_path / "r.txt"), "--params", str(toml),
                     "--model", "lumped"]) == 0
    assert (tmp_path / "r.txt").read_text(encoding="utf-8") == export.urdf(p, "lumped")
    assert (tmp_path / "r.yaml").read_text(encoding="utf-8") == export.closures(p)
    assert "wrote" in capsys.readouterr().out
    assert cli.main(["export", "--out", str(tmp_path / "robot.json")]) == 2
    assert "--format" in capsys.readouterr().err
    assert cli.main(["export", "--out", str(tmp_path / "missing" / "robot.urdf")]) == 1
    with pytest.raises(ValueError, match="unknown export format"):
        export.write("sdf", str(tmp_path / "x.sdf"))
    assert cli.main(["export", "--format", "urdf", "--out", str(tmp_path / "robot.yaml")]) == 2
    assert "overwritten" in capsys.readouterr().err
