"""The exported MJCF run in MuJoCo against the closed form (asymbot.export.mujoco_check and
``asymbot validate --engine mujoco``): open-loop tracking of a quintic move under held
closed-form torques, loop closure, softness of the constraints at qpos0, gravity hold."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from asymbot import Params, cli, export
from asymbot.export import mujoco_check as C
from asymbot.types import MODELS


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def report(mujoco) -> dict:
    """One run of ``asymbot validate --engine mujoco --json`` (both mass models, about 3 s)."""
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert cli.main(["validate", "--engine", "mujoco", "--json"]) == 0
    return json.loads(out.getvalue())


@pytest.mark.parametrize("model", MODELS)
def test_open_loop_tracking_of_held_closed_form_torques(report, model):
    r = report[model]
    assert r["ok"] and r["timestep"] == export.mujoco_model.TIMESTEP and r["integrator"] == "RK4"
    assert max(r["tracking"]) < 1e-4  # m, rad, rad, no feedback
    # the error is the zero-order hold's half-step delay: against the move half a step late it
    # is over a thousand times smaller, and it vanishes with the motion at the end
    assert max(r["tracking_half_step"]) < 1e-3 * max(r["tracking"])
    assert max(r["end_error"]) < 1e-7
    assert r["closure"] < 1e-6 and r["parallelogram"] < 1e-6  # m, rad


@pytest.mark.parametrize("model", MODELS)
def test_gravity_torques_hold_the_robot_still(report, model):
    r = report[model]
    assert r["hold_seconds"] == 1.0 and r["hold_deviation"] < 1e-6 and r["hold_closure"] < 1e-6
    assert r["steps"] == 15000


def test_constraints_are_stiff_at_qpos0(report, mujoco):
    """R / A_ii, the part of each constraint that MuJoCo gives up, is about (1 − d)/d = 1e-4
    with qpos0 at the home pose. With the platform joint at 0 in qpos0 instead (the tree's
    neutral pose puts the platform on body I's hinge axis) the parallelogram coupling would
    be given up entirely: its R / A_ii would exceed 1."""
    assert max(report[m]["softness"] for m in MODELS) < 1e-3
    root = ET.fromstring(export.mjcf())
    root.find(".//body[@name='platform']").set("pos", "0 0 0")
    root.find(".//joint[@name='X']").set("ref", "0")
    m = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    ratio = d.efc_R / np.einsum("ij,ij->i", d.efc_J.reshape(d.nefc, m.nv), _minv_j(mujoco, m, d))
    assert ratio[-1] > 1.0 and np.all(ratio[:-1] < 1e-3)  # the joint equality is the last row


def _minv_j(mujoco, m, d) -> np.ndarray:
    J = d.efc_J.reshape(d.nefc, m.nv)
    out = np.zeros_like(J)
    mujoco.mj_solveM(m, d, out, J)
    return out


def test_check_reports_failures(mujoco):
    """A move too fast for the timestep's half-step delay fails the tracking requirement, and
    says so."""
    r = C.run(Params.paper(), target=(0.12, 1.7, 0.2), duration=0.15, hold=0.01)
    assert not r.ok and r.failures == ["tracking"]
    assert r.as_dict()["ok"] is False


def test_validate_mujoco_text_output(capsys, mujoco, monkeypatch):
    fake = C.run(hold=0.01)
    monkeypatch.setattr(C, "run", lambda model: fake)
    assert cli.main(["validate", "--engine", "mujoco"]) == 0
    out = capsys.readouterr().out
    assert "tracking" in out and "loop closure" in out and out.strip().endswith("s)")
