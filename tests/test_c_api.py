"""The C library and the C++ header against the Python package, bit for bit.

tests/c/check.c and tests/c/check.cpp are compiled with the system's ``cc`` and ``c++``
against ``libasymbot_c.a`` and ``libasymbot_c.so`` (``cargo build --release -p asymbot-c``;
``ASYMBOT_C_LIB_DIR`` names another directory, and makes a missing library a failure rather
than a skip, as in CI), read a parameter file written by ``asymbot params --out``, and
compute every call on a few hundred random reachable samples: each scalar call against
Python's scalar call, each batch against Python's batch (with and without codes), all from
the compiled core, at the SIMD level of this process. They also show the documented status
of an unreachable q, a singular q, a NaN input, a NULL pointer and the other refusals, with
the core's messages.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import asymbot
import asymbot_rs

ROOT = Path(__file__).resolve().parents[1]
LIB_DIR = Path(os.environ.get("ASYMBOT_C_LIB_DIR", ROOT / "target" / "release"))
#: what a static link of the Rust library needs besides it, from its one home (rust/c/CMakeLists.txt,
#: which also writes it into the pkg-config file and the CMake package)
STATIC_LIBS = re.search(r'set\(ASYMBOT_STATIC_LIBS "([^"]+)"\)',
                        (ROOT / "rust" / "c" / "CMakeLists.txt").read_text(encoding="utf-8"))[1].split()
NAMES = ("q", "qd", "qdd", "tau", "x", "xd", "xdd")
N_GOOD, N_MIXED = 300, 40

Call = Callable[..., Any]


def _models(calls: Callable[[str], list[tuple[str, Call]]]) -> list[tuple[str, Call]]:
    return [c for model in asymbot_rs.MODELS for c in calls(model)]


#: the batched calls, in the order of check.c's batches() (each takes the mechanism, the
#: samples and the keywords of a batch)
BATCHED: list[tuple[str, Call]] = [
    ("fk", lambda m, s, **k: m.forward_kinematics(s.q, **k)),
    ("fk motion", lambda m, s, **k: m.forward_kinematics(s.q, s.qd, s.qdd, **k)),
    ("ik", lambda m, s, **k: m.inverse_kinematics(s.x, **k)),
    ("jacobians", lambda m, s, **k: m.jacobians(s.q, **k)),
    ("margins", lambda m, s, **k: m.margins(s.q, **k)),
    ("constraint residuals", lambda m, s, **k: m.constraint_residuals(s.q, s.x, **k)),
    ("task jacobian", lambda m, s, **k: m.task_jacobian(s.q, **k)),
    ("joint rates", lambda m, s, **k: m.joint_rates(s.q, s.xd, **k)),
    ("joint accelerations", lambda m, s, **k: m.joint_accelerations(s.q, s.qd, s.xdd, **k)),
] + _models(lambda model: [
    ("id", lambda m, s, **k: m.inverse_dynamics(s.q, s.qd, s.qdd, model, **k)),
    ("fd", lambda m, s, **k: m.forward_dynamics(s.q, s.qd, s.tau, model, **k)),
    ("M", lambda m, s, **k: m.mass_matrix(s.q, model, **k)),
    ("h", lambda m, s, **k: m.bias_forces(s.q, s.qd, model, **k)),
    ("G", lambda m, s, **k: m.gravity_forces(s.q, model, **k)),
    ("terms", lambda m, s, **k: m.dynamics_terms(s.q, s.qd, model, **k)),
    ("id derivatives", lambda m, s, **k: m.inverse_dynamics_derivatives(s.q, s.qd, s.qdd, model, **k)),
    ("fd derivatives", lambda m, s, **k: m.forward_dynamics_derivatives(s.q, s.qd, s.tau, model, **k)),
])

KP, KD = [400.0, 900.0, 1600.0], [40.0, 60.0, 80.0]


def _step(model: str) -> Call:
    """The computed-torque step of check.c: measured sample i, desired sample i + 1."""

    def step(m: Any, s: Any) -> Any:
        ctrl = asymbot_rs.ComputedTorque(m, model, kp=KP, kd=KD)
        return ctrl.step(s.q, s.qd, s.next.q, s.next.qd, s.next.qdd)

    return step


#: the scalar calls, in the order of check.c's scalars()
#: the calls without a model, first in BATCHED, and those of each model after them
N_PLAIN, N_MODEL = 9, 8
SCALAR: list[tuple[str, Call]] = BATCHED[:N_PLAIN] + [
    c for i, model in enumerate(asymbot_rs.MODELS)
    for c in [*BATCHED[N_PLAIN + N_MODEL * i: N_PLAIN + N_MODEL * (i + 1)], ("computed torque", _step(model))]
]


def _flat(result: Any) -> np.ndarray:
    parts = result if isinstance(result, tuple) else (result,)
    return np.concatenate([np.asarray(p, dtype=np.float64).ravel() for p in parts])


def _samples(m: asymbot.Mechanism, rng: np.random.Generator) -> SimpleNamespace:
    """N_GOOD random samples on which every call succeeds."""
    n = 3 * N_GOOD
    q = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(0.2, 1.4, n), rng.uniform(0.2, 1.4, n)])
    s = SimpleNamespace(q=q, qd=rng.normal(size=(n, 3)), qdd=5 * rng.normal(size=(n, 3)),
                        xd=rng.normal(size=(n, 3)), xdd=5 * rng.normal(size=(n, 3)))
    x, ok, _ = m.forward_kinematics(q, errors="mask")
    s.x = np.where(ok[:, None], x, 0.0)
    s.tau = m.inverse_dynamics(np.where(ok[:, None], q, [0, 0.8, 0.8]), s.qd, s.qdd, "distributed") \
        + rng.normal(size=(n, 3))
    for _, call in BATCHED:
        ok &= call(m, s, errors="mask")[1]
    keep = np.flatnonzero(ok)[:N_GOOD]
    assert keep.size == N_GOOD, "too few reachable samples drawn"
    return SimpleNamespace(**{k: np.ascontiguousarray(getattr(s, k)[keep]) for k in NAMES})


def _mixed(good: SimpleNamespace) -> SimpleNamespace:
    """N_MIXED samples, a few of them bad (unreachable, singular, NaN, the other mode)."""
    s = SimpleNamespace(**{k: getattr(good, k)[:N_MIXED].copy() for k in NAMES})
    s.q[3] = [0.29, 0.0, 0.0]  # out of reach
    s.q[7] = [0.0, 2e-7, 2e-7]  # singular (det Jx)
    s.q[11, 1] = np.nan
    s.qd[13, 2] = np.inf
    s.x[5] = [0.0, 0.0, -0.05]  # the other assembly mode only
    s.x[17, 0] = np.nan
    s.tau[19, 0] = np.nan
    return s


def _row(s: SimpleNamespace, i: int) -> SimpleNamespace:
    row = SimpleNamespace(**{k: getattr(s, k)[i] for k in NAMES})
    row.next = SimpleNamespace(**{k: getattr(s, k)[(i + 1) % len(s.q)] for k in NAMES})
    return row


def _expected(m: asymbot.Mechanism, good: SimpleNamespace, mixed: SimpleNamespace) -> list[tuple[str, np.ndarray]]:
    """What check.c writes, section by section, from Python."""
    rows = [_row(good, i) for i in range(len(good.q))]
    sections = [(f"scalar {name}", np.concatenate([_flat(call(m, r)) for r in rows])) for name, call in SCALAR]
    sections += [(f"batch {name}", _flat(call(m, good))) for name, call in BATCHED]
    for name, call in BATCHED:
        result, _, code = call(m, mixed, errors="mask")
        sections.append((f"masked batch {name}", np.concatenate([_flat(result), code.astype(np.float64)])))
    return sections


def _compile(compiler: str, source: Path, out: Path, link: str, flags: list[str]) -> Path:
    libs = ([str(LIB_DIR / "libasymbot_c.a"), *STATIC_LIBS] if link == "static"
            else [f"-L{LIB_DIR}", "-lasymbot_c", f"-Wl,-rpath,{LIB_DIR}", "-lm"])
    std = "-std=c++17" if source.suffix == ".cpp" else "-std=c11"
    cmd = [compiler, std, "-O1", "-Wall", "-Wextra", "-Werror", f"-I{ROOT / 'include'}", *flags, str(source),
           "-o", str(out), *libs]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def _eigen_flags() -> list[str] | None:
    """The compiler flags of Debian's libeigen3-dev, if installed."""
    if shutil.which("pkg-config") is None:
        return None
    r = subprocess.run(["pkg-config", "--cflags", "eigen3"], capture_output=True, text=True)
    return r.stdout.split() if r.returncode == 0 else None


