"""Your own trajectory: asymbot.trajectories.derivatives and from_samples, the CSV files of
asymbot.trajectory_csv, and ``asymbot torques|control --trajectory`` on hand-written files in
joint space and in task space, against the Python API."""

from __future__ import annotations

import numpy as np
import pytest

import asymbot
from asymbot import cli, paper
from asymbot import trajectories as tr
from asymbot.trajectory_csv import HEADER, parse

# Hand-written files: every derivative given, so that the CLI and the Python API compute from
# the very same numbers (12 significant digits and more).
JOINT_CSV = """\
t [s],q1 [m],q2 [rad],q3 [rad],qd1 [m/s],qd2 [rad/s],qd3 [rad/s],qdd1 [m/s^2],qdd2 [rad/s^2],qdd3 [rad/s^2]
0.000,0.0,0.785398163397,0.785398163397,0.0,0.0,0.0,0.0,0.0,0.0
0.010,0.00213457689012,0.801234567891,0.771234567891,0.412345678901,1.52345678901,-1.48765432109,21.2345678901,49.8765432101,-51.2345678901
0.020,0.00834567890123,0.832109876543,0.745678901234,0.823456789012,2.98765432101,-2.91234567890,18.7654321098,46.5432109876,-47.6543210987
0.030,0.0176543210987,0.875432109876,0.712345678901,1.01234567890,3.87654321098,-3.65432109876,-5.43210987654,12.3456789012,-10.9876543210
"""
TASK_CSV = """# a short move near the home pose, end-effector coordinates in m
t [s],x1 [m],x2 [m],x3 [m],xd1 [m/s],xd2 [m/s],xd3 [m/s],xdd1 [m/s^2],xdd2 [m/s^2],xdd3 [m/s^2]
0.0,0.0,0.0,0.319510457235,0.0,0.0,0.0,0.0,0.0,0.0
0.01,0.00123456789012,-0.00234567890123,0.321234567890,0.234567890123,-0.456789012345,0.321098765432,12.3456789012,-23.4567890123,9.87654321098
0.02,0.00456789012345,-0.00812345678901,0.326543210987,0.412345678901,-0.789012345678,0.543210987654,4.32109876543,-8.76543210987,2.10987654321
"""


def _write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _torques_cli(tmp_path, src, *extra: str) -> dict[str, np.ndarray]:
    """The columns of what ``asymbot torques --trajectory src`` writes, by quantity (t, q, qd, ...)."""
    out = tmp_path / "out.csv"
    assert cli.main(["torques", "--trajectory", str(src), "--out", str(out), *extra]) == 0
    assert out.read_text().splitlines()[0] == ",".join(HEADER)
    data = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return {"t": data[:, 0]} | {k: data[:, c:c + 3] for k, c in (("q", 1), ("qd", 4), ("qdd", 7), ("x", 10),
                                                                   ("tau", 13))}


def _columns(text: str) -> np.ndarray:
    return np.loadtxt([ln for ln in text.splitlines() if not ln.startswith("#")], delimiter=",", skiprows=1)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# -- derivatives ------------------------------------------------------------------------------------


def test_derivatives_are_exact_for_polynomials_of_degree_six_on_any_grid(rng) -> None:
    t = np.sort(rng.uniform(0.0, 1.0, 40))
    c = rng.normal(size=(7, 2))
    y = np.polynomial.polynomial.polyval(t, c).T
    yd = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(c)).T
    ydd = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(c, 2)).T
    d1, d2 = tr.derivatives(t, y)
    np.testing.assert_allclose(d1, yd, rtol=0, atol=1e-7 * np.max(np.abs(yd)))
    np.testing.assert_allclose(d2, ydd, rtol=0, atol=1e-6 * np.max(np.abs(ydd)))
    # fewer than 7 samples: the polynomial through all of them
    d1, d2 = tr.derivatives(t[:3], t[:3] ** 2)
    np.testing.assert_allclose(d2, 2.0, rtol=1e-9)


@pytest.mark.parametrize(("rate", "qd_err", "qdd_err"), [(1000, 2.6e-10, 3.7e-8), (250, 1.1e-6, 3.7e-5)])
def test_derivatives_have_their_stated_accuracy(rate: int, qd_err: float, qdd_err: float) -> None:
    """The figures of the docstring of derivatives(), on the paper's simulation 2."""
    s = paper.simulation(2, dt=1.0 / rate)
    qd, qdd = tr.derivatives(s.t, s.q)
    assert _rel(qd, s.qd) < 1.1 * qd_err and _rel(qdd, s.qdd) < 1.1 * qdd_err
    assert _rel(qdd, s.qdd) > 0.5 * qdd_err  # the figure is what it is, not a loose bound
    inner = slice(3, -3)
    if rate == 1000:
        assert np.max(np.abs(qdd - s.qdd)[inner]) / np.max(np.abs(s.qdd)) < 2e-11


