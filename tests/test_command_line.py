"""The command line as one tool: one vocabulary of options (vectors comma-separated, a value
may start with a minus, a position is three numbers, a limit one or three with inf for none,
an option that does nothing is an error, one default model), and one way of failing (one
line on stderr, never a traceback, no numpy repr or internal name; a missing optional extra
names its ``pip install``; a closed pipe ends quietly)."""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import re
import subprocess
import sys
import textwrap
import tomllib

import pytest

from asymbot import cli
from asymbot.commands import _common

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _options(name: str) -> list[argparse.Action]:
    return [a for a in _subcommands()[name]._actions if a.option_strings]


def _main(argv: list[str], capsys) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``asymbot ARGV``; a usage error's SystemExit counts."""
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def _one_line(err: str) -> str:
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    return lines[0]


# -- one vocabulary ---------------------------------------------------------------------------------

#: The commands another part of the project owns the options of (their vectors are names).
OWN_VOCABULARY = {"design"}


def test_every_vector_option_is_a_position_or_a_limit_separated_by_commas() -> None:
    vectors = {}
    for name in _subcommands():
        for a in _options(name):
            assert a.nargs in (None, 0), f"{name} {a.option_strings[0]}: values separated by spaces"
            if name not in OWN_VOCABULARY and "," in str(a.metavar or ""):
                vectors[f"{name} {a.option_strings[0]}"] = a.type
    assert len(vectors) == 16, vectors  # torques 2, plan 6, min-effort 3, excite 3, mpc 2
    assert set(vectors.values()) == {_common.position, _common.limit}, vectors
    assert vectors["plan --at"] is vectors["min-effort --start"] is vectors["min-effort --goal"] is _common.position
    assert {vectors[f"{c} --tau-max"] for c in ("min-effort", "torques", "excite", "plan", "mpc")} == {_common.limit}
    assert vectors["mpc --at"] is _common.position


@pytest.mark.parametrize("name", ["plan", "min-effort", "torques", "excite", "mpc"])
def test_a_value_may_start_with_a_minus(name: str) -> None:
    """argparse takes '-0.1525,0,0.32' for an option unless told otherwise: every vector
    option of every command reads it as written (a limit then refuses it as a limit)."""
    parser = _subcommands()[name]
    required = {"plan": ["--tau-max", "60"], "min-effort": [], "torques": ["--out", "-"], "excite": ["--out", "x"],
                "mpc": ["--tau-max", "60"]}
    for a in _options(name):
        flag = a.option_strings[-1]
        if a.type is _common.position:
            args = parser.parse_args([*required[name], flag, "-0.1525,0,0.32"])
            assert getattr(args, a.dest) == (-0.1525, 0.0, 0.32)
        elif a.type is _common.limit:
            with pytest.raises(argparse.ArgumentTypeError, match=r"a limit must be > 0 \(inf for none\), got '-1,2,3'"):
                a.type("-1,2,3")  # the value reaches the option's type: not "expected one argument"
            with pytest.raises(SystemExit):
                parser.parse_args([*required[name], flag, "-1,2,3"])


