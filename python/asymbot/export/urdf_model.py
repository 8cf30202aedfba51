"""The mechanism as a URDF tree plus its loop closures in an Extended-URDF side file.

URDF describes trees only. The Extended URDF of Batto, de Matteis and Mansard (2025) keeps
the URDF as it is and puts what a tree cannot say in a YAML file beside it: the closed loops
(``closed_loop``, pairs of frames whose origins, for a ``3d`` closure, coincide), their
``type`` and the actuated joints (``name_mot``). Pinocchio's own URDF parser reads the tree;
the side file's pairs become loop constraints (:func:`load_urdf` builds them for
:class:`asymbot.validate.ClosedChain`; the authors' ``example-parallel-robots`` loader turns
them into Pinocchio ``RigidConstraintModel``\\ s). It was preferred to SDFormat, which can
describe the loops in one file, because ROS tools (robot_state_publisher, RViz) read URDF and
not SDFormat, and the Extended URDF leaves the URDF untouched for them.

The tree is :func:`asymbot.multibody.cut_tree` with the parallelogram's orientation closure in
its point form (:meth:`~asymbot.multibody.CutTree.with_point_closures`: a second, massless
bar whose end meets body I), since the Extended URDF knows point and frame contacts only.
That closure is planar, so one of its three rows (along x1) is identically satisfied: 9 rows,
8 independent. URDF has no spherical joint: each spherical joint of the tree is three
revolute joints about x1, x2 and x3 in turn (``C_rx``, ``C_ry``, ``C_rz``, two massless links
between them), singular only where the distal bar lies along x1, i.e. at |q1| = a2, the edge
of the workspace. Joint names: ``q1``, ``q2``, ``q3`` for the actuators, the tree's names
otherwise; every frame of the tree (E_bar, E_plat, …) is a massless link on a fixed joint.

The frame is the paper's, with x3 pointing **down**: gravity is (0, 0, +g). URDF has no place
for gravity, so the side file carries it as an extra ``gravity`` entry (loaders of the
Extended URDF ignore keys they do not know); in a ROS scene with z up, mount the base link
turned by π about x.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from ..robot import multibody
from ..robot.params import Params
from ..robot.types import Model, check_model
from .mujoco_model import BAR_RADIUS, JOINT_RADIUS, joint_name, num, vec

#: Name of the URDF's root link (the fixed base; the world frame of the conventions).
BASE = "base"
#: URDF requires effort and velocity limits; the paper gives none. Actuated joints get this
#: (N or N·m, m/s or rad/s), passive joints an effort limit of 0 (nothing drives them).
UNLIMITED = 1e6
#: Axes of the three revolute joints that stand for a spherical joint, in order.
CARDAN = (("rx", (1.0, 0.0, 0.0)), ("ry", (0.0, 1.0, 0.0)), ("rz", (0.0, 0.0, 1.0)))


def _tree(p: Params) -> multibody.CutTree:
    return multibody.cut_tree(p).with_point_closures()


def cardan_angles(R: np.ndarray) -> tuple[float, float, float]:
    """Angles (a, b, c) with R = Rx(a) Ry(b) Rz(c), b in [−π/2, π/2]."""
    b = math.asin(max(-1.0, min(1.0, float(R[0, 2]))))
    a = math.atan2(-float(R[1, 2]), float(R[2, 2]))
    c = math.atan2(-float(R[0, 1]), float(R[0, 0]))
    return a, b, c


def _link(j: multibody.Joint, tree: multibody.CutTree) -> str:
    """The URDF link moved by joint ``j``: its body's name, or the joint's for a massless one."""
    b = tree.body(j.name)
    return b.name if b is not None else f"{j.name}_link"


def joint_positions(params: Params | None = None, q=(0.0, math.pi / 4, math.pi / 4)) -> dict[str, float]:
    """Every joint of :func:`urdf`'s tree by name with the loops closed at the actuated ``q``
    (3,): what a ``sensor_msgs/JointState`` of the robot holds."""
    p = Params.coerce(params)
    tree = _tree(p)
    c = multibody.joint_coordinates(p, q)
    out: dict[str, float] = {}
    for j in tree.joints:
        if j.kind == "spherical":
            for (suffix, _), angle in zip(CARDAN, cardan_angles(np.asarray(c[j.name]))):
                out[f"{j.name}_{suffix}"] = angle
        else:
            out[joint_name(j)] = float(c[j.name])  # type: ignore[arg-type]
    return out


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -float(R[2, 0]))))
    roll = math.atan2(float(R[2, 1]), float(R[2, 2]))
    yaw = math.atan2(float(R[1, 0]), float(R[0, 0]))
    return roll, pitch, yaw


def _cylinder(end: np.ndarray) -> tuple[np.ndarray, tuple[float, float, float], float]:
    """Origin, rpy and length of a URDF cylinder (along its z) from 0 to ``end``."""
    length = float(np.linalg.norm(end))
    R = multibody.smallest_rotation(np.array([0.0, 0.0, 1.0]), end / length)
    return end / 2, _rpy(R), length


def urdf(params: Params | None = None, model: Model = "distributed") -> str:
    """The URDF (an XML string) of the mechanism's tree with the masses of ``model``
    ("lumped": point masses, "distributed": rods); its loops are in :func:`closures`."""
    check_model(model)
    p = Params.coerce(params)
    tree = _tree(p)
    L: list[str] = []
    w = L.append
    platform = _link(tree.joint(tree.platform), tree)

    def attrs(**kv: object) -> str:
        return " ".join(f"{k}={quoteattr(str(v))}" for k, v in kv.items())

    def visuals(ends: list[np.ndarray], joint_sphere: bool, material: str = "bar") -> None:
        for e in ends:
            if np.linalg.norm(e) > 1e-12:
                o, rpy, length = _cylinder(e)
                w(f"    <visual><origin {attrs(xyz=vec(o), rpy=vec(rpy))}/>"
                  f"<geometry><cylinder {attrs(radius=num(BAR_RADIUS), length=num(length))}/></geometry>"
                  f"<material {attrs(name=material)}/></visual>")
        if joint_sphere:
            w(f'    <visual><geometry><sphere {attrs(radius=num(JOINT_RADIUS))}/></geometry>'
              '<material name="joint"/></visual>')

    def link(name: str, body: multibody.Body | None, ends: list[np.ndarray], joint_sphere: bool) -> None:
        if body is None and not ends and not joint_sphere:
            w(f"  <link {attrs(name=name)}/>")
            return
        w(f"  <link {attrs(name=name)}>")
        if body is not None:
            i = body.inertia(model)
            I = np.asarray(i.inertia)
            w(f"    <inertial><origin {attrs(xyz=vec(i.com), rpy='0 0 0')}/><mass {attrs(value=num(i.mass))}/>"
              f"<inertia {attrs(ixx=num(I[0, 0]), ixy=num(I[0, 1]), ixz=num(I[0, 2]), iyy=num(I[1, 1]))} "
              f"{attrs(iyz=num(I[1, 2]), izz=num(I[2, 2]))}/></inertial>")
        visuals(ends, joint_sphere, "platform" if name == platform else "bar")
        w("  </link>")

    def joint(name: str, kind: str, parent: str, child: str, xyz, axis, actuated: bool, span: float) -> None:
        effort = UNLIMITED if actuated else 0.0
        w(f"  <joint {attrs(name=name, type=kind)}>")
        w(f"    <parent {attrs(link=parent)}/><child {attrs(link=child)}/>")
        w(f"    <origin {attrs(xyz=vec(xyz), rpy='0 0 0')}/>")
        if axis is not None:
            w(f"    <axis {attrs(xyz=vec(axis))}/>")
            limits = attrs(lower=num(-span), upper=num(span), effort=num(effort), velocity=num(UNLIMITED))
            w(f"    <limit {limits}/>")
        w("  </joint>")

    w('<?xml version="1.0"?>')
    w(f"<!-- asymbot export: the tree of the 2RSS+PPaP robot ({model} masses), SI units, x3 pointing down "
      "(gravity +g along z); its loop closures are in the Extended-URDF side file beside it -->")
    w(f"<robot {attrs(name='asymbot')}>")
    w('  <material name="bar"><color rgba="0.2 0.4 0.8 1"/></material>')
    w('  <material name="platform"><color rgba="0.7 0.13 0.13 1"/></material>')
    w('  <material name="joint"><color rgba="0.9 0.6 0.1 1"/></material>')
    w('  <material name="base"><color rgba="0.5 0.5 0.5 1"/></material>')
    A, B = (np.asarray(tree.joint(n).placement) for n in ("A", "B"))
    o, rpy, length = _cylinder(B - A)
    w(f"  <link {attrs(name=BASE)}>")
    w(f"    <visual><origin {attrs(xyz=vec(A + o), rpy=vec(rpy))}/>"
      f"<geometry><cylinder {attrs(radius=num(BAR_RADIUS), length=num(length))}/></geometry>"
      '<material name="base"/></visual>')
    w("  </link>")
    reach = p.a1 + p.a2 + p.a5 + p.L + p.l  # no coordinate of the closed mechanism goes further
    for j in tree.joints:
        parent = BASE if j.parent is None else _link(tree.joint(j.parent), tree)
        child = _link(j, tree)
        ends = [np.asarray(k.placement, dtype=float) for k in tree.joints if k.parent == j.name]
        ends += [np.asarray(f.placement, dtype=float) for f in tree.frames if f.joint == j.name]
        if j.kind == "spherical":
            names = [f"{j.name}_{s}" for s, _ in CARDAN]
            links = [f"{n}_link" for n in names[:-1]] + [child]
            up = parent
            for k, ((_, axis), name, lk) in enumerate(zip(CARDAN, names, links)):
                joint(name, "revolute", up, lk, j.placement if k == 0 else (0, 0, 0), axis, False, math.pi)
                if lk != child:
                    link(lk, None, [], False)
                up = lk
        else:
            kind = "revolute" if j.kind == "revolute" else "prismatic"
            span = math.pi if j.kind == "revolute" else reach
            joint(joint_name(j), kind, parent, child, j.placement, j.axis, j.actuated is not None, span)
        link(child, tree.body(j.name), ends, True)
        for f in tree.frames:
            if f.joint == j.name:
                joint(f"{f.name}_joint", "fixed", child, f.name, f.placement, None, False, 0.0)
                link(f.name, None, [], False)
    w("</robot>")
    return "\n".join(L) + "\n"


def closures(params: Params | None = None) -> str:
    """The Extended-URDF side file (YAML) of :func:`urdf`: the loop closures, the actuated
    joints and, as an asymbot addition, gravity."""
    p = Params.coerce(params)
    tree = _tree(p)

    def seq(items: list[str]) -> str:
        return "[" + ", ".join(items) + "]"

    lines = [
        "# Extended URDF (Batto, de Matteis & Mansard, 2025): the loop closures of the asymbot URDF.",
        "# E, F: the platform's spherical joints; G: the parallelogram's second bar meeting body I",
        "# (a planar loop: its row along x1 repeats, 9 rows of which 8 are independent).",
        "closed_loop: " + seq([seq([c.a, c.b]) for c in tree.points]),
        "type: " + seq(["3d"] * len(tree.points)),
        "name_mot: " + seq([joint_name(tree.joint(n)) for n in tree.actuated]),
        "# asymbot addition, ignored by Extended-URDF loaders: gravity in the base frame (m/s^2; x3 points down)",
        "gravity: " + seq([num(g) for g in tree.gravity]),
    ]
    return "\n".join(lines) + "\n"


def configuration(model: Any, positions: Mapping[str, float]) -> np.ndarray:
    """Pinocchio configuration vector of ``model`` (read from :func:`urdf`) holding the joint
    positions ``positions`` (by name, e.g. :func:`joint_positions`)."""
    q = np.zeros(model.nq)
    for name, value in positions.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def load_urdf(urdf_file: str, closures_file: str, model: str = "urdf", rank: int | None = None) -> Any:
    """Pinocchio's model of ``urdf_file`` (its own URDF parser) closed by the loops of the
    side file ``closures_file``: an :class:`asymbot.validate.ClosedChain` whose mass model is
    called ``model``. ``rank``: the number of independent closure rows (all by default; 8 for
    asymbot's own files). Needs Pinocchio and PyYAML (``pip install 'asymbot[validate]'``)."""
    import yaml

    from ..analysis import pinocchio_model
    from ..analysis.validate import ClosedChain

    pin = pinocchio_model.load()
    with open(closures_file, encoding="utf-8") as fh:
        side = yaml.safe_load(fh)
    kinds = {str(k).lower() for k in side["type"]}
    if kinds != {"3d"}:
        raise ValueError(f"{closures_file}: only 3d closures are supported, got {sorted(kinds)}")
    m = pin.buildModelFromUrdf(urdf_file)
    if "gravity" in side:
        m.gravity = pin.Motion(np.asarray(side["gravity"], dtype=float), np.zeros(3))
    return ClosedChain(pin, {model: m}, [tuple(c) for c in side["closed_loop"]], [], side["name_mot"], rank)
