"""The checked-in stub of the compiled module matches it (stubtest), and the binding tests
type-check against the stub (mypy), so the stub cannot drift."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "args",
    [["-m", "mypy.stubtest", "asymbot_rs._core"], ["-m", "mypy", "--config-file", str(ROOT / "pyproject.toml")]],
    ids=["stubtest", "mypy"],
)
def test_stub_matches_module(args: list[str]) -> None:
    pytest.importorskip("mypy")
    run = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
