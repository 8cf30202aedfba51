"""asymbot_rs.Mpc from Python (docs/mpc.md): the cost against an independent RK4 rollout of
forward_dynamics, the gradient against central differences, a solution's bounds and KKT
conditions, settings that pickle, compare and hash, the warm start and reset, refusals naming
the sample; the closed loop of ``asymbot mpc`` on the project's plant and on MuJoCo, and the
command line with its files. (The KKT conditions from 100 starts, the RK4 step's derivatives
and the no-allocation step are in tests/mpc.rs and tests/no_alloc.rs.)"""

from __future__ import annotations

import contextlib
import io
import json
import pickle

import numpy as np
import pytest

import asymbot
import asymbot_rs
from asymbot import cli, control, mpc, plan, trajectory_csv
from asymbot.paths import adept_cycle

TAU_MAX = np.array([60.0, 15.0, 15.0])
H = 10


@pytest.fixture(scope="module")
def reference():
    """The time-optimal Adept cycle at 90 % of the limits, sampled at 1 kHz (q, qd, tau)."""
    mech = asymbot.Mechanism()
    p = plan.time_optimal(mech, adept_cycle(mech=mech), 0.9 * TAU_MAX)
    s = p.states(np.arange(int(p.duration / 1e-3) + H + 2) * 1e-3)
    return s.q, s.qd, s.tau


def _window(ref, k: int, h: int = H):
    q, qd, tau = ref
    return q[k:k + h + 1], qd[k:k + h + 1], tau[k:k + h]


def _rollout_cost(mech, q, qd, tau, q_ref, qd_ref, tau_ref, w, wd, wt, dt) -> float:
    """J of docs/mpc.md's formula, with RK4 written here on mech.forward_dynamics."""
    j = 0.0
    for k in range(len(tau)):
        j += np.sum(w * (q - q_ref[k]) ** 2 + wd * (qd - qd_ref[k]) ** 2 + wt * (tau[k] - tau_ref[k]) ** 2)

        def f(q_, qd_, t=tau[k]):
            return np.asarray(mech.forward_dynamics(q_, qd_, t, "distributed"))

        a1 = f(q, qd)
        q2, v2 = q + 0.5 * dt * qd, qd + 0.5 * dt * a1
        a2 = f(q2, v2)
        q3, v3 = q + 0.5 * dt * v2, qd + 0.5 * dt * a2
        a3 = f(q3, v3)
        q4, v4 = q + dt * v3, qd + dt * a3
        a4 = f(q4, v4)
        q, qd = q + dt / 6 * (qd + 2 * v2 + 2 * v3 + v4), qd + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    return j + float(np.sum(w * (q - q_ref[-1]) ** 2 + wd * (qd - qd_ref[-1]) ** 2))


def test_cost_is_the_formula_on_an_independent_rk4_rollout(reference) -> None:
    mech = asymbot.Mechanism(asymbot.Params(fv1=2.0, fc2=0.1, v_eps=0.05))
    m = asymbot_rs.Mpc(mech, dt=1e-3, horizon=H, tau_max=TAU_MAX, q_weight=(1e8, 2e7, 3e7), tau_weight=(1, 2, 3))
    rng = np.random.default_rng(1)
    worst = 0.0
    for k in (0, 100, 250, 380):
        q_ref, qd_ref, tau_ref = _window(reference, k)
        q = q_ref[0] + rng.uniform(-1e-3, 1e-3, 3)
        qd = qd_ref[0] + rng.uniform(-0.05, 0.05, 3)
        tau = tau_ref + rng.uniform(-3.0, 3.0, tau_ref.shape)
        for ff in (tau_ref, None):
            got = m.cost(q, qd, tau, q_ref, qd_ref, ff)
            want = _rollout_cost(mech, q, qd, tau, q_ref, qd_ref, np.zeros_like(tau) if ff is None else ff,
                                 np.array(m.q_weight), np.array(m.qd_weight), np.array(m.tau_weight), m.dt)
            worst = max(worst, abs(got - want) / want)
    assert worst <= 1e-10, worst


