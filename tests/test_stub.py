"""The committed type stub python/lga_cpp/_core.pyi must describe the compiled module it ships with:
every public name and every public method of every class (regenerate with scripts/gen_stubs.sh)."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import lga_cpp
from lga_cpp import _core


def _stub_tree() -> ast.Module:
    path = Path(lga_cpp.__file__).with_name("_core.pyi")
    assert path.is_file(), f"missing type stub {path}"
    return ast.parse(path.read_text())


def _public(names):
    return {n for n in names if not n.startswith("_")}


def test_stub_lists_every_public_name_of_the_module():
    tree = _stub_tree()
    stub_names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            stub_names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stub_names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            stub_names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    module_names = {n for n in _public(dir(_core)) if not inspect.ismodule(getattr(_core, n))}
    missing = sorted(module_names - stub_names)
    assert not missing, f"_core.pyi lacks {missing}: run scripts/gen_stubs.sh"


def test_stub_lists_every_public_method_of_every_class():
    classes = {node.name: node for node in _stub_tree().body if isinstance(node, ast.ClassDef)}
    problems = []
    for name, obj in inspect.getmembers(_core, inspect.isclass):
        if name.startswith("_") or issubclass(obj, BaseException):
            continue
        stub_members = (
            {
                getattr(n, "name", None) or (n.target.id if isinstance(n, ast.AnnAssign) else None)
                for n in classes[name].body
            }
            if name in classes
            else set()
        )
        own = _public(vars(obj))
        lacking = sorted(own - stub_members)
        if lacking:
            problems.append(f"{name}: {lacking}")
    assert not problems, "_core.pyi is stale: " + "; ".join(problems) + " (run scripts/gen_stubs.sh)"
