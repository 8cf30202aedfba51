"""Build the API reference: pdoc on ``asymbot`` and ``asymbot_rs`` (the installed packages),
with the pages of ``docs/`` as ``docs.<name>`` next to them (in the module index and the
search), and every mention of a page (```docs/<name>.md```) linked to it.

    python docs/api.py [OUT]        # default target/api; then open OUT/index.html

Warnings are errors (CI builds it so): a docstring pdoc cannot read fails the build.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
import types
import warnings
from pathlib import Path

import pdoc
import pdoc.doc
import pdoc.render

DOCS = Path(__file__).resolve().parent
#: the packages documented; the command line's modules are left out (``asymbot --help`` is theirs)
PACKAGES = ("asymbot", "asymbot_rs")
SKIP = ("asymbot.cli", "asymbot.commands")
_MENTION = re.compile(r"<code>docs/([A-Za-z0-9_-]+)\.md</code>")


def module_names() -> list[str]:
    """Every module of the packages but the command line's, whether listed in ``__all__`` or not."""
    names = []
    for package in PACKAGES:
        names.append(package)
        path = importlib.import_module(package).__path__
        for info in pkgutil.walk_packages(path, f"{package}."):
            if not info.name.startswith(SKIP) and not info.name.split(".")[-1].startswith("_"):
                names.append(info.name)
    return names


def pages() -> dict[str, pdoc.doc.Module]:
    """The pages of docs/ as documentation-only modules ``docs.<name>``."""
    out = {}
    for path in sorted(DOCS.glob("*.md")):
        name = f"docs.{path.stem}"
        module = types.ModuleType(name, path.read_text(encoding="utf-8"))
        out[name] = pdoc.doc.Module(module)
    return out


def link_pages(html: str, depth: int, names: set[str]) -> str:
    """``docs/<name>.md`` mentions linked to their pages, from a page ``depth`` levels down."""

    def link(m: re.Match[str]) -> str:
        if f"docs.{m.group(1)}" not in names:
            return m.group(0)
        return f'<a href="{"../" * depth}docs/{m.group(1)}.html">{m.group(0)}</a>'

    return _MENTION.sub(link, html)


def build(out: Path) -> list[Path]:
    """Write the reference into ``out``; return the files written."""
    pdoc.render.configure(docformat="restructuredtext", footer_text="asymbot API reference", search=True)
    modules = {name: pdoc.doc.Module.from_name(name) for name in module_names()}
    modules |= pages()
    written = []
    for module in modules.values():
        path = out / f"{module.fullname.replace('.', '/')}.html"
        path.parent.mkdir(parents=True, exist_ok=True)
        html = link_pages(pdoc.render.html_module(module, modules), module.fullname.count("."), set(modules))
        path.write_text(html, encoding="utf-8")
        written.append(path)
    index, search = pdoc.render.html_index(modules), pdoc.render.search_index(modules)
    for name, text in (("index.html", index), ("search.js", search)):
        (out / name).write_text(text, encoding="utf-8")
        written.append(out / name)
    return written


def main(argv: list[str]) -> int:
    out = Path(argv[0] if argv else "target/api")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        files = build(out)
    print(f"wrote {len(files)} files to {out}; open {out / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
