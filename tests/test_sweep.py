"""Envelope sweep: bisection, bound, resume, determinism across workers, bad input."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app
from wbc.errors import WbcError
from wbc.sweep.adapter import Job
from wbc.sweep.backends import LocalBackend, SerialBackend
from wbc.sweep.bisection import Bisection, expected_runs
from wbc.sweep.config import load_sweep
from wbc.sweep.driver import run_sweep
from wbc.sweep.envelope import bounds_of, edge_distance, envelope, markdown
from wbc.sweep.main import sweep as sweep_main
from wbc.sweep.oracle import SyntheticOracle

REPO = Path(__file__).resolve().parents[1]
SWEEPS = REPO / "scenarios" / "sweeps"

SYNTHETIC = """\
base: {base}
directions: 4
push: {{body: torso, point: [0.0, 0.0, 0.1], start: 1.0, duration: 0.2}}
impulse: {{upper: 100.0, resolution: 2.0}}
variants:
  - {{name: a, stepping: false}}
  - {{name: b, stepping: true, distribution: qp}}
"""


def synthetic_sweep(tmp_path: Path, text: str = SYNTHETIC) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(text.format(base=SWEEPS / "paper_stance_base.yaml"))
    return path


def bisect(oracle, lower: float, upper: float, resolution: float, checks: int = 0) -> Bisection:
    b = Bisection(lower, upper, resolution, checks)
    while (j := b.next_impulse()) is not None:
        b.record(j, oracle(j))
    return b


@pytest.mark.parametrize("threshold", [0.3, 1.0, 17.0, 33.3, 49.99, 50.0, 77.7, 99.0])
def test_bisection_brackets_the_threshold(threshold: float):
    b = bisect(lambda j: j <= threshold, 0.0, 100.0, 2.0)
    assert b.largest_recovered is not None and b.failing is not None
    assert b.largest_recovered <= threshold < b.failing
    assert b.failing - b.largest_recovered <= 2.0
    assert len(b.runs) == expected_runs(0.0, 100.0, 2.0, 0) == 1 + math.ceil(math.log2(50))
    assert b.censored is None and not b.non_monotone


def test_bisection_censored_at_the_bounds():
    up = bisect(lambda j: True, 10.0, 100.0, 2.0)
    assert up.runs == [(100.0, True)] and up.censored == "upper"
    assert up.largest_recovered == 100.0 and up.failing is None
    low = bisect(lambda j: j < 5.0, 10.0, 100.0, 2.0)
    assert low.runs == [(100.0, False), (10.0, False)] and low.censored == "lower"
    assert low.largest_recovered is None and low.failing == 10.0
    mid = bisect(lambda j: j < 40.0, 10.0, 100.0, 5.0)
    assert mid.runs[:2] == [(100.0, False), (10.0, True)]
    assert mid.largest_recovered < 40.0 <= mid.failing


def test_bisection_detects_non_monotone_evidence():
    def oracle(j: float) -> bool:
        return j <= 60.0 and not 20.0 <= j <= 30.0

    plain = bisect(oracle, 0.0, 100.0, 2.0)
    checked = bisect(oracle, 0.0, 100.0, 2.0, checks=4)
    assert plain.runs == checked.runs[: len(plain.runs)]
    assert plain.largest_recovered == checked.largest_recovered  # the bisection's reading
    assert not plain.non_monotone  # 50, 75, 62.5, ... never lands in the hole
    assert checked.non_monotone  # a check below the envelope failed
    assert all(f < r for f, r in checked.non_monotone)


def test_bound_matches_the_reference_figures():
    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    assert edge_distance(np.zeros(2), square, 0.0) == pytest.approx(1.0)
    assert edge_distance(np.zeros(2), square, 45.0) == pytest.approx(math.sqrt(2.0))
    assert edge_distance(np.array([0.5, 0.0]), square, 180.0) == pytest.approx(1.5)
    # Nominal stance (feet side by side): the heel edge is 0.075 m behind the CoM,
    # omega = sqrt(9.81 / 0.85) = 3.40 1/s: about 24 N s (reference README).
    path = SWEEPS / "tiny.yaml"
    sweep = load_sweep(path)
    nominal = sweep.variants["balance-closed-form"].model_copy(update={"stance": None})
    sweep.variants["balance-closed-form"] = nominal
    bound = bounds_of(sweep)["balance-closed-form"]
    assert bound.omega == pytest.approx(3.397, abs=1e-3)
    assert bound.edge_distance(180.0) == pytest.approx(0.075, abs=1e-6)
    assert bound.impulse(180.0) == pytest.approx(23.7, abs=0.1)
    assert bound.edge_distance(90.0) == pytest.approx(0.14, abs=1e-6)


class Interrupting:
    """The oracle, interrupted (Ctrl-C) at its k+1-th call; counts the keys it ran."""

    def __init__(self, oracle: SyntheticOracle, k: int | None) -> None:
        self.oracle, self.k, self.keys = oracle, k, []
        self.cache_tag = oracle.cache_tag

    def __call__(self, job: Job) -> dict:
        if self.k is not None and len(self.keys) >= self.k:
            raise KeyboardInterrupt
        self.keys.append(job.key)
        return self.oracle(job)


def test_resume_after_interrupt_repeats_no_run(tmp_path: Path):
    path = synthetic_sweep(tmp_path)
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0})
    env_full, full, _ = sweep_main(
        path, tmp_path / "full", workers=1, runner=oracle, progress=False
    )
    total = env_full["runs"]
    assert full.runs_new == total == 2 * 4 * expected_runs(0.0, 100.0, 2.0, 0)

    first = Interrupting(oracle, k=11)
    env_part, part, out = sweep_main(
        path, tmp_path / "resume", workers=1, runner=first, progress=False
    )
    assert part.interrupted and not env_part["complete"]
    assert len((out / "runs.jsonl").read_text().splitlines()) == 11
    second = Interrupting(oracle, k=None)
    env_again, again, _ = sweep_main(path, out, workers=1, runner=second, progress=False)
    assert again.runs_cached == 11 and again.runs_new == total - 11
    assert not set(first.keys) & set(second.keys)
    assert env_again == env_full
    keys = [json.loads(line)["key"] for line in (out / "runs.jsonl").read_text().splitlines()]
    assert len(keys) == len(set(keys)) == total
    third = Interrupting(oracle, k=0)  # everything cached: no run at all
    env_third, _, _ = sweep_main(path, out, workers=1, runner=third, progress=False)
    assert env_third == env_full and not third.keys


def test_ctrl_c_that_a_library_raises_as_its_own_error_still_interrupts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    """Ctrl-C during pydantic-core's serializer of a probe's scenario reaches the driver as
    a PydanticSerializationError ("KeyboardInterrupt: "), seen once in
    test_ctrl_c_keeps_finished_runs_and_resumes: the sweep still ends as interrupted,
    with the runs before it kept, and no traceback."""
    from wbc.sweep.config import Sweep

    sweep = load_sweep(synthetic_sweep(tmp_path))
    resolved = Sweep.scenario
    probes: list[float] = []

    def scenario(self, variant: str, direction_deg: float, impulse: float):
        probes.append(impulse)
        if len(probes) == 12:  # after 8 first probes and 4 runs: a Ctrl-C in the call
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5.0)  # the handler runs here
            except KeyboardInterrupt:
                raise ValueError("Error serializing to JSON: KeyboardInterrupt: ") from None
        return resolved(self, variant, direction_deg, impulse)

    monkeypatch.setattr(Sweep, "scenario", scenario)
    cache = tmp_path / "runs.jsonl"
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0})
    result = run_sweep(sweep, SerialBackend(), cache, oracle, progress=False)
    assert result.interrupted
    assert len(cache.read_text().splitlines()) == result.runs_new == 4
    # The same error with no Ctrl-C behind it is an error: it propagates.
    probes.clear()

    def failing(self, variant: str, direction_deg: float, impulse: float):
        raise ValueError("not an interrupt")

    monkeypatch.setattr(Sweep, "scenario", failing)
    with pytest.raises(ValueError, match="not an interrupt"):
        run_sweep(sweep, SerialBackend(), None, oracle, progress=False)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_renamed_variant_reuses_its_runs(tmp_path: Path):
    oracle = SyntheticOracle()
    _, first, out = sweep_main(
        synthetic_sweep(tmp_path), tmp_path / "o", workers=1, runner=oracle, progress=False
    )
    renamed = synthetic_sweep(tmp_path, SYNTHETIC.replace("name: a,", "name: alpha,"))
    env2, again, _ = sweep_main(renamed, out, workers=1, runner=oracle, progress=False)
    assert again.runs_new == 0 and again.runs_cached == first.runs_new
    assert [v["name"] for v in env2["variants"]] == ["alpha", "b"]


def test_torn_last_line_is_ignored(tmp_path: Path):
    path = synthetic_sweep(tmp_path)
    oracle = SyntheticOracle()
    env, _, out = sweep_main(path, tmp_path / "o", workers=1, runner=oracle, progress=False)
    lines = (out / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:20])
    env2, rerun, _ = sweep_main(path, out, workers=1, runner=oracle, progress=False)
    assert rerun.runs_new == 1 and env2 == env


def test_envelope_does_not_depend_on_workers(tmp_path: Path):
    path = synthetic_sweep(tmp_path)
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0})
    sweep = load_sweep(path)
    bounds = bounds_of(sweep)
    serial = envelope(run_sweep(sweep, SerialBackend(), None, oracle, progress=False), bounds)
    pooled = envelope(run_sweep(sweep, LocalBackend(2), None, oracle, progress=False), bounds)
    assert json.dumps(serial) == json.dumps(pooled)
    for v in serial["variants"]:
        for row in v["directions"]:
            threshold = oracle.threshold(v["name"], row["direction_deg"])
            assert row["largest_recovered_Ns"] <= threshold < row["first_failing_Ns"]
            assert row["delta_v_mps"] == pytest.approx(row["largest_recovered_Ns"] / 93.0, 1e-3)
            assert row["ratio_to_bound"] == pytest.approx(
                row["largest_recovered_Ns"] / row["bound_Ns"]
            )


def test_criterion_clean_bisects_on_the_clean_verdict(tmp_path: Path):
    """criterion: clean counts a run only when it is `clean`: here the runs above 60 % of
    the recovered threshold are recovered but not clean."""
    text = SYNTHETIC.replace("variants:", "criterion: clean\nvariants:")
    sweep = load_sweep(synthetic_sweep(tmp_path, text))
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0}, clean_share=0.6)
    env = envelope(
        run_sweep(sweep, SerialBackend(), None, oracle, progress=False), bounds_of(sweep)
    )
    assert env["criterion"] == "clean"
    for v in env["variants"]:
        for row in v["directions"]:
            clean_threshold = 0.6 * oracle.threshold(v["name"], row["direction_deg"])
            assert row["largest_recovered_Ns"] <= clean_threshold < row["first_failing_Ns"]
            failing = [run for run in row["runs"] if run["impulse_Ns"] == row["first_failing_Ns"]]
            assert failing and not failing[0]["clean"]
            if failing[0]["recovered"]:  # what it broke, in envelope.json and .md
                assert row["first_failing_clean_failures"] == ["foot_slide"]
            else:
                assert row["first_failing_clean_failures"] is None
    table = markdown(env)
    broke = [row for v in env["variants"] for row in v["directions"]]
    assert table.count(" S / ") == sum(
        row["first_failing_clean_failures"] is not None for row in broke
    )
    assert " S / " in table


def test_ray_backend_agrees_with_local(tmp_path: Path):
    ray = pytest.importorskip("ray")
    small = SYNTHETIC.replace("directions: 4", "directions: 3").replace(
        "resolution: 2.0", "resolution: 10.0"
    )
    path = synthetic_sweep(tmp_path, small)
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0})
    local, _, out_local = sweep_main(
        path, tmp_path / "local", workers=2, runner=oracle, progress=False
    )
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote, result, out_ray = sweep_main(
            path, tmp_path / "ray", backend="ray", runner=oracle, progress=False
        )
    finally:
        ray.shutdown()
    assert result.backend == "ray" and result.workers == 2
    assert (out_local / "envelope.json").read_bytes() == (out_ray / "envelope.json").read_bytes()
    assert remote == local


def test_ray_backend_agrees_with_local_on_real_runs(tmp_path: Path):
    """The tiny shipped sweep, real simulations: Ray workers give the local pool's bytes."""
    ray = pytest.importorskip("ray")
    path = SWEEPS / "tiny.yaml"
    local, _, out_local = sweep_main(path, tmp_path / "local", workers=2, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote, result, out_ray = sweep_main(path, tmp_path / "ray", backend="ray", progress=False)
    finally:
        ray.shutdown()
    assert result.backend == "ray" and result.runs_new == len(
        (out_local / "runs.jsonl").read_text().splitlines()
    )
    assert (out_local / "envelope.json").read_bytes() == (out_ray / "envelope.json").read_bytes()
    assert remote == local


def test_cli_tiny_real_sweep(tmp_path: Path):
    out = tmp_path / "tiny"
    result = CliRunner().invoke(
        app,
        ["sweep", str(SWEEPS / "tiny.yaml"), "--out", str(out), "--workers", "2", "--no-progress"],
    )
    assert result.exit_code == 0, result.output
    env = json.loads((out / "envelope.json").read_text())
    assert {p.name for p in out.iterdir()} >= {
        "envelope.json",
        "envelope.md",
        "envelope.png",
        "runs.jsonl",
        "timing.json",
    }
    rows = env["variants"][0]["directions"]
    assert [row["direction_deg"] for row in rows] == [0.0, 90.0]
    for row in rows:
        assert row["runs"][0]["impulse_Ns"] == 40.0
        assert row["largest_recovered_Ns"] is not None
    again = CliRunner().invoke(
        app, ["sweep", str(SWEEPS / "tiny.yaml"), "--out", str(out), "--no-progress"]
    )
    assert again.exit_code == 0 and "0 new" in again.output
    assert json.loads((out / "envelope.json").read_text()) == env
    serial = tmp_path / "serial"  # real runs in process: the same bytes
    once = CliRunner().invoke(
        app,
        [
            "sweep",
            str(SWEEPS / "tiny.yaml"),
            "--out",
            str(serial),
            "--workers",
            "1",
            "--no-progress",
        ],
    )
    assert once.exit_code == 0 and "4 new" in once.output, once.output
    assert (serial / "envelope.json").read_bytes() == (out / "envelope.json").read_bytes()


def test_ctrl_c_keeps_finished_runs_and_resumes(tmp_path: Path):
    """Ctrl-C at a terminal (SIGINT to the whole process group) during a pooled sweep."""
    text = (SWEEPS / "tiny.yaml").read_text().replace("directions: [0.0, 90.0]", "directions: 8")
    path = tmp_path / "eight.yaml"
    path.write_text(text.replace("base: ", f"base: {SWEEPS}/"))
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "wbc.cli", "sweep", str(path), "--out", str(out)]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2", "--no-progress"],
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    cache = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while not (cache.is_file() and cache.read_text().strip()) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    kept = len(cache.read_text().splitlines())
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert 1 <= kept < 16
    env = json.loads((out / "envelope.json").read_text())
    assert not env["complete"]
    again = subprocess.run(
        [*cmd, "--workers", "2", "--no-progress"], capture_output=True, text=True, timeout=120
    )
    assert again.returncode == 0, again.stderr
    assert f"({16 - kept} new, {kept} cached)" in again.stdout
    assert json.loads((out / "envelope.json").read_text())["complete"]