VARIANTS = [("c", "static"), ("c", "shared"), ("c++", "static"), ("c++", "shared"), ("c++ eigen", "shared")]


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SimpleNamespace]:
    if not (LIB_DIR / "libasymbot_c.a").exists() or not (LIB_DIR / "libasymbot_c.so").exists():
        if "ASYMBOT_C_LIB_DIR" in os.environ:
            pytest.fail(f"no libasymbot_c.a and .so in {LIB_DIR}")
        pytest.skip("the C library is not built: cargo build --release -p asymbot-c")
    tmp = tmp_path_factory.mktemp("c_api")
    # parameters that are not Table 1, completed by the command line
    (tmp / "in.toml").write_text("[params]\nm2 = 0.35\nM = 0.2\nI_AC = 0.001\nfv2 = 0.01\nfc3 = 0.02\nv_eps = 0.05\n")
    # the command line of the asymbot imported here (the source tree's or an installed one)
    package = str(Path(asymbot.__file__).resolve().parent.parent)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package, os.environ.get("PYTHONPATH")])))
    subprocess.run([sys.executable, "-m", "asymbot.cli", "params", "--params", str(tmp / "in.toml"),
                    "--out", str(tmp / "params.toml")], check=True, env=env)
    params = asymbot.Params.from_toml(tmp / "params.toml")
    assert params.I_CE == params.m2 * params.a2**2 / 12 and params.I_AC == 0.001
    m = asymbot.Mechanism(params)
    good = _samples(m, np.random.default_rng(28))
    mixed = _mixed(good)
    header = np.array([len(good.q), len(mixed.q)], dtype=np.float64)
    arrays = [getattr(s, k).ravel() for s in (good, mixed) for k in NAMES]
    np.concatenate([header, *arrays]).tofile(tmp / "in.bin")
    yield SimpleNamespace(tmp=tmp, m=m, good=good, mixed=mixed, expected=_expected(m, good, mixed))


