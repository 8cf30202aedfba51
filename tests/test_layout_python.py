"""The layout of python/asymbot, read from the sources with ``ast``: no import circle between
modules (imports inside functions included), no file over 700 lines, no private name imported
across modules, the numpy reference imported by nothing of the package, and the documented
top-level paths (``asymbot.plan`` for ``asymbot.planning.plan``, ...) used by nothing of the
package and each the module of its layer."""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "python"
MAX_LINES = 700


def module_name(path: Path, root: Path = ROOT) -> str:
    """The dotted name of a source file under ``root``; a package's ``__init__`` is the package."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def sources(root: Path = ROOT, package: str = "asymbot") -> dict[str, Path]:
    """Every module of ``package`` under ``root``, by dotted name."""
    return {module_name(p, root): p for p in sorted((root / package).rglob("*.py"))}


def _base(module: str, is_package: bool, level: int) -> str:
    """The package a relative import of ``level`` dots in ``module`` starts from."""
    parts = module.split(".") if is_package else module.split(".")[:-1]
    return ".".join(parts[: len(parts) - (level - 1)])


def imports(tree: ast.AST, module: str, is_package: bool, known: Iterable[str]) -> set[tuple[str, str]]:
    """(imported module, imported name or "") of every import in ``tree``, at any depth (in
    functions too), relative ones resolved: ``from M import a`` is module ``M.a`` when that is
    a module of ``known``, else the name ``a`` of module ``M``."""
    known = set(known)
    found: set[tuple[str, str]] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update((alias.name, "") for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _base(module, is_package, node.level)
                source = f"{base}.{node.module}" if node.module else base
            else:
                source = node.module or ""
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                found.add((sub, "") if sub in known else (source, alias.name))
    return found


def _within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def graph(trees: Mapping[str, tuple[ast.AST, bool]]) -> dict[str, set[str]]:
    """Module → the modules of ``trees`` it imports (``trees``: name → (ast, is a package)).
    Importing ``p.q.m`` runs the ``__init__`` of ``p`` and ``p.q`` too, so these count, but for
    the packages the importer is itself in (they are being initialised already) unless it
    imports a name of theirs (``from . import name``)."""
    edges = {}
    for name, (tree, is_pkg) in trees.items():
        deps = set()
        for module, _ in imports(tree, name, is_pkg, trees):
            parts = module.split(".")
            prefixes = (".".join(parts[:k]) for k in range(1, len(parts) + 1))
            deps.update(m for m in prefixes if m in trees and (m == module or not _within(name, m)))
        deps.discard(name)
        edges[name] = deps
    return edges


def circles(edges: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def _parsed() -> dict[str, tuple[ast.AST, bool]]:
    return {name: (ast.parse(p.read_text(encoding="utf-8")), p.name == "__init__.py") for name, p in sources().items()}


PARSED = _parsed()


def test_the_graph_finds_a_circle_through_a_function_level_import() -> None:
    fake = {
        "pkg": ("", True),
        "pkg.a": ("from .b import f\n", False),
        "pkg.b": ("def g():\n    from .sub import c\n", False),
        "pkg.sub": ("", True),
        "pkg.sub.c": ("from .. import a\n", False),
        "pkg.d": ("import pkg.a\n", False),
    }
    edges = graph({k: (ast.parse(src), is_pkg) for k, (src, is_pkg) in fake.items()})
    assert edges["pkg.sub.c"] == {"pkg.a"} and edges["pkg.d"] == {"pkg.a"}
    assert edges["pkg.b"] == {"pkg.sub", "pkg.sub.c"}  # the package a function-level import enters
    assert circles(edges) == [["pkg.a", "pkg.b", "pkg.sub.c"]]
    del edges["pkg.b"]
    assert circles(edges) == []


def test_the_graph_counts_the_init_of_the_packages_an_import_enters() -> None:
    fake = {
        "pkg": ("", True),
        "pkg.design": ("from .search import run\n", True),
        "pkg.design.metrics": ("from .. import plots\n", False),
        "pkg.design.search": ("from .metrics import label\n", False),
        "pkg.plots": ("def f():\n    from .design.metrics import label\n", False),
        "pkg.design.search2": ("import pkg.plots\n", False),
    }
    edges = graph({k: (ast.parse(src), is_pkg) for k, (src, is_pkg) in fake.items()})
    assert edges["pkg.plots"] == {"pkg.design", "pkg.design.metrics"}
    assert edges["pkg.design.search"] == {"pkg.design.metrics"}
    assert circles(edges) == [["pkg.design", "pkg.design.metrics", "pkg.design.search", "pkg.plots"]]


def test_a_package_init_importing_from_its_own_module_back_is_a_circle() -> None:
    fake = {"pkg": ("from ._x import y\n", True), "pkg._x": ("from . import z\n", False)}
    assert circles(graph({k: (ast.parse(s), p) for k, (s, p) in fake.items()})) == [["pkg", "pkg._x"]]


def test_no_import_circle() -> None:
    assert circles(graph(PARSED)) == []


@pytest.mark.parametrize("name", sorted(sources()))
def test_no_file_over_700_lines(name: str) -> None:
    n = len(sources()[name].read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{sources()[name]} has {n} lines"


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def test_no_private_name_imported_across_modules() -> None:
    """Neither ``from m import _f`` nor a private module ``p._m`` imported from outside ``p``."""
    bad = []
    for name, (tree, is_pkg) in PARSED.items():
        for module, imported in imports(tree, name, is_pkg, PARSED):
            owner, _, last = module.rpartition(".")
            outside = not (name == owner or name.startswith(owner + "."))
            if _private(imported) or (_private(last) and outside and module in PARSED):
                bad.append(f"{name} imports {module} {imported}".strip())
    assert bad == []


def test_the_reference_is_imported_by_nothing_of_the_package() -> None:
    edges = graph(PARSED)
    users = {n for n, deps in edges.items() if not n.startswith("asymbot.reference") and any(
        d == "asymbot.reference" or d.startswith("asymbot.reference.") for d in deps)}
    assert users == set()


def test_the_package_imports_its_modules_where_they_are() -> None:
    """Every ``asymbot.…`` import in the package names a module file (or a name of one): none
    goes through a documented path of ``asymbot/_aliases.py``."""
    bad = []
    for name, (tree, is_pkg) in PARSED.items():
        for module, imported in imports(tree, name, is_pkg, PARSED):
            if module.split(".")[0] == "asymbot" and module not in PARSED:
                bad.append(f"{name} imports {module} {imported}".strip())
    assert bad == []


def test_the_documented_paths_are_their_layer_modules() -> None:
    import importlib

    from asymbot._aliases import MOVED

    assert {"asymbot.plan", "asymbot.paths", "asymbot.trajectories", "asymbot.params"} <= set(MOVED)
    for old, new in MOVED.items():
        assert old not in PARSED and new in PARSED, (old, new)
        assert importlib.import_module(old) is importlib.import_module(new), old


#: The layers, lowest first, as the package docstring lists them: a module imports none of a
#: later layer (the top-level modules, the reference and the applications' own files aside).
LAYERS = ("robot", "motion", "planning", "analysis", "export", "controllers", "identify", "reports", "design",
          "commands")


def test_no_layer_imports_a_later_one() -> None:
    rank = {layer: i for i, layer in enumerate(LAYERS)}
    assert set(rank) == {n.split(".")[1] for n, (_, is_pkg) in PARSED.items() if is_pkg and n.count(".") == 1} - {
        "reference"}

    def layer(name: str) -> str | None:
        parts = name.split(".")
        return parts[1] if len(parts) > 1 and parts[1] in rank else None

    up = sorted(f"{a} -> {d}" for a, deps in graph(PARSED).items() for d in deps
                if layer(a) and layer(d) and rank[layer(d)] > rank[layer(a)])
    assert up == []