def test_gradient_matches_central_differences(reference) -> None:
    m = control.Mpc(asymbot.Mechanism(), dt=1e-3, horizon=H, tau_max=TAU_MAX)
    q_ref, qd_ref, tau_ref = _window(reference, 150)
    q, qd = q_ref[0] + [1e-3, -2e-3, 3e-3], qd_ref[0]
    tau = tau_ref + 1.0
    g = m.gradient(q, qd, tau, q_ref, qd_ref, tau_ref)
    fd = np.empty_like(tau)
    for idx in np.ndindex(*tau.shape):
        t = tau.copy()
        t[idx] += 1e-3
        plus = m.cost(q, qd, t, q_ref, qd_ref, tau_ref)
        t[idx] -= 2e-3
        fd[idx] = (plus - m.cost(q, qd, t, q_ref, qd_ref, tau_ref)) / 2e-3
    assert np.linalg.norm(g - fd) <= 1e-6 * np.linalg.norm(fd)


def test_solve_keeps_the_bounds_and_the_kkt_conditions(reference) -> None:
    m = asymbot_rs.Mpc(asymbot.Mechanism(), horizon=H, tau_max=TAU_MAX)
    q_ref, qd_ref, tau_ref = _window(reference, 60)
    q, qd = q_ref[0] + [3e-3, 1e-2, -1e-2], qd_ref[0]  # 3 mm and 10 mrad off: the limits bind
    sol = m.solve(q, qd, q_ref, qd_ref, tau_ref, tol=1e-10)
    assert sol.converged and sol.optimality <= 1e-10 and sol.tau.shape == (H, 3) and sol.q.shape == (H + 1, 3)
    assert np.all(np.abs(sol.tau) <= TAU_MAX) and np.any(np.abs(sol.tau) == TAU_MAX)
    assert sol.cost == m.cost(q, qd, sol.tau, q_ref, qd_ref, tau_ref)
    np.testing.assert_array_equal(sol.q[0], q)
    scaled = m.gradient(q, qd, sol.tau, q_ref, qd_ref, tau_ref) * TAU_MAX / sol.cost
    at = np.abs(sol.tau) == TAU_MAX
    assert np.all(np.abs(scaled[~at]) <= 1e-10) and np.all(scaled[at] * np.sign(sol.tau[at]) <= 1e-10)
    rng = np.random.default_rng(2)
    for _ in range(20):
        trial = np.clip(sol.tau + 1e-3 * TAU_MAX * rng.uniform(-1, 1, sol.tau.shape), -TAU_MAX, TAU_MAX)
        assert m.cost(q, qd, trial, q_ref, qd_ref, tau_ref) >= sol.cost


def test_settings_pickle_compare_and_hash_the_warm_start_does_not(reference) -> None:
    mech = asymbot.Mechanism(asymbot.Params(M=0.2))
    a = asymbot_rs.Mpc(mech, "lumped", dt=2e-3, horizon=7, tau_max=50.0, q_weight=(1e9, 2e9, 3e9), step_iterations=2)
    assert control.Mpc is asymbot_rs.Mpc
    assert (a.model, a.dt, a.horizon, a.tau_max, a.q_weight, a.step_iterations) == (
        "lumped", 2e-3, 7, [50.0] * 3, [1e9, 2e9, 3e9], 2)
    assert a.qd_weight == [4e6, 4e5, 4e5] and a.tau_weight == [1.0] * 3  # the documented defaults
    q_ref, qd_ref, tau_ref = _window(reference, 0, 7)
    a.step(q_ref[0], qd_ref[0], q_ref, qd_ref, tau_ref)
    assert a.warm
    for back in (pickle.loads(pickle.dumps(a)), __import__("copy").deepcopy(a)):
        assert type(back) is asymbot_rs.Mpc and back == a and hash(back) == hash(a) and not back.warm
    b = asymbot_rs.Mpc(asymbot.Mechanism({"M": 0.2}), "lumped", dt=2e-3, horizon=7, tau_max=[50.0] * 3,
                       q_weight=(1e9, 2e9, 3e9), step_iterations=2)
    assert b == a and hash(b) == hash(a) and len({a, b}) == 1
    assert a != asymbot_rs.Mpc(mech, "lumped", dt=2e-3, horizon=8, tau_max=50.0, q_weight=(1e9, 2e9, 3e9),
                               step_iterations=2)
    a.reset()
    assert not a.warm
    # after reset a step is a new controller's, bit for bit
    fresh = b.step(q_ref[0], qd_ref[0], q_ref, qd_ref, tau_ref)
    np.testing.assert_array_equal(a.step(q_ref[0], qd_ref[0], q_ref, qd_ref, tau_ref), fresh)


