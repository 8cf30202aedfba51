"""asymbot.design: tasks, the metrics against direct computations, the searches, the result,
the execution on threads, processes and Dask, and bad input. Run directories, faults and
resuming: tests/test_design_runs.py."""

from __future__ import annotations

import math
import os
import socket
import time

import numpy as np
import pytest

import asymbot
from asymbot import design, trajectories
from asymbot.cli import main
from asymbot.design import metrics

pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def task() -> design.Task:
    """The default task on a small grid (5³ points, one Adept cycle of 1001 samples)."""
    return design.Task.default(workspace=design.Box((-0.15, -0.1, 0.29), (0.15, 0.1, 0.35), 5))


# --------------------------------------------------------------------------------------------
# pieces


def test_inverse_condition_matches_numpy(rng) -> None:
    J = rng.normal(size=(500, 3, 3))
    J[0] = np.eye(3)  # isotropic
    J[1] = np.diag([1.0, 1.0, 1e-7])  # nearly singular: the small eigenvalue from det(J)²
    J[2] = np.diag([2.0, 1.0, 1.0])  # two equal eigenvalues
    J[3] = np.outer([1.0, 2.0, 3.0], [1.0, 0.0, 1.0])  # singular
    ic = metrics.inverse_condition(J)
    with np.errstate(divide="ignore"):
        ref = 1.0 / np.linalg.cond(J)
    np.testing.assert_allclose(ic, ref, rtol=1e-7, atol=1e-12)
    J[4, 1, 1] = np.nan
    assert np.isnan(metrics.inverse_condition(J)[4])
    assert metrics.inverse_condition(J.reshape(25, 20, 3, 3)).shape == (25, 20)


def test_box_grid_includes_the_faces_and_weights_the_volume() -> None:
    box = design.Box((0.0, -1.0, 2.0), (1.0, 1.0, 4.0), (3, 4, 5))
    x, w = box.grid()
    assert x.shape == (60, 3) and math.isclose(w.sum(), 1.0)
    np.testing.assert_allclose(x.min(axis=0), box.lo)
    np.testing.assert_allclose(x.max(axis=0), box.hi)
    f = 2.0 * x[:, 0] + x[:, 1] - x[:, 2]  # trapezoid rule: exact for a linear function
    assert math.isclose(w @ f, 2 * 0.5 + 0.0 - 3.0, abs_tol=1e-12)


def test_cylinder_grid_lies_in_the_cylinder_and_weights_the_volume() -> None:
    cyl = design.Cylinder((0.1, -0.05, 0.3), 0.05, 0.04, (8, 24, 5))
    x, w = cyl.grid()
    r = np.hypot(x[:, 0] - 0.1, x[:, 1] + 0.05)
    assert r.max() == pytest.approx(0.05)
    assert (x[:, 2].min(), x[:, 2].max()) == pytest.approx((0.28, 0.32))
    assert math.isclose(w.sum(), 1.0)
    assert w @ (r * r) == pytest.approx(0.05**2 / 2, rel=0.02)  # the mean of r² over a disc: R²/2


def test_adept_cycle_is_up_across_down_and_back() -> None:
    c = design.AdeptCycle((-0.1525, 0.0, 0.32), "x1", lift_time=0.1, traverse_time=0.3, dt=1e-3)
    traj = c.trajectory()
    assert len(traj) == 1001 and traj.duration == pytest.approx(1.0)
    np.testing.assert_allclose(traj.x[0], c.at)
    np.testing.assert_allclose(traj.x[-1], c.at, atol=1e-12)
    assert traj.x[:, 2].min() == pytest.approx(0.32 - 0.025)
    assert traj.x[:, 0].max() == pytest.approx(-0.1525 + 0.305)
    np.testing.assert_allclose(traj.x[:, 1], 0.0)
    other = design.AdeptCycle((0.0, -0.1525, 0.32), "x2").trajectory()
    assert other.x[:, 1].max() == pytest.approx(0.1525) and np.all(other.x[:, 0] == 0.0)