def _run(data: SimpleNamespace, variant: tuple[str, str]) -> tuple[np.ndarray, list[list[str]]]:
    language, link = variant
    flags: list[str] = []
    if language == "c++ eigen":
        eigen = _eigen_flags()
        if eigen is None:
            pytest.skip("Eigen is not installed (Debian's libeigen3-dev)")
        flags = [*eigen, "-DASYMBOT_CHECK_EIGEN"]
    compiler = os.environ.get("CC", "cc") if language == "c" else os.environ.get("CXX", "c++")
    source = ROOT / "tests" / "c" / ("check.c" if language == "c" else "check.cpp")
    name = f"check_{language.replace(' ', '_').replace('+', 'p')}_{link}"
    exe = _compile(compiler, source, data.tmp / name, link, flags)
    out = data.tmp / f"{name}.bin"
    r = subprocess.run([str(exe), str(data.tmp / "params.toml"), str(data.tmp / "in.bin"), str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return np.fromfile(out, dtype=np.float64), [line.split("\t") for line in r.stdout.splitlines()]


@pytest.mark.parametrize("variant", VARIANTS, ids=[f"{lang}-{link}" for lang, link in VARIANTS])
def test_c_results_are_pythons_bit_for_bit(data: SimpleNamespace, variant: tuple[str, str]) -> None:
    got, lines = _run(data, variant)
    assert [line for line in lines if line[0] == "simd"] == [["simd", asymbot_rs.simd_level()]]
    at = 0
    for name, want in data.expected:
        part = got[at: at + want.size]
        assert part.size == want.size, f"{name}: the program wrote {part.size} values, Python {want.size}"
        differ = np.flatnonzero(part.view(np.uint64) != want.view(np.uint64))
        assert differ.size == 0, f"{name}: value {differ[0]} is {part[differ[0]]!r}, Python's {want[differ[0]]!r}"
        at += want.size
    assert at == got.size
    # the batches on the mixed samples without codes: the first bad sample's status, named
    eigen = [line[1:] for line in lines if line[0] == "eigen"]
    if variant[0] == "c++ eigen":  # the Eigen overloads give the std::array calls' values
        assert len(eigen) == 1 and int(eigen[0][0]) == N_GOOD * (3 + 9 + 3 + 3 + 2 * (3 + 3 + 9 + 3 + 3)), eigen
        assert eigen[0][1] == "0", f"{eigen[0][1]} of the Eigen overloads' values differ"
    else:
        assert eigen == []
    raised = [(line[1], int(line[2]), line[3]) for line in lines if line[0] == "raise"]
    for (name, call), (raised_name, status, message) in zip(BATCHED, raised, strict=True):
        _, ok, code = call(data.m, data.mixed, errors="mask")
        first = int(np.argmax(~ok))
        assert (raised_name, status) == (name, int(code[first]))
        assert f"_batch: sample {first}: " in message, message


def _python_message(call: Callable[[], Any]) -> str:
    with pytest.raises(ValueError) as e:
        call()
    return str(e.value)


@pytest.mark.parametrize("variant", [("c", "shared"), ("c++", "shared")], ids=["c", "c++"])
def test_refusals_have_the_documented_statuses_and_messages(data: SimpleNamespace, variant: tuple[str, str]) -> None:
    _, lines = _run(data, variant)
    status = {line[1]: (asymbot_rs.ERROR_CODES[int(line[2])] if int(line[2]) >= 0 else "none", line[3:])
              for line in lines if line[0] == "status"}
    m, z = data.m, np.zeros(3)
    expected = {
        "unreachable": ("out_of_reach", "asymbot_forward_kinematics: "
                        + _python_message(lambda: m.forward_kinematics([0.29, 0.0, 0.0]))),
        "singular": ("singular_jx", "asymbot_inverse_dynamics: "
                     + _python_message(lambda: m.inverse_dynamics([0.0, 2e-7, 2e-7], z, z))),
        "nan": ("non_finite_input", "asymbot_inverse_dynamics: q[1] = NaN is not finite"),
        "null_input": ("null_pointer", "asymbot_inverse_dynamics: q is NULL"),
        "null_output": ("null_pointer", "asymbot_mass_matrix: M is NULL"),
        "null_mechanism": ("null_pointer", "asymbot_forward_kinematics: m is NULL"),
        "unknown_model": ("unknown_model",
                          "asymbot_mass_matrix: model 7 is neither ASYMBOT_LUMPED (0) nor ASYMBOT_DISTRIBUTED (1)"),
        "overlap": ("invalid_buffer", "asymbot_forward_kinematics_batch: the output buffer x overlaps q"),
        "null_batch": ("null_pointer", "asymbot_inverse_dynamics_batch: qdd is NULL"),
        "invalid_parameter": ("invalid_parameter", "asymbot_params_set: parameter a2 = -0.3 must be > 0"),
        "null_gain": ("null_pointer", "asymbot_computed_torque_new: kd is NULL"),
        "file": ("ok", None),
    }
    for case, (name, message) in expected.items():
        assert status[case][0] == name, case
        if message is not None:
            assert status[case][1] == [message], case
    assert status["unknown_parameter"][0] == "unknown_parameter"
    assert status["unknown_parameter"][1][0].startswith('asymbot_params_set: unknown parameter "m9" (the parameters')
    assert status["missing_file"][0] == "file_error"
    assert "parameter file no/such/file.toml: cannot read it" in status["missing_file"][1][0]
    # a refused set changes nothing; an unknown name reads NaN
    assert [line for line in lines if line[0] == "get"] == [["get", "0.29999999999999999", "1"]]


def test_the_control_loop_allocates_nothing(data: SimpleNamespace) -> None:
    """examples/c/control_loop.c with every allocation of the process counted (the static
    library linked with -Wl,--wrap): none in 20 000 controller steps and 80 000 forward-dynamics
    calls, nor in a batch of 8192 samples; the wrappers do see the library's (a mechanism made
    and freed)."""
    wrap = ",".join(f"--wrap={f}" for f in ("malloc", "calloc", "realloc", "free", "posix_memalign", "aligned_alloc",
                                            "memalign"))
    exe = _compile(os.environ.get("CC", "cc"), ROOT / "examples" / "c" / "control_loop.c", data.tmp / "control_loop",
                   "static", ["-DASYMBOT_COUNT_ALLOCATIONS", f"-Wl,{wrap}"])
    r = subprocess.run([str(exe), str(data.tmp / "params.toml")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert ("heap allocations: 0 inside the loops (20000 controller steps, 80000 forward-dynamics calls), 0 inside a "
            "batch of 8192 samples (making and freeing a mechanism: 2)") in r.stdout
    # both controllers track the reference; the distributed one, the plant's model, closer
    found = re.search(r"lumped controller (.*); distributed (.*)", r.stdout)
    assert found is not None, r.stdout
    lumped, distributed = ([float(v) for v in g.split()] for g in found.groups())
    assert max(distributed) < 0.1 * max(lumped) < 1e-3
