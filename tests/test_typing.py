"""The checked-in stub of the compiled module matches it (stubtest), and the binding tests
type-check against the stub (mypy), so the stub cannot drift."""

from __future__ import annotations

import inspect
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "args",
    [
        ["-m", "mypy.stubtest", "asymbot_rs._core"],
        # a cache of its own: the checkout's .mypy_cache could hide an error a clean clone reports
        ["-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"), "--cache-dir", "{tmp}/cache"],
    ],
    ids=["stubtest", "mypy"],
)
def test_stub_matches_module(args: list[str], tmp_path: pathlib.Path) -> None:
    pytest.importorskip("mypy")
    command = [sys.executable, *(a.format(tmp=tmp_path) for a in args)]
    run = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr


def test_reference_signatures_survive_the_checks(tmp_path: pathlib.Path) -> None:
    """The public functions of asymbot.reference keep their own signatures through the decorator
    that adds the batch checks: for inspect.signature, and for mypy (a misspelt keyword is an
    error, a correct call is not)."""
    from asymbot import reference

    assert list(inspect.signature(reference.inverse_dynamics).parameters) == ["p", "q", "qd", "qdd", "model"]
    pytest.importorskip("mypy")
    snippet = tmp_path / "calls.py"
    snippet.write_text(
        "from asymbot import Params, reference\n"
        "reference.inverse_dynamics(Params.paper(), [0, 0.8, 0.8], [0, 0, 0], [0, 0, 0], model='distributed')\n"
        "reference.inverse_dynamics(Params.paper(), [0, 0.8, 0.8], [0, 0, 0], [0, 0, 0], modle='distributed')\n"
    )
    run = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                          "--cache-dir", str(tmp_path / "cache"), str(snippet)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 1 and run.stdout.count("error:") == 1, run.stdout + run.stderr
    assert 'Unexpected keyword argument "modle"' in run.stdout, run.stdout
