"""The paper's layers: the wbc core never imports tasks; tasks never imports the top layer."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TOP_LAYER = ("wbc/runner", "wbc/cli.py")


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_core_does_not_import_tasks():
    offenders = []
    for path in (REPO / "wbc").rglob("*.py"):
        relative = path.relative_to(REPO).as_posix()
        if relative.startswith(TOP_LAYER):
            continue
        if any(m == "tasks" or m.startswith("tasks.") for m in imported_modules(path)):
            offenders.append(relative)
    assert offenders == []


def test_tasks_do_not_import_the_runner_or_cli():
    offenders = []
    for path in (REPO / "tasks").rglob("*.py"):
        modules = imported_modules(path)
        if any(m.startswith(("wbc.runner", "wbc.cli", "wbc.plant")) for m in modules):
            offenders.append(path.name)
    assert offenders == []


def test_the_checker_sees_imports():
    """Guard the guard: the top layer does import tasks, and the scan finds it."""
    assert "tasks.controller" in imported_modules(REPO / "wbc/runner/run.py")


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Every module of wbc/ and tasks/ and the modules of the two packages it imports,
    anywhere in its code (a function's import closes a circle too)."""
    paths = [*(REPO / "wbc").rglob("*.py"), *(REPO / "tasks").rglob("*.py")]
    names = {module_name(path) for path in paths}
    graph: dict[str, set[str]] = {}
    for path in paths:
        own = module_name(path)
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                candidates = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                # `from a import b` imports a, and a.b when that is a module.
                candidates = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            else:
                continue
            edges |= {name for name in candidates if name in names and name != own}
        graph[own] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of `graph` (one per strongly connected component of 2 or more
    modules, Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_no_module_imports_itself_in_a_circle():
    """No import circle anywhere in wbc/ and tasks/, function-level imports included."""
    assert cycles(import_graph()) == []


def test_the_cycle_check_finds_a_circle():
    """Guard the guard: a circle of three modules and a package's own import are found."""
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    real = import_graph()
    assert "tasks.tick" in real["tasks.controller"]  # the scan sees real imports
