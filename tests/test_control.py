"""asymbot.limits and asymbot.control: the limits report, the computed-torque law, the RK4
step, closed-loop tracking (matched and mismatched models) and the ``asymbot control`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import asymbot
from asymbot import control, paper
from asymbot import trajectories as tr
from asymbot.cli import main
from asymbot.limits import ActuatorLimits, check


@pytest.fixture(scope="module")
def mech() -> asymbot.Mechanism:
    return asymbot.Mechanism()


# --------------------------------------------------------------------------------------------
# limits


def test_limits_report() -> None:
    t = np.linspace(0.0, 1.0, 11)
    qd = np.zeros((11, 3))
    tau = np.zeros((11, 3))
    qd[3] = (0.5, -12.0, 2.0)
    tau[7] = (-90.0, 1.0, 19.0)
    lim = ActuatorLimits(effort=(80.0, 20.0, 20.0), speed=(1.0, 10.0, 10.0))
    r = check(lim, qd, tau, t=t)
    assert not r.ok
    assert {(c.actuator + 1, c.quantity) for c in r.failures} == {(1, "effort"), (2, "speed")}
    e1 = r.get(1, "effort")
    assert (e1.peak, e1.limit, e1.index, e1.time, e1.ok) == (90.0, 80.0, 7, pytest.approx(0.7), False)
    assert e1.ratio == pytest.approx(90 / 80)
    s2 = r.get(2, "speed")
    assert (s2.peak, s2.index, s2.unit) == (12.0, 3, "rad/s")
    assert r.get(3, "effort").ok and r.get(3, "effort").unit == "N·m"
    text = str(r)
    assert "EXCEEDED" in text and "2 limit(s) exceeded" in text and "t = 0.7 s" in text
    assert len(r.as_dicts()) == 6
    ok = check(ActuatorLimits(effort=100.0, speed=20.0), qd, tau)
    assert ok.ok and "all limits respected" in str(ok) and ok.get(1, "effort").time is None
    unlimited = check(ActuatorLimits(), qd, tau)
    assert unlimited.ok and "none" in str(unlimited)


def test_limits_validation() -> None:
    with pytest.raises(ValueError):
        ActuatorLimits(effort=(1.0, -1.0, 1.0))
    with pytest.raises(ValueError):
        ActuatorLimits(speed=(1.0, float("nan"), 1.0))
    with pytest.raises(ValueError):
        check(ActuatorLimits(), np.zeros((4, 3)), np.zeros((5, 3)))


def test_limits_on_paper_simulation_2() -> None:
    sim = paper.simulation(2)
    r = check(ActuatorLimits(effort=(80.0, 15.0, 15.0), speed=(1.5, 10.0, 10.0)), sim.qd, sim.tau_distributed, sim.t)
    assert [c.actuator for c in r.failures] == [2]  # τ3 peaks at 16.8 N·m
    assert r.get(3, "effort").peak == pytest.approx(np.max(np.abs(sim.tau_distributed[:, 2])))


# --------------------------------------------------------------------------------------------
# building blocks


def test_gains() -> None:
    g = control.Gains.critically_damped(10.0)
    assert g.kp == (100.0, 100.0, 100.0) and g.kd == (20.0, 20.0, 20.0)
    d = control.Gains.critically_damped()
    assert d.omega[0] == pytest.approx(2 * math.pi * 20)
    with pytest.raises(ValueError):
        control.Gains.critically_damped(-1.0)


@pytest.mark.parametrize("model", ("lumped", "distributed"))
def test_computed_torque_is_inverse_dynamics_on_the_reference(mech, model: str) -> None:
    q, qd, qdd = np.array([0.02, 0.8, 0.7]), np.array([0.3, -1.0, 2.0]), np.array([4.0, 30.0, -20.0])
    g = control.Gains.critically_damped()
    tau = control.computed_torque(mech, model, q, qd, q, qd, qdd, g)
    np.testing.assert_allclose(tau, mech.inverse_dynamics(q, qd, qdd, model), rtol=1e-13, atol=1e-13)
    # with the model of the plant the commanded acceleration is q̈_d + K_d ė + K_p e
    qr, qdr = q + 1e-3, qd - 1e-2
    tau = control.computed_torque(mech, model, q, qd, qr, qdr, qdd, g)
    want = qdd + np.asarray(g.kd) * (qdr - qd) + np.asarray(g.kp) * (qr - q)
    np.testing.assert_allclose(mech.forward_dynamics(q, qd, tau, model), want, rtol=1e-12)


def test_rk4_is_fourth_order() -> None:
    w = 3.0

    def accel(t, q, qd):
        return -w * w * q

    errs = []
    for n in (50, 100):
        q, qd = np.array([1.0, 0.0, 0.5]), np.array([0.0, w, 0.0])
        h = 1.0 / n
        for k in range(n):
            q, qd = control.rk4_step(accel, k * h, q, qd, h)
        exact = np.array([math.cos(w), math.sin(w), 0.5 * math.cos(w)])
        errs.append(np.max(np.abs(q - exact)))
    assert 14.0 < errs[0] / errs[1] < 18.0


# --------------------------------------------------------------------------------------------
# closed loop


@pytest.mark.parametrize("n, substeps", [(1, 1), (2, 2)])
@pytest.mark.parametrize("model", ("lumped", "distributed"))
def test_matched_model_tracks_to_round_off(mech, n: int, substeps: int, model: str) -> None:
    """Controller model == plant model, exact initial state, law at every RK4 stage: the error
    dynamics are ë + K_d ė + K_p e = 0 from e(0) = 0, so only RK4 truncation remains (sim 2 at
    1 kHz gives 7e-8 rad with one step per period, 4e-9 with two)."""
    run = control.track(n, model, model, mech=mech, hold="continuous", substeps=substeps)
    s = run.summary()
    assert max(s["max_error"]) < 1e-8
    assert s["max_constraint_residual"] < 1e-14
    assert s["max_ee_error"] < 1e-8


def test_matched_model_under_zero_order_hold(mech) -> None:
    """With τ held over each period the matched controller lags: the commanded acceleration is
    that of t_k while the reference's and the plant's (at constant τ) drift over the period,
    an error of order q⃛_d·dt/(2ω²) (exactly that where the reference's jerk dominates, q3)."""
    run = control.track(2, "distributed", "distributed", mech=mech, hold="zoh")
    spec = paper.SIMULATIONS[2]
    jerk = np.asarray(paper.AMPLITUDES) * np.asarray(spec.k) ** 3
    predicted = jerk * 1e-3 / (2 * run.gains.kp[0])
    ratio = np.asarray(run.summary()["max_error"]) / predicted
    assert np.all((ratio > 0.5) & (ratio < 5.0)), ratio
    assert ratio[2] == pytest.approx(1.0, abs=0.1)
    # ten times the rate: about ten times smaller
    fast = control.track(2, "distributed", "distributed", mech=mech, hold="zoh", rate_hz=10000)
    r = np.asarray(run.summary()["max_error"]) / np.asarray(fast.summary()["max_error"])
    assert np.all((r > 7) & (r < 13))


def test_mismatched_model_is_larger_but_small(mech) -> None:
    for n, bound in ((1, 1e-4), (2, 5e-3)):
        matched = control.track(n, "distributed", "distributed", mech=mech, hold="continuous").summary()
        lumped = control.track(n, "lumped", "distributed", mech=mech, hold="continuous").summary()
        assert max(lumped["max_error"]) > 1e3 * max(matched["max_error"])
        assert max(lumped["max_error"]) < bound
        assert all(r <= m for r, m in zip(lumped["rms_error"], lumped["max_error"]))
        assert lumped["max_constraint_residual"] < 1e-14


def test_run_records(mech) -> None:
    run = control.track(2, "lumped", mech=mech, rate_hz=500)
    assert run.t.size == 501 and run.q.shape == run.tau.shape == run.x.shape == (501, 3)
    np.testing.assert_array_equal(run.q[0], run.q_ref[0])  # starts at the reference state
    np.testing.assert_array_equal(run.qd[0], run.qd_ref[0])
    ref = paper.simulation(2, dt=2e-3)
    np.testing.assert_allclose(run.q_ref, ref.q, atol=1e-15)
    np.testing.assert_allclose(run.x_ref, ref.x, atol=1e-15)
    # the applied torque is close to the inverse dynamics of the distributed plant
    rel = np.max(np.abs(run.tau - ref.tau_distributed), axis=0) / np.max(np.abs(ref.tau_distributed), axis=0)
    assert np.all(rel < 0.1)
    with pytest.raises(ValueError):
        control.track(2, "rigid")
    with pytest.raises(ValueError):
        control.track(2, hold="foh")
    with pytest.raises(ValueError):
        control.track(2, rate_hz=300.7)  # does not divide 1 s


def test_swappable_law_and_step(mech) -> None:
    calls = {"law": 0, "step": 0}

    def law(*a):
        calls["law"] += 1
        return control.computed_torque(*a)

    def step(*a):
        calls["step"] += 1
        return control.rk4_step(*a)

    run = control.track(2, "lumped", mech=mech, rate_hz=500, law=law, step=step, substeps=3)
    assert calls == {"law": 501, "step": 1500}
    base = control.track(2, "lumped", mech=mech, rate_hz=500, substeps=3)
    np.testing.assert_array_equal(run.q, base.q)


def test_track_a_sampled_pick_and_place(mech) -> None:
    ref = tr.to_joint_space(tr.pick_and_place(dt=1e-3), mech)
    run = control.track(ref, "lumped", "distributed", mech=mech)
    s = run.summary()
    assert s["rate_hz"] == pytest.approx(1000.0)
    assert 0 < max(s["max_error"]) < 1e-3
    with pytest.raises(ValueError, match="continuous"):
        control.track(ref, hold="continuous", mech=mech)


def test_tracking_study_table() -> None:
    rows = control.tracking_study(sims=(2,), rate_hz=500, holds=("zoh",))
    assert [(r["sim"], r["controller_model"], r["plant_model"]) for r in rows] == [
        ("simulation 2", "lumped", "distributed"), ("simulation 2", "distributed", "distributed")]
    for r in rows:
        assert len(r["max_error"]) == len(r["rms_error"]) == 3
        json.dumps(r)
    md = control.markdown_table(rows)
    assert md.count("\n") == 3 and md.startswith("| sim |")


def test_plot_tracking(mech, tmp_path) -> None:
    runs = [control.track(2, m, mech=mech, rate_hz=200) for m in ("lumped", "distributed")]
    path = tmp_path / "t.png"
    fig = control.plot_tracking(runs, str(path))
    assert path.stat().st_size > 1000 and len(fig.axes) == 3


# --------------------------------------------------------------------------------------------
# command line


def test_cli_json(capsys) -> None:
    assert main(["control", "--sim", "2", "--hold", "zoh", "--rate", "500", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["rows"]) == 2 and data["figure"] is None
    assert {r["controller_model"] for r in data["rows"]} == {"lumped", "distributed"}


def test_cli_markdown_and_figure(capsys, tmp_path) -> None:
    assert main(["control", "--sim", "2", "--rate", "500", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("| sim |") and out.count("simulation 2") == 4
    assert (tmp_path / "tracking.png").stat().st_size > 1000
    assert len(json.loads((tmp_path / "tracking.json").read_text())["rows"]) == 4
