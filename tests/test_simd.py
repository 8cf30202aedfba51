"""The batched calls at every SIMD level this CPU has, each forced by ASYMBOT_SIMD in a
process of its own: the same bits as the scalar level, the same errors and codes."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import asymbot_rs

CHILD = r"""
import json, sys
import numpy as np
import asymbot_rs

rng = np.random.default_rng(7)
n = 203
q = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(0.3, 1.3, n), rng.uniform(0.3, 1.3, n)])
q[5] = (0.29, 0.0, 0.0)  # outside
q[17] = (0.0, 1e-5, 1e-5)  # singular
qd, qdd = rng.uniform(-5, 5, (n, 3)), rng.uniform(-50, 50, (n, 3))
m = asymbot_rs.Mechanism()
out = {"level": asymbot_rs.simd_level()}
for model in asymbot_rs.MODELS:
    tau, ok, code = m.inverse_dynamics(q, qd, qdd, model=model, errors="mask")
    out[f"tau_{model}"] = [tau.tobytes().hex(), code.tolist()]
(x, xd, xdd), ok, code = m.forward_kinematics(q, qd, qdd, errors="mask")
out["motion"] = [np.concatenate([x, xd, xdd]).tobytes().hex(), code.tolist()]
out["ik"] = m.inverse_kinematics(x[ok]).tobytes().hex()
(jx, jq), ok, code = m.jacobians(q, errors="mask")
out["jacobians"] = [np.concatenate([jx, jq]).tobytes().hex(), code.tolist()]
try:
    m.inverse_dynamics(q, qd, qdd)
except asymbot_rs.WorkspaceError as e:
    out["raised"] = [e.index, str(e)]
json.dump(out, sys.stdout)
"""


def run_at(level: str) -> dict:
    """The child's results with ASYMBOT_SIMD=level."""
    env = {**os.environ, "ASYMBOT_SIMD": level}
    done = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
    assert done.stderr == ""
    return json.loads(done.stdout)


def test_levels_listed() -> None:
    levels = asymbot_rs.simd_levels()
    assert levels[:2] == ["scalar", "sse2"] and asymbot_rs.simd_level() in levels
    assert set(levels) <= {"scalar", "sse2", "avx2", "avx512"}


@pytest.mark.parametrize("level", [v for v in asymbot_rs.simd_levels() if v != "scalar"])
def test_level_equals_scalar(level: str) -> None:
    scalar, forced = run_at("scalar"), run_at(level)
    assert scalar.pop("level") == "scalar" and forced.pop("level") == level
    assert forced == scalar
    assert forced["raised"][0] == 5


def test_unknown_level_warns_and_falls_back() -> None:
    env = {**os.environ, "ASYMBOT_SIMD": "avx3"}
    code = "import asymbot_rs; print(asymbot_rs.simd_level())"
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    plain = {k: v for k, v in os.environ.items() if k != "ASYMBOT_SIMD"}
    default = subprocess.run([sys.executable, "-c", code], env=plain, capture_output=True, text=True, check=True)
    best = default.stdout.strip()
    assert best in asymbot_rs.simd_levels() and best != "scalar"
    assert done.stdout.strip() == best
    assert f"ASYMBOT_SIMD=avx3: unknown SIMD level (expected scalar, sse2, avx2 or avx512); using {best}" in done.stderr
