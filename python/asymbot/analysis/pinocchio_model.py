"""A Pinocchio model of a cut tree (:mod:`asymbot.multibody`).

:func:`build` turns the neutral description into a ``pinocchio.Model`` of the open tree, one
per mass model; the loop closures stay with the caller (:mod:`asymbot.validate` closes them by
Newton iterations on frame placements). Joint frames, bodies and frames keep the names of the
description, and the joints are added in its order, so Pinocchio's joint ids and
configuration indices follow it.

Pinocchio (PyPI package ``pin``) is an optional dependency: this module always imports, and
:func:`load` raises :class:`PinocchioMissingError` (an ``ImportError``) when it is missing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..robot.multibody import CutTree, Joint
from ..robot.types import Model


class PinocchioMissingError(ImportError):
    """Pinocchio (PyPI package ``pin``) is needed for the multibody model."""


def load() -> Any:
    """The ``pinocchio`` module, or :class:`PinocchioMissingError` saying how to install it."""
    try:
        import pinocchio
    except ImportError as exc:  # pragma: no cover - exercised only without pinocchio
        raise PinocchioMissingError(
            "Pinocchio is not installed; asymbot.validate and asymbot.pinocchio_model need it: "
            "pip install 'asymbot[validate]'"
        ) from exc
    return pinocchio


def version() -> str:
    """``"pinocchio <version>"`` of the installed Pinocchio."""
    return f"pinocchio {load().__version__}"


_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _joint_model(pin: Any, j: Joint) -> Any:
    """Pinocchio's joint model of ``j``: an axis-aligned type (RX, PZ, …) for an axis equal to
    +e1, +e2 or +e3, the unaligned type otherwise."""
    if j.kind == "spherical":
        return pin.JointModelSpherical()
    if j.axis is None:
        raise ValueError(f"joint {j.name}: a {j.kind} joint needs an axis")
    aligned = {"revolute": ("RX", "RY", "RZ"), "prismatic": ("PX", "PY", "PZ")}[j.kind]
    if j.axis in _AXES:
        return getattr(pin, f"JointModel{aligned[_AXES.index(j.axis)]}")()
    unaligned = {"revolute": pin.JointModelRevoluteUnaligned, "prismatic": pin.JointModelPrismaticUnaligned}
    return unaligned[j.kind](*j.axis)


def build(tree: CutTree, model: Model) -> Any:
    """The open tree of ``tree`` as a ``pinocchio.Model`` with the inertias of ``model``
    ("lumped" or "distributed"); frames are operational frames (``OP_FRAME``)."""
    pin = load()

    def se3(t: tuple[float, float, float]) -> Any:
        return pin.SE3(np.eye(3), np.asarray(t, dtype=float))

    out = pin.Model()
    out.name = tree.name
    out.gravity = pin.Motion(np.asarray(tree.gravity, dtype=float), np.zeros(3))
    ids: dict[str | None, int] = {None: 0}  # the world is joint 0
    for j in tree.joints:
        jid = out.addJoint(ids[j.parent], _joint_model(pin, j), se3(j.placement), j.name)
        ids[j.name] = jid
        for b in tree.bodies:
            if b.joint == j.name:
                i = b.inertia(model)
                inertia = pin.Inertia(i.mass, np.asarray(i.com, dtype=float), np.asarray(i.inertia, dtype=float))
                out.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        for f in tree.frames:
            if f.joint == j.name:
                out.addFrame(pin.Frame(f.name, jid, se3(f.placement), pin.FrameType.OP_FRAME))
    return out
