"""numba checks a cached kernel against its own source file only: a kernel that calls a
kernel of another file keeps the callee compiled in, and after that file is edited the
cache would still hold the old callee. Such calls are allowed only from a module that keeps
a digest of its callees' files and drops its cache when one changes (`CALLEE_FILES`,
`wbc.kernel_cache.drop_stale_cache`)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import types
from pathlib import Path

from numba.core.registry import CPUDispatcher

import tasks
import wbc


def modules() -> list[types.ModuleType]:
    found = []
    for package in (wbc, tasks):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if ".sweep" in info.name or info.name.endswith(("video", "plot", "cli")):
                continue  # no kernels there; optional imports
            found.append(importlib.import_module(info.name))
    return found


def names_of(code: types.CodeType) -> set[str]:
    """Global names a function's code (and the code nested in it) refers to."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= names_of(const)
    return names


def cross_file_calls() -> list[tuple[types.ModuleType, str, CPUDispatcher]]:
    calls = []
    for module in modules():
        own = module.__name__
        for name, kernel in vars(module).items():
            if not isinstance(kernel, CPUDispatcher) or kernel.py_func.__module__ != own:
                continue
            namespace = kernel.py_func.__globals__
            for referred in names_of(kernel.py_func.__code__):
                callee = namespace.get(referred)
                if isinstance(callee, CPUDispatcher) and callee.py_func.__module__ != own:
                    calls.append((module, name, callee))
    return calls


def test_kernels_call_other_files_kernels_only_under_a_digest():
    calls = cross_file_calls()
    assert calls, "the scan found no cross-file call at all (the compiled tick makes many)"
    for module, name, callee in calls:
        callee_file = Path(inspect.getfile(callee.py_func)).resolve()
        kept = getattr(module, "CALLEE_FILES", ())
        assert callee_file in kept, (
            f"{module.__name__}.{name} calls {callee.py_func.__module__}."
            f"{callee.py_func.__name__}: keep its file in {module.__name__}.CALLEE_FILES "
            "(and drop the cache when it changes), or call it from Python"
        )


def test_callee_digests_cover_the_callees_own_callees():
    """A kernel compiled into another file's kernel carries its own callees along: the
    caller's digest must cover their files too, or an edit two files down goes unseen."""
    import sys

    for module, name, callee in cross_file_calls():
        kept = set(getattr(module, "CALLEE_FILES", ()))
        callee_module = sys.modules[callee.py_func.__module__]
        missing = set(getattr(callee_module, "CALLEE_FILES", ())) - kept
        assert not missing, (
            f"{module.__name__}.{name} calls {callee_module.__name__}.{callee.py_func.__name__},"
            f" which compiles in {sorted(str(p) for p in missing)}: add them to"
            f" {module.__name__}.CALLEE_FILES"
        )
