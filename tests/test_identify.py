"""Identification: the regressor against the numpy reference, the base parameters against the
regrouping rules of docs/identification.md, the worked experiment (excitation, a perturbed
robot, noise and encoder quantisation, the fit, the prediction of simulation 2), the Python tour's
experiment through the command line, the physical bounds and the bad logs, each named by its
cause."""

from __future__ import annotations

import re

import numpy as np
import pytest

import asymbot
from asymbot import identify, paper
from asymbot import reference as ref
from asymbot.errors import AsymbotError
from asymbot.params import PI_NAMES
from conftest import random_params, random_states

MODELS = ("lumped", "distributed")


def with_friction(p: asymbot.Params, rng: np.random.Generator, v_eps: float) -> asymbot.Params:
    return p.replace(
        fv1=rng.uniform(0, 3), fv2=rng.uniform(0, 0.05), fv3=rng.uniform(0, 0.05),
        fc1=rng.uniform(0, 2), fc2=rng.uniform(0, 0.1), fc3=rng.uniform(0, 0.1), v_eps=v_eps,
    )


def valid_states(mech, rng, n=200):
    """Up to n random states that mech can compute (at least 30)."""
    q, qd, qdd = random_states(rng, 20 * n)
    _, ok, _ = mech.inverse_dynamics(q, qd, qdd, errors="mask")
    assert ok.sum() >= 30
    return q[ok][:n], qd[ok][:n], qdd[ok][:n]


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("model", MODELS)
def test_regressor_times_pi_is_the_reference_inverse_dynamics(seed: int, model: str) -> None:
    rng = np.random.default_rng(seed)
    p = with_friction(random_params(rng), rng, v_eps=(0.0, 0.05)[seed % 2])
    mech = asymbot.Mechanism(p)
    q, qd, qdd = valid_states(mech, rng)
    y = identify.regressor(mech, q, qd, qdd, model=model)
    assert y.shape == (len(q), 3, 16) and identify.PARAMETERS[model] == PI_NAMES
    tau = ref.inverse_dynamics(p, q, qd, qdd, model=model)
    terms = np.abs(y * p.pi()).max(axis=(1, 2))  # the scale of the sum's round-off
    assert np.max(np.abs(y @ p.pi() - tau).max(axis=1) / terms) <= 1e-12
    # each column is the reference's inverse dynamics with that one parameter at 1 (the
    # numpy reference writes the model body by body, independently of the core's basis)
    for j, name in enumerate(PI_NAMES):
        unit = np.zeros(16)
        unit[j] = 1.0
        col = ref.inverse_dynamics(p.with_pi(unit), q, qd, qdd, model=model)
        scale = max(np.abs(col).max(), 1e-300)
        assert np.abs(y[:, :, j] - col).max() <= 1e-12 * scale, name
    if model == "lumped":
        assert not y[:, :, 7:10].any()