def test_masses_follow_the_lengths_by_linear_density() -> None:
    t = design.Task.default(payload=0.2)
    p = t.design({"a1": 0.3, "a2": 0.4, "a5": 0.2, "L": 0.25})
    assert (p.m1, p.m2, p.m5) == pytest.approx((0.3, 0.4, 0.4))  # Table 1: 1, 1 and 2 kg/m
    assert p.I_CE == pytest.approx(0.4 * 0.4**2 / 12)  # slender rods
    assert (p.m3, p.m4, p.m6, p.M, p.l) == (0.45, 0.1, 0.1, 0.2, 0.1)  # fixed; the payload; the base's l
    assert t.reference() == asymbot.Params.paper().replace(M=0.2)
    dense = design.Task.default(masses=design.LinearDensity(rho2=2.0))
    assert dense.design({"a2": 0.4}).m2 == pytest.approx(0.8) and dense.design({"a2": 0.4}).m1 == pytest.approx(0.2)
    fixed = design.Task.default(base=asymbot.Params(I_CE=1e-3))  # an explicit inertia stays put
    assert fixed.design({"a2": 0.4}).I_CE == 1e-3
    by_hand = design.Task.default(masses=metrics_free_masses)
    assert by_hand.design({"a1": 0.25}).m1 == 0.5


def metrics_free_masses(lengths):
    """A user's own mass model (module level, so that it pickles)."""
    return {"m1": 2.0 * lengths["a1"]}


# --------------------------------------------------------------------------------------------
# the metrics against direct computations


def test_evaluate_table1_against_direct_computation(task) -> None:
    p = task.reference()
    r = design.evaluate(p, task)
    for key in ("assembles", "contains_workspace", "gci", "peak_tau1", "peak_tau2", "peak_tau3", "rms_tau1",
                "rms_tau2", "rms_tau3", "feasible"):
        assert key in r
    assert r["assembles"] and r["contains_workspace"] and r["feasible"] and r["fails"] == ""
    mech = asymbot.Mechanism(p)
    X, w = task.grid
    q = mech.inverse_kinematics(X)
    with np.errstate(divide="ignore"):
        gci = w @ (1.0 / np.linalg.cond(mech.task_jacobian(q)))
    assert r["gci"] == pytest.approx(gci, rel=1e-10)
    m = trajectories.margins(mech, q, X)
    assert r["min_det_jx"] == pytest.approx(m["|det Jx|/a2^2"].min())
    traj = task.motions[0].trajectory()
    js = trajectories.to_joint_space(traj, mech)
    tau = mech.inverse_dynamics(js.q, js.qd, js.qdd, model="distributed")
    np.testing.assert_allclose([r[f"peak_tau{k}"] for k in (1, 2, 3)], np.abs(tau).max(axis=0), rtol=1e-12)
    np.testing.assert_allclose([r[f"rms_tau{k}"] for k in (1, 2, 3)], np.sqrt((tau**2).mean(axis=0)), rtol=1e-12)
    np.testing.assert_allclose([r[f"peak_power{k}"] for k in (1, 2, 3)], np.abs(tau * js.qd).max(axis=0), rtol=1e-12)
    assert r["max_tau_ratio"] == pytest.approx(max(r[f"peak_tau{k}"] / task.tau_max[k - 1] for k in (1, 2, 3)))


def test_a_design_too_small_for_the_workspace_fails_it(task) -> None:
    r = design.evaluate(task.design({"a1": 0.12, "a2": 0.18}), task)
    assert r["assembles"] and not r["contains_workspace"] and not r["feasible"]
    assert "workspace_reach" in r["fails"].split(";") and r["workspace_fraction"] < 1.0 and r["violation"] > 0


def test_evaluate_many_is_per_design_whatever_the_chunk(task) -> None:
    values = design.sample(task, "lhs", 12, seed=3)
    together = design.evaluate_many(values, task)
    for i in (0, 5, 11):
        alone = design.evaluate_many(values[i:i + 1], task)
        for k, v in together.items():
            assert alone[k][0] == v[i] or (isinstance(v[i], float) and np.isnan(v[i]) and np.isnan(alone[k][0])), k
    ps = [task.design(v) for v in values[:3]]
    from_params = design.evaluate_many(ps, task)
    np.testing.assert_array_equal(from_params["peak_tau2"], together["peak_tau2"][:3])


