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
