"""The mechanism as a cut tree: an open kinematic tree plus loop-closure constraints, as plain
data that no multibody library has to understand.

:func:`cut_tree` describes the 2RSS+PPaP mechanism of a :class:`~asymbot.params.Params` this
way; :mod:`asymbot.pinocchio_model` turns the description into a Pinocchio model, and an
exporter (MJCF, URDF) would start from it too. The frame, the points and the masses are those
of ``docs/conventions.md`` (x3 points down, gravity ``(0, 0, +g)``, origin at the centre of
the base):

* chain 1: revolute A at (0, −L, 0) about −x1 (angle q2, so that
  C = (0, −L − a1 cos q2, a1 sin q2)) → bar AC → spherical C → bar CE; the tree is cut at E:
  the end of bar CE must coincide with the platform point x + (0, −l, 0);
* chain 2: revolute B at (0, +L, 0) about +x1 (angle q3) → bar BD → spherical D → bar DF; cut
  at F: the end of DF coincides with x + (0, +l, 0);
* chain 3 (PPaP): prismatic H along x1 (q1, the slider) → revolute P about x1 (the
  parallelogram, one bar carrying the total mass m5 at its midpoint and the total inertia
  I_par) → revolute I about x1 (body I) → prismatic X along x3 (the platform, mass m3 + M,
  whose joint origin is the end-effector position x). A parallelogram keeps I translating: the
  rotation of I about x1 is constrained to zero (one constraint row).

Every bar carries its mass at its midpoint. In the lumped model the bodies have no rotational
inertia; in the distributed model every bar is a rod: the same moment about both axes across it
(I_AC for the proximal bars, I_CE for the distal ones, I_par for the parallelogram) and none
about its own axis. A proximal or parallelogram bar only turns about x1, so only its moment
about x1 enters the dynamics; the distal bars' spin about their own axis (free at the
spherical joints) is dynamically irrelevant. The slider, body I and the platform are point
masses in both models.

The parallelogram's orientation closure has a second form, for formats that only know closed
point contacts (the Extended URDF): the parallelogram's second bar, massless, hinged on the
slider at (0, a4, 0) about x1 and meeting body I at (0, a4, 0) (:class:`PointRealization`,
:meth:`CutTree.with_point_closures`). a4 is in Table 1 but in no equation; taken here as the
parallelogram's width, it changes neither the kinematics nor the dynamics. Being planar, that
loop repeats one row (along x1) of its point contact: 9 rows, 8 independent, for the same 7
constraints on the same 9 passive coordinates plus the second bar's angle.

:func:`placements` is the forward kinematics of the open tree (world rotation and origin of
every joint frame for given joint coordinates) and :func:`joint_coordinates` the coordinates
that close the loops at an actuated q, from the core's forward kinematics: exporters and
drawings use them without a multibody library.

All joint frames are parallel to the world frame in the neutral configuration (all joint
coordinates zero, identity rotations for the spherical joints), so a placement is a
translation only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .params import Params
from .types import Model

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

#: Height of the slider H (x3 of its joint origin); no result depends on it.
H0 = 0.0

_ZERO3: Mat3 = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def _diag(a: float, b: float, c: float) -> Mat3:
    return ((a, 0.0, 0.0), (0.0, b, 0.0), (0.0, 0.0, c))


@dataclass(frozen=True)
class Joint:
    """One joint of the tree.

    ``placement`` is the joint frame's origin in the frame of ``parent`` (``None``: the world);
    ``axis`` the unit axis of a revolute or prismatic joint in its own frame (``None`` for a
    spherical joint); ``actuated`` the index in q = (q1, q2, q3) of the actuated coordinate the
    joint carries (``None`` for a passive joint).
    """

    name: str
    kind: Literal["revolute", "prismatic", "spherical"]
    parent: str | None
    placement: Vec3
    axis: Vec3 | None = None
    actuated: int | None = None


@dataclass(frozen=True)
class Inertia:
    """Mass (kg), centre of mass (m, in the joint frame) and rotational inertia about the
    centre of mass (kg·m², axes of the joint frame)."""

    mass: float
    com: Vec3
    inertia: Mat3


@dataclass(frozen=True)
class Body:
    """A rigid body fixed to ``joint``, with its inertia in each mass model."""

    name: str
    joint: str
    lumped: Inertia
    distributed: Inertia

    def inertia(self, model: Model) -> Inertia:
        """The body's inertia in ``model``."""
        return self.lumped if model == "lumped" else self.distributed