def test_cycle_time_is_the_planners(task) -> None:
    plan = pytest.importorskip("asymbot.plan")
    from asymbot import paths

    assert metrics.cycle_time_metrics in design.metric_functions(task)
    p = task.design({"a1": 0.22, "a2": 0.28})
    direct = plan.time_optimal(asymbot.Mechanism(p), paths.adept_cycle(), task.tau_max, model="distributed")
    assert design.evaluate(p, task)["cycle_time"] == direct.duration


def test_cycle_time_metric_plugs_in_when_the_planner_exists(task, monkeypatch) -> None:
    """With a stand-in for asymbot.plan/paths, the metric runs once per Adept cycle
    with the task's limits and the distributed model, and the planner's refusal marks a design."""
    import sys
    import types

    calls = []

    class Plan:
        duration = 0.5

    def time_optimal(mech, path, tau_max, qd_max=None, model=None, tolerances=None):
        calls.append((path, tau_max, qd_max, model, tolerances))
        if mech.params.a1 > 0.25:
            raise asymbot.WorkspaceError("path leaves the workspace")
        return Plan()

    fakes = {"plan": types.SimpleNamespace(time_optimal=time_optimal),
             "paths": types.SimpleNamespace(adept_cycle=lambda **kw: kw)}
    for name, fake in fakes.items():  # as a module and as the planning layer's attribute
        monkeypatch.setitem(sys.modules, f"asymbot.planning.{name}", fake)
        monkeypatch.setattr(asymbot.planning, name, fake, raising=False)
    assert task.plans_cycle_time and metrics.cycle_time_metrics in design.metric_functions(task)
    cols = design.evaluate_many([task.reference(), task.design({"a1": 0.27})], task)
    np.testing.assert_array_equal(cols["cycle_time"], [0.5, np.nan])
    assert "cycle_time" in cols["fails"][1] and cols["feasible"][0]
    path, tau_max, qd_max, model, tolerances = calls[0]
    assert path == {"at": (-0.1525, 0.0, 0.32), "axis": "x1", "height": 0.025, "length": 0.305, "radius": 0.01,
                    "check": False}
    assert (tau_max, qd_max, model, tolerances) == ((60.0, 15.0, 15.0), None, "distributed", task.margin)
    off = design.Task.default(cycle_time=False)
    assert metrics.cycle_time_metrics not in design.metric_functions(off)


# --------------------------------------------------------------------------------------------
# searches


def test_samplers_stay_in_bounds_and_are_seeded(task) -> None:
    lo = np.array([task.variables[k][0] for k in task.names])
    hi = np.array([task.variables[k][1] for k in task.names])
    for method in ("random", "lhs", "grid"):
        v = design.sample(task, method, 40, seed=7)
        assert np.all((v >= lo) & (v <= hi)), method
        np.testing.assert_array_equal(v, design.sample(task, method, 40, seed=7))
    lhs = design.sample(task, "lhs", 40, seed=1)  # one design in each of 40 slices of each variable
    for j in range(len(task.names)):
        assert sorted(np.floor((lhs[:, j] - lo[j]) / (hi[j] - lo[j]) * 40).astype(int)) == list(range(40))
    assert len(design.sample(task, "grid", 40, seed=0)) == 2**5  # ⌊40^(1/5)⌋ = 2 per variable
    with pytest.raises(ValueError, match="needs n >= 2"):
        design.sample(task, "grid", 20)


def test_run_best_pareto_and_files(task, tmp_path) -> None:
    res = design.run(task, "lhs", 48, seed=2, workers=1)
    assert len(res.table) == 48 and res.table.index.name == "design"
    feas = res.feasible
    best = res.best
    assert isinstance(best, asymbot.Params)
    assert res.table.loc[res.best_index, "max_tau_ratio"] == feas["max_tau_ratio"].min()
    front = res.pareto("peak_tau2", "gci")
    assert len(front) >= 1 and front["peak_tau2"].is_monotonic_increasing and front["gci"].is_monotonic_increasing
    for _, row in feas.iterrows():  # nothing feasible beats a front point in both
        beats = (front["peak_tau2"] > row["peak_tau2"]) & (front["gci"] < row["gci"])
        assert not beats.any()
    res.plot_pareto("peak_tau2", "gci")
    res.write(str(tmp_path / "t.parquet"))
    res.write(str(tmp_path / "t.csv"))
    back = pd.read_parquet(tmp_path / "t.parquet")
    np.testing.assert_array_equal(back["gci"], res.table["gci"])
    assert res.write_best(str(tmp_path / "best.toml")) == best
    assert asymbot.Params.from_toml(str(tmp_path / "best.toml")) == best  # every --params reads it
    assert main(["torques", "--params", str(tmp_path / "best.toml"), "--out", str(tmp_path / "tau.csv")]) == 0


