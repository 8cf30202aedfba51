"""asymbot.optimize.min_effort and ``asymbot min-effort``: a small problem (four basis
functions per joint, 21 samples) solved with exact and with finite-difference gradients."""

from __future__ import annotations

import json

import numpy as np
import pytest

import asymbot
from asymbot import optimize
from asymbot.cli import main
from asymbot.trajectories import DEFAULT_PICK, DEFAULT_PLACE

pytest.importorskip("scipy")

SMALL = {"n_basis": 4, "n_samples": 21}  # three cannot meet LIMITS
LIMITS = (6.0, 2.5, 2.5)  # below the straight-line quintic's peaks (6.6 N, 2.7 N·m)


@pytest.fixture(scope="module")
def runs() -> dict[str, optimize.MinEffort]:
    m = asymbot.Mechanism()
    return {g: optimize.min_effort(m, DEFAULT_PICK, DEFAULT_PLACE, 0.3, tau_max=LIMITS, gradient=g, **SMALL)
            for g in optimize.GRADIENTS}


def test_optimum_saves_effort_within_the_limits(runs) -> None:
    r = runs["exact"]
    assert r.success, r.message
    assert (r.quintic.peak > LIMITS).any()  # the quintic breaks the limits, the optimum does not
    assert (r.move.peak <= np.array(LIMITS) * (1 + 1e-6)).all()
    assert r.move.effort < r.start.effort and r.saved > 0.1
    assert r.saved == pytest.approx(1 - r.move.effort / r.quintic.effort)


def test_exact_gradients_need_fewer_evaluations(runs) -> None:
    exact, fd = runs["exact"], runs["finite-difference"]
    assert fd.success, fd.message
    assert exact.move.effort == pytest.approx(fd.move.effort, rel=1e-6)  # the same optimum
    assert fd.derivative_evaluations == 0 and exact.derivative_evaluations > 0
    # finite differences cost one evaluation per coefficient and gradient
    assert fd.evaluations > 4 * (exact.evaluations + exact.derivative_evaluations)


def test_the_move_is_rest_to_rest_between_the_points(runs) -> None:
    m, mv = asymbot.Mechanism(), runs["exact"].move
    np.testing.assert_allclose(mv.x[[0, -1]], [DEFAULT_PICK, DEFAULT_PLACE], atol=1e-12)
    np.testing.assert_allclose(mv.qd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(mv.qdd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(mv.tau, m.inverse_dynamics(mv.q, mv.qd, mv.qdd), rtol=1e-15)
    assert mv.t[0] == 0.0 and mv.t[-1] == pytest.approx(0.3)
    # the efforts of the three moves are integrated alike: the quintic by itself
    q = runs["exact"].quintic
    w = np.r_[1, np.tile([4, 2], 9), 4, 1] * (0.3 / 20) / 3
    assert q.effort == pytest.approx(float(np.sum(w[:, None] * q.tau**2)), rel=1e-12)


def test_gradient_is_the_derivative_of_the_effort() -> None:
    m = asymbot.Mechanism(asymbot.Params(fv2=0.2, fc1=0.5, v_eps=0.05))
    q_s, q_g = m.inverse_kinematics(DEFAULT_PICK), m.inverse_kinematics(DEFAULT_PLACE)
    prob = optimize._Problem(m, "distributed", q_s, q_g, 0.3, 3, 21, np.array([1.0, 4.0, 4.0]))
    c = np.random.default_rng(0).normal(scale=0.02, size=9)
    h = 1e-6
    fd = [(prob.effort(c + h * e) - prob.effort(c - h * e)) / (2 * h) for e in np.eye(9)]
    np.testing.assert_allclose(prob.effort_gradient(c), fd, rtol=1e-6, atol=1e-9)
    lim, which = np.array([6.0, np.inf, 2.5]), np.array([0, 2])
    fdj = np.stack([(prob.limits(c + h * e, lim, which) - prob.limits(c - h * e, lim, which)) / (2 * h)
                    for e in np.eye(9)], axis=1)
    np.testing.assert_allclose(prob.limits_jacobian(c, lim, which), fdj, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("kw", [{"T": 0.0}, {"n_samples": 20}, {"n_basis": 0}, {"tau_max": (1.0, -1.0, 1.0)},
                                {"gradient": "adjoint"}, {"weights": (0.0, 0.0, 0.0)}])
def test_bad_arguments(kw) -> None:
    args = {"T": 0.3, **kw}
    with pytest.raises(ValueError):
        optimize.min_effort(asymbot.Mechanism(), DEFAULT_PICK, DEFAULT_PLACE, **args)


def test_unreachable_goal() -> None:
    with pytest.raises(asymbot.WorkspaceError):
        optimize.min_effort(asymbot.Mechanism(), DEFAULT_PICK, (0.0, 0.0, 0.9), 0.3)


def test_command_writes_the_figure_and_the_numbers(tmp_path, capsys) -> None:
    assert main(["min-effort", "--basis", "4", "--samples", "21", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "straight-line quintic" in out and "finite-difference" in out
    assert (tmp_path / "min_effort.png").stat().st_size > 10_000
    runs = json.loads((tmp_path / "min_effort.json").read_text())["runs"]
    assert [r["gradient"] for r in runs] == list(optimize.GRADIENTS)
    assert runs[0]["evaluations"] < runs[1]["evaluations"] and runs[0]["saved"] > 0.1
