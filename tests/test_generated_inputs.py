"""Generated bad and extreme inputs (tests/input_cases.py, seed 18): every case ends in
one line naming the file or field and exit 2, or in a run whose `recovered: true` is true.

Through the loader in process for all of them, through the real CLI in a subprocess for a
sample; valid extremes and faults forced past the loader are run in process.
"""

from __future__ import annotations

import math
import os
import random
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from input_cases import (
    BASE,
    SEED,
    Case,
    all_cases,
    inside_values,
    number_fields,
    set_at,
)

from wbc.config.robot import RobotConfig
from wbc.config.scenario import DistributionKind, PushConfig, ScenarioConfig, load_scenario
from wbc.errors import WbcError
from wbc.runner.run import RunResult, make_setup, run_scenario
from wbc.sweep.config import SweepConfig, load_sweep
from wbc.sweep.envelope import bounds_of

REPO = Path(__file__).resolve().parents[1]
BASE_SCENARIO = REPO / "scenarios" / "sweeps" / "paper_stance_base.yaml"
CASES = all_cases(str(BASE_SCENARIO))
KINDS = sorted({case.kind for case in CASES})


def write_case(case: Case, directory: Path) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / case.filename
    path.write_bytes(case.content)
    return path


def load_error(case: Case, directory: Path) -> str | None:
    """The error the loader (and the run's set-up, for the push bodies) gives, or None."""
    path = write_case(case, directory)
    try:
        if case.command == "sweep":
            bounds_of(load_sweep(path))
        else:
            config = load_scenario(path)
            if case.expect and "body" in case.expect:
                make_setup(config, path.parent, DistributionKind.CLOSED_FORM)
    except WbcError as err:
        return str(err)
    return None


def test_the_generator_uses_the_limits_of_the_code():
    import input_cases

    from wbc.config import limits

    for name in ("MAX_TICKS", "MAX_PHYSICS_STEPS", "MIN_PHYSICS_TIMESTEP_S", "MAX_DURATION_S"):
        assert getattr(input_cases, name) == getattr(limits, name), name
    assert input_cases.MAX_PUSH_FORCE_N == limits.MAX_PUSH_FORCE_N
    assert input_cases.tick_count(0.3, 0.001) == limits.tick_count(0.3, 0.001) == 300


def test_every_number_of_the_schemas_has_a_finite_range():
    """Guard of the generator: a number field without both bounds would get no case."""
    for model in (ScenarioConfig, SweepConfig, RobotConfig):
        sample = {"damping": "legs", "effort_limits": "x", "stance_seed": "x"}
        fields = number_fields(model, (), sample)
        assert fields, model
        unbounded = [f.dotted for f in fields if not (math.isfinite(f.low + f.high))]
        assert unbounded == [], model.__name__


@pytest.mark.parametrize("kind", KINDS)
def test_generated_cases_through_the_loader(kind: str, tmp_path: Path):
    cases = [case for case in CASES if case.kind == kind]
    wrong = []
    for n, case in enumerate(cases):
        error = load_error(case, tmp_path / str(n))
        if case.expect is None and error is not None:
            wrong.append(f"{case.name}: refused: {error}")
        elif case.expect is not None and (error is None or case.expect not in error):
            wrong.append(f"{case.name}: expected {case.expect!r}, got {error!r}")
        elif error is not None and "\n" in error:
            wrong.append(f"{case.name}: more than one line: {error!r}")
    assert len(cases) >= 15
    assert wrong == [], f"{len(wrong)} of {len(cases)}:\n" + "\n".join(wrong[:20])


def cli_sample() -> list[Case]:
    """Three invalid cases of each kind, and the valid file with a byte-order mark."""
    rng = random.Random(SEED)
    sample = []
    for kind in KINDS:
        invalid = [case for case in CASES if case.kind == kind and case.expect is not None]
        sample += rng.sample(invalid, 3)
    return [*sample, next(case for case in CASES if case.name == "bom")]


