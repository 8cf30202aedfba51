"""The robot in the tools users already have, built from the cut-tree description of
:mod:`asymbot.multibody` (the same one the Pinocchio cross-check uses):

* MuJoCo: :func:`mjcf` writes the MJCF model (cut tree, equality constraints closing the loops,
  motors ``tau1``..``tau3`` on the joints ``q1``..``q3``, the ``home`` keyframe);
  :func:`mujoco_qpos` gives its full configuration for any actuated q;
  :mod:`asymbot.export.mujoco_check` runs it against the closed form
  (:mod:`asymbot.export.mujoco_model` has the modelling and the solver settings);
* URDF (:mod:`asymbot.export.urdf_model`): :func:`urdf` writes the tree, :func:`closures` its
  loop closures as an Extended-URDF side file; :func:`joint_positions` gives every URDF joint for an actuated q;
  :func:`load_urdf` reads both back into Pinocchio (its own URDF parser);
* :func:`write` writes either format to files, the front end of ``asymbot export``.

Writing needs neither MuJoCo nor Pinocchio.
"""

from __future__ import annotations

import os

from ..robot.params import Params
from ..robot.types import Model
from .mujoco_model import HOME, mjcf, mujoco_qpos
from .urdf_model import closures, joint_positions, load_urdf, urdf

__all__ = [
    "FORMATS", "HOME", "closures", "joint_positions", "load_urdf", "mjcf", "mujoco_qpos", "side_file", "urdf", "write",
]

#: The formats :func:`write` knows.
FORMATS = ("mjcf", "urdf")


def side_file(path: str) -> str:
    """The Extended-URDF side file that goes with the URDF ``path``: the same name, ``.yaml``."""
    return os.path.splitext(path)[0] + ".yaml"


def write(fmt: str, out: str, params: Params | None = None, model: Model = "distributed") -> list[str]:
    """Write the mechanism (``params``, masses of ``model``) as ``fmt`` ("mjcf" or "urdf")
    to ``out``; for URDF also its side file (:func:`side_file`). Returns the paths written."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown export format {fmt!r} (expected one of {', '.join(FORMATS)})")
    if fmt == "mjcf":
        texts = {out: mjcf(params, model)}
    elif side_file(out) == out:
        raise ValueError(f"the URDF {out} would be overwritten by its side file: name it .urdf")
    else:
        texts = {out: urdf(params, model), side_file(out): closures(params)}
    for path, text in texts.items():
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    return list(texts)