def test_shipped_sweeps_load():
    for path in [*sorted(SWEEPS.glob("envelope_*.yaml")), SWEEPS / "tiny.yaml"]:
        sweep = load_sweep(path)
        assert sweep.config.variants
    paper = load_sweep(SWEEPS / "envelope_paper_stance.yaml")
    assert len(paper.config.direction_angles()) == 16
    kinds = {
        (s.controller.stepping.enabled, s.controller.distribution.value)
        for s in paper.variants.values()
    }
    assert kinds == {(False, "closed-form"), (False, "qp"), (True, "closed-form"), (True, "qp")}


def test_push_body_defaults_to_the_robots_torso(tmp_path: Path):
    """No body named: the push acts on the robot.yaml's torso_body, not on a fixed name."""
    text = SYNTHETIC.replace("body: torso, ", "").replace(
        "  - {{name: b,", "  - {{name: c, body: pelvis}}\n  - {{name: b,"
    )
    sweep = load_sweep(synthetic_sweep(tmp_path, text))
    assert sweep.config.push.body is None
    assert sweep.push_body("a") == ("torso", (0.0, 0.0, 0.1))
    assert sweep.push_body("c")[0] == "pelvis"
    assert sweep.scenario("a", 90.0, 10.0).pushes[0].body == "torso"