def test_cli_sample_in_a_subprocess(tmp_path: Path):
    """The real `wbc` command: one line `error: ...` on stderr, exit 2, nothing on stdout,
    no output directory; the valid case runs and exits 0."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    wrong = []
    sample = cli_sample()
    for n, case in enumerate(sample):
        path = write_case(case, tmp_path / f"in{n}")
        out = tmp_path / f"out{n}"
        extra = ["--workers", "1"] if case.command == "sweep" else []
        command = [sys.executable, "-m", "wbc.cli", case.command, str(path), "--out", str(out)]
        result = subprocess.run(
            [*command, "--no-progress", *extra],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
            cwd=tmp_path,
        )
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        if "Traceback" in result.stderr + result.stdout:
            wrong.append(f"{case.name}: traceback: {result.stderr[-300:]}")
        elif case.expect is None:
            if result.returncode != 0 or not (out / "summary.json").is_file():
                wrong.append(f"{case.name}: valid input gave {result.returncode}: {lines}")
        elif result.returncode != 2 or len(lines) != 1 or result.stdout.strip():
            wrong.append(f"{case.name}: exit {result.returncode}, {lines} {result.stdout!r}")
        elif not lines[0].startswith("error: ") or case.expect not in lines[0]:
            wrong.append(f"{case.name}: expected {case.expect!r} in {lines[0]!r}")
        elif out.exists():
            wrong.append(f"{case.name}: {out} was created")
    assert len(sample) >= 20
    assert wrong == [], "\n".join(wrong)


def unclean(result: RunResult, scenario: ScenarioConfig) -> str | None:
    """Why the run's log shows physics that diverged or was reset, or a push not applied as
    written (None if it shows none of them), read from the log, not from `error`."""
    log, summary = result.log, result.summary
    t = log["t"]
    if len(t) and (t[0] != 0.0 or np.any(np.diff(t) <= 0.0)):
        return "the clock did not move forward (MuJoCo reset the simulation)"
    for name in ("qpos", "qvel", "tau"):
        if not np.all(np.isfinite(log[name])):
            return f"non-finite {name}"
    applied = summary.extra.get("push_ticks")
    if applied is None:
        return "the pushes' ticks are not reported"
    for n, (push, ticks) in enumerate(zip(scenario.pushes, applied, strict=True)):
        written = int(np.sum((t >= push.start) & (t < push.start + push.duration)))
        if ticks != written:
            return f"pushes[{n}] acted on {ticks} ticks, written for {written}"
    return None


def extreme_scenarios(rng: random.Random) -> list[tuple[str, ScenarioConfig]]:
    """Valid scenarios at the edges of the ranges: each bounded number at a bound or at a
    random value inside (a sample of them)."""
    found = []
    for field in number_fields():
        for value in inside_values(field, rng):
            try:
                config = ScenarioConfig.model_validate(set_at(BASE, field.path, value))
            except ValueError:
                continue  # outside a rule between fields (the loader's suite covers them)
            found.append((f"{field.dotted}={value:g}", config))
    return rng.sample(found, 40)


def forced_scenarios(rng: random.Random) -> list[tuple[str, ScenarioConfig]]:
    """Numbers the loader refuses, forced past it (model_copy does not validate): pushes of
    1e6 to 1e12 N, infinite, NaN or huge damping, huge gains. (A non-finite gain stops at
    the set-up, in the controller's warm-up, with numpy's LinAlgError: not a run.)"""
    base = ScenarioConfig.model_validate({**BASE, "pushes": []})
    bodies = ["torso", "pelvis", "left_foot", "right_shank", "left_thigh"]
    found = []
    for _ in range(12):
        magnitude = 10.0 ** rng.uniform(6.0, 12.0)
        angle = rng.uniform(0.0, 2.0 * math.pi)
        push = PushConfig.model_construct(
            body=rng.choice(bodies),
            point=(0.0, 0.0, 0.0),
            force=(magnitude * math.cos(angle), magnitude * math.sin(angle), 0.0),
            start=round(rng.uniform(0.02, 0.15), 3),
            duration=round(rng.uniform(0.001, 0.1), 3),
        )
        found.append(
            (f"push-{magnitude:.1e}-{push.body}", base.model_copy(update={"pushes": (push,)}))
        )
    controller = base.controller
    for value in (math.inf, 1e12, math.nan):
        damped = controller.model_copy(update={"damping": {"legs": value}})
        found.append((f"damping-{value}", base.model_copy(update={"controller": damped})))
    for value in (1e9, 1e12):
        balance = controller.balance.model_copy(update={"kp_per_mass": (value, value, value)})
        gains = controller.model_copy(update={"balance": balance})
        found.append((f"kp-{value}", base.model_copy(update={"controller": gains})))
    return found


@pytest.mark.filterwarnings("ignore:invalid value encountered in multiply")
def test_runs_report_recovered_only_when_the_physics_was_sound(tmp_path: Path, monkeypatch):
    """0 runs with `recovered: true` whose log shows a divergence, a reset or a push not
    applied as written; every run whose log shows one ends with `error` set."""
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    rng = random.Random(SEED)
    outcomes: Counter = Counter()
    wrong = []
    for group, scenarios in (
        ("extreme", extreme_scenarios(rng)),
        ("forced", forced_scenarios(rng)),
    ):
        for name, scenario in scenarios:
            try:
                result = run_scenario(scenario, REPO / "scenarios", None)
            except WbcError as err:
                outcomes[f"{group}: refused at set-up"] += 1
                if group == "forced":
                    wrong.append(f"{name}: refused ({err}), not run")
                continue
            summary = result.summary
            reason = unclean(result, scenario)
            if summary.recovered and reason:
                wrong.append(f"{name}: recovered: true, but {reason}")
            if reason and summary.error is None:
                wrong.append(f"{name}: no error, but {reason}")
            if summary.error and result.log.n != summary.ticks:
                wrong.append(f"{name}: {result.log.n} rows logged, {summary.ticks} ticks")
            kind = "error" if summary.error else "recovered" if summary.recovered else "done"
            outcomes[f"{group}: {kind}"] += 1
    assert outcomes["forced: error"] >= 14, outcomes
    assert wrong == [], "\n".join(wrong)
