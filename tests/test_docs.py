"""The pages of docs/ as written.

- Every page's code fences balance (a closing fence alone on its line).
- The Python blocks of docs/python.md and docs/errors.md run, in order, as one script each,
  and print what their comments say; the shell blocks of docs/command-line.md run as written
  in a temporary directory, on the files its other blocks write (a block whose first line is
  a comment ``# NAME: …`` is the file NAME). The blocks of the method pages are checked for
  their syntax only: every Python block compiles, every TOML block parses (the task file of
  docs/design.md loads as a `design.Task`), every `asymbot …` command parses with the command
  line's own parser; running them needs files of the reader's (a robot's log) or minutes.
- The Rust blocks of docs/rust.md are doctests (rust/src/lib.rs includes the page under
  ``cfg(doctest)``); the `#![no_std]` block of docs/embedding.md cannot be one, and CI builds
  rust/no_std_check in its place.
- The error-code table of docs/errors.md is ``asymbot_rs.ERROR_CODES`` (which the compiled
  module builds from the Rust ``ErrorCode``), code for code and name for name.
- Every link and anchor of README.md and docs/*.md resolves inside the repository, and every
  ``docs/NAME.md`` the pages mention exists.
- The pages speak of the project, not of its history: no issue numbers, no rounds.
"""

from __future__ import annotations

import pathlib
import re
import tomllib

import numpy as np
import pytest

import asymbot_rs
from asymbot import cli, design
from doc_blocks import PAGES, README, ROOT, anchors, blocks, commands, links, run_commands, run_python

DOCS = ROOT / "docs"


def _page(name: str) -> str:
    return (DOCS / name).read_text(encoding="utf-8")


def _run_python(name: str) -> dict:
    return run_python(blocks(_page(name), name), DOCS / name)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_the_fences_balance(page: pathlib.Path) -> None:
    blocks(page.read_text(encoding="utf-8"), page.name)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_block_parses(page: pathlib.Path, tmp_path) -> None:
    parser = cli.build_parser()
    for block in blocks(page.read_text(encoding="utf-8"), page.name):
        if block.lang == "python":
            compile(block.code, f"{page.name} line {block.line}", "exec")
        elif block.lang == "toml":
            tomllib.loads(block.code)
        elif block.lang == "sh":
            for argv in commands(block):
                parser.parse_args(argv[1:])
    if page.name == "design.md":
        task = next(b for b in blocks(page.read_text(encoding="utf-8")) if b.lang == "toml")
        (tmp_path / "task.toml").write_text(task.code, encoding="utf-8")
        assert design.Task.from_toml(str(tmp_path / "task.toml")).name == "my cell"


def test_the_python_page_runs_and_prints_what_it_says(tmp_path, monkeypatch) -> None:
    for extra in ("scipy", "pandas"):
        pytest.importorskip(extra)
    monkeypatch.chdir(tmp_path)
    scope = _run_python("python.md")
    text = _page("python.md")
    np.testing.assert_allclose(scope["tau"], scope["tau_ref"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(scope["qdd_back"], scope["qdd"], atol=1e-9)
    np.testing.assert_allclose(scope["q_back"], scope["q"], atol=1e-12)
    # the time-optimal Adept cycle and its numbers as the text gives them
    best, smooth = scope["best"], scope["smooth"]
    assert f"# {best.duration:.4f} s, {60 / best.duration:.1f} picks/min" in text
    assert f"# {smooth.duration:.4f} s, +{100 * smooth.gap:.1f} %" in text
    # the minimum-effort move: the saving the text gives, within the limits
    least = scope["least"]
    assert f"# {100 * least.saved:.1f} %, within the limits" in text
    assert (least.move.peak <= np.array([6.0, 2.5, 2.5]) * (1 + 1e-6)).all()
    # the elbow branches are floats (the NaN rows of errors="mask" need them), and shown so
    assert scope["signs"].dtype == np.float64
    assert scope["signs"].tolist() == [-1.0, -1.0, 1.0]
    shown = re.search(r"signs = mech\.branches\(q_in\) +# (\[[^\]]*\])", text)
    assert shown is not None and shown.group(1) == "[-1., -1., 1.]"
    assert scope["x"].shape == (1001, 3) and scope["derivs"][0].shape == (1001, 3, 3)
    assert scope["Y"].shape == (1001, 3, 16) and len(scope["base"].names) == 13


def test_the_errors_page_runs_and_shows_its_codes() -> None:
    scope = _run_python("errors.md")
    assert scope["ok"].tolist() == [True, False] and scope["code"].tolist() == [0, 3]
    assert asymbot_rs.ERROR_CODES[3] == "out_of_reach" and np.isnan(scope["x"][1]).all()


def test_the_error_code_table_is_the_cores() -> None:
    section = _page("errors.md").split("## Error codes", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \| (.+) \|$", section, flags=re.M)
    assert [int(code) for code, _, _ in rows] == sorted(asymbot_rs.ERROR_CODES)
    assert {int(code): name for code, name, _ in rows} == asymbot_rs.ERROR_CODES
    assert all(when.strip() for _, _, when in rows)


def test_the_command_line_page_runs(tmp_path) -> None:
    found = blocks(_page("command-line.md"), "command-line.md")
    for block in found:
        named = re.match(r"# ([\w.-]+):", block.code)
        if named:
            (tmp_path / named.group(1)).write_text(block.code, encoding="utf-8")
    assert run_commands(found, tmp_path) >= 3


def test_the_rust_page_is_a_doctest() -> None:
    assert any(b.lang == "rust" for b in blocks(_page("rust.md")))
    lib = (ROOT / "rust" / "src" / "lib.rs").read_text(encoding="utf-8")
    assert '#[cfg(doctest)]\n#[doc = include_str!("../../docs/rust.md")]' in lib
    # every other page's Rust is the no_std crate's, which a doctest cannot be
    others = {p.name for p in PAGES if p.name != "rust.md" and any(b.lang == "rust" for b in blocks(p.read_text()))}
    assert others == {"embedding.md"}


@pytest.mark.parametrize("page", [README, *PAGES], ids=lambda p: p.name)
def test_every_link_resolves_inside_the_repository(page: pathlib.Path) -> None:
    text = page.read_text(encoding="utf-8")
    for target in links(text):
        path, _, fragment = target.partition("#")
        assert path or fragment, target
        assert "://" not in path and not path.startswith("/"), f"{page.name}: {target} points outside"
        resolved = (page.parent / path).resolve() if path else page
        assert resolved.is_relative_to(ROOT), f"{page.name}: {target} leaves the repository"
        assert resolved.exists(), f"{page.name}: {target} does not exist"
        if fragment:
            assert resolved.suffix == ".md", target
            assert fragment in anchors(resolved.read_text(encoding="utf-8")), f"{page.name}: no anchor {target}"
    for name in re.findall(r"\bdocs/([\w-]+\.md)", text):
        assert (DOCS / name).is_file(), f"{page.name} mentions docs/{name}"
    assert not re.search(r"(?<![\w.])/(work|tmp|home|root)/", text), f"{page.name} names a path outside"


@pytest.mark.parametrize("page", [README, *PAGES], ids=lambda p: p.name)
def test_the_pages_speak_of_the_project_not_its_history(page: pathlib.Path) -> None:
    text = page.read_text(encoding="utf-8")
    assert not re.search(r"\bissues? *#? *\d", text, flags=re.I), page.name
    assert not re.search(r"\brounds?\b(?![- ](off|trip))", text, flags=re.I), page.name