def test_best_toml_says_that_its_load_is_the_tasks_payload(task, tmp_path) -> None:
    """best.toml keeps M = the payload (its efforts are those the task was designed for), with
    a comment right above it saying so and how to change it; without the line, M is 0."""
    res = design.run(task, "lhs", 16, seed=2, workers=1)
    path = tmp_path / "best.toml"
    res.write_best(str(path))
    lines = path.read_text().splitlines()
    i = next(j for j, line in enumerate(lines) if line.startswith("M "))
    assert lines[i - 1] == ("# M is the design task's payload (0.1 kg), what its motions carried: set the load you "
                            "will carry (0, or delete the line, for none)")
    assert asymbot.Params.from_toml(str(path)).M == task.payload == 0.1
    path.write_text("\n".join(lines[:i] + lines[i + 1:]))
    assert asymbot.Params.from_toml(str(path)).M == 0.0


def test_every_column_has_a_label_and_unit_and_the_pareto_axes_show_them(task) -> None:
    res = design.run(task, "lhs", 16, seed=2, workers=1)
    assert set(res.table.columns) == set(task.names) | set(metrics.COLUMNS)
    ax = res.plot_pareto("peak_tau2", "gci").axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("peak |τ2| [N·m]", "GCI")
    assert [metrics.label(c) for c in ("peak_tau1", "peak_qd3", "peak_power2", "cycle_time", "a1")] == [
        "peak |τ1| [N]", "peak |q̇3| [rad/s]", "peak |τ2 q̇2| [W]", "cycle time [s]", "a1 [m]"]


def test_the_docs_list_every_column_with_its_unit() -> None:
    """docs/design.md's table of the columns is metrics.COLUMNS (one table, two readers)."""
    from pathlib import Path

    text = (Path(__file__).parents[1] / "docs" / "design.md").read_text()
    rows = {}
    for line in text[text.index("| column | unit | meaning |"):].splitlines()[2:]:
        if not line.startswith("|"):
            break
        name, unit, meaning = (c.strip() for c in line.strip("|").split("|"))
        rows[name.strip("`")] = (unit, meaning)
    expected = {k: (u or "–", m) for k, (_, u, m) in metrics.COLUMNS.items()}
    expected["L, l, a1, a2, a5"] = ("m", "the design variables (those of the task's variables)")
    assert rows == expected


def test_cmaes_improves_on_table1(task) -> None:
    res = design.run(task, "cmaes", 60, seed=0, workers=1, popsize=12)
    assert len(res.table) == 60  # five generations of 12
    ref = design.evaluate(task.reference(), task)
    assert res.table.loc[res.best_index, "max_tau_ratio"] < ref["max_tau_ratio"]
    again = design.run(task, "cmaes", 60, seed=0, workers=1, popsize=12)
    pd.testing.assert_frame_equal(res.table, again.table)


def test_threads_and_processes_give_the_serial_table(task) -> None:
    serial = design.run(task, "random", 40, seed=4, workers=1)
    threads = design.run(task, "random", 40, seed=4, workers=2, chunk_size=7)
    pd.testing.assert_frame_equal(serial.table, threads.table)
    procs = design.run(task, "random", 40, seed=4, workers=2, chunk_size=16, local="processes")
    pd.testing.assert_frame_equal(serial.table, procs.table)


def test_a_task_that_does_not_pickle_is_refused_for_processes(task) -> None:
    t = design.Task.default(masses=lambda lengths: {"m1": lengths["a1"]})
    with pytest.raises(TypeError, match="a local process pool needs a task that pickles"):
        design.run(t, "lhs", 8, workers=2, local="processes")
    assert len(design.run(t, "lhs", 8, workers=2).table) == 8  # threads need no pickling