def test_plan_at_with_a_minus_as_written(capsys) -> None:
    code, out, _ = _main(["plan", "--at", "-0.1525,0,0.32", "--tau-max", "60,15,15", "--json", "--grid", "400"],
                         capsys)
    assert code == 0 and '"cycle_time": 0.42' in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--tau-max", "60", "--at", "0.1"], r"argument --at: expected three numbers X1,X2,X3"),
        (["plan", "--tau-max", "60", "--at", "0.1,0.2,0.3,0.4"], r"argument --at: expected three numbers"),
        (["plan", "--tau-max", "60", "--at", "0,0,nan"], r"argument --at: expected three numbers .*finite"),
        (["min-effort", "--start", "0.1,0.2"], r"argument --start: expected three numbers"),
        (["min-effort", "--goal", "0.1 0.2 0.3"], r"argument --goal: expected three numbers"),
        (["torques", "--out", "-", "--tau-max", "1,2"], r"argument --tau-max: expected one limit for all three"),
        (["torques", "--out", "-", "--tau-max", "0"], r"argument --tau-max: a limit must be > 0 \(inf for none\)"),
        (["torques", "--out", "-", "--qd-max", "nan"], r"argument --qd-max: a limit must be > 0"),
        (["min-effort", "--tau-max", "6,-2.5,2.5"], r"argument --tau-max: a limit must be > 0"),
        (["excite", "--out", "x", "--qdd-max", "abc"], r"argument --qdd-max: expected one limit .*, got 'abc'"),
        (["min-effort", "--duration", "0"], r"argument --duration: expected a finite number > 0, got '0'"),
        (["min-effort", "--samples", "4"], r"argument --samples: expected an odd whole number >= 3, got '4'"),
        (["min-effort", "--basis", "0"], r"argument --basis: expected a whole number >= 1, got '0'"),
        (["torques", "--out", "-", "--dt", "nan"], r"argument --dt: expected a finite number > 0"),
        (["control", "--omega", "-1"], r"argument --omega: expected a finite number > 0"),
        (["validate", "--samples", "-1"], r"argument --samples: expected a whole number >= 0"),
    ],
)
def test_a_bad_value_is_one_line_naming_the_option(argv: list[str], message: str, capsys) -> None:
    code, _, err = _main(argv, capsys)
    line = _one_line(err)
    assert code == 2 and line.startswith(f"asymbot {argv[0]}: error: "), line
    assert re.search(message, line), line
    assert line.endswith(f"(see asymbot {argv[0]} --help)")
    for leak in ("np.float64", "n_samples", "n_basis", " T must"):
        assert leak not in line


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["min-effort", "--start", "0.5,0,0.3"], r"the start point: x = \(0\.5, 0, 0\.3\): outside the workspace"),
        (["min-effort", "--goal", "0,0,0.6"], r"the goal point: x = \(0, 0, 0\.6\): "),
        (["excite", "--out", "x.csv", "--duration", "3"],
         r"whole number of periods of 2 s \(the base frequency is 0\.5 Hz\), got 3 s"),
        (["excite", "--out", "x.csv", "--tau-max", "1"],
         r"holding still at start = \(0, 0\.785398, 0\.785398\) needs \|tau\| = \(0, 1\.57\d, 1\.57\d\), over the "
         r"effort limits \(1, 1, 1\)"),
    ],
)
def test_a_message_speaks_of_what_the_user_gave(argv: list[str], message: str, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(argv, capsys)
    line = _one_line(err)
    assert code == 2 and re.search(message, line), line
    for leak in ("np.float64", "array(", "base_frequency", "x_start", "min_effort", "n_samples"):
        assert leak not in line


def test_limits_say_what_they_got_as_numbers() -> None:
    from asymbot.limits import ActuatorLimits

    with pytest.raises(ValueError, match=r"^parameter tau_max\[0\] = 0 must be > 0 \(inf for no limit\)$"):
        ActuatorLimits(effort=0.0)
    with pytest.raises(ValueError, match=r"^parameter qd_max\[1\] = -2 must be > 0"):
        ActuatorLimits(speed=[1.0, -2.0, math.inf])


def test_one_limit_is_for_all_three_and_inf_is_no_limit() -> None:
    assert _common.limit("60") == (60.0, 60.0, 60.0)
    assert _common.limit("60,inf,15") == (60.0, math.inf, 15.0)
    assert _common.limit("inf") == (math.inf,) * 3
    args = _subcommands()["min-effort"].parse_args(["--tau-max", "inf,2.5,2.5"])
    assert args.tau_max == (math.inf, 2.5, 2.5)


def test_inf_is_no_limit_in_the_check_of_torques(tmp_path, capsys) -> None:
    code, out, _ = _main(["torques", "--sim", "2", "--dt", "0.01", "--out", str(tmp_path / "t.csv"),
                          "--tau-max", "inf,1,inf"], capsys)
    assert code == 1  # τ2 exceeds 1 N m; the others are not limited
    rows = {line.split()[0] + line.split()[2]: line for line in out.splitlines() if "effort" in line}
    assert "none" in rows["q1effort"] and "ok" in rows["q1effort"]
    assert "EXCEEDED" in rows["q2effort"] and "none" in rows["q3effort"]


@pytest.mark.parametrize(
    ("argv", "option", "why"),
    [
        (["plan", "--tau-max", "60,15,15", "--map-size", "5"], "--map-size", "without --map"),
        (["plan", "--map", "--tau-max", "60,15,15", "--dt", "0.0005"], "--dt", "with --map"),
        (["plan", "--map", "--tau-max", "60,15,15", "--jerk-max", "1e4"], "--jerk-max", "with --map"),
        (["plan", "--map", "--tau-max", "60,15,15", "--tau-rate-max", "1e4"], "--tau-rate-max", "with --map"),
        (["torques", "--trajectory", "t.csv", "--dt", "0.01", "--out", "-"], "--dt", "with --trajectory"),
        (["validate", "--engine", "mujoco", "--samples", "5"], "--samples", "with --engine mujoco"),
        (["validate", "--engine", "mujoco", "--seed", "1"], "--seed", "with --engine mujoco"),
        (["reproduce", "--out", "o", "--no-plots", "--format", "svg"], "--format", "with --no-plots"),
    ],
)
def test_an_option_that_does_nothing_is_an_error(argv: list[str], option: str, why: str, tmp_path,
                                                 capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(argv, capsys)
    assert code == 2 and _one_line(err).startswith(f"asymbot {argv[0]}: error: {option} does nothing {why}"), err
    assert list(tmp_path.iterdir()) == []  # refused before any work


def test_the_default_model_is_distributed_on_every_command() -> None:
    for name in _subcommands():
        for a in _options(name):
            if a.dest in ("model", "plant"):
                assert a.default == "distributed", (name, a.dest)
                assert "default distributed" in a.help, (name, a.help)


def test_torques_default_is_the_distributed_model(tmp_path) -> None:
    default, distributed = tmp_path / "d.csv", tmp_path / "x.csv"
    assert cli.main(["torques", "--sim", "2", "--dt", "0.05", "--out", str(default)]) == 0
    assert cli.main(["torques", "--sim", "2", "--dt", "0.05", "--model", "distributed", "--out", str(distributed)]) == 0
    assert default.read_text() == distributed.read_text()


# -- one way of failing -----------------------------------------------------------------------------


def test_an_unexpected_error_is_one_line_and_a_distinct_status(capsys, monkeypatch) -> None:
    from asymbot.commands import params

    def broken(args):
        return 1 / 0

    monkeypatch.setattr(params, "run", broken)
    monkeypatch.delenv(cli.TRACEBACK_VARIABLE, raising=False)
    code, _, err = _main(["params"], capsys)
    assert code == 70
    assert _one_line(err) == ("asymbot params: internal error: ZeroDivisionError: division by zero (a bug in asymbot: "
                              "please report it; ASYMBOT_TRACEBACK=1 shows the traceback)")
    monkeypatch.setenv(cli.TRACEBACK_VARIABLE, "1")
    with pytest.raises(ZeroDivisionError):
        cli.main(["params"])


def test_a_file_that_cannot_be_written_is_one_line_and_status_1(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    inside = str(blocker / "sub")  # a directory inside a file: cannot be made
    cases = {
        "torques": ["torques", "--sim", "1", "--dt", "0.1", "--out", f"{inside}.csv"],
        "params": ["params", "--out", f"{inside}.toml"],
        "export": ["export", "--out", f"{inside}.xml"],
        "plan": ["plan", "--tau-max", "60,15,15", "--grid", "400", "--out", inside],
        "control": ["control", "--sim", "2", "--hold", "zoh", "--rate", "200", "--out", inside],
        "animate": ["animate", "--sim", "2", "--fps", "1", "--out", f"{inside}.gif"],
        "reproduce": ["reproduce", "--no-plots", "--dt", "0.01", "--out", inside],
    }
    for name, argv in cases.items():
        code, _, err = _main(argv, capsys)
        line = _one_line(err)
        assert code == 1 and re.fullmatch(rf"asymbot {name}: error: cannot write (to )?{re.escape(inside)}\S*: "
                                          r"Not a directory", line), line


def test_a_file_that_cannot_be_read_is_one_line(tmp_path, capsys) -> None:
    for name in ("torques", "control", "animate"):
        argv = [name, "--trajectory", str(tmp_path / "none.csv")] + {"torques": ["--out", "-"], "control": [],
                                                                     "animate": ["--out", "a.gif"]}[name]
        code, _, err = _main(argv, capsys)
        assert code == 1 and _one_line(err) == (f"asymbot {name}: error: cannot read {tmp_path / 'none.csv'}: "
                                                "No such file or directory")


def test_a_closed_pipe_ends_quietly() -> None:
    """``asymbot torques --out - | head``: no message, the status of a program SIGPIPE ended."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, "-m", "asymbot.cli", "torques", "--sim", "1", "--out", "-"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    assert proc.stdout is not None and proc.stderr is not None
    head = proc.stdout.read(200)
    proc.stdout.close()  # as head does after its lines: the 1.3 MB of sim 1 do not fit a pipe
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141 and err == ""
    assert head.startswith(b"t [s],q1 [m]")


# -- a missing optional extra --------------------------------------------------------------------------

#: Runs ``asymbot ARGV`` with the modules in sys.argv[1] (comma-separated) not installed.
BLOCKED = textwrap.dedent(
    """
    import importlib.abc, sys

    blocked = set(sys.argv[1].split(","))

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.partition(".")[0] in blocked:
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None

    if __name__ == "__main__":
        sys.meta_path.insert(0, Block())
        if "ffmpeg" in blocked:  # not a module: a program matplotlib does not find
            import matplotlib
            matplotlib.rcParams["animation.ffmpeg_path"] = "/nonexistent/ffmpeg"
        from asymbot.cli import main
        sys.exit(main(sys.argv[2:]))
    """
)

MISSING = {
    "min-effort/scipy": ("scipy", ["min-effort"], "pip install 'asymbot[optimize]'"),
    "excite/scipy": ("scipy", ["excite", "--out", "x.csv"], "pip install 'asymbot[identify]'"),
    "identify/scipy": ("scipy", ["identify", "--data", "log.csv"], "pip install 'asymbot[identify]'"),
    "design/pandas": ("pandas", ["design", "-n", "8", "--workers", "1", "--out", "d"], "pip install 'asymbot[design]'"),
    "design/cmaes": ("cmaes", ["design", "--method", "cmaes", "-n", "8", "--workers", "1", "--out", "d"],
                     "pip install 'asymbot[design]'"),
    "design/dask": ("distributed", ["design", "-n", "8", "--scheduler", "tcp://127.0.0.1:9", "--out", "d"],
                    "pip install 'asymbot[dask]'"),
    "animate/three.js": ("jupyter_threejs_sage", ["animate", "--fps", "1", "--out", "a.html"],
                         "pip install 'asymbot[animate]'"),
    "animate/ffmpeg": ("ffmpeg", ["animate", "--fps", "1", "--out", "a.mp4"], "install ffmpeg"),
    "validate/pinocchio": ("pinocchio", ["validate", "--samples", "1"], "pip install 'asymbot[validate]'"),
    "validate/mujoco": ("mujoco", ["validate", "--engine", "mujoco"], "pip install 'asymbot[mujoco]'"),
    "mpc/mujoco": ("mujoco", ["mpc", "--tau-max", "60,15,15", "--plant", "mujoco", "--out", "m"],
                   "pip install 'asymbot[mujoco]'"),
}


@pytest.mark.parametrize("case", list(MISSING))
def test_a_missing_extra_is_one_line_naming_its_install(case: str, tmp_path) -> None:
    module, argv, install = MISSING[case]
    script = tmp_path / "blocked.py"
    script.write_text(BLOCKED)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    env.pop(cli.TRACEBACK_VARIABLE, None)
    run = subprocess.run([sys.executable, str(script), module, *argv], capture_output=True, text=True,
                         cwd=tmp_path, env=env, timeout=300)
    line = _one_line(run.stderr)
    assert run.returncode == 2 and line.startswith(f"asymbot {argv[0]}: error: "), (run.returncode, line)
    assert install in line, line
    assert not [p for p in tmp_path.iterdir() if p != script]  # nothing written


def test_the_extras_of_the_command_line_are_those_of_pyproject() -> None:
    """cli.EXTRAS (the modules a command imports) matches [project.optional-dependencies]."""
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    module = {"pin": "pinocchio", "pyyaml": "yaml", "jupyter-threejs-sage": "jupyter_threejs_sage",
              "dask[distributed]": ("dask", "distributed")}
    for extra, modules in cli.EXTRAS.items():
        names: list[str] = []
        for requirement in declared[extra]:
            dist = re.split(r"[<>=!~ ]", requirement, maxsplit=1)[0]
            found = module.get(dist, dist)
            names += list(found) if isinstance(found, tuple) else [found]
        assert sorted(names) == sorted(modules), extra
    for command, extra in cli.COMMAND_EXTRAS.items():
        assert command in _subcommands() and extra in cli.EXTRAS
    assert set(declared) - set(cli.EXTRAS) == {"docs", "test"}  # no command needs these