@dataclass(frozen=True)
class Frame:
    """A named point fixed to ``joint``, at ``placement`` in the joint frame."""

    name: str
    joint: str
    placement: Vec3


@dataclass(frozen=True)
class PointClosure:
    """A cut spherical joint: the origins of frames ``a`` and ``b`` coincide (3 constraints)."""

    name: str
    a: str
    b: str


@dataclass(frozen=True)
class OrientationClosure:
    """Frame ``frame`` does not rotate about the world axis ``axis`` (1 constraint)."""

    name: str
    frame: str
    axis: Vec3


@dataclass(frozen=True)
class PointRealization:
    """The orientation closure ``closure`` made of massless ``joints`` (and their bodies), with
    ``frames`` on them and point ``points`` contacts instead: the same mechanism for formats
    that know no orientation closure."""

    closure: str
    joints: tuple[Joint, ...]
    frames: tuple[Frame, ...]
    points: tuple[PointClosure, ...]


@dataclass(frozen=True)
class CutTree:
    """The open tree (joints in parent-before-child order, bodies, frames), its loop closures
    and gravity (m/s², world frame). ``platform`` is the joint whose origin is the end-effector
    position x; ``realizations`` the point-contact forms of orientation closures."""

    name: str
    gravity: Vec3
    joints: tuple[Joint, ...]
    bodies: tuple[Body, ...]
    frames: tuple[Frame, ...]
    points: tuple[PointClosure, ...]
    orientations: tuple[OrientationClosure, ...]
    platform: str
    realizations: tuple[PointRealization, ...] = ()

    def joint(self, name: str) -> Joint:
        """The joint called ``name``."""
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r}")

    @property
    def actuated(self) -> tuple[str, ...]:
        """Names of the joints that carry q1, q2, q3, in that order."""
        act = sorted((j.actuated, j.name) for j in self.joints if j.actuated is not None)
        return tuple(name for _, name in act)

    @property
    def n_constraints(self) -> int:
        """Number of loop-closure constraint rows."""
        return 3 * len(self.points) + len(self.orientations)

    @property
    def redundant_rows(self) -> int:
        """Constraint rows that repeat others: one per point contact of a realization in use
        (:meth:`with_point_closures`), which closes a planar loop (its row along the loop's
        hinge axes is identically zero)."""
        held = {c.name for c in self.orientations}
        return sum(len(r.points) for r in self.realizations if r.closure not in held)

    @property
    def rank(self) -> int:
        """Number of independent constraint rows."""
        return self.n_constraints - self.redundant_rows

    def body(self, joint: str) -> Body | None:
        """The body fixed to ``joint`` (``None`` for a massless joint); at most one per joint."""
        found = [b for b in self.bodies if b.joint == joint]
        if len(found) > 1:
            raise ValueError(f"joint {joint} carries {len(found)} bodies; exporters expect one")
        return found[0] if found else None

    def with_point_closures(self) -> CutTree:
        """The same mechanism with every orientation closure replaced by its realization
        (massless joints appended after the tree's own, their frames, point contacts)."""
        done = {r.closure for r in self.realizations}
        missing = [c.name for c in self.orientations if c.name not in done]
        if missing:
            raise ValueError(f"orientation closures without a point realization: {missing}")
        return dataclasses.replace(
            self,
            joints=self.joints + tuple(j for r in self.realizations for j in r.joints),
            frames=self.frames + tuple(f for r in self.realizations for f in r.frames),
            points=self.points + tuple(c for r in self.realizations for c in r.points),
            orientations=(),
        )


