"""The code blocks, links and headings of the Markdown pages (README.md, docs/*.md), read as
GitHub renders them: a fence is a line of three or more backticks, with an info string (the
language) when it opens a block and nothing else when it closes one."""

from __future__ import annotations

import dataclasses
import os
import pathlib
import re
import shlex
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))

_FENCE = re.compile(r"^( {0,3})(`{3,})(.*)$")


class FenceError(ValueError):
    """A fence that does not close, or a closing fence with text after it."""


@dataclasses.dataclass(frozen=True)
class Block:
    """One fenced code block: its language (the info string's first word), its text and the
    line of its opening fence (1-based)."""

    lang: str
    code: str
    line: int


def blocks(text: str, name: str = "<text>") -> list[Block]:
    """The fenced code blocks of ``text``, in order. Raises FenceError for a fence left open at
    the end, and for a line inside a block that starts as a fence but carries text after it
    (GitHub reads it as code, so the block runs on: the text after it renders as code)."""
    out: list[Block] = []
    opened: tuple[int, str, str] | None = None  # (line, backticks, lang)
    body: list[str] = []
    for number, line in enumerate(text.splitlines(), start=1):
        m = _FENCE.match(line.lstrip() if opened is None else line.strip())
        if opened is None:
            if m:
                opened, body = (number, m.group(2), m.group(3).strip().split(" ")[0]), []
            continue
        if m and len(m.group(2)) >= len(opened[1]) and not m.group(3).strip():
            out.append(Block(opened[2], "".join(f"{b}\n" for b in body), opened[0]))
            opened = None
        elif m:
            raise FenceError(f"{name} line {number}: a fence with text after it inside the block opened at line "
                             f"{opened[0]}: a closing fence stands alone on its line")
        else:
            body.append(line)
    if opened is not None:
        raise FenceError(f"{name} line {opened[0]}: this fence is never closed")
    return out


def prose(text: str, spans: bool = False) -> str:
    """``text`` without its code blocks, and without its inline code spans (whose brackets are
    no links) unless ``spans``."""
    lines, inside = [], False
    for line in text.splitlines():
        if _FENCE.match(line.strip()):
            inside = not inside
            lines.append("")
        else:
            lines.append("" if inside else line)
    return "\n".join(lines) if spans else re.sub(r"`[^`\n]*`", "", "\n".join(lines))


def links(text: str) -> list[str]:
    """The targets of the Markdown links and images of ``text`` (a link's text may span lines)."""
    return re.findall(r"\]\(([^)\s]*)\)", prose(text))


def anchor(heading: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces as hyphens."""
    text = re.sub(r"`", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(text: str) -> set[str]:
    """The anchors of the headings of ``text`` (a repeated heading gets -1, -2, …)."""
    out: set[str] = set()
    for line in prose(text, spans=True).splitlines():
        m = re.match(r"^#{1,6} +(.*?) *#* *$", line)
        if m:
            a, n = anchor(m.group(1)), 1
            while a in out:
                a, n = f"{anchor(m.group(1))}-{n}", n + 1
            out.add(a)
    return out


def commands(block: Block) -> list[list[str]]:
    """The ``asymbot …`` command lines of a shell block, as argument lists (comments dropped)."""
    return [shlex.split(line, comments=True) for line in block.code.splitlines() if line.startswith("asymbot ")]


def run_commands(found: list[Block], cwd: pathlib.Path) -> int:
    """Run the ``asymbot …`` commands of the shell blocks among ``found`` in ``cwd``, each
    through this interpreter; assert that each succeeds and writes its ``--out``. Returns how
    many ran."""
    argvs = [argv for b in found if b.lang == "sh" for argv in commands(b)]
    env = dict(os.environ, MPLBACKEND="Agg")
    for argv in argvs:
        run = subprocess.run([sys.executable, "-m", "asymbot.cli", *argv[1:]], cwd=cwd, env=env,
                             capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, (argv, run.stdout, run.stderr)
        assert (cwd / argv[argv.index("--out") + 1]).exists(), argv
    return len(argvs)


def run_python(found: list[Block], path: pathlib.Path) -> dict:
    """Execute the Python blocks among ``found`` in order in one scope (tracebacks name the
    page's lines); return the scope."""
    scope: dict = {}
    for block in (b for b in found if b.lang == "python"):
        exec(compile("\n" * block.line + block.code, str(path), "exec"), scope)  # noqa: S102 - our own pages
    return scope