def hand_rules(p: asymbot.Params, model: str) -> dict[str, dict[str, float]]:
    """The base parameters derived by hand in docs/identification.md."""
    rules = {"m1": {"m1": 1.0}, "m2": {"m2": 1.0}, "m3R": {"m3": 1.0, "M": 1.0}, "m4": {"m4": 1.0},
             "m5": {"m5": 1.0}, "m6": {"m6": 1.0}}
    if model == "distributed":
        ce, par = 4.0 / p.a2**2, 4.0 / p.a5**2
        rules = {
            "m1R": {"m1": 1.0, "I_CE": ce}, "m2R": {"m2": 1.0, "I_CE": -ce},
            "m3R": {"m3": 1.0, "M": 1.0, "I_CE": ce}, "m4R": {"m4": 1.0, "I_par": par / 2},
            "m5R": {"m5": 1.0, "I_par": -par}, "m6R": {"m6": 1.0, "I_par": par / 2},
            "I_ACR": {"I_AC": 1.0, "I_CE": p.a1**2 / p.a2**2},
        }
    rules.update({f: {f: 1.0} for f in PI_NAMES[10:]})
    return rules


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("seed", range(3))
def test_base_parameters_follow_the_regrouping_rules(model: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    p = asymbot.Params.paper() if seed == 0 else random_params(rng)
    base = identify.base_parameters(asymbot.Mechanism(p), model)
    rules = hand_rules(p, model)
    assert base.names == tuple(rules)
    for i, name in enumerate(base.names):
        terms = base.terms(i)
        assert terms.keys() == rules[name].keys(), name
        for k, c in rules[name].items():
            assert terms[k] == pytest.approx(c, rel=1e-9), (name, k)
    assert base.regrouped == (("M",) if model == "lumped" else ("M", "I_CE", "I_par"))
    assert base.absent == (("I_AC", "I_CE", "I_par") if model == "lumped" else ())
    # Y π = Y_β β at random states and parameters
    mech = asymbot.Mechanism(with_friction(random_params(rng), rng, 0.0).replace(
        L=p.L, l=p.l, a1=p.a1, a2=p.a2, a5=p.a5))
    q, qd, qdd = valid_states(mech, rng)
    pr = with_friction(random_params(rng), rng, 0.0)
    y = identify.regressor(mech, q, qd, qdd, model=model)
    np.testing.assert_allclose(base.regressor(q, qd, qdd) @ base.beta(pr.pi()), y @ pr.pi(), rtol=1e-10, atol=1e-12)


# --------------------------------------------------------------------------------------------
# the worked experiment of docs/identification.md

#: nominal friction (Table 1 has none): viscous N s/m, N m s/rad; Coulomb N, N m
NOMINAL_FRICTION = {"fv1": 2.0, "fv2": 0.02, "fv3": 0.02, "fc1": 1.0, "fc2": 0.05, "fc3": 0.05}
PERTURBED = ("m1", "m2", "m3", "m4", "m5", "m6", "I_AC", "I_CE", "I_par", *NOMINAL_FRICTION)


def true_robot(seed: int = 1) -> asymbot.Params:
    """Table 1 with nominal friction, each mass, inertia and friction coefficient times a
    factor drawn in [0.7, 1.3] (the inertias then no longer those of slender rods)."""
    rng = np.random.default_rng(seed)
    nominal = asymbot.Params.paper().replace(**NOMINAL_FRICTION)
    return nominal.replace(**{n: getattr(nominal, n) * rng.uniform(0.7, 1.3) for n in PERTURBED})


def measured(ex, tau: np.ndarray, seed: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Encoder quantisation of q (1 µm on q1, 2⁻¹⁷ rev on q2, q3) and 1 % Gaussian noise of
    each joint's torque RMS on τ."""
    rng = np.random.default_rng(seed)
    q = ex.q.copy()
    step = np.array([1e-6, 2 * np.pi / 2**17, 2 * np.pi / 2**17])
    q = np.round(q / step) * step
    rms = np.sqrt(np.mean(tau**2, axis=0))
    return q, tau + 0.01 * rms * rng.normal(size=tau.shape)


@pytest.fixture(scope="module")
def experiment():
    ex = identify.excitation(seed=0)
    truth = true_robot()
    tau = asymbot.Mechanism(truth).inverse_dynamics(ex.q, ex.qd, ex.qdd, model="distributed")
    return ex, truth, tau


def test_excitation_is_periodic_at_rest_and_within_its_limits(experiment) -> None:
    ex, _, _ = experiment
    lim = identify.ExcitationLimits()
    assert ex.duration == pytest.approx(10.0) and ex.harmonics == 5
    np.testing.assert_array_equal(ex.q[0], identify.HOME)
    np.testing.assert_array_equal(ex.q[-1], identify.HOME)
    assert not ex.qd[[0, -1]].any() and not ex.qdd[[0, -1]].any()
    period = int(round(1.0 / ex.base_frequency / (ex.t[1] - ex.t[0])))
    np.testing.assert_allclose(ex.q[period:2 * period], ex.q[:period], atol=1e-12)
    assert np.all(np.abs(ex.qd).max(axis=0) <= lim.speed)
    assert np.all(np.abs(ex.qdd).max(axis=0) <= lim.acceleration)
    tau = asymbot.Mechanism().inverse_dynamics(ex.q, ex.qd, ex.qdd, model="distributed")
    assert np.all(np.abs(tau).max(axis=0) <= lim.effort)
    asymbot.trajectories.check_margins(asymbot.Mechanism(), ex.q)  # raises below the margins
    # the anchor to beat: 595 for a 3-RPS robot (Mata et al. 2008)
    assert ex.scaled_condition_number < 595 / 10
    assert np.isfinite(ex.condition_number)


def test_worked_experiment_recovers_the_base_parameters(experiment) -> None:
    ex, truth, tau = experiment
    q, tau_m = measured(ex, tau)
    fit = identify.fit(ex.t, q, tau_m)  # only t, q and τ
    beta = fit.base.beta(truth)
    tight = fit.relative_std < 1.0
    assert tight.sum() >= 10
    assert np.all(np.abs(fit.beta - beta)[tight] <= 3 * fit.std[tight]), (fit.beta - beta) / fit.std
    # the identified model predicts simulation 2 (not used in the fit) within 2 % RMS
    s2 = paper.simulation(2)
    tau2 = asymbot.Mechanism(truth).inverse_dynamics(s2.q, s2.qd, s2.qdd, model="distributed")
    err = np.sqrt(np.mean((fit.predict(s2.q, s2.qd, s2.qdd) - tau2) ** 2, axis=0))
    assert np.all(err <= 0.02 * np.sqrt(np.mean(tau2**2, axis=0)))


def test_noise_free_with_exact_derivatives_recovers_every_base_parameter(experiment) -> None:
    ex, truth, tau = experiment
    fit = identify.fit(ex.t, ex.q, tau, qd=ex.qd, qdd=ex.qdd)
    beta = fit.base.beta(truth)
    assert np.max(np.abs(fit.beta - beta) / np.abs(beta)) <= 1e-8
    # the prior supplies what the data cannot: with the true M, I_CE, I_par, π comes back
    back = fit.params(prior=truth)
    np.testing.assert_allclose(back.pi(), truth.pi(), rtol=1e-7, atol=1e-12)
    assert (back.L, back.a2) == (truth.L, truth.a2)
    # by default the prior is the fitted mechanism's (Table 1): its M, I_CE, I_par, the rest fitted
    nominal = fit.params()
    table1 = asymbot.Params.paper()
    assert (nominal.M, nominal.I_CE, nominal.I_par) == (table1.M, table1.I_CE, table1.I_par)
    np.testing.assert_allclose(fit.base.beta(nominal), beta, rtol=1e-8)
    assert np.all(nominal.pi() >= 0.0) and not fit.active
    with_prior = identify.fit(ex.t, ex.q, tau, qd=ex.qd, qdd=ex.qdd, prior=truth)
    assert with_prior.params() == back
    partial = fit.params(prior={"M": 0.0, "I_CE": truth.I_CE, "I_par": truth.I_par})
    assert partial.m3 == pytest.approx(truth.m3 + truth.M, rel=1e-7)


def test_lumped_fit_and_ols_and_bounds(experiment) -> None:
    ex, truth, tau = experiment
    lumped_truth = asymbot.Mechanism(truth).inverse_dynamics(ex.q, ex.qd, ex.qdd, model="lumped")
    for method in ("ols", "wls"):
        fit = identify.fit(ex.t, ex.q, lumped_truth, qd=ex.qd, qdd=ex.qdd, model="lumped", method=method)
        assert len(fit.beta) == 12
        np.testing.assert_allclose(fit.beta, fit.base.beta(truth), rtol=1e-8)
    # friction the robot does not have, fitted with bounds, stays at 0 rather than below
    fric_free = asymbot.Mechanism(truth.replace(fc1=0.0)).inverse_dynamics(ex.q, ex.qd, ex.qdd, model="distributed")
    q, tau_m = measured(ex, fric_free)
    bounded = identify.fit(ex.t, q, tau_m)
    assert bounded.beta[bounded.names.index("fc1")] >= 0.0 and bounded.pi[PI_NAMES.index("fc1")] >= 0.0
    free = identify.fit(ex.t, q, tau_m, bounds=None)
    assert abs(free.beta[free.names.index("fc1")]) <= 3 * free.std[free.names.index("fc1")]


def test_fit_report_forms(experiment) -> None:
    ex, _, tau = experiment
    fit = identify.fit(ex.t, ex.q, tau, qd=ex.qd, qdd=ex.qdd)
    d = fit.as_dict()
    assert {"model", "samples", "condition_number", "base", "rms"} <= set(d)
    assert d["parameters"]["m1"] == pytest.approx(fit.pi[0]) and d["from_prior"] == ["M", "I_CE", "I_par"]
    assert d["samples"] == len(ex.t) and d["model"] == "distributed" and len(d["rms"]) == 3
    assert d["base"][0]["name"] == "m1R" and d["base"][0]["combination"]["m1"] == 1.0
    assert "| m2R | m2 - 44.4444 I_CE |" in fit.table()


# --------------------------------------------------------------------------------------------
# bad input


def test_bad_logs_are_refused_with_the_cause(experiment) -> None:
    ex, _, tau = experiment
    t, q = ex.t, ex.q
    bad = q.copy()
    bad[[17, 4000]] = np.nan
    with pytest.raises(AsymbotError, match=r"sample 17, sample 4000 \(2 of 10001\) hold NaN or inf in q:"):
        identify.fit(t, bad, tau)
    back = t.copy()
    back[300] = back[299]
    with pytest.raises(AsymbotError, match=r"t is not increasing at sample 300"):
        identify.fit(back, q, tau)
    jitter = t.copy()
    jitter[500:] += 5e-4
    with pytest.raises(AsymbotError, match=r"not uniformly sampled.*sample 500"):
        identify.fit(jitter, q, tau)
    # a log that moves but not long enough for the filters at the cut-off asked for
    with pytest.raises(AsymbotError, match=r"the log is too short for the filters: 3 s \(3001 samples at 1000 Hz\)"
                       r".* at least 6\.\d+ s \(\d+ samples\): log the robot running an excitation trajectory"):
        identify.fit(t[:3001], q[:3001], tau[:3001], cutoff=1.0)
    with pytest.raises(ValueError, match=r"q must have shape"):
        identify.fit(t, q[:, :2], tau)
    with pytest.raises(ValueError, match="both qd and qdd"):
        identify.fit(t, q, tau, qd=ex.qd)


def test_a_motion_that_never_moves_q1_names_what_it_cannot_identify() -> None:
    """Simulation 2's q2 and q3 (eq. 17-18) with q1 held at 0: nothing acts on the slider's
    friction, nor (without friction) on its mass."""
    t = np.arange(5001) * 1e-3
    q, qd, qdd = paper.joint_trajectory(t, paper.spec(2).k)
    for a in (q, qd, qdd):
        a[:, 0] = 0.0
    tau = asymbot.Mechanism(true_robot()).inverse_dynamics(q, qd, qdd, model="distributed")
    with pytest.raises(AsymbotError, match=r"^q1 stands still in the log \(q1 moves by 0 m over 5 s\) while q2 and q3 "
                       r"move: the friction of its actuator \(fv1, fc1\) cannot be identified.*asymbot excite"):
        identify.fit(t, q, tau, qd=qd, qdd=qdd)
    with pytest.raises(AsymbotError, match=r"^the log does not excite m4R in the distributed model: q1 stands still "
                       r"\(the base regressor is singular\)"):
        identify.fit(t, q, tau, qd=qd, qdd=qdd, friction=False)


def test_a_mirror_symmetric_motion_cannot_separate_the_central_limb() -> None:
    """Simulation 1 moves q2 and q3 alike: x2 = 0, the parallelogram never swings, and m4R,
    m5R, m6R act only as one mass on q1 (the condition number of that exactly singular case is
    round-off: 1e16-1e19). Breaking the symmetry by 1e-6 rad gives a finite condition number
    over the limit, which the caller may raise."""
    t = np.arange(10001) * 1e-3
    mech = asymbot.Mechanism(asymbot.Params.paper().replace(fv1=1.0, fc2=0.1))
    for eps, match in ((0.0, r"\d\.\d+e\+1[6-9]"), (1e-6, r"1\.0\de\+07")):
        q, qd, qdd = paper.joint_trajectory(t, (2.0, 5.0, 5.0))
        q[:, 2] += eps * np.sin(7 * t)
        qd[:, 2] += 7 * eps * np.cos(7 * t)
        qdd[:, 2] -= 49 * eps * np.sin(7 * t)
        tau = mech.inverse_dynamics(q, qd, qdd, model="distributed")
        with pytest.raises(AsymbotError, match=r"^the log cannot tell m4R, m5R and m6R apart \(along its motion they "
                           r"act on the torques only together\) in the distributed model \(the base regressor's "
                           r"condition number is " + match + r" with unit-norm columns, above the limit 1e\+06"):
            identify.fit(t, q, tau, qd=qd, qdd=qdd)
    fit = identify.fit(t, q, tau, qd=qd, qdd=qdd, cond_limit=1e9)
    assert 1e6 < fit.scaled_condition_number < 1e9


def test_excitation_refuses_what_it_cannot_meet() -> None:
    with pytest.raises(ValueError, match="whole number of periods"):
        identify.excitation(duration=3.0, base_frequency=0.5)
    with pytest.raises(AsymbotError, match="holding still"):
        identify.excitation(limits=identify.ExcitationLimits(effort=(60.0, 0.5, 0.5)))
    with pytest.raises(ValueError, match="harmonics"):
        identify.excitation(harmonics=1)


# --------------------------------------------------------------------------------------------
# the command line


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    from asymbot.cli import main

    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def write_log(path, t, q, tau, extra: dict | None = None) -> None:
    cols = {"t [s]": t, "q1 [m]": q[:, 0], "q2 [rad]": q[:, 1], "q3 [rad]": q[:, 2],
            "tau1 [N]": tau[:, 0], "tau2 [N m]": tau[:, 1], "tau3 [N m]": tau[:, 2], **(extra or {})}
    np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",", header=",".join(cols), comments="",
               fmt="%.12g")


def test_excite_writes_the_columns_identify_reads(tmp_path, capsys) -> None:
    out = tmp_path / "traj.csv"
    code, text, _ = run_cli(capsys, "excite", "--out", str(out), "--duration", "4", "--base-frequency", "0.5",
                            "--harmonics", "3", "--qd-max", "0.5,5,5")
    assert code == 0 and "condition number" in text and "|qd| <= 0.5,5,5" in text
    lines = out.read_text().splitlines()
    assert lines[0] == ("t [s],q1 [m],q2 [rad],q3 [rad],qd1 [m/s],qd2 [rad/s],qd3 [rad/s],qdd1 [m/s^2],"
                        "qdd2 [rad/s^2],qdd3 [rad/s^2],x1 [m],x2 [m],x3 [m]")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (4001, 13) and np.abs(data[:, 4:7]).max(axis=0)[0] <= 0.5
    np.testing.assert_allclose(data[0, 1:4], identify.HOME, atol=1e-12)


def test_identify_command_reports_and_writes_params(experiment, tmp_path, capsys) -> None:
    ex, truth, tau = experiment
    q, tau_m = measured(ex, tau)
    log = tmp_path / "log.csv"
    write_log(log, ex.t, q, tau_m)
    code, text, _ = run_cli(capsys, "identify", "--data", str(log), "--json")
    assert code == 0
    import json

    d = json.loads(text)
    assert {"model", "samples", "condition_number", "base", "rms"} <= set(d) and d["samples"] == len(ex.t)
    beta_true = [sum(c * getattr(truth, k) for k, c in b["combination"].items()) for b in d["base"]]
    for b, bt in zip(d["base"], beta_true):
        assert set(b) == {"name", "combination", "value", "std"}
        assert abs(b["value"] - bt) <= 4 * b["std"] + 1e-3 * abs(bt), b["name"]
    out = tmp_path / "out"
    code, text, _ = run_cli(capsys, "identify", "--data", str(log), "--out", str(out))
    assert code == 0 and "| m3R | m3 + M + 44.4444 I_CE |" in text
    assert {p.name for p in out.iterdir()} == {"report.md", "torque.png", "residuals.png", "identified.toml"}
    report = (out / "report.md").read_text()
    assert "M, I_CE, I_par from the prior (Table 1)" in report and "![residuals](residuals.png)" in report
    identified = asymbot.Params.from_toml(str(out / "identified.toml"))
    assert identified.I_CE == asymbot.Params.paper().I_CE and identified.M == 0.0
    assert identified.m3 == pytest.approx(truth.m3 + 4 * (truth.I_CE - identified.I_CE) / truth.a2**2, rel=2e-2)
    # any other command takes it
    code, _, _ = run_cli(capsys, "torques", "--sim", "2", "--params", str(out / "identified.toml"),
                         "--out", str(tmp_path / "t.csv"))
    assert code == 0


def test_identify_command_names_bad_logs(experiment, tmp_path, capsys) -> None:
    ex, _, tau = experiment
    log = tmp_path / "log.csv"
    write_log(log, ex.t, ex.q, tau)
    text = log.read_text().splitlines()
    cases = {
        "missing": ([text[0].replace(",tau2 [N m]", "")] + [",".join(r.split(",")[:5] + r.split(",")[6:])
                                                             for r in text[1:]], r"missing column\(s\) tau2"),
        "unknown": ([text[0].replace("tau2 [N m]", "torque2")] + text[1:], r"'torque2': unknown column"),
        "unit": ([text[0].replace("tau2 [N m]", "tau2 [N mm]")] + text[1:], r"the unit of tau2 must be Nm"),
        "cell": (text[:5] + [text[5].replace(text[5].split(",")[2], "abc", 1)] + text[6:],
                 r"line 6, column 3 'q2': 'abc' is not a number"),
        "nan": (text[:9] + [",".join(["nan"] + text[9].split(",")[1:])] + text[10:20]
                + [",".join(text[20].split(",")[:-1] + ["nan"])] + text[21:],
                r"line 10, column 1 't': nan is not finite \(2 rows are not finite: lines 10, 21\)"),
        "time": (text[:3] + [text[2]] + text[4:], r"line 4, column 1 't': t = 0.001 s does not increase"),
        "half": ([text[0] + ",qd1,qd2,qd3"] + [r + ",0,0,0" for r in text[1:]], r"give both qd1..qd3 and qdd1..qdd3"),
        "outside": (text[:1000] + [",".join([r.split(",")[0], "0.29"] + r.split(",")[2:]) for r in text[1000:1500]]
                    + text[1500:], r"outside\.csv line \d+: sample \d+: q = .*outside the workspace"),
        # a last instant off the grid, as plan.csv has it
        "grid": (text[:-1] + [",".join([f"{float(text[-1].split(',')[0]) - 4e-4:.15g}"] + text[-1].split(",")[1:])],
                 rf"grid\.csv line {len(text)}: t is not uniformly sampled: the step before sample {len(text) - 2}"),
    }
    for name, (lines, match) in cases.items():
        bad = tmp_path / f"{name}.csv"
        bad.write_text("\n".join(lines) + "\n")
        code, _, err = run_cli(capsys, "identify", "--data", str(bad))
        assert code == 2 and re.search(match, err), (name, err)


# --------------------------------------------------------------------------------------------
# the experiment of docs/python.md: one verdict with and without --out, physical estimates, bad logs


@pytest.fixture(scope="module")
def readme():
    """The experiment of docs/python.md: a one-start excitation, the robot p.replace(m3=0.5, fv1=2.0,
    fc2=0.05) (Table 1 has no friction: fv2, fv3, fc1, fc3 are 0), τ from the distributed
    model."""
    p = asymbot.Params.paper()
    ex = identify.excitation(asymbot.Mechanism(p), starts=1)
    robot = p.replace(m3=0.5, fv1=2.0, fc2=0.05)
    tau = asymbot.Mechanism(robot).inverse_dynamics(ex.q, ex.qd, ex.qdd, model="distributed")
    return ex, robot, tau


def identify_both(capsys, tmp_path, log, *extra: str):
    """``asymbot identify`` on ``log`` without and with ``--out``: (code, stdout, stderr) of each
    and the output directory (named after the log and the options)."""
    plain = run_cli(capsys, "identify", "--data", str(log), *extra)
    out = tmp_path / "-".join(["out", log.stem, *(e.strip("-") for e in extra)])
    written = run_cli(capsys, "identify", "--data", str(log), *extra, "--out", str(out))
    return plain, written, out


def test_readme_experiment_gives_one_verdict_with_and_without_out(readme, tmp_path, capsys) -> None:
    import json

    ex, robot, tau = readme
    log = tmp_path / "readme.csv"
    write_log(log, ex.t, ex.q, tau)
    (code, text, err), (code_out, text_out, err_out), out = identify_both(capsys, tmp_path, log, "--json")
    assert code == code_out == 0 and err == err_out == ""
    d, d_out = json.loads(text), json.loads(text_out)
    assert d.keys() == d_out.keys()
    assert [b["parameter"] for b in d["bounds"]] == [b["parameter"] for b in d_out["bounds"]]
    identified = asymbot.Params.from_toml(str(out / "identified.toml"))
    # the full physical set, close to the true robot: within 0.03 % measured (I_AC), 1e-3 asserted;
    # the friction it does not have within 3e-5 N (fc1) measured, 1e-4 asserted
    for name, true in zip(PI_NAMES, robot.pi()):
        got = getattr(identified, name)
        assert got >= 0.0 and d["parameters"][name] == pytest.approx(got, rel=1e-9, abs=1e-15), name
        assert abs(got - true) <= (1e-3 * true if true else 1e-4), (name, got, true)
    # the bounds that hold are the friction the robot does not have, each reported as such
    held = {b["parameter"] for b in d["bounds"]}
    assert held and held <= {"fv2", "fv3", "fc1", "fc3"}
    for b in d["bounds"]:
        assert b["z"] > -3 and "within the noise of 0" in b["note"] and getattr(identified, b["parameter"]) == 0.0
        assert next(r for r in d["base"] if r["name"] == b["base"])["std"] is None
    code, text, _ = run_cli(capsys, "identify", "--data", str(log))
    assert code == 0
    for name in held:
        assert re.search(rf"^\| {name} \| {name} \| 0 \(at bound\) \| — \| — \|$", text, re.M)
        assert re.search(rf"^note: {name} is held at its bound 0 \(the fit without bounds gives -?\d", text, re.M)
    assert "note: " in (out / "report.md").read_text() and "# note: " in (out / "identified.toml").read_text()


def test_a_bound_the_data_push_against_is_reported_as_suspect(readme) -> None:
    """A prior whose I_CE (not identifiable) is too large for the data: m1 = m1R - 44.44 I_CE
    would be negative; it is held at 0 and the note says the model or the log is suspect."""
    ex, robot, tau = readme
    prior = asymbot.Params.paper().replace(I_CE=0.01)  # 44.44 I_CE = 0.44 kg > m1R = 0.30 kg
    fit = identify.fit(ex.t, ex.q, tau, prior=prior)
    m1 = next(b for b in fit.active if b.parameter == "m1")
    assert isinstance(m1, identify.ActiveBound) and m1.base == "m1R" and "m1R" in fit.at_bound
    assert m1.unbounded == pytest.approx(robot.m1 + 4 / robot.a2**2 * (robot.I_CE - 0.01), rel=1e-3)
    assert m1.z < -100 and "the data push it well below zero" in m1.note()
    assert all("is suspect" in note for note in fit.notes())  # the others it drags to 0 too
    i = fit.names.index("m1R")
    assert np.isnan(fit.std[i]) and fit.beta[i] == pytest.approx(4 / robot.a2**2 * 0.01)
    assert fit.pi[PI_NAMES.index("m1")] == 0.0 and fit.params().I_CE == 0.01 and np.all(fit.params().pi() >= 0)
    # without bounds the same data give m1 < 0: not a result
    free = identify.fit(ex.t, ex.q, tau, prior=prior, bounds=None)
    with pytest.raises(AsymbotError, match=r"without the physical bounds give m1 = -0\.14\d* kg, .* < 0, not a "
                       r"physical robot"):
        free.params()


def still_logs(ex, robot) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(q, τ) of logs where nothing moves, only q1 moves, q3 stands still (the others as in
    the excitation), over the excitation's 10 s."""
    mech = asymbot.Mechanism(robot)
    home = np.broadcast_to(ex.q[0], ex.q.shape)
    logs = {}
    for name, moving in (("nothing", ()), ("q1-only", (0,)), ("q3-still", (0, 1))):
        q, qd, qdd = home.copy(), np.zeros_like(ex.qd), np.zeros_like(ex.qdd)
        for j in moving:
            q[:, j], qd[:, j], qdd[:, j] = ex.q[:, j], ex.qd[:, j], ex.qdd[:, j]
        logs[name] = (q, mech.inverse_dynamics(q, qd, qdd, model="distributed"))
    return logs


def test_bad_logs_are_named_by_cause_with_and_without_out(readme, tmp_path, capsys) -> None:
    ex, robot, tau = readme
    cases = {name: (ex.t, q, t_) for name, (q, t_) in still_logs(ex, robot).items()}
    cases["short"] = (ex.t[:201], ex.q[:201], tau[:201])  # 0.2 s
    causes = {
        "nothing": r"nothing moves in the log: over its 10 s no joint moves by 1 mm \(q1\) or 0\.01 rad \(q2, q3\) "
                   r"\(q1 by 0 m, q2 by 0 rad, q3 by 0 rad\)",
        "q1-only": r"q2 and q3 stand still in the log \(q2 moves by 0 rad, q3 moves by 0 rad over 10 s\) while q1 "
                   r"moves: the friction of their actuators \(fv2, fc2, fv3, fc3\) cannot be identified",
        "q3-still": r"q3 stands still in the log \(q3 moves by 0 rad over 10 s\) while q1 and q2 move: the friction "
                    r"of its actuator \(fv3, fc3\)",
        "short": r"the log is too short: in its 0\.2 s no joint goes back and forth \(reversals of direction: "
                 r"q1 0, q2 0, q3 0; each joint needs at least 2, as in one 2 s period",
    }
    for name, (t, q, tau_) in cases.items():
        log = tmp_path / f"{name}.csv"
        write_log(log, t, q, tau_)
        for code, text, err in identify_both(capsys, tmp_path, log)[:2]:
            assert code == 2 and text == "", name
            assert re.fullmatch(rf"asymbot identify: error: {re.escape(str(log))}: {causes[name]}.*asymbot excite "
                                r"--out traj\.csv writes one: 10 s, 5 periods of 2 s; run it whole\)\n", err), err
        assert not (tmp_path / f"out-{name}").exists()  # nothing written
        with pytest.raises(AsymbotError, match="^" + causes[name]):
            identify.fit(t, q, tau_)


def test_a_short_log_is_physical_or_refused(readme, tmp_path, capsys) -> None:
    """Prefixes of the Python tour's log with encoder quantisation and 1 % torque noise: each either
    refused as too short or identified with every standard parameter >= 0 (the fit without
    bounds gives negative friction for the robot's absent friction from 2 s on: refused as a
    result)."""
    import json

    ex, _, tau = readme
    q, tau_m = measured(ex, tau)
    verdicts = {}
    for duration in (0.2, 0.5, 1.0, 2.0, 3.0):
        n = int(round(duration * 1000)) + 1
        try:
            fit = identify.fit(ex.t[:n], q[:n], tau_m[:n])
        except AsymbotError as exc:
            assert re.match(r"(the log is too short|q\d( and q\d)? do(es)? not go back and forth)", str(exc))
            verdicts[duration] = "refused"
        else:
            assert np.all(fit.pi >= 0.0) and np.all(fit.params().pi() >= 0.0)
            verdicts[duration] = "physical"
    assert verdicts == {0.2: "refused", 0.5: "refused", 1.0: "refused", 2.0: "physical", 3.0: "physical"}
    log = tmp_path / "two.csv"
    write_log(log, ex.t[:2001], q[:2001], tau_m[:2001])
    plain, written, out = identify_both(capsys, tmp_path, log, "--json")
    assert plain[0] == written[0] == 0
    for text in (plain[1], written[1]):
        assert all(v >= 0.0 for v in json.loads(text)["parameters"].values())
    assert np.all(asymbot.Params.from_toml(str(out / "identified.toml")).pi() >= 0.0)
    plain, written, out = identify_both(capsys, tmp_path, log, "--no-bounds")
    for code, text, err in (plain, written):
        assert code == 2 and text == "" and re.search(r"without the physical bounds give .* < 0, not a physical", err)
    assert not out.exists()


def test_reversals_count_back_and_forth_above_the_noise() -> None:
    from asymbot.identify._verdict import reversals

    t = np.linspace(0.0, 3.0, 3001)
    x = np.sin(2 * np.pi * t)  # 3 periods: 6 extremes, each a reversal
    assert reversals(x, 0.1) == 6
    rng = np.random.default_rng(0)
    assert reversals(x + 0.02 * rng.uniform(-1, 1, t.size), 0.1) == 6
    assert reversals(t, 0.1) == 0 and reversals(0.02 * rng.uniform(-1, 1, t.size), 0.1) == 0
