"""Glue for `wbc sweep`: load, bound, run, write; returns the envelope and the run."""

from __future__ import annotations

from pathlib import Path

from wbc.runner.outputs import check_writable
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
        OutputError: the output directory cannot be written (checked before any run).
    """
    loaded = load_sweep(path)
    out = out_dir or Path("runs") / "sweeps" / loaded.name
    bounds = bounds_of(loaded)  # also checks the push bodies, before any run
    check_writable(out, "--out" if out_dir is not None else "output directory")
    chosen = make_backend(backend, workers, address)
    result = run_sweep(loaded, chosen, out / "runs.jsonl", runner=runner, progress=progress)
    env = envelope(result, bounds)
    timing = {
        "wall_s": round(result.wall_s, 3),
        "workers": result.workers,
        "backend": result.backend,
        "runs_new": result.runs_new,
        "runs_cached": result.runs_cached,
        "interrupted": result.interrupted,
    }
    write_outputs(env, timing, out)
    return env, result, out