# -- from_samples ----------------------------------------------------------------------------------


def test_from_samples_in_joint_space_matches_the_analytic_derivatives() -> None:
    mech = asymbot.Mechanism()
    s = paper.simulation(2, dt=1e-3)
    traj = tr.from_samples(s.t, q=s.q, mech=mech)
    assert _rel(traj.qdd, s.qdd) < 5e-8 and _rel(traj.qd, s.qd) < 5e-10
    np.testing.assert_allclose(traj.x, s.x, atol=1e-15)
    # a given rate is used as is, the acceleration then differentiates it
    qd = np.array(s.qd)
    traj = tr.from_samples(s.t, q=s.q, qd=qd, mech=mech)
    np.testing.assert_array_equal(traj.qd, s.qd)
    assert _rel(traj.qdd, s.qdd) < 5e-10
    assert not traj.qd.flags.writeable and qd.flags.writeable  # the result is frozen, not the input


def test_from_samples_in_task_space_goes_through_ik_and_the_jacobians() -> None:
    mech = asymbot.Mechanism()
    move = tr.point_to_point((-0.02, 0.03, 0.31), (0.03, -0.04, 0.35), 0.3, dt=1e-3)
    exact = tr.to_joint_space(move, mech)
    given = tr.from_samples(move.t, x=move.x, xd=move.xd, xdd=move.xdd, mech=mech)
    for a, b in ((given.q, exact.q), (given.qd, exact.qd), (given.qdd, exact.qdd)):
        np.testing.assert_array_equal(a, b)
    derived = tr.from_samples(move.t, x=move.x, mech=mech)
    assert _rel(derived.qdd, exact.qdd) < 1e-6 and _rel(derived.qd, exact.qd) < 1e-9


def test_from_samples_names_the_bad_sample() -> None:
    mech = asymbot.Mechanism()
    t = np.arange(5) * 0.01
    q = np.tile([0.0, 0.8, 0.8], (5, 1))
    with pytest.raises(ValueError, match=r"sample 3: t = 0\.02 s does not increase \(sample 2: t = 0\.02 s\)"):
        tr.from_samples(np.array([0, 0.01, 0.02, 0.02, 0.03]), q=q, mech=mech)
    bad = q.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"sample 2: q2 = nan is not finite"):
        tr.from_samples(t, q=bad, mech=mech)
    bad = q.copy()
    bad[4, 0] = 0.29
    outside = r"^sample 4 \(t = 0\.04 s\): q = \(0\.29, 0\.8, 0\.8\): outside"
    with pytest.raises(asymbot.WorkspaceError, match=outside) as e:
        tr.from_samples(t, q=bad, mech=mech)
    assert e.value.index == 4
    with pytest.raises(ValueError, match="not both"):
        tr.from_samples(t, q=q, x=q, mech=mech)
    with pytest.raises(ValueError, match="xd goes with x"):
        tr.from_samples(t, q=q, xd=q, mech=mech)


# -- uniform grids and resampling -----------------------------------------------------------------


def test_off_grid_names_the_first_sample_off_the_grid_of_the_first_step() -> None:
    t = np.arange(424) * 1e-3
    assert tr.off_grid(t) is None and tr.off_grid(t[:1]) is None
    assert tr.off_grid(np.append(t, 0.423112928)) == 424  # plan.csv's final instant
    jitter = t.copy()
    jitter[100] += 1e-6
    assert tr.off_grid(jitter) == 100


