"""The paper's simulations (asymbot.paper), the torques command and the workspace module,
checked against the numbers the paper prints (``asymbot.paper.PAPER_REPORTS``)."""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import asymbot
from asymbot import Params, cli, paper
from asymbot import workspace as W
from asymbot.trajectory_csv import HEADER


@pytest.fixture(scope="module")
def sims() -> dict[int, paper.Simulation]:
    return {n: paper.simulation(n) for n in (1, 2)}


def _env() -> dict:
    root = str(Path(asymbot.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    return env


# -- simulations ---------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 2])
def test_peaks_match_paper_to_printed_precision(sims, n):
    """Sim 1: 0.6 m/s and 3.9 m/s²; sim 2: 2.9 m/s and 97.5 m/s² (max of the Euclidean norms)."""
    s = paper.reported(sims[n])
    ref = paper.PAPER_REPORTS[f"sim{n}"]
    assert round(s["peak_speed"], 1) == ref["peak_speed"]
    assert round(s["peak_accel"], 1) == ref["peak_accel"]


def test_peak_values_regression(sims):
    """What we actually get (sim 1's speed is 0.554 m/s: the paper rounds it up to 0.6)."""
    s1, s2 = paper.reported(sims[1]), paper.reported(sims[2])
    assert s1["peak_speed"] == pytest.approx(0.55400, abs=5e-5)
    assert s1["peak_accel"] == pytest.approx(3.8618, abs=5e-4)
    assert s2["peak_speed"] == pytest.approx(2.89855, abs=5e-5)
    assert s2["peak_accel"] == pytest.approx(97.540, abs=5e-3)


def test_lumped_vs_distributed_sim1_below_paper_bound(sims):
    r = paper.reported(sims[1])["lumped_vs_distributed_max_rel"]
    assert max(r) < paper.PAPER_REPORTS["lumped_vs_distributed_max_rel"]
    np.testing.assert_allclose(r, [0.03340, 0.01641, 0.01641], atol=5e-5)


def test_lumped_vs_distributed_sim2_values(sims):
    """Sim 2: the paper says only that the differences are "of the same magnitude" as in sim 1.
    With slender-rod inertias τ2 stays below 5 %, τ1 and τ3 are slightly above."""
    r = paper.reported(sims[2])["lumped_vs_distributed_max_rel"]
    np.testing.assert_allclose(r, [0.05515, 0.04473, 0.05896], atol=5e-5)
    assert r[1] < 0.05


@pytest.mark.xfail(strict=True, reason="sim 2: τ1 5.5 %, τ3 5.9 % exceed the paper's 5 % (slender-rod inertias)")
def test_lumped_vs_distributed_sim2_below_5_percent(sims):
    assert max(paper.reported(sims[2])["lumped_vs_distributed_max_rel"]) < 0.05


def test_relative_difference_window_and_definition(sims):
    s = sims[1]
    sel = s.t >= 0.1 - 1e-12
    k = 0
    diff = np.max(np.abs(s.tau_lumped[sel, k] - s.tau_distributed[sel, k]))
    expect = diff / np.max(np.abs(s.tau_distributed[sel, k]))
    assert paper.relative_difference(s.tau_lumped, s.tau_distributed, s.t)[k] == pytest.approx(expect, rel=1e-15)


def test_simulation_record(sims):
    s = sims[1]
    assert s.t.shape == (5001,) and s.t[0] == 0.0 and s.t[-1] == 5.0
    assert sims[2].t.shape == (1001,) and sims[2].t[-1] == 1.0
    for name in ("q", "qd", "qdd", "x", "xd", "xdd", "tau_lumped", "tau_distributed"):
        a = getattr(s, name)
        assert a.shape == (5001, 3) and np.all(np.isfinite(a))
        with pytest.raises(ValueError):
            a[0, 0] = 1.0  # read-only
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.t = None  # type: ignore[misc]  # frozen
    np.testing.assert_allclose(s.q[0], [0.0, math.pi / 4, math.pi / 4])
    np.testing.assert_allclose(s.x[0], [0.0, 0.0, 0.319510], atol=5e-7)
    np.testing.assert_array_equal(s.x[:, 0], s.q[:, 0])  # x1 = q1
    # analytic rates against central differences of q
    h = s.t[1] - s.t[0]
    np.testing.assert_allclose((s.q[2:] - s.q[:-2]) / (2 * h), s.qd[1:-1], atol=2e-5)
    np.testing.assert_allclose((s.q[2:] - 2 * s.q[1:-1] + s.q[:-2]) / h**2, s.qdd[1:-1], atol=2e-4)
    # and the end-effector velocity against differences of x
    np.testing.assert_allclose((s.x[2:] - s.x[:-2]) / (2 * h), s.xd[1:-1], atol=2e-5)
    assert s.tau("lumped") is s.tau_lumped
    with pytest.raises(ValueError):
        s.tau("rigid")


def test_simulation_arguments():
    with pytest.raises(ValueError):
        paper.simulation(3)
    with pytest.raises(ValueError):
        paper.simulation(1, dt=0.3)
    with pytest.raises(ValueError):
        paper.simulation(1, dt=0.0)
    coarse = paper.simulation(1, dt=0.01)
    assert coarse.t.shape == (501,)
    heavy = paper.simulation(1, Params.paper().replace(M=0.5), dt=0.01)
    assert np.all(np.abs(heavy.tau_lumped[:, 1:]) > 0) and not np.allclose(heavy.tau_lumped, coarse.tau_lumped)


def test_reference_matches_engine():
    """The numpy reference reproduces the simulation computed by the Rust core."""
    from asymbot import reference

    fast = paper.simulation(2, dt=0.01)
    p = Params.paper()
    x, xd, xdd = reference.forward_kinematics(p, fast.q, fast.qd, fast.qdd)
    slow = {
        "x": x, "xd": xd, "xdd": xdd,
        "tau_lumped": reference.inverse_dynamics(p, fast.q, fast.qd, fast.qdd, model="lumped"),
        "tau_distributed": reference.inverse_dynamics(p, fast.q, fast.qd, fast.qdd, model="distributed"),
    }
    for name in ("x", "xd", "xdd", "tau_lumped", "tau_distributed"):
        np.testing.assert_allclose(slow[name], getattr(fast, name), rtol=1e-10, atol=1e-12)


def test_paper_reports_table():
    R = paper.PAPER_REPORTS
    assert R["sim1"] == {"peak_speed": 0.6, "peak_accel": 3.9}
    assert R["sim2"] == {"peak_speed": 2.9, "peak_accel": 97.5}
    assert R["cost_per_sample"] == {"lumped": 6.2e-6, "distributed": 703e-6}
    assert R["adams_max_rel_err"] == {"lumped": 1e-3, "distributed": 2e-2}
    assert R["lumped_vs_distributed_max_rel"] == 0.05


# -- the torques command -------------------------------------------------------------------------


def test_torques_csv(tmp_path, sims):
    out = tmp_path / "t.csv"
    assert cli.main(["torques", "--sim", "1", "--model", "lumped", "--out", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(HEADER)
    assert lines[0] == ("t [s],q1 [m],q2 [rad],q3 [rad],qd1 [m/s],qd2 [rad/s],qd3 [rad/s],qdd1 [m/s^2],"
                        "qdd2 [rad/s^2],qdd3 [rad/s^2],x1 [m],x2 [m],x3 [m],tau1 [N],tau2 [N m],tau3 [N m]")
    assert len(lines) == 1 + 5001
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (5001, 16)
    s = sims[1]
    np.testing.assert_allclose(data[:, 0], s.t, atol=1e-12)
    np.testing.assert_allclose(data[:, 1:4], s.q, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(data[:, 4:7], s.qd, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(data[:, 7:10], s.qdd, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(data[:, 10:13], s.x, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(data[:, 13:16], s.tau_lumped, rtol=1e-13, atol=1e-13)


def test_torques_csv_sim2_distributed_params(tmp_path):
    toml = tmp_path / "p.toml"
    toml.write_text("M = 0.2\n")
    out = tmp_path / "t.csv"
    assert cli.main(["torques", "--sim", "2", "--model", "distributed", "--params", str(toml),
                     "--dt", "0.01", "--out", str(out)]) == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (101, 16)
    s = paper.simulation(2, Params.paper().replace(M=0.2), dt=0.01)
    np.testing.assert_allclose(data[:, 13:16], s.tau_distributed, rtol=1e-13, atol=1e-13)


def test_torques_unknown_param_key(tmp_path, capsys):
    toml = tmp_path / "bad.toml"
    toml.write_text("a1 = 0.25\nfoo = 1.0\n")
    assert cli.main(["torques", "--params", str(toml), "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "unknown parameter(s): foo" in err
    assert not (tmp_path / "x.csv").exists()


def test_torques_missing_params_file(tmp_path, capsys):
    assert cli.main(["torques", "--params", str(tmp_path / "none.toml"), "--out", str(tmp_path / "x.csv")]) == 2
    assert "cannot read parameter file" in capsys.readouterr().err


def test_torques_subprocess_exit_code(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text("foo = 1.0\n")
    proc = subprocess.run(
        [sys.executable, "-m", "asymbot.cli", "torques", "--params", str(toml), "--out", str(tmp_path / "x.csv")],
        capture_output=True, text=True, env=_env(), timeout=120,
    )
    assert proc.returncode == 2
    assert "asymbot torques: error: unknown parameter(s): foo" in proc.stderr
    assert "Traceback" not in proc.stderr


# -- workspace -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def p() -> Params:
    return Params.paper()


def test_workspace_geometry_is_the_cores(p, sims):
    """The workspace module computes with the core's margins; they agree with the numpy
    reference's Jacobians, written independently."""
    eng = asymbot.Mechanism(p)
    s = sims[2]
    Jx, Jq = asymbot.reference.jacobians(p, s.q)
    det_jx, jq22, jq33, det_jq = W.determinants(p, eng.margins(s.q))
    np.testing.assert_allclose(det_jx, np.linalg.det(Jx), atol=1e-14)
    np.testing.assert_allclose(det_jq, np.linalg.det(Jq), atol=1e-15)
    np.testing.assert_allclose(jq22, Jq[:, 1, 1], atol=1e-15)
    # at a given assembly (q, x), either mode: the other root of the same q has -det Jx
    other = eng.inverse_kinematics(s.x, assembly="any")
    np.testing.assert_allclose(other, s.q, atol=1e-10)
    np.testing.assert_allclose(W.determinants(p, eng.margins(s.q, s.x))[0], det_jx, atol=1e-14)
    c = W.classify(p, s.x)
    assert c.inside.all()
    np.testing.assert_allclose(c.q, s.q, atol=1e-10)
    m = W.trajectory_margins(p, s.q)
    assert 0.3 < m["min_det_jx_rel"] < 1 and 0.3 < m["min_det_jq_rel"] < 1


def test_classify_rejects(p):
    pts = np.array([
        [0.0, 0.0, -0.3],     # above the base
        [0.0, 0.0, 0.6],      # out of reach
        [0.31, 0.0, 0.3],     # |x1| > a2
        [0.0, 0.26, 0.3],     # beyond the parallelogram
        [0.0, 0.0, 0.3195],   # home: inside
    ])
    c = W.classify(p, pts)
    np.testing.assert_array_equal(c.inside, [False, False, False, False, True])
    assert not c.below_base[0] and not c.reachable[1] and not c.reachable[2] and not c.parallelogram[3]


def test_workspace_volume_two_methods(p):
    ws = W.workspace(p, n=64, n_q=120)
    assert ws.volume == pytest.approx(0.0873, rel=0.01)
    assert ws.volume_q == pytest.approx(ws.volume, rel=0.01)
    assert ws.volume_any_side == pytest.approx(0.1794, rel=0.01)
    assert ws.volume_q_any_side == pytest.approx(ws.volume_any_side, rel=0.02)
    e = ws.extent()
    assert e["x3"][0] > 0 and e["x3"][1] < p.a1 + p.a2
    assert abs(e["x2"][1]) < p.a5 and abs(e["x1"][1]) < p.a2


def test_singularity_slice(p):
    s = W.singularity_slice(p, 0.1, n=121)
    assert s.det_jx.shape == s.x2.shape == s.inside.shape
    assert np.all(s.det_jx[s.inside] > 0) and np.all(s.det_jq[s.inside] > 0)
    # det Jx changes sign inside the reachable region (the set det Jx = 0 is crossed)
    r = s.det_jx[s.reachable]
    assert (r < 0).any() and (r > 0).any()


def test_det_jx_zero_table1(p):
    """Table 1 has a1 < a2, yet det Jx = 0 occurs in the working mode: not on the plane x1 = 0
    below the base (there a1 + L − l = a2 exactly, a degenerate touch), but for any x1 ≠ 0."""
    r = W.det_jx_zero_in_working_mode(p, (0.0, 0.1))
    t0, t1 = r["tangent"]
    assert not t0["found"]
    assert t1["found_below_base"]
    q = np.array(t1["example_q"])
    x = np.array(t1["example_x"])
    det_jx, jq22, jq33, _ = W.determinants(p, asymbot.Mechanism(p).margins(q, x))
    assert abs(det_jx) < 1e-9 and jq22 > 0 and jq33 > 0
    # the configuration closes eq. 1: both distal bars have length a2
    C = np.array([0.0, -p.L - p.a1 * math.cos(q[1]), p.a1 * math.sin(q[1])])
    D = np.array([0.0, p.L + p.a1 * math.cos(q[2]), p.a1 * math.sin(q[2])])
    assert np.linalg.norm(x - [0, p.l, 0] - C) == pytest.approx(p.a2, abs=1e-12)
    assert np.linalg.norm(x + [0, p.l, 0] - D) == pytest.approx(p.a2, abs=1e-12)
    # coincident elbow circles q2 = q3 = ±120 deg: in the working mode, but above the base (the
    # two mirror images have the same margin to round-off: the example may be either)
    c0 = r["coincident"][0]
    assert c0["found"] and not c0["found_below_base"]
    np.testing.assert_allclose(np.abs(c0["example_q"][1:]), [2 * math.pi / 3] * 2)
    assert c0["example_q"][1] == c0["example_q"][2]


def test_det_jx_condition_involves_L_minus_l(p):
    """At x1 = 0 the tangent singularity needs a1 + |L − l| > a2, not a1 > a2; with L = l this is
    the paper's condition."""
    for pp in (p, p.replace(l=0.2), p.replace(l=0.3), p.replace(L=0.3)):
        for row in W.det_jx_study(pp, np.round(np.linspace(0.06, 0.5, 12), 3)):
            assert row["tangent_found"] == row["tangent_condition"], (pp, row)
            assert row["coincident_found"] == row["coincident_condition"], (pp, row)
    rows = W.det_jx_study(p.replace(l=0.2), [0.29, 0.31])  # L = l
    assert [r["tangent_found"] for r in rows] == [r["paper_condition_a1_gt_a2"] for r in rows] == [False, True]
    rows = W.det_jx_study(p, [0.25])  # Table 1 with a longer a1 < a2
    assert rows[0]["tangent_found"] and not rows[0]["paper_condition_a1_gt_a2"]


def test_tangent_threshold_in_x1(p):
    for a1 in (0.12, 0.16):
        r = W.tangent_singularity_x1(p.replace(a1=a1))
        assert abs(r["x1_found"] - r["x1_predicted"]) <= 1.5 * r["x1_step"]
