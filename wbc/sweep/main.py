"""Glue for `wbc sweep`: load, bound, run, write; returns the envelope and the run."""

from __future__ import annotations

import json
from pathlib import Path

from wbc.sweep.adapter import simulate
from wbc.sweep.backends import make_backend
from wbc.sweep.config import load_sweep
from wbc.sweep.driver import Runner, SweepRun, run_sweep
from wbc.sweep.envelope import bounds_of, envelope, write_outputs


def sweep(
    path: Path,
    out_dir: Path | None = None,
    workers: int | None = None,
    backend: str = "local",
    address: str | None = None,
    runner: Runner = simulate,
    progress: bool = True,
) -> tuple[dict, SweepRun, Path]:
    """Run (or resume) the sweep of `path`; write envelope.{json,md,png} and timing.json.

    Raises:
        ConfigError: bad sweep file, base scenario, body, backend or workers.
    """
    loaded = load_sweep(path)
    out = out_dir or Path("runs") / "sweeps" / loaded.name
    bounds = bounds_of(loaded)  # also checks the push bodies, before any run
    chosen = make_backend(backend, workers, address)
    result = run_sweep(loaded, chosen, out / "runs.jsonl", runner=runner, progress=progress)
    env = envelope(result, bounds)
    write_outputs(env, out)
    timing = {
        "wall_s": round(result.wall_s, 3),
        "workers": result.workers,
        "backend": result.backend,
        "runs_new": result.runs_new,
        "runs_cached": result.runs_cached,
        "interrupted": result.interrupted,
    }
    (out / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")
    return env, result, out