def test_refusals_name_the_sample(reference) -> None:
    m = asymbot_rs.Mpc(asymbot.Mechanism(), horizon=H, tau_max=TAU_MAX)
    q_ref, qd_ref, tau_ref = _window(reference, 0)
    q, qd = q_ref[0], qd_ref[0]
    with pytest.raises(asymbot.WorkspaceError, match=r"^sample 0: q = \(0\.29, "):
        m.step([0.29, q[1], q[2]], qd, q_ref, qd_ref, tau_ref)
    bad = q_ref.copy()
    bad[4, 0] = 0.29
    with pytest.raises(asymbot.WorkspaceError, match=r"^sample 4: q_ref = \(0\.29, ") as e:
        m.solve(q, qd, bad, qd_ref, tau_ref)
    assert e.value.index == 4
    with pytest.raises(ValueError, match=r"q_ref must have shape \(11, 3\)"):
        m.step(q, qd, q_ref[:-1], qd_ref, tau_ref)
    with pytest.raises(ValueError, match=r"tau_seq must have shape \(10, 3\)"):
        m.cost(q, qd, tau_ref[:-1], q_ref, qd_ref)
    with pytest.raises(asymbot.ParameterError, match="tau_max"):
        asymbot_rs.Mpc(asymbot.Mechanism(), tau_max=(60.0, 0.0, 15.0))
    with pytest.raises(asymbot.ParameterError, match="tau_max is required"):
        asymbot_rs.Mpc(asymbot.Mechanism())
    with pytest.raises(asymbot.ParameterError, match="horizon"):
        asymbot_rs.Mpc(asymbot.Mechanism(), horizon=0, tau_max=TAU_MAX)


@pytest.fixture(scope="module", params=["distributed", "mujoco"])
def study(request):
    """The closed loop of docs/mpc.md on the whole cycle: 0.1 kg unknown, 90 % plan, 1 kHz."""
    if request.param == "mujoco":
        pytest.importorskip("mujoco")
    return mpc.closed_loop(plant=request.param)


def test_the_mpc_keeps_the_limits_and_halves_clipped_computed_torques_error(study) -> None:
    s = study.summary()["controllers"]
    ct = s["computed torque, clipped"]
    assert s["mpc"]["max_tau_ratio"] <= 1.0 and s["mpc, payload known"]["max_tau_ratio"] <= 1.0
    assert ct["max_tau_ratio"] == pytest.approx(1.0)  # it saturates
    assert s["mpc"]["rms_error_mm"] <= 0.5 * ct["rms_error_mm"], s
    # the best gains are the best of the sweep
    assert ct["rms_error_mm"] == min(r["rms_error_mm"] for r in study.summary()["computed_torque_sweep"])
    assert s["mpc, payload known"]["rms_error_mm"] <= s["mpc"]["rms_error_mm"]


def test_the_command_prints_json_and_writes_files_the_others_read(tmp_path) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = cli.main(["mpc", "--tau-max", "60,15,15", "--horizon", "5", "--plant", "lumped", "--out",
                         str(tmp_path), "--json"])
    assert code == 0
    r = json.loads(out.getvalue())
    assert set(r["controllers"]) == {"mpc", "computed torque, clipped", "computed torque, unclipped",
                                     "mpc, payload known"}
    assert {"rms_error_mm", "max_error_mm", "max_tau_ratio"} <= set(r["controllers"]["mpc"])
    assert 0 < r["step_us_p50"] <= r["step_us_p99"] and r["horizon"] == 5 and r["plant"] == "lumped"
    assert (tmp_path / "tracking.png").stat().st_size > 0 and (tmp_path / "effort.png").stat().st_size > 0
    run = trajectory_csv.read(str(tmp_path / "mpc.csv"))
    assert run.q.shape[1] == 3 and run.t[0] == 0.0
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main(["torques", "--trajectory", str(tmp_path / "mpc.csv"), "--out", str(tmp_path / "tau.csv")]) == 0
    assert trajectory_csv.read(str(tmp_path / "tau.csv")).t.size == run.t.size


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--tau-max", "60,inf,15"], "--tau-max must be finite"),
        (["--tau-max", "60,15,15", "--plan-fraction", "1.5"], "--plan-fraction must be at most 1"),
        (["--tau-max", "60,15,15", "--payload", "-1"], "--payload must be finite and >= 0"),
    ],
)
def test_the_command_refuses_bad_options(argv, message, capsys) -> None:
    assert cli.main(["mpc", *argv]) == 2
    assert message in capsys.readouterr().err
