"""The package's import graph: the library (everything outside ``lga_cpp.experiments`` and the CLI)
imports no driver, and no two modules import each other, directly or through others. Imports
inside functions count: they are still dependencies."""

from __future__ import annotations

import ast
from pathlib import Path

import lga_cpp

PACKAGE = Path(lga_cpp.__file__).parent
DRIVERS = ("lga_cpp.experiments", "lga_cpp.cli", "lga_cpp.__main__")


def _module_name(path: Path) -> str:
    parts = ["lga_cpp", *path.relative_to(PACKAGE).with_suffix("").parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    if level == 0:
        return target or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def import_graph() -> dict[str, set[str]]:
    """module -> the lga_cpp modules it imports (``from X import name`` counts X, and X.name when
    that is a module of the package)."""
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        is_package = path.name == "__init__.py"
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(name, is_package, node.level, node.module)
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            else:
                continue
            deps.update(t for t in targets if t in files and t != name)
        graph[name] = deps
    return graph


def _is_driver(module: str) -> bool:
    return any(module == d or module.startswith(d + ".") for d in DRIVERS)


def test_the_library_imports_no_driver():
    graph = import_graph()
    assert "lga_cpp.experiments.reaching" in graph and "lga_cpp.reaching.figures" in graph
    offending = sorted(
        f"{m} imports {d}" for m, deps in graph.items() if not _is_driver(m) for d in deps if _is_driver(d)
    )
    assert not offending, offending


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def _without_parent_packages(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    # Importing lga_cpp.x.y runs lga_cpp/__init__ and lga_cpp/x/__init__ first; an edge from a
    # package's own submodule back to the package (``from .. import _core``) is that order, not a
    # cycle of the code.
    return {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in graph.items()}


def test_no_import_cycle():
    graph = _without_parent_packages(import_graph())
    assert _cycles(graph) == []


def test_the_cycle_check_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []
