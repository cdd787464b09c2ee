"""The one place the sweep calls the runner: a resolved scenario in, an outcome out.

Kept small so that changes in wbc.runner stay out of the sweep; the synthetic oracle of
the tests has the same signature (`Job -> dict`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from pathlib import Path

import wbc


@dataclass(frozen=True)
class Job:
    """One run of a sweep."""

    key: str
    variant: str
    direction_deg: float
    impulse: float
    scenario_json: str
    """The fully resolved ScenarioConfig as JSON."""
    scenario_dir: str
    """Where the scenario's relative paths (robot) are resolved."""


VERSIONED = ("numpy", "numba", "daqp", "proxsuite", "qpsolvers")
"""Libraries whose version is in the code version besides mujoco and pinocchio: each
computes a run's numbers."""


@cache
def code_version() -> str:
    """Hash of the simulation code (wbc without the sweep, tasks, the built-in robot
    files), of the package version and of the versions of the libraries that compute a run:
    a change invalidates cached runs."""
    import mujoco
    import pinocchio

    root = Path(wbc.__file__).resolve().parent
    digest = hashlib.sha256()
    digest.update(f"wbc {wbc.__version__} mujoco {mujoco.__version__}".encode())
    digest.update(f" pinocchio {pinocchio.__version__}".encode())
    for package in VERSIONED:
        try:
            digest.update(f" {package} {metadata.version(package)}".encode())
        except metadata.PackageNotFoundError:
            digest.update(f" {package} absent".encode())
    files = sorted(
        p
        for base in (root, root.parent / "tasks")
        for p in base.rglob("*")
        if p.is_file()
        and p.suffix in {".py", ".xml", ".yaml", ".stl", ".obj"}
        and "sweep" not in p.relative_to(base).parts
        and p.name != "cli.py"
    )
    for path in files:
        digest.update(str(path.relative_to(root.parent)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


NOT_SIMULATED = ("name", "description", "expect")
"""Scenario fields that do not change a run: left out of the cache key."""


def run_key(scenario_json: str, scenario_dir: str, robot: str, tag: str, inputs: str) -> str:
    """Cache key of a run: the resolved scenario (but its name, description and expect),
    where it resolves paths (only for a robot given as a path), the digest of the files it
    reads (`wbc.sweep.inputs`: robot config, model, what the model includes), the code
    version and the evaluator's tag."""
    where = scenario_dir if robot.endswith((".yaml", ".yml")) or "/" in robot else ""
    scenario = {k: v for k, v in json.loads(scenario_json).items() if k not in NOT_SIMULATED}
    payload = json.dumps(
        {"scenario": scenario, "dir": where, "inputs": inputs, "code": tag},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


class InterruptedRunError(RuntimeError):
    """The run was interrupted: its outcome is not stored."""


def simulate(job: Job) -> dict:
    """Run the scenario of `job` (no files written) and reduce it to the sweep's outcome."""
    from wbc.config.scenario import ScenarioConfig
    from wbc.runner.run import run_scenario
    from wbc.runner.summary import finite_or_none

    scenario = ScenarioConfig.model_validate_json(job.scenario_json)
    result = run_scenario(scenario, Path(job.scenario_dir), None)
    summary, error = result.summary, result.summary.error
    if summary.interrupted:
        raise InterruptedRunError(error)
    if result.failure is not None:  # a bug, not an outcome: the sweep stops, as on any
        raise result.failure
    return {
        "recovered": bool(summary.recovered),
        "clean": bool(summary.clean),
        "fallen": bool(summary.fallen),
        "steps": int(summary.steps),
        "error": error,
        **finite_or_none(summary.survival.to_dict()),
    }


simulate.cache_tag = "simulate"  # type: ignore[attr-defined]
