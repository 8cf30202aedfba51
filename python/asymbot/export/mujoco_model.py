"""The mechanism as an MJCF model for MuJoCo: :func:`mjcf` writes it, :func:`mujoco_qpos`
gives its full configuration for an actuated q.

The model is the cut tree of :mod:`asymbot.multibody`: one body per joint of the tree, the
cut points E and F closed by ``connect`` equalities between sites, the parallelogram by a
``joint`` equality (the rotation of body I, the sum of the bar's angle and I's, is zero).
Bodies are written at the home pose q = (0, π/4, π/4), and every hinge and slide joint has
its home coordinate as ``ref``, so that MuJoCo's reference configuration qpos0 is the
assembled home pose: the viewer opens on it, and MuJoCo computes the constraints'
softness there, at a regular pose of the closed mechanism, rather than in the tree's
unassembled neutral pose. Hinge and slide coordinates keep the meaning of the tree's (q1, q2
and q3 are the actuated coordinates themselves); a ball joint's quaternion is its rotation
from the home pose.

Solver settings (``<option>``, see :data:`TIMESTEP` and :data:`SOLREF`): a 0.1 ms step,
RK4, the Newton solver (the problem has equality constraints only, so its cost is quadratic
and one Newton step solves it) to a 1e-12 tolerance, and equality constraints as stiff as
MuJoCo allows: ``solimp`` impedance 0.9999 (MuJoCo's maximum; the regularization, the part
of the constraint force that is given up, is (1 − d)/d ≈ 1e-4 of the constraint's inverse
inertia) and a ``solref`` time constant of twice the step (MuJoCo's floor for stability) with
critical damping. With them the loops stay closed to about 1e-10 m along the check's move
(:mod:`asymbot.export.mujoco_check`; figures in ``docs/export.md``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from xml.sax.saxutils import quoteattr

import numpy as np

from ..robot import multibody
from ..robot.params import Params
from ..robot.types import Model, check_model

#: The home pose q = (q1 m, q2 rad, q3 rad) of the ``home`` keyframe and of qpos0.
HOME = (0.0, math.pi / 4, math.pi / 4)
#: Integration step (s). Each control is held over one step (zero-order hold), which delays
#: the applied torque by half a step on average, so the joints trail a move by about
#: (step/2)·|q̇|: at 0.1 ms, 5.6e-5 rad for the check's 0.5 s quintic move (peak 1.1 rad/s;
#: the requirement is 1e-4), and 10 000 RK4 steps of this model take about half a second.
TIMESTEP = 1e-4
#: Equality constraints: time constant (2 steps, MuJoCo's floor) and damping ratio, at the
#: default step.
SOLREF = (2 * TIMESTEP, 1.0)
#: Equality constraints: impedance 0.9999 (MuJoCo's maximum) everywhere.
SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
#: Smallest principal moment of inertia (kg m²) of a body: MuJoCo needs a positive-definite
#: inertia, and the tree's point masses (every body of the lumped model) and the rods' moment
#: about their own axis are zero. Raising them to this changes the lumped model's torques by
#: about 1e-10 N m per rad/s² of the bars' angular accelerations, the distributed model's by
#: the same through the distal bars' turning about their own axis, which the closed form
#: leaves out.
MIN_INERTIA = 1e-10
#: Radii (m) of the capsules drawn for the bars and of the spheres drawn at the joints.
BAR_RADIUS = 0.008
JOINT_RADIUS = 0.014


def joint_name(j: multibody.Joint) -> str:
    """The exported name of a joint: ``q1``, ``q2``, ``q3`` for the actuated ones, the tree's
    name otherwise."""
    return j.name if j.actuated is None else f"q{j.actuated + 1}"


def _quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of the rotation matrix ``R`` (Shepperd's method:
    from its largest component, well conditioned for every rotation)."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + t)
        qv = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + 2 * R[0, 0] - t)
        qv = [(R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 + 2 * R[1, 1] - t)
        qv = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + 2 * R[2, 2] - t)
        qv = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4]
    out = np.array(qv) / np.linalg.norm(qv)
    return -out if out[0] < 0 else out


def num(v: float) -> str:
    """``v`` as an XML attribute: the shortest repr that reads back exactly, "0" for zero."""
    return repr(float(v)) if v != 0.0 else "0"


def vec(v: Iterable[float]) -> str:
    """``v`` as an XML attribute: its components by :func:`num`, space-separated."""
    return " ".join(num(c) for c in v)


def _positive(inertia: np.ndarray) -> np.ndarray:
    """``inertia`` with every principal moment below :data:`MIN_INERTIA` raised to it."""
    w, V = np.linalg.eigh(inertia)
    if np.all(w >= MIN_INERTIA):
        return inertia
    return (V * np.maximum(w, MIN_INERTIA)) @ V.T


def _home(p: Params) -> dict[str, multibody.Coordinate]:
    return multibody.joint_coordinates(p, HOME)


def mujoco_qpos(params: Params | None = None, q=HOME) -> np.ndarray:
    """MuJoCo's full configuration (nq = 14) of :func:`mjcf`'s model with the loops closed at
    the actuated ``q`` (3,) or ``q`` (N, 3) → (N, 14): hinge and slide coordinates, and for
    each ball joint its quaternion (w, x, y, z) from the home pose. Needs no MuJoCo."""
    p = Params.coerce(params)
    qa = np.asarray(q, dtype=float)
    if qa.shape[-1:] != (3,) or qa.ndim > 2:
        raise ValueError(f"q must have shape (3,) or (N, 3), got {qa.shape}")
    tree, home = multibody.cut_tree(p), _home(p)
    from ..robot.mechanism import Mechanism

    x = np.atleast_2d(Mechanism(p).forward_kinematics(np.atleast_2d(qa)))
    rows = []
    for qi, xi in zip(np.atleast_2d(qa), x):
        c = multibody.joint_coordinates(p, qi, xi)
        row: list[float] = []
        for j in tree.joints:
            if j.kind == "spherical":
                row.extend(_quat(np.asarray(home[j.name]).T @ np.asarray(c[j.name])))
            else:
                row.append(float(c[j.name]))  # type: ignore[arg-type]
        rows.append(row)
    out = np.array(rows)
    return out[0] if qa.ndim == 1 else out


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.depth = 0

    def tag(self, element: str, close: bool = True, **attrs: object) -> None:
        text = " ".join(f"{k}={quoteattr(str(v))}" for k, v in attrs.items() if v is not None)
        self.lines.append("  " * self.depth + f"<{element}{' ' + text if text else ''}{'/' if close else ''}>")
        if not close:
            self.depth += 1

    def end(self, name: str) -> None:
        self.depth -= 1
        self.lines.append("  " * self.depth + f"</{name}>")

    def comment(self, text: str) -> None:
        self.lines.append("  " * self.depth + f"<!-- {text} -->")


def _parallelogram_equality(
    tree: multibody.CutTree, home: dict[str, multibody.Coordinate]
) -> tuple[str, str, float, float]:
    """(joint1, joint2, a0, a1) of the joint equality that holds the orientation closure:
    the frame's rotation about the closure axis is the signed sum of the two hinge angles on
    its path from the world, and MuJoCo's joint equality is joint1 − ref1 = a0 + a1 (joint2 −
    ref2)."""
    (closure,) = tree.orientations
    frame = next(f for f in tree.frames if f.name == closure.frame)
    path: list[multibody.Joint] = []
    name: str | None = frame.joint
    while name is not None:
        j = tree.joint(name)
        path.append(j)
        name = j.parent
    hinges = [j for j in path if j.kind == "revolute"]
    axis = np.asarray(closure.axis)
    signs = [float(np.asarray(j.axis) @ axis) for j in hinges]
    if len(hinges) != 2 or any(abs(abs(s) - 1.0) > 1e-12 for s in signs):
        raise ValueError(f"orientation closure {closure.name}: expected two hinges about its axis on the path")
    (j1, s1), (j2, s2) = zip(hinges, signs)
    a1 = -s2 / s1
    r1, r2 = float(home[j1.name]), float(home[j2.name])  # type: ignore[arg-type]
    return joint_name(j1), joint_name(j2), a1 * r2 - r1, a1


def mjcf(params: Params | None = None, model: Model = "distributed", timestep: float = TIMESTEP) -> str:
    """The MJCF model (an XML string) of the mechanism with the masses of ``model``
    ("lumped": point masses, "distributed": rods), for MuJoCo ≥ 3.2 (connect equalities
    between sites). See the module docstring for the modelling and the solver settings;
    ``timestep`` (s) changes the step, and the constraints' time constant with it (2 steps)."""
    check_model(model)
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be finite and > 0, got {timestep}")
    p = Params.coerce(params)
    tree = multibody.cut_tree(p)
    home = _home(p)
    from ..robot.mechanism import Mechanism

    hold = Mechanism(p).gravity_forces(np.array(HOME), model=model)
    w = _Writer()
    w.tag("mujoco", close=False, model=f"{tree.name} ({model} masses)")
    w.comment(
        "asymbot export: the 2RSS+PPaP robot as a cut tree closed by equality constraints; SI units; "
        "x3 points down, so gravity is +g along z"
    )
    w.tag("compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    w.tag(
        "option", close=False, timestep=num(timestep), gravity=vec(tree.gravity), integrator="RK4",
        solver="Newton", iterations="50", tolerance="1e-12",
    )
    w.tag("flag", energy="enable")
    w.end("option")
    w.tag("default", close=False)
    w.tag("equality", solref=vec((2 * timestep, SOLREF[1])), solimp=vec(SOLIMP))
    w.tag("joint", limited="false", damping="0", armature="0")
    w.tag("geom", contype="0", conaffinity="0", group="1")
    w.tag("site", size="0.004", group="3")
    w.end("default")
    w.tag("visual", close=False)
    w.tag("global", azimuth="90", elevation="0")
    w.tag("headlight", ambient="0.35 0.35 0.35", diffuse="0.6 0.6 0.6")
    w.end("visual")
    w.tag("worldbody", close=False)
    w.tag("light", name="top", pos="0 0 -1.5", dir="0 0 1", directional="true")
    # looking at the robot from +x1 with x3 (down) pointing down the image
    w.tag("camera", name="front", pos=vec((1.4, 0.0, 0.2)), xyaxes=vec((0, -1, 0, 0, 0, -1)))
    w.comment("the fixed base (welded to the world): the line through A and B, the slider's rail along x1")
    w.tag("body", close=False, name="base")
    # a welded body's inertia does not enter MuJoCo's dynamics; other MJCF readers (Pinocchio's)
    # want every body to have one
    w.tag("inertial", pos="0 0 0", mass=num(MIN_INERTIA), diaginertia=vec([MIN_INERTIA] * 3))
    A, B = (np.asarray(tree.joint(n).placement) for n in ("A", "B"))
    rail = np.asarray(tree.joint("H").placement)
    w.tag("geom", name="base_line", type="capsule", size=num(BAR_RADIUS), fromto=vec((*A, *B)), rgba="0.5 0.5 0.5 1")
    w.tag(
        "geom", name="rail", type="capsule", size=num(BAR_RADIUS / 2),
        fromto=vec((*(rail - [p.a2, 0, 0]), *(rail + [p.a2, 0, 0]))), rgba="0.5 0.5 0.5 1",
    )
    children = {j.name: [c for c in tree.joints if c.parent == j.name] for j in tree.joints}
    frames = {j.name: [f for f in tree.frames if f.joint == j.name] for j in tree.joints}

    def body(j: multibody.Joint) -> None:
        c = home[j.name]
        pos = np.asarray(j.placement, dtype=float)
        quat = None
        if j.kind == "revolute":
            quat = _quat(multibody.rotation(j.axis, float(c)))  # type: ignore[arg-type]
        elif j.kind == "prismatic":
            pos = pos + float(c) * np.asarray(j.axis)  # type: ignore[arg-type]
        else:
            quat = _quat(np.asarray(c))
        b = tree.body(j.name)
        name = b.name if b else j.name
        w.tag("body", close=False, name=name, pos=vec(pos), quat=None if quat is None else vec(quat))
        kind = {"revolute": "hinge", "prismatic": "slide", "spherical": "ball"}[j.kind]
        w.tag(
            "joint", name=joint_name(j), type=kind, axis=None if j.axis is None else vec(j.axis),
            ref=None if j.kind == "spherical" else num(float(c)),  # type: ignore[arg-type]
        )
        if b is not None:
            i = b.inertia(model)
            I = _positive(np.asarray(i.inertia, dtype=float))
            full = (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
            w.tag("inertial", pos=vec(i.com), mass=num(i.mass), fullinertia=vec(full))
        # what to draw: a capsule to every child joint and every frame (the platform's in red), a
        # sphere at the joint, and for a slide on a moving body its rod, as long as at home
        ends = [np.asarray(k.placement, dtype=float) for k in children[j.name]]
        ends += [np.asarray(f.placement, dtype=float) for f in frames[j.name]]
        colour = "0.7 0.13 0.13 1" if j.name == tree.platform else "0.2 0.4 0.8 1"
        for e in ends:
            if np.linalg.norm(e) > 1e-12:
                w.tag("geom", type="capsule", size=num(BAR_RADIUS), fromto=vec((0, 0, 0, *e)), rgba=colour)
        if j.kind == "prismatic" and j.parent is not None:
            rod = -float(c) * np.asarray(j.axis)  # type: ignore[arg-type]
            w.tag("geom", type="capsule", size=num(BAR_RADIUS / 2), fromto=vec((0, 0, 0, *rod)), rgba="0.5 0.5 0.5 1")
        w.tag("geom", type="sphere", size=num(JOINT_RADIUS), rgba="0.9 0.6 0.1 1")
        for f in frames[j.name]:
            w.tag("site", name=f.name, pos=vec(f.placement))
        for k in children[j.name]:
            body(k)
        w.end("body")

    for j in tree.joints:
        if j.parent is None:
            body(j)
    w.end("body")
    w.end("worldbody")
    w.tag("equality", close=False)
    for cl in tree.points:
        w.tag("connect", name=cl.name, site1=cl.a, site2=cl.b)
    j1, j2, a0, a1 = _parallelogram_equality(tree, home)
    w.tag("joint", name=tree.orientations[0].name, joint1=j1, joint2=j2, polycoef=vec((a0, a1, 0, 0, 0)))
    w.end("equality")
    w.tag("actuator", close=False)
    for name in tree.actuated:
        j = tree.joint(name)
        w.tag("motor", name=f"tau{j.actuated + 1}", joint=joint_name(j), gear="1", ctrllimited="false")  # type: ignore[operator]
    w.end("actuator")
    w.tag("keyframe", close=False)
    w.comment("q = (0, pi/4, pi/4) at rest; ctrl: the torques that hold it still against gravity")
    w.tag("key", name="home", qpos=vec(mujoco_qpos(p, HOME)), qvel=vec(np.zeros(tree_nv(tree))), ctrl=vec(hold))
    w.end("keyframe")
    w.end("mujoco")
    return "\n".join(w.lines) + "\n"


def tree_nv(tree: multibody.CutTree) -> int:
    """Degrees of freedom of the open tree (3 per spherical joint, 1 per other joint)."""
    return sum(3 if j.kind == "spherical" else 1 for j in tree.joints)
