"""One workflow: the commands chained on each other's output files, as an integrator would run
them (plan -> animate -> torques -> control, excite -> a log -> identify), each step checked
for what it computed, not only for its exit code. Sized for CI: short motions, small
animations, a two-second excitation."""

from __future__ import annotations

import json

import numpy as np
import pytest

import asymbot
from asymbot import cli
from asymbot.trajectory_csv import parse


@pytest.fixture
def run(capsys):
    """``run(*argv)`` -> (stdout, stderr) of ``asymbot ARGV``, which must exit 0."""

    def go(*argv: str) -> tuple[str, str]:
        code = cli.main([str(a) for a in argv])
        out = capsys.readouterr()
        assert code == 0, (argv, out.err)
        assert "Traceback" not in out.err
        return out.out, out.err

    return go


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """plan.csv of the Adept cycle of the README (Table 1, 60 N, 15 N m, 15 N m)."""
    out = tmp_path_factory.mktemp("plan")
    assert cli.main(["plan", "--at", "-0.1525,0,0.32", "--tau-max", "60,15,15", "--out", str(out), "--json"]) == 0
    return out / "plan.csv"


def _rows(text: str) -> list[dict]:
    return json.loads(text)["rows"]


def test_torques_then_control_tracks_the_file(tmp_path, run) -> None:
    tau = tmp_path / "tau.csv"
    run("torques", "--sim", "2", "--out", tau)
    out, _ = run("control", "--trajectory", tau, "--json")
    rows = _rows(out)
    assert [r["controller_model"] for r in rows] == ["lumped", "distributed"]
    assert all(r["rate_hz"] == pytest.approx(1000.0) and r["steps"] == 1000 for r in rows)
    # the matched controller tracks simulation 2 to its zero-order hold's lag: 2.3e-4 m, 1.2e-3 rad at 1 kHz
    assert max(rows[1]["max_error"]) < 3e-3 and rows[1]["max_ee_error"] < 1e-3
    # the same run as tracking simulation 2 itself, to the file's 15 digits
    sim = asymbot.control.track(2, "distributed")
    assert rows[1]["max_error"] == pytest.approx(sim.summary()["max_error"], rel=1e-6)


def test_torques_then_animate(tmp_path, run) -> None:
    tau = tmp_path / "tau.csv"
    run("torques", "--sim", "1", "--dt", "0.01", "--out", tau)
    out, _ = run("animate", "--trajectory", tau, "--out", tmp_path / "robot.gif", "--fps", "2", "--speed", "5")
    assert out.strip() == f"wrote {tmp_path / 'robot.gif'} (3 frames)"
    assert (tmp_path / "robot.gif").read_bytes()[:6] == b"GIF89a"


def test_plan_then_control_tracks_the_plan(tmp_path, run, planned) -> None:
    """plan.csv ends off its 1 kHz grid: control resamples it, says so naming the line, and
    tracks the plan to its end."""
    out, err = run("control", "--trajectory", planned, "--json", "--out", tmp_path)
    assert f"{planned} line 426: t = 0.423112928 s is off the uniform time grid" in err
    rows = _rows(out)
    plan = parse(str(planned))
    assert all(r["steps"] == 423 and r["rate_hz"] == pytest.approx(423 / plan.t[-1], rel=1e-12) for r in rows)
    assert all(r["max_ee_error"] < 5e-4 for r in rows)  # the end effector within 0.5 mm of the plan
    # the run's plant motion, a trajectory file, ends where the plan ends
    tracked = parse(str(tmp_path / "tracked_trajectory_zoh_distributed.csv"))
    assert tracked.t[-1] == pytest.approx(plan.t[-1], abs=1e-12)
    np.testing.assert_allclose(tracked.arrays["x"][-1], plan.arrays["x"][-1], atol=5e-4)
    np.testing.assert_allclose(tracked.arrays["x"][0], plan.arrays["x"][0], atol=1e-15)
    # and it is read back by torques: τ = ID(q, q̇, q̈) of the plant's own q̈ = FD(q, q̇, τ)
    again = tmp_path / "again.csv"
    run("torques", "--trajectory", tmp_path / "tracked_trajectory_zoh_distributed.csv", "--out", again)
    tau = parse(str(again)).arrays["tau"]
    np.testing.assert_allclose(tau, tracked.arrays["tau"], rtol=0, atol=1e-9 * np.abs(tracked.arrays["tau"]).max())


def test_plan_then_animate(tmp_path, run, planned) -> None:
    out, _ = run("animate", "--trajectory", planned, "--out", tmp_path / "plan.html", "--fps", "10")
    assert out.strip() == f"wrote {tmp_path / 'plan.html'} (6 frames)"  # 0.4231 s at 10 frames per second
    assert "plan.csv, distributed masses" in (tmp_path / "plan.html").read_text()


def test_plan_then_torques_gives_the_plans_efforts(tmp_path, run, planned) -> None:
    """plan.csv holds q, qd, qdd, x and the efforts: torques reads q and its derivatives
    (x and tau ignored) and recomputes the efforts the plan wrote."""
    tau = tmp_path / "tau.csv"
    out, _ = run("torques", "--trajectory", planned, "--out", tau, "--tau-max", "60.1,15,15")
    assert "all limits respected" in out  # within the discretisation's 1e-3 of the limits
    plan, got = parse(str(planned)), parse(str(tau))
    np.testing.assert_array_equal(got.t, plan.t)
    for k in ("q", "qd", "qdd"):
        np.testing.assert_allclose(got.arrays[k], plan.arrays[k], rtol=1e-14, atol=1e-15)
    peak = np.abs(plan.arrays["tau"]).max(axis=0)
    np.testing.assert_allclose(got.arrays["tau"], plan.arrays["tau"], rtol=0, atol=1e-12 * peak.max())
    np.testing.assert_allclose(got.arrays["x"], plan.arrays["x"], rtol=0, atol=1e-12)
    assert peak[0] == pytest.approx(60.0, rel=2e-3)  # the slider's effort at its limit, as planned


def test_excite_then_a_simulated_log_then_identify(tmp_path, run) -> None:
    """The excitation, run on a simulated robot (asymbot torques --trajectory with its
    parameters: the log), and identified back from the log."""
    ex, log = tmp_path / "excite.csv", tmp_path / "log.csv"
    run("excite", "--out", ex, "--duration", "2", "--base-frequency", "1", "--harmonics", "3")
    robot = asymbot.Params.paper().replace(m3=0.5, fv1=2.0, fc2=0.05)
    (tmp_path / "robot.toml").write_text("m3 = 0.5\nfv1 = 2.0\nfc2 = 0.05\n")
    run("torques", "--trajectory", ex, "--params", tmp_path / "robot.toml", "--out", log)
    assert parse(str(log)).t.size == 2001
    out, _ = run("identify", "--data", log, "--json")
    base = json.loads(out)["base"]
    by_name = {b["name"]: b for b in base}
    for b in base:
        truth = sum(c * getattr(robot, k) for k, c in b["combination"].items())
        assert b["value"] == pytest.approx(truth, abs=1e-6 + 1e-6 * abs(truth)), b["name"]
    assert by_name["m3R"]["value"] == pytest.approx(0.5 + robot.M + 4 * robot.I_CE / robot.a2**2, rel=1e-9)
