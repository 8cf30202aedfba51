"""Cross-validation of the closed-form inverse dynamics against Pinocchio.

Pinocchio (PyPI ``pin``) is installed in CI, so these tests run there; ``importorskip`` is only
a guard for local environments without it.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from asymbot import Params, paper
from asymbot import reference as ref
from asymbot import trajectories as tr
from asymbot import validate as V

TOL = 1e-9
HOME = np.array([0.0, math.pi / 4, math.pi / 4])


@pytest.fixture(scope="module")
def pin():
    return pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def p():
    return Params.paper()


def _env() -> dict:
    """The current environment with asymbot's parent directory first on PYTHONPATH."""
    import asymbot

    root = str(Path(asymbot.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    return env


# -- the Pinocchio model on its own ------------------------------------------------------------


def test_home_pose_geometry(pin, p):
    x = V.forward_kinematics(p, HOME)
    assert x.shape == (3,)
    np.testing.assert_allclose(x, [0.0, 0.0, 0.319510], atol=5e-7)
    # the loops are closed to round-off and the working mode is the hanging one
    mech = V.pinocchio_mechanism(p)
    qt = mech.solve_position(HOME)
    assert np.max(np.abs(mech._residual(qt))) < 1e-14


def test_working_mode_is_det_jx_positive(pin, p):
    """On the straight line from the home pose to q = (0, 3.0, 1.8) the larger-x3 root of eq. 1
    changes assembly mode about 87 % of the way; the loop closure follows the det Jx > 0 root
    continuously to the end instead of refusing it."""
    mech = V.pinocchio_mechanism(p)
    end = np.array([0.0, 3.0, 1.8])
    qt = None
    for s in np.linspace(0.0, 1.0, 101):
        qt = mech.solve_position(HOME + s * (end - HOME), qt)
    x = mech.platform_position(qt)
    np.testing.assert_allclose(x, [0.0, -0.201809, 0.038965], atol=1e-6)
    assert np.max(np.abs(ref.constraint_residuals(p, end, x))) < 1e-14
    E, F = x - [0, p.l, 0], x + [0, p.l, 0]
    C = np.array([0, -p.L - p.a1 * math.cos(end[1]), p.a1 * math.sin(end[1])])
    D = np.array([0, p.L + p.a1 * math.cos(end[2]), p.a1 * math.sin(end[2])])
    u, w = E - C, F - D
    assert u[1] * w[2] - u[2] * w[1] > 0
    # the other root (the mirror image of x about the line through the circle centres) has
    # the larger x3: the left circle's centre lies right of the right one's here
    c, e = np.array([C[1] + p.l, C[2]]), np.array([D[1] - p.l - C[1] - p.l, D[2] - C[2]])
    r = x[1:] - c
    other = c + 2.0 * (r @ e) / (e @ e) * e - r
    assert e[0] < 0 and other[1] > x[2] + 0.1


def test_energy_balance(pin, p):
    """tau_act . qd equals d/dt (kinetic + potential energy) computed by Pinocchio."""
    mech = V.pinocchio_mechanism(p)

    def state(t):
        return paper.joint_trajectory(t, paper.SIMULATIONS[2].k)

    h = 1e-4
    for t in (0.13, 0.37, 0.71):
        qq, vv, aa, Jc = mech.solve_state(*state(t))
        for model in V.MODELS:
            E = [mech.energy(*mech.solve_state(*state(t + s * h))[:2], model) for s in (-2, -1, 1, 2)]
            dE = (E[0] - 8 * E[1] + 8 * E[2] - E[3]) / (12 * h)
            tau, _, res = mech.actuator_forces(qq, vv, aa, Jc, model)
            assert res < 1e-12
            power = float(tau @ state(t)[1])
            assert abs(power - dE) < 1e-7 * max(np.max(np.abs(tau * state(t)[1])), 1.0)


def test_shapes_and_residuals(pin, p):
    traj = tr.paper_trajectory(2, dt=0.05)
    q, qd, qdd = traj.q, traj.qd, traj.qdd
    tau = V.inverse_dynamics(p, q, qd, qdd, "distributed")
    assert tau.shape == q.shape
    one = V.inverse_dynamics(p, q[3], qd[3], qdd[3], "distributed")
    assert one.shape == (3,)
    np.testing.assert_allclose(one, tau[3], rtol=1e-12, atol=1e-12)
    sol = V.solve(p, q, qd, qdd)
    for model in V.MODELS:
        assert np.max(sol.residual[model]) < 1e-12
    with pytest.raises(ValueError):
        V.inverse_dynamics(p, q, qd, qdd, "bogus")


# -- agreement with our closed form ------------------------------------------------------------


@pytest.mark.parametrize("model", V.MODELS)
def test_home_pose_agreement(pin, p, model):
    rng = np.random.default_rng(1)
    qd = np.vstack([np.zeros(3), rng.normal(0, 2, (4, 3))])
    qdd = np.vstack([np.zeros(3), rng.normal(0, 40, (4, 3))])
    q = np.tile(HOME, (5, 1))
    err = V.compare(p, q, qd, qdd, model)
    assert err.shape == (5,)
    assert np.max(err) <= TOL
    assert float(V.compare(p, HOME, qd[1], qdd[1], model)) <= TOL


@pytest.mark.parametrize("sim", [1, 2])
@pytest.mark.parametrize("model", V.MODELS)
def test_paper_simulations(pin, p, sim, model):
    traj = tr.paper_trajectory(sim, dt=0.01)
    q, qd, qdd = traj.q, traj.qd, traj.qdd
    err = V.compare(p, q, qd, qdd, model)
    assert err.shape == (len(q),)
    assert np.max(err) <= TOL, f"simulation {sim}, {model}: max relative error {np.max(err):.3e}"


def test_random_params_and_states(pin):
    cases = V.random_cases(150, seed=7)
    for model in V.MODELS:
        worst = max(float(V.compare(pr, q, qd, qdd, model)) for pr, q, qd, qdd in cases)
        assert worst <= TOL, f"{model}: max relative error {worst:.3e}"


# -- the check can fail ------------------------------------------------------------------------


def _ours(p, q, qd, qdd, model):
    return V.default_ours(p, q, qd, qdd, model)


def _other(model):
    return "lumped" if model == "distributed" else "distributed"


def _k1_m2_over_4(p, q, qd, qdd, model):
    tau = np.array(_ours(p, q, qd, qdd, model), dtype=float)
    tau[..., 0] -= p.m2 / 4 * np.asarray(qdd, dtype=float)[..., 0]
    return tau


@pytest.mark.parametrize(
    "name, wrong",
    [
        # appendix K1 as printed: m2/4 in place of m2/2 for the distal bars along x1
        ("K1 with m2/4", lambda p, q, qd, qdd, m: _k1_m2_over_4(p, q, qd, qdd, m)),
        # gravity with a flipped sign
        ("flipped gravity", lambda p, q, qd, qdd, m: _ours(p.replace(g=-p.g), q, qd, qdd, m)),
        # eq. 4 as printed: 2*m5 for the parallelogram's inertia
        ("2 m5", lambda p, q, qd, qdd, m: _ours(p.replace(m5=2 * p.m5), q, qd, qdd, m)),
        # the other mass model
        ("other model", lambda p, q, qd, qdd, m: _ours(p, q, qd, qdd, _other(m))),
    ],
)
def test_wrong_model_is_detected(pin, p, name, wrong):
    traj = tr.paper_trajectory(2, dt=0.02)
    q, qd, qdd = traj.q, traj.qd, traj.qdd
    for model in V.MODELS:
        err = np.max(V.compare(p, q, qd, qdd, model, ours=wrong))
        assert err > 1e-4, f"{name} not detected for {model}: {err:.3e}"
    result = V.run_validation(samples=20, seed=3, dt=0.05, ours=wrong)
    assert result["lumped"]["max_rel_err"] > 1e-4 or result["distributed"]["max_rel_err"] > 1e-4


def test_printed_appendix_is_detected(pin, p):
    """The appendix exactly as printed (errata 2-5 unfixed) is far from Pinocchio."""
    from asymbot import reference

    literal = getattr(reference, "inverse_dynamics_appendix_literal", None)
    if literal is None:
        pytest.skip("asymbot.reference has no inverse_dynamics_appendix_literal")
    traj = tr.paper_trajectory(2, dt=0.01)
    q, qd, qdd = traj.q, traj.qd, traj.qdd
    assert np.max(V.compare(p, q, qd, qdd, "lumped", ours=literal(p, q, qd, qdd))) > 1e-2


# -- run_validation and the command line -------------------------------------------------------


def test_run_validation(pin):
    result = V.run_validation(samples=30, seed=1, dt=0.05)
    assert set(result) == {"engine", "lumped", "distributed"}
    assert result["engine"] == f"pinocchio {pin.__version__}"
    for model in V.MODELS:
        assert set(result[model]) == {"max_rel_err", "samples"}
        assert result[model]["samples"] == 101 + 21 + 30
        assert 0.0 <= result[model]["max_rel_err"] <= TOL


def test_cli_json(pin, capsys):
    """The default run meets the target: >= 1000 samples per model, max error <= 1e-9."""
    from asymbot.cli import main

    assert main(["validate", "--json"]) == 0
    out = capsys.readouterr().out
    result = json.loads(out)
    assert set(result) == {"engine", "lumped", "distributed"}
    assert result["engine"].startswith("pinocchio ")
    for model in V.MODELS:
        assert set(result[model]) == {"max_rel_err", "samples"}
        assert isinstance(result[model]["samples"], int) and result[model]["samples"] >= 1000
        assert isinstance(result[model]["max_rel_err"], float)
        assert result[model]["max_rel_err"] <= TOL


def test_cli_subprocess_text(pin):
    proc = subprocess.run(
        [sys.executable, "-m", "asymbot.cli", "validate", "--samples", "5", "--seed", "2"],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "pinocchio" in proc.stdout and "OK" in proc.stdout


def test_import_without_pinocchio():
    """asymbot.validate imports without Pinocchio; using it says how to install it."""
    code = (
        "import sys; sys.modules['pinocchio'] = None\n"
        "import asymbot.validate as v\n"
        "from asymbot import Params\n"
        "try:\n"
        "    v.inverse_dynamics(Params.paper(), [0, 0.8, 0.8], [0, 0, 0], [0, 0, 0])\n"
        "except ImportError as e:\n"
        "    assert isinstance(e, v.PinocchioMissingError), type(e)\n"
        "    print(e)\n"
        "else:\n"
        "    raise SystemExit('no ImportError')\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert "pip install 'asymbot[validate]'" in proc.stdout
