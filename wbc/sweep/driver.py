"""Run a sweep: one bisection per (variant, direction), runs cached in DIR/runs.jsonl.

Each bisection has at most one run in flight; a finished run is appended to the cache at
once, so an interrupted sweep resumes where it stopped, and the next probe of a bisection
depends only on that bisection's earlier outcomes (deterministic for any backend).
"""

from __future__ import annotations

import json
import signal
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from wbc.sweep.adapter import InterruptedRunError, Job, code_version, run_key, simulate
from wbc.sweep.bisection import Bisection, expected_runs
from wbc.sweep.config import Sweep
from wbc.sweep.inputs import files_digest, robot_files

Runner = Callable[[Job], dict]


class RunCache:
    """One JSON line per finished run; a torn last line (interrupt) is ignored."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.records: dict[str, dict] = {}
        if path is not None and path.is_file():
            for line in path.read_text().splitlines():
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(record, dict) and "key" in record and "recovered" in record:
                    self.records[record["key"]] = record
        if path is not None and path.is_file():
            text = path.read_text()
            if text and not text.endswith("\n"):
                with path.open("a") as f:
                    f.write("\n")

    def get(self, key: str) -> dict | None:
        return self.records.get(key)

    def add(self, record: dict) -> None:
        self.records[record["key"]] = record
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a") as f:
                f.write(json.dumps(record, sort_keys=True) + "\n")
                f.flush()


@dataclass
class SweepRun:
    """What a sweep produced: the bisections, and how the runs were obtained."""

    sweep: Sweep
    bisections: dict[tuple[str, float], Bisection]
    records: dict[tuple[str, float], list[dict]]
    runs_new: int
    runs_cached: int
    wall_s: float
    workers: int
    backend: str
    interrupted: bool


@contextmanager
def noting_interrupts() -> Iterator[list[bool]]:
    """SIGINT raises KeyboardInterrupt, as Python's own handler does, and is noted (the
    flag yielded turns True).

    A library may turn the KeyboardInterrupt into an error of its own: Ctrl-C during
    pydantic-core's serializer (`model_dump_json`, each probe's key) reaches the caller
    as a PydanticSerializationError ("KeyboardInterrupt: "). With the note, the sweep
    still ends as an interrupt, its finished runs kept. Where SIGINT is not Python's
    default (ignored, another handler, not the main thread) nothing is installed.
    """
    noted = [False]

    def handler(signum: int, frame: object) -> None:
        noted[0] = True
        raise KeyboardInterrupt

    try:
        installed = signal.getsignal(signal.SIGINT) is signal.default_int_handler
        if installed:
            signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread
        installed = False
    try:
        yield noted
    finally:
        if installed:
            signal.signal(signal.SIGINT, signal.default_int_handler)


def evaluate(args: tuple[Runner, Job]) -> tuple[str, dict, float]:
    """Worker entry point: (runner, job) -> (key, outcome, wall time [s])."""
    runner, job = args
    start = time.perf_counter()
    outcome = runner(job)
    return job.key, outcome, time.perf_counter() - start


def run_sweep(
    sweep: Sweep,
    backend,
    cache_path: Path | None,
    runner: Runner = simulate,
    progress: bool = True,
) -> SweepRun:
    """Bisect every (variant, direction); KeyboardInterrupt stops it with the runs kept."""
    impulse = sweep.config.impulse
    tag = code_version() if runner is simulate else str(runner.cache_tag)  # type: ignore[attr-defined]
    directions = sweep.config.direction_angles()
    cells = [(v.name, d) for v in sweep.config.variants for d in directions]
    bisections = {
        c: Bisection(impulse.lower, impulse.upper, impulse.resolution, impulse.monotonicity_checks)
        for c in cells
    }
    records: dict[tuple[str, float], list[dict]] = {c: [] for c in cells}
    criterion = sweep.config.criterion

    def success(outcome: dict) -> bool:
        if criterion == "upright":
            return not outcome["fallen"]
        return bool(outcome["clean" if criterion == "clean" else "recovered"])

    cache = RunCache(cache_path)
    per_cell = expected_runs(
        impulse.lower, impulse.upper, impulse.resolution, impulse.monotonicity_checks
    )
    bar = tqdm(
        total=per_cell * len(cells),
        disable=not progress,
        unit="run",
        desc=sweep.name,
        dynamic_ncols=True,
    )
    in_flight: dict[object, tuple[tuple[str, float], Job]] = {}
    new = cached = 0
    start = time.perf_counter()
    interrupted = False

    where = str(sweep.scenario_dir.resolve())
    # The files each robot's runs read, hashed once per sweep (wbc.sweep.inputs).
    inputs = {
        robot: files_digest(robot_files(robot, sweep.scenario_dir))
        for robot in {scenario.robot for scenario in sweep.variants.values()}
    }

    def job_of(cell: tuple[str, float], j: float) -> Job:
        scenario = sweep.scenario(cell[0], cell[1], j)
        text = scenario.model_dump_json()
        key = run_key(text, where, scenario.robot, tag, inputs[scenario.robot])
        return Job(key, cell[0], cell[1], j, text, where)

    def finish(cell: tuple[str, float], job: Job, outcome: dict) -> None:
        bisection = bisections[cell]
        bisection.record(job.impulse, success(outcome))
        records[cell].append(outcome)
        bar.update(1)
        if bisection.done:
            bar.total -= per_cell - len(bisection.runs)  # ended early at a bound
            bar.refresh()

    def advance(cell: tuple[str, float]) -> None:
        """Feed cached runs to the bisection; submit its first uncached probe."""
        nonlocal cached
        bisection = bisections[cell]
        while (j := bisection.next_impulse()) is not None:
            job = job_of(cell, j)
            record = cache.get(job.key)
            if record is None:
                in_flight[backend.submit(evaluate, (runner, job))] = (cell, job)
                return
            cached += 1
            finish(cell, job, record)

    with noting_interrupts() as sigint:
        try:
            for cell in cells:
                advance(cell)
            while in_flight:
                for handle in backend.wait(list(in_flight)):
                    cell, job = in_flight.pop(handle)
                    key, outcome, wall = backend.result(handle)
                    record = {
                        "key": key,
                        "variant": job.variant,
                        "direction_deg": job.direction_deg,
                        "impulse_Ns": job.impulse,
                        **outcome,
                        "wall_s": round(wall, 3),
                    }
                    cache.add(record)
                    new += 1
                    finish(cell, job, record)
                    advance(cell)
            backend.close()
        except (KeyboardInterrupt, InterruptedRunError):
            interrupted = True
            backend.close(cancel=True)
        except BaseException:
            backend.close(cancel=True)
            if not sigint[0]:
                raise
            interrupted = True  # a Ctrl-C that a library raised as its own error
        finally:
            bar.close()
    return SweepRun(
        sweep=sweep,
        bisections=bisections,
        records=records,
        runs_new=new,
        runs_cached=cached,
        wall_s=time.perf_counter() - start,
        workers=backend.workers,
        backend=backend.name,
        interrupted=interrupted,
    )