def cut_tree(p: Params) -> CutTree:
    """The 2RSS+PPaP mechanism of ``p`` as a cut tree (see the module docstring)."""

    def bar(name: str, joint: str, mass: float, com: Vec3, inertia: Mat3) -> Body:
        return Body(name, joint, Inertia(mass, com, _ZERO3), Inertia(mass, com, inertia))

    def point(name: str, joint: str, mass: float) -> Body:
        return Body(name, joint, Inertia(mass, (0.0, 0.0, 0.0), _ZERO3), Inertia(mass, (0.0, 0.0, 0.0), _ZERO3))

    x1: Vec3 = (1.0, 0.0, 0.0)
    joints = (
        Joint("A", "revolute", None, (0.0, -p.L, 0.0), (-1.0, 0.0, 0.0), actuated=1),
        Joint("C", "spherical", "A", (0.0, -p.a1, 0.0)),
        Joint("B", "revolute", None, (0.0, p.L, 0.0), x1, actuated=2),
        Joint("D", "spherical", "B", (0.0, p.a1, 0.0)),
        Joint("H", "prismatic", None, (0.0, 0.0, H0), x1, actuated=0),
        Joint("P", "revolute", "H", (0.0, 0.0, 0.0), x1),
        Joint("I", "revolute", "P", (0.0, 0.0, p.a5), x1),
        Joint("X", "prismatic", "I", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    )
    bodies = (
        bar("AC", "A", p.m1, (0.0, -p.a1 / 2, 0.0), _diag(p.I_AC, 0.0, p.I_AC)),
        bar("CE", "C", p.m2, (0.0, 0.0, p.a2 / 2), _diag(p.I_CE, p.I_CE, 0.0)),
        bar("BD", "B", p.m1, (0.0, p.a1 / 2, 0.0), _diag(p.I_AC, 0.0, p.I_AC)),
        bar("DF", "D", p.m2, (0.0, 0.0, p.a2 / 2), _diag(p.I_CE, p.I_CE, 0.0)),
        point("slider", "H", p.m4),
        bar("parallelogram", "P", p.m5, (0.0, 0.0, p.a5 / 2), _diag(p.I_par, p.I_par, 0.0)),
        point("I", "I", p.m6),
        point("platform", "X", p.m3 + p.M),
    )
    frames = (
        Frame("E_bar", "C", (0.0, 0.0, p.a2)),
        Frame("F_bar", "D", (0.0, 0.0, p.a2)),
        Frame("I_body", "I", (0.0, 0.0, 0.0)),
        Frame("E_plat", "X", (0.0, -p.l, 0.0)),
        Frame("F_plat", "X", (0.0, p.l, 0.0)),
    )
    return CutTree(
        name="asymbot-2RSS+PPaP",
        gravity=(0.0, 0.0, p.g),
        joints=joints,
        bodies=bodies,
        frames=frames,
        points=(PointClosure("E", "E_bar", "E_plat"), PointClosure("F", "F_bar", "F_plat")),
        orientations=(OrientationClosure("parallelogram", "I_body", x1),),
        platform="X",
        realizations=(
            PointRealization(
                "parallelogram",
                (Joint("P2", "revolute", "H", (0.0, p.a4, 0.0), x1),),
                (Frame("G_bar", "P2", (0.0, 0.0, p.a5)), Frame("G_plat", "I", (0.0, p.a4, 0.0))),
                (PointClosure("G", "G_bar", "G_plat"),),
            ),
        ),
    )


# --------------------------------------------------------------------------------------------
# positions of the open tree and of the closed mechanism

#: A joint coordinate: a float for a revolute (rad) or prismatic (m) joint, the rotation matrix
#: (3, 3) relative to the parent frame for a spherical joint.
Coordinate = float | np.ndarray


def rotation(axis, angle: float) -> np.ndarray:
    """The rotation matrix of ``angle`` (rad) about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _motion(j: Joint, c: Coordinate) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation of joint ``j``'s motion at coordinate ``c``, in its frame."""
    if j.kind == "spherical":
        return np.asarray(c, dtype=float), np.zeros(3)
    axis = np.asarray(j.axis, dtype=float)
    if j.kind == "revolute":
        return rotation(axis, float(c)), np.zeros(3)  # type: ignore[arg-type]
    return np.eye(3), float(c) * axis  # type: ignore[arg-type]


def placements(tree: CutTree, coords: Mapping[str, Coordinate]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """World rotation and origin of every joint frame of ``tree`` after its motion, for joint
    coordinates ``coords`` (by joint name; a missing joint is at zero)."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for j in tree.joints:
        R0, t0 = (np.eye(3), np.zeros(3)) if j.parent is None else out[j.parent]
        Rm, tm = _motion(j, coords.get(j.name, np.eye(3) if j.kind == "spherical" else 0.0))
        out[j.name] = (R0 @ Rm, t0 + R0 @ (np.asarray(j.placement) + tm))
    return out


def frame_positions(tree: CutTree, placed: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, np.ndarray]:
    """World position of every frame of ``tree`` for the joint placements ``placed``."""
    return {f.name: placed[f.joint][1] + placed[f.joint][0] @ np.asarray(f.placement) for f in tree.frames}


def smallest_rotation(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the unit vector ``u`` to the unit vector ``v`` (a half turn
    about an axis across ``u`` when they are opposite)."""
    c = float(u @ v)
    if c <= -1.0 + 1e-12:
        across = np.cross(u, np.eye(3)[int(np.argmin(np.abs(u)))])
        return rotation(across / np.linalg.norm(across), math.pi)
    k = np.cross(u, v)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + K + (K @ K) / (1.0 + c)


def joint_coordinates(p: Params, q, x=None) -> dict[str, Coordinate]:
    """Coordinates of every joint of ``cut_tree(p)`` and of its point realizations that close
    the loops at the actuated ``q`` (3,), with the end effector at ``x`` (the core's forward
    kinematics, the working mode, when ``None``).

    The central limb follows from x: the parallelogram's bars (joints P and P2) turn by
    θ = atan2(−x2, s), s = √(a5² − x2²), body I turns back by −θ, and the platform joint X
    slides by x3 − (h0 + s). Each spherical joint takes the smallest rotation (no spin about
    the bar) that points its bar at the platform point its cut closes on.
    """
    qa = np.asarray(q, dtype=float)
    if x is None:
        from .mechanism import Mechanism

        x = Mechanism(p).forward_kinematics(qa)
    x = np.asarray(x, dtype=float)
    tree = cut_tree(p)
    full = tree.with_point_closures()
    coords: dict[str, Coordinate] = {name: float(qa[k]) for k, name in enumerate(tree.actuated)}
    # the central limb: the bars' angle from the platform's x2; the frame the orientation
    # closure holds is on body I, whose parent joint is the parallelogram's bar
    (closure,) = tree.orientations
    body_i = tree.joint(next(f.joint for f in tree.frames if f.name == closure.frame))
    assert body_i.parent is not None
    pivot = placements(full, coords)[body_i.parent][1]
    dy = x[1] - pivot[1]
    if not abs(dy) < p.a5:
        raise ValueError(f"the parallelogram cannot reach x2 = {x[1]}: |x2| >= a5 = {p.a5}")
    s = math.sqrt(p.a5**2 - dy**2)
    theta = math.atan2(-dy, s)
    coords.update({j.name: theta for r in tree.realizations for j in r.joints})
    coords[body_i.parent], coords[body_i.name] = theta, -theta
    coords[tree.platform] = float(x[2] - (pivot[2] + s))
    # the RSS limbs: each spherical joint points its bar at the platform point of its cut
    placed = placements(full, coords)
    at = frame_positions(full, placed)
    frames = {f.name: f for f in full.frames}
    for c in tree.points:
        fa = frames[c.a]
        j = full.joint(fa.joint)
        if j.kind != "spherical":
            raise ValueError(f"cut {c.name}: frame {c.a} is not on a spherical joint")
        R0 = np.eye(3) if j.parent is None else placed[j.parent][0]
        d = R0.T @ (at[c.b] - placed[j.name][1])
        u = np.asarray(fa.placement, dtype=float)
        coords[j.name] = smallest_rotation(u / np.linalg.norm(u), d / np.linalg.norm(d))
    return coords
