"""Every code block of README.md is run, and its fences balance.

- Python blocks: executed in order in one scope, their printed numbers checked against the
  comments beside them.
- Shell blocks: the `asymbot …` commands run as written, in a temporary directory (so each
  `--out` is a temporary one). The two blocks of "Two commands" (the install-and-reproduce
  command and the test command) are not run here, since they install the package and run
  this very suite: `.ci/run` runs them itself (pip install '.[test]', cargo test --workspace
  and pytest, and `asymbot reproduce` from an installed wheel); this test checks that they
  are written as `.ci/run` runs them.
- Rust blocks: compiled and run by `cargo test` as doctests (rust/src/lib.rs includes
  README.md under `cfg(doctest)`); this test checks the inclusion.
"""

from __future__ import annotations

import numpy as np
import pytest

from doc_blocks import README, ROOT, FenceError, blocks, run_commands, run_python

TEXT = README.read_text(encoding="utf-8")
INSTALL = "pip install '.[validate]' && asymbot reproduce --out out"
TESTS = "pip install '.[test]' && cargo test --workspace && python -m pytest"


def test_the_fences_balance() -> None:
    found = blocks(TEXT, "README.md")
    assert {b.lang for b in found} == {"sh", "python", "rust"}, [b.lang for b in found]


@pytest.mark.parametrize(("text", "message"), [
    # a closing fence with text after it: GitHub renders the rest as code, until a bare fence
    ("```python\nx = 1\n``` The distributed model adds\n\ntext\n\n```python\ny = 2\n```\n", "text after it"),
    ("Text\n\n```sh\nls\n", "never closed"),
    ("```python\nx = 1\n```\n\n```\n", "never closed"),
], ids=["text-after-a-closing-fence", "unclosed", "odd-number"])
def test_an_unbalanced_fence_is_caught(text: str, message: str) -> None:
    with pytest.raises(FenceError, match=message):
        blocks(text)


def test_the_two_commands_are_those_ci_runs() -> None:
    sh = [b.code.strip() for b in blocks(TEXT) if b.lang == "sh"]
    assert sh[:2] == [INSTALL, TESTS]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    for step in ("pip install '.[test]'", "cargo test --locked --workspace", "python3 -m pytest",
                 "asymbot reproduce --no-plots --out out"):
        assert step in ci, step


def test_the_rust_blocks_are_doctests() -> None:
    assert any(b.lang == "rust" for b in blocks(TEXT))
    lib = (ROOT / "rust" / "src" / "lib.rs").read_text(encoding="utf-8")
    assert '#[cfg(doctest)]\n#[doc = include_str!("../../README.md")]' in lib


def test_the_python_blocks_run_and_print_what_they_say() -> None:
    assert any(b.lang == "python" for b in blocks(TEXT)), "README.md has no python block"
    scope = run_python(blocks(TEXT), README)
    np.testing.assert_allclose(scope["x"], [0.0, 0.0, 0.319510], atol=5e-7)
    np.testing.assert_allclose(scope["qdd"], scope["sim"].qdd, atol=1e-9)
    np.testing.assert_array_equal(scope["tau"], scope["sim"].tau_distributed)
    best = scope["best"]
    printed = f"{best.duration:.4f} s per cycle, {60 / best.duration:.1f} picks/min"
    assert printed == "0.4231 s per cycle, 141.8 picks/min"
    assert "# 0.4231 s, 141.8 picks/min" in TEXT


def test_the_shell_commands_run(tmp_path) -> None:
    sh = [b for b in blocks(TEXT) if b.lang == "sh"]
    assert sh[0].code.count("asymbot ") == 1 and sh[1].code.count("asymbot") == 0  # the two commands: .ci/run's
    assert run_commands(sh[2:], tmp_path) >= 3