def test_dask_local_cluster_gives_the_local_table(task) -> None:
    distributed = pytest.importorskip("dask.distributed")
    local = design.run(task, "lhs", 40, seed=5, workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = design.run(task, "lhs", 40, seed=5, client=client, chunk_size=8)
            cma_local = design.run(task, "cmaes", 24, seed=5, workers=1, popsize=12)
            cma_remote = design.run(task, "cmaes", 24, seed=5, client=client, popsize=12)
    pd.testing.assert_frame_equal(local.table, remote.table)
    pd.testing.assert_frame_equal(cma_local.table, cma_remote.table)


# --------------------------------------------------------------------------------------------
# bad input


def test_infeasible_task_says_which_constraint_fails_most(task) -> None:
    far = design.Task.default(workspace=design.Box((-0.1, -0.1, 0.6), (0.1, 0.1, 0.7), 3))  # below every reach
    res = design.run(far, "lhs", 24, seed=0, workers=1)
    assert not res.table["feasible"].any()
    assert res.failures().index[0] == "workspace_reach" and res.failures().iloc[0] == 24
    with pytest.raises(design.InfeasibleTaskError, match=r"fails most often: workspace_reach \(24 of 24 designs\)"):
        res.best  # noqa: B018 - the property raises


def test_bounds_that_cannot_assemble() -> None:
    with pytest.raises(asymbot.ParameterError, match="the bounds cannot assemble"):
        design.Task.default(variables={"L": (0.6, 0.8), "a1": (0.1, 0.2), "a2": (0.1, 0.2)})
    # some designs assemble, others not: those rows say so and no core call is made for them
    t = design.Task.default(variables={"L": (0.2, 0.7), "a1": (0.1, 0.2)}, workspace=design.Box((0, 0, 0.3),
                            (0, 0, 0.3), 1))
    res = design.run(t, "grid", 16, workers=1)
    bad = ~res.table["assembles"]
    assert bad.any() and (res.table.loc[bad, "fails"] == "assembles").all() and res.table.loc[bad, "gci"].isna().all()
    assert (res.table.loc[bad, "violation"] >= metrics.UNASSEMBLED_VIOLATION).all()


@pytest.mark.parametrize(
    "change, error, match",
    [
        ({"variables": {"a3": (0.1, 0.2)}}, asymbot.ParameterError, "unknown design variable"),
        ({"variables": {"a1": (0.3, 0.2)}}, asymbot.ParameterError, "0 < lo < hi"),
        ({"tau_max": (60.0, 0.0, 15.0)}, ValueError, "tau_max"),
        ({"margin": 1.5}, ValueError, "margin det_jx"),
        ({"payload": -1.0}, asymbot.ParameterError, "payload"),
        ({"motions": (trajectories.paper_trajectory(1),)}, TypeError, "JointTrajectory"),
        ({"require": {"gci": (0.5, 0.1)}}, ValueError, "lo <= hi"),
    ],
)
def test_bad_task(change, error, match) -> None:
    with pytest.raises(error, match=match):
        design.Task.default(**change)


def test_bad_objective_or_requirement_is_refused_before_any_work(task) -> None:
    with pytest.raises(ValueError, match="objective 'peak_torque' is not a metric"):
        design.run(design.Task.default(objective="peak_torque"), "lhs", 10)
    with pytest.raises(ValueError, match="require: 'speed' is not a metric"):
        design.run(design.Task.default(require={"speed": (0, 1)}), "lhs", 10)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_fails_within_the_timeout(task) -> None:
    t0 = time.perf_counter()
    with pytest.raises(design.SchedulerError, match="cannot reach the Dask scheduler"):
        design.run(task, "lhs", 10, client=f"tcp://127.0.0.1:{_free_port()}", timeout=1.0)
    assert time.perf_counter() - t0 < 10


# --------------------------------------------------------------------------------------------
# task files and the command line

TASK_TOML = """
name = "from a file"
payload = 0.1
tau_max = [60, 15, 15]
margin = {det_jx = 0.05, jq = 0.05, parallelogram = 0.3}
objective = "max_tau_ratio"
require = {gci = [0.1, inf]}

[workspace]
shape = "cylinder"
centre = [0.0, 0.0, 0.32]
radius = 0.08
height = 0.04
n = [2, 8, 3]

[variables]
a1 = [0.15, 0.25]
a2 = [0.25, 0.35]

[scaling]
rho2 = 1.2

[params]
m3 = 0.5

[[motions]]
kind = "adept"
at = [-0.1525, 0.0, 0.32]
axis = "x1"

[[motions]]
kind = "pick_and_place"
pick = [-0.05, -0.05, 0.33]
place = [0.05, 0.05, 0.33]
lift = 0.02

[[motions]]
kind = "segments"
dt = 0.002
segments = [{start = [0, 0, 0.3], end = [0, 0.05, 0.3], duration = 0.2, profile = "cycloidal"}]
"""


def test_task_file(tmp_path) -> None:
    path = tmp_path / "task.toml"
    path.write_text(TASK_TOML)
    t = design.Task.from_toml(str(path))
    assert isinstance(t.workspace, design.Cylinder) and len(t.grid[0]) == 3 * (1 + 2 * 8)
    assert t.names == ("a1", "a2") and t.require == {"gci": (0.1, math.inf)}
    assert t.design({"a2": 0.3}).m2 == pytest.approx(0.36) and t.base.m3 == 0.5
    assert len(t.motions) == 3 and isinstance(t.motions[0], design.AdeptCycle)
    assert len(t.samples[0]) == 1001 + len(t.motions[1]) + 101
    path.write_text(TASK_TOML.replace("payload", "paylod"))
    with pytest.raises(ValueError, match="unknown key.*paylod"):
        design.Task.from_toml(str(path))
    path.write_text(TASK_TOML.replace('kind = "adept"', 'kind = "adept"\nspeed = 2'))
    with pytest.raises(ValueError, match=r"\[\[motions\]\] 0 \(adept\): unknown key.*speed"):
        design.Task.from_toml(str(path))


def test_cli_design(tmp_path, capsys) -> None:
    path = tmp_path / "task.toml"
    path.write_text(TASK_TOML)
    out = tmp_path / "out"
    code = main(["design", "--task", str(path), "-n", "16", "--workers", "1", "--out", str(out), "--format", "csv",
                 "--no-progress", "--json"])
    assert code == 0
    assert {"designs.csv", "best.toml", "pareto.png"} <= set(os.listdir(out))
    assert '"designs": 16' in capsys.readouterr().out
    assert asymbot.Params.from_toml(str(out / "best.toml")).m3 == 0.5


@pytest.mark.parametrize("args, option", [
    (["--example", "-n", "200"], "-n"),
    (["--example", "--method", "cmaes"], "--method"),
    (["--timeout", "5"], "--timeout"),
    (["--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], "--workers"),
    (["--resume", "--force"], "--resume"),
])
def test_cli_design_refuses_an_option_that_does_nothing(args, option, tmp_path, capsys) -> None:
    assert main(["design", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"asymbot design: error: {option} does nothing here: ") and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_cli_design_errors(tmp_path, capsys) -> None:
    path = tmp_path / "far.toml"
    path.write_text(TASK_TOML.replace("centre = [0.0, 0.0, 0.32]", "centre = [0.0, 0.0, 0.9]"))
    assert main(["design", "--task", str(path), "-n", "8", "--workers", "1", "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "no design out of 8 satisfies the task" in err and "workspace_reach (8 of 8 designs)" in err
    t0 = time.perf_counter()
    assert main(["design", "-n", "8", "--scheduler", f"tcp://127.0.0.1:{_free_port()}", "--timeout", "1",
                 "--out", str(tmp_path / "o2")]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err and time.perf_counter() - t0 < 10


def test_worked_example_small(tmp_path) -> None:
    from asymbot.design.example import worked_example

    s = worked_example(str(tmp_path), n_map=48, n_opt=24, seed=1, workers=1, progress=False)
    assert {"designs.parquet", "best.toml", "workspace.png", "pareto.png"} <= set(os.listdir(tmp_path))
    assert s["table1_feasible"] and s["designs"] == {"lhs": 48, "cmaes": 24}
    best, ref = s["metrics"]["best"], s["metrics"]["table1"]
    assert best["max_tau_ratio"] <= ref["max_tau_ratio"] and best["gci"] >= 0.15
    assert s["saving"]["peak_tau1"] == pytest.approx(1 - best["peak_tau1"] / ref["peak_tau1"])