def test_resample_is_exact_for_a_quintic_and_passes_through_the_samples(rng) -> None:
    t = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 0.5, 30)), [0.5]])
    c = rng.normal(size=(6, 3))  # q(t) of degree 5 per joint
    P = np.polynomial.polynomial
    q, qd, qdd = (P.polyval(t, P.polyder(c, k)).T for k in range(3))
    traj = tr.JointTrajectory(t, q, qd, qdd, name="poly")
    grid = np.linspace(0.0, 0.5, 101)
    out = tr.resample(traj, grid)
    for k, got in enumerate((out.q, out.qd, out.qdd)):
        want = P.polyval(grid, P.polyder(c, k)).T
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.max(np.abs(want)))
    back = tr.resample(traj, t)  # the samples themselves, with their rates and accelerations
    for got, want in ((back.q, q), (back.qd, qd), (back.qdd, qdd)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
    assert out.name == "poly" and out.x is None and not out.q.flags.writeable
    with pytest.raises(ValueError, match=r"resample within \[0, 0.5\] s"):
        tr.resample(traj, [0.1, 0.6])


def test_control_refuses_a_sampled_reference_off_a_uniform_grid() -> None:
    s = paper.simulation(1, dt=1e-3)
    t = np.append(s.t[:100], s.t[99] + 2e-4)
    q, qd, qdd = (np.vstack([a[:100], a[99]]) for a in (s.q, s.qd, s.qdd))
    ref = tr.JointTrajectory(t, q, qd, qdd)
    with pytest.raises(ValueError, match=r"uniform time grid: sample 100 \(t = 0\.0992 s\) is 0\.0002 s after"):
        asymbot.control.track(ref, "distributed")
    run = asymbot.control.track(tr.resample(ref, np.linspace(0.0, t[-1], 100)), "distributed")
    assert run.t[-1] == t[-1] and run.rate_hz == pytest.approx(99 / t[-1])


# -- the command line on hand-written files -----------------------------------------------------------


def test_cli_torques_of_a_joint_space_file_agree_with_the_python_api(tmp_path) -> None:
    data = _columns(JOINT_CSV)
    q, qd, qdd = data[:, 1:4], data[:, 4:7], data[:, 7:10]
    mech = asymbot.Mechanism()
    for model in asymbot.mechanism.MODELS:
        out = _torques_cli(tmp_path, _write(tmp_path, "joint.csv", JOINT_CSV), "--model", model)
        tau = mech.inverse_dynamics(q, qd, qdd, model)
        assert _rel(out["tau"], tau) <= 1e-9, model
        np.testing.assert_allclose(out["q"], q, rtol=1e-14)
        np.testing.assert_allclose(out["qd"], qd, rtol=1e-14)
        np.testing.assert_allclose(out["qdd"], qdd, rtol=1e-14)
        np.testing.assert_allclose(out["x"], mech.forward_kinematics(q), rtol=1e-13, atol=1e-15)


def test_cli_torques_of_a_task_space_file_agree_with_the_python_api(tmp_path) -> None:
    data = _columns(TASK_CSV)
    x, xd, xdd = data[:, 1:4], data[:, 4:7], data[:, 7:10]
    mech = asymbot.Mechanism()
    q = mech.inverse_kinematics(x)
    qd = mech.joint_rates(q, xd)
    qdd = mech.joint_accelerations(q, qd, xdd)
    tau = mech.inverse_dynamics(q, qd, qdd, "distributed")
    out = _torques_cli(tmp_path, _write(tmp_path, "task.csv", TASK_CSV), "--model", "distributed")
    assert _rel(out["tau"], tau) <= 1e-9
    np.testing.assert_allclose(out["x"], x, rtol=1e-13)
    np.testing.assert_allclose(out["qd"], qd, rtol=1e-13, atol=1e-15)


def test_cli_derives_missing_derivatives_as_from_samples_does(tmp_path) -> None:
    s = paper.simulation(1, dt=0.01)
    rows = "\n".join(",".join(f"{v:.15g}" for v in r) for r in np.column_stack([s.t[:60], s.q[:60]]))
    src = _write(tmp_path, "q.csv", "t,q1,q2,q3\n" + rows + "\n")
    out = _torques_cli(tmp_path, src)
    samples = parse(str(src))
    traj = tr.from_samples(samples.t, q=samples.arrays["q"])
    assert _rel(out["tau"], asymbot.Mechanism().inverse_dynamics(traj.q, traj.qd, traj.qdd, "distributed")) <= 1e-9
    assert _rel(out["qdd"], s.qdd[:60]) < 1e-6


def test_cli_limits_are_checked_and_reported(tmp_path, capsys) -> None:
    src = _write(tmp_path, "joint.csv", JOINT_CSV)
    out = tmp_path / "o.csv"
    assert cli.main(["torques", "--trajectory", str(src), "--out", str(out), "--tau-max", "1000",
                     "--qd-max", "5,10,10"]) == 0
    report = capsys.readouterr().out
    assert "all limits respected" in report and "q2 (revolute)" in report
    assert cli.main(["torques", "--trajectory", str(src), "--out", str(out), "--qd-max", "0.5,10,10"]) == 1
    report = capsys.readouterr().out
    assert "EXCEEDED" in report and "1 limit(s) exceeded" in report and out.exists()
    assert cli.main(["torques", "--sim", "2", "--dt", "0.01", "--out", str(out), "--tau-max", "1,1,1"]) == 1
    assert "3 limit(s) exceeded" in capsys.readouterr().out


def test_cli_control_tracks_your_own_trajectory(tmp_path, capsys) -> None:
    s = paper.simulation(1, dt=1e-3)
    n = 201  # 0.2 s
    rows = "\n".join(",".join(f"{v:.15g}" for v in r) for r in np.column_stack([s.t[:n], s.q[:n], s.qd[:n]]))
    src = _write(tmp_path, "ref.csv", "t [s],q1 [m],q2 [rad],q3 [rad],qd1 [m/s],qd2 [rad/s],qd3 [rad/s]\n" + rows)
    assert cli.main(["control", "--trajectory", str(src), "--json"]) == 0
    import json

    rows_out = json.loads(capsys.readouterr().out)["rows"]
    assert [r["controller_model"] for r in rows_out] == ["lumped", "distributed"]
    assert all(r["sim"] == str(src) and r["rate_hz"] == pytest.approx(1000.0) for r in rows_out)
    assert max(rows_out[1]["max_error"]) < 1e-5  # the matched controller tracks
    # another rate resamples the reference: the same motion, tracked at 500 Hz
    assert cli.main(["control", "--trajectory", str(src), "--rate", "500", "--json"]) == 0
    rows_500 = json.loads(capsys.readouterr().out)["rows"]
    assert all(r["rate_hz"] == pytest.approx(500.0) and r["steps"] == 100 for r in rows_500)
    assert max(rows_500[1]["max_error"]) < 1e-4


# -- errors of the files: line and column --------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("t,q1,q2\n0,0,0.8\n", r"missing column\(s\) q3 \(have t, q1, q2\)"),
        ("q1,q2,q3\n0,0.8,0.8\n", r"missing columns: the columns are q1, q2, q3"),
        ("t,q1,q2,q3,tau1\n", r"missing column\(s\) tau2, tau3"),
        ("t,q1,q2,q3,current1\n", r"line 1, column 5 'current1': unknown column"),
        ("t [s],q1 [m],q2 [deg],q3 [rad]\n", r"line 1, column 3 'q2 \[deg\]': the unit of q2 must be rad"),
        ("t,x1,x2,x3,qd1,qd2,qd3\n", r"column qd1 goes with q1\.\.q3, but the file gives x1\.\.x3"),
        ("t,q1,q2,q3\n0,0,0.8,0.8\n0.01,0,abc,0.8\n", r"line 3, column 3 'q2': 'abc' is not a number"),
        ("t,q1,q2,q3\n0,0,0.8,0.8\n0.01,0,nan,0.8\n", r"line 3, column 3 'q2': nan is not finite"),
        ("t,q1,q2,q3\n0,0,0.8,0.8\n\n0.01,0,0.8\n", r"line 4: 3 values for the 4 columns"),
        ("t,q1,q2,q3\n0,0,0.8,0.8\n0.01,0,0.8,0.8\n0.01,0,0.8,0.8\n",
         r"line 4, column 1 't': t = 0\.01 s does not increase \(line 3: t = 0\.01 s\)"),
        ("t,q1,q2,q3\n0,0,0.8,0.8\n0.01,0,0.8,0.8\n", r"2 sample\(s\); the derivatives need at least 3"),
    ],
)
def test_file_errors_name_the_line_and_the_column(tmp_path, capsys, text: str, message: str) -> None:
    src = _write(tmp_path, "bad.csv", text)
    assert cli.main(["torques", "--trajectory", str(src), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"asymbot torques: error: {src}"), err
    assert __import__("re").search(message, err), err
    assert not (tmp_path / "o.csv").exists()


def test_a_row_outside_the_workspace_is_named_by_its_line(tmp_path) -> None:
    lines = JOINT_CSV.splitlines()
    lines[3] = lines[3].replace("0.00834567890123", "0.29", 1)
    src = _write(tmp_path, "out.csv", "\n".join(lines) + "\n")
    with pytest.raises(asymbot.WorkspaceError, match=r"out\.csv line 4: sample 2 \(t = 0\.02 s\): q = \(0\.29, ") as e:
        parse(str(src)).trajectory()
    assert e.value.index == 2
    task = TASK_CSV.replace("0.326543210987", "0.6")
    with pytest.raises(asymbot.WorkspaceError, match=r"task\.csv line 5: sample 2 \(t = 0\.02 s\): x = \("):
        parse(str(_write(tmp_path, "task.csv", task))).trajectory()
