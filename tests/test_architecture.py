"""Data flows one way: the package's import graph has no cycle and nothing imports the CLI."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "suspension_ctrl"


def _graph():
    graph = {}
    for f in PKG.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(f.read_text())):   # also imports inside functions
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                deps.add(node.module.split(".")[0])
            elif isinstance(node, ast.ImportFrom) and node.level == 1:
                deps.update(a.name for a in node.names)
        graph[f.stem] = deps - {f.stem}
    return graph


def _cycles(graph):
    state, found = {}, []

    def visit(node, path):
        if state.get(node) == "done":
            return
        if state.get(node) == "open":
            found.append(" -> ".join([*path, node]))
            return
        state[node] = "open"
        for dep in sorted(graph.get(node, ())):
            visit(dep, [*path, node])
        state[node] = "done"

    for node in sorted(graph):
        if node != "__init__":
            visit(node, [])
    return found


def test_no_import_cycles():
    assert _cycles(_graph()) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a -> b -> c -> a"]


def test_nothing_below_imports_the_cli():
    users = [m for m, deps in _graph().items() if "cli" in deps and m != "__main__"]
    assert users == []