BASE = "base: {base}\n"
OK_IMPULSE = "impulse: {{upper: 50.0}}\n"
OK_VARIANTS = "variants:\n  - {{name: a}}\n"
BAD = {
    "unknown_key": (BASE + OK_IMPULSE + OK_VARIANTS + "colour: red\n", "colour: unknown key"),
    "missing_upper": (BASE + "impulse: {{resolution: 2.0}}\n" + OK_VARIANTS, "impulse.upper"),
    "bounds_ordered": (
        BASE + "impulse: {{lower: 60.0, upper: 50.0}}\n" + OK_VARIANTS,
        "lower must be below upper",
    ),
    "negative_resolution": (
        BASE + "impulse: {{upper: 50.0, resolution: -1}}\n" + OK_VARIANTS,
        "impulse.resolution",
    ),
    "no_variants": (BASE + OK_IMPULSE + "variants: []\n", "variants"),
    "duplicate_variant": (
        BASE + OK_IMPULSE + "variants:\n  - {{name: a}}\n  - {{name: a}}\n",
        "variant names must be unique",
    ),
    "bad_distribution": (
        BASE + OK_IMPULSE + "variants:\n  - {{name: a, distribution: magic}}\n",
        "variants.0.distribution",
    ),
    "unknown_variant_key": (
        BASE + OK_IMPULSE + "variants:\n  - {{name: a, steping: true}}\n",
        "variants.0.steping: unknown key",
    ),
    "bad_override": (
        BASE
        + OK_IMPULSE
        + "variants:\n  - name: a\n    overrides:\n"
        + "      {{controller: {{balance: {{kp_per_mass: 3}}}}}}\n",
        "variants.0.overrides.controller.balance.kp_per_mass",
    ),
    "unknown_override": (
        BASE + OK_IMPULSE + "variants:\n  - name: a\n    overrides: {{floor: {{ice: 1}}}}\n",
        "variants.0.overrides.floor.ice: unknown key",
    ),
    "duration_without_force": (
        BASE + "push: {{vary: duration}}\n" + OK_IMPULSE + OK_VARIANTS,
        "force is required",
    ),
    "bad_directions": (BASE + "directions: 0\n" + OK_IMPULSE + OK_VARIANTS, "directions"),
    "missing_base": ("base: nowhere.yaml\n" + OK_IMPULSE + OK_VARIANTS, "base:"),
    "unknown_body": (
        BASE + "push: {{body: nose}}\n" + OK_IMPULSE + OK_VARIANTS,
        "push.body: 'nose' is not a body",
    ),
    "push_after_run": (
        BASE + "duration: 0.5\npush: {{start: 0.4}}\n" + OK_IMPULSE + OK_VARIANTS,
        "push: ends at",
    ),
    "not_a_mapping": ("- 1\n", "top level must be a mapping"),
    "nan_direction": (
        BASE + "directions: [0.0, .nan]\n" + OK_IMPULSE + OK_VARIANTS,
        "directions.1: Input should be a finite number",
    ),
    "nan_point": (
        BASE + "push: {{point: [0.0, .nan, 0.1]}}\n" + OK_IMPULSE + OK_VARIANTS,
        "push.point.1: Input should be a finite number",
    ),
    "infinite_upper": (
        BASE + "impulse: {{upper: .inf}}\n" + OK_VARIANTS,
        "impulse.upper: Input should be a finite number",
    ),
    "force_beyond_the_limit": (
        BASE + "impulse: {{upper: 2.5e4}}\n" + OK_VARIANTS,
        "impulse.upper: 25000 N s in push.duration 0.2 s is a force of 125000 N",
    ),
    "resolution_below_the_rounding": (
        BASE + "impulse: {{upper: 50.0, resolution: 1.0e-9}}\n" + OK_VARIANTS,
        "impulse.resolution: Value error, 1e-09 N s is below the floor of 1e-08 N s",
    ),
    "push_on_the_world": (
        BASE + "push: {{body: world}}\n" + OK_IMPULSE + OK_VARIANTS,
        "push.body: 'world' is not a body",
    ),
    "duplicate_key": (
        BASE + OK_IMPULSE + OK_VARIANTS + "directions: 4\ndirections: 8\n",
        "duplicate key",
    ),
    "name_leaves_the_root": ("name: ../x\n" + BASE + OK_IMPULSE + OK_VARIANTS, "name: "),
    "probe_shorter_than_a_tick": (
        BASE
        + "push: {{vary: duration, force: 5000.0}}\nimpulse: {{upper: 50.0, resolution: 0.01}}\n"
        + OK_VARIANTS,
        "push.force: at 5000 N the smallest impulse the bisection can probe (0.005 N s) lasts",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_sweep_gives_one_line_and_exit_2(case: str, tmp_path: Path):
    text, expected = BAD[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(text.format(base=SWEEPS / "paper_stance_base.yaml"))
    result = CliRunner().invoke(
        app, ["sweep", str(path), "--out", str(tmp_path / "o"), "--no-progress"]
    )
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    assert expected in lines[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("args", "expected"),
    [(["--workers", "0"], "--workers"), (["--backend", "slurm"], "--backend")],
)
def test_bad_options_exit_2(args: list[str], expected: str, tmp_path: Path):
    result = CliRunner().invoke(
        app, ["sweep", str(SWEEPS / "tiny.yaml"), "--out", str(tmp_path / "o"), *args]
    )
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert expected in result.output


@pytest.mark.parametrize("resolution", [1e-9, 1e-12, 1e-15, 1e-30])
def test_bisection_ends_even_below_the_rounding_of_its_probes(resolution: float):
    """A midpoint that rounds onto a bound ends the bisection (it used to repeat forever)."""
    b = Bisection(0.0, 100.0, resolution)
    for _ in range(200):
        j = b.next_impulse()
        if j is None:
            break
        b.record(j, j <= 33.3)
    assert b.done
    assert b.failing - b.largest_recovered <= 2e-9


def test_bisection_probes_stay_above_the_smallest_probe():
    from wbc.sweep.bisection import smallest_probe

    for lower, resolution, checks in [(0.0, 2.0, 0), (0.0, 0.5, 3), (5.0, 20.0, 2)]:
        least = smallest_probe(lower, 100.0, resolution, checks)
        for threshold in (0.01, 0.3, 7.0, 55.5):
            b = bisect(lambda j, t=threshold: j <= t, lower, 100.0, resolution, checks)
            assert min(j for j, _ in b.runs) >= least


def copy_robot(directory: Path) -> Path:
    """The built-in robot copied to `directory`, its model loading a mesh file."""
    from wbc.config.robot import resolve_robot_path

    source = resolve_robot_path("cb").parent
    directory.mkdir()
    (directory / "robot.yaml").write_text((source / "robot.yaml").read_text())
    (directory / "part.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n")
    asset = '<asset><mesh name="part" file="part.obj"/></asset>\n  <option '
    (directory / "cb.xml").write_text((source / "cb.xml").read_text().replace("<option ", asset, 1))
    return directory / "robot.yaml"


def test_cache_key_covers_every_file_the_run_reads(tmp_path: Path):
    """Editing an external robot's config, its model or a mesh the model loads reruns."""
    robot = copy_robot(tmp_path / "robot")
    base = tmp_path / "base.yaml"
    base.write_text((SWEEPS / "paper_stance_base.yaml").read_text() + f"robot: {robot}\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(SYNTHETIC.format(base=base).replace("directions: 4", "directions: 2"))
    oracle = SyntheticOracle(base={"a": 20.0, "b": 50.0})
    _, first, out = sweep_main(path, tmp_path / "o", workers=1, runner=oracle, progress=False)
    assert first.runs_new > 0 and first.runs_cached == 0
    _, again, _ = sweep_main(path, out, workers=1, runner=oracle, progress=False)
    assert again.runs_new == 0 and again.runs_cached == first.runs_new
    edits = [
        ("part.obj", lambda text: text.replace("v 0 0 1", "v 0 0 2")),
        ("cb.xml", lambda text: text.replace("<!--", "<!-- edited", 1)),
        ("robot.yaml", lambda text: text + "# edited\n"),
    ]
    for name, edit in edits:
        file = robot.parent / name
        file.write_text(edit(file.read_text()))
        _, rerun, _ = sweep_main(path, out, workers=1, runner=oracle, progress=False)
        assert rerun.runs_cached == 0 and rerun.runs_new == first.runs_new, name


def test_model_files_follow_includes_and_asset_directories(tmp_path: Path):
    from wbc.sweep.inputs import model_files

    (tmp_path / "meshes").mkdir()
    (tmp_path / "main.xml").write_text(
        '<mujoco><compiler meshdir="meshes" texturedir="tex"/><include file="more.xml"/>'
        '<asset><mesh file="a.stl"/><texture name="t" type="cube" fileup="up.png"/>'
        "</asset></mujoco>"
    )
    (tmp_path / "more.xml").write_text('<mujoco><asset><hfield file="h.png"/></asset></mujoco>')
    names = [p.relative_to(tmp_path).as_posix() for p in model_files(tmp_path / "main.xml")]
    assert names == ["main.xml", "more.xml", "meshes/a.stl", "tex/up.png", "tex/h.png"]


def test_code_version_covers_the_package_version(monkeypatch: pytest.MonkeyPatch):
    import wbc
    from wbc.sweep.adapter import code_version

    before = code_version()
    code_version.cache_clear()
    monkeypatch.setattr(wbc, "__version__", "99.0")
    try:
        assert code_version() != before
    finally:
        code_version.cache_clear()


def test_bad_out_is_reported_before_any_run(tmp_path: Path):
    (tmp_path / "a_file").write_text("")
    calls = []

    def runner(job):
        calls.append(job)
        return {"recovered": True, "fallen": False, "steps": 0, "error": None}

    runner.cache_tag = "counting"
    with pytest.raises(WbcError, match=r"--out .*a_file: is not a directory"):
        sweep_main(synthetic_sweep(tmp_path), tmp_path / "a_file", workers=1, runner=runner)
    assert calls == []
