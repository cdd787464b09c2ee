"""A run keeps what it computed when it stops early, stops at a physics fault, writes its
outputs atomically, and is deterministic."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import PushConfig, ScenarioConfig
from wbc.errors import ConfigError
from wbc.plant.mujoco_plant import MujocoPlant
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_fall_stops_the_run_and_keeps_the_log(tmp_path: Path):
    scenario = ScenarioConfig.model_validate(
        {
            "name": "knockdown",
            "duration": 6.0,
            "pushes": [
                {"body": "torso", "force": [-1500.0, 0.0, 0.0], "start": 0.5, "duration": 0.3}
            ],
        }
    )
    result = run_scenario(scenario, SCENARIOS, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["fallen"] is True and summary["recovered"] is False
    assert summary["error"].startswith("fell at t = ")
    assert 500 < summary["ticks"] < 6000  # stopped early, after the push
    log = np.load(tmp_path / "log.npz")
    assert log["t"].shape == (summary["ticks"],)
    assert np.all(np.isfinite(log["com"]))
    assert result.log.n == summary["ticks"]


def test_same_scenario_same_log_bit_for_bit(tmp_path: Path):
    scenario = ScenarioConfig.model_validate(
        {
            "name": "twice",
            "duration": 1.0,
            "pushes": [
                {"body": "pelvis", "force": [0.0, 80.0, 0.0], "start": 0.2, "duration": 0.2}
            ],
        }
    )
    run_scenario(scenario, SCENARIOS, tmp_path / "a")
    run_scenario(scenario, SCENARIOS, tmp_path / "b")
    assert (tmp_path / "a" / "log.npz").read_bytes() == (tmp_path / "b" / "log.npz").read_bytes()


def forced_push(body: str, force: float, start: float, duration: float) -> ScenarioConfig:
    """A 1 s scenario with a push the loader refuses (> 1e5 N), forced past it."""
    scenario = ScenarioConfig.model_validate({"name": "forced", "duration": 1.0})
    push = PushConfig.model_construct(
        body=body, point=(0.0, 0.0, 0.0), force=(force, 0.0, 0.0), start=start, duration=duration
    )
    return scenario.model_copy(update={"pushes": (push,)})


@pytest.mark.parametrize(
    ("body", "force", "duration"), [("pelvis", 1e9, 0.2), ("left_foot", 1e9, 0.001)]
)
def test_mujoco_s_automatic_reset_ends_the_run_with_the_log_kept(
    body: str, force: float, duration: float, tmp_path: Path, monkeypatch
):
    """Without the check, these runs restart from MuJoCo's initial state, several times,
    and report recovered: true."""
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    run_scenario(forced_push(body, force, 0.1, duration), SCENARIOS, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["recovered"] is False and summary["fallen"] is False
    assert "MuJoCo reset the simulation" in summary["error"]
    assert "[mjWARN_BADQACC]" in summary["error"]
    log = np.load(tmp_path / "log.npz")
    assert log["t"].shape == (summary["ticks"],) and 100 < summary["ticks"] < 300
    assert np.all(np.diff(log["t"]) > 0.0)  # the log ends at the fault, before the reset


@pytest.mark.filterwarnings("ignore:invalid value encountered in multiply")
def test_a_non_finite_torque_ends_the_run(tmp_path: Path, monkeypatch):
    """Infinite damping makes every commanded torque non-finite (forced past the loader)."""
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    scenario = ScenarioConfig.model_validate({"name": "damped", "duration": 0.5})
    controller = scenario.controller.model_copy(update={"damping": {"legs": math.inf}})
    result = run_scenario(scenario.model_copy(update={"controller": controller}), SCENARIOS, None)
    assert result.summary.recovered is False
    assert "torque command" in result.summary.error and "[mjWARN_BADCTRL]" in result.summary.error
    assert result.summary.ticks == 1


def test_a_nan_push_is_refused_not_dropped():
    with pytest.raises(ConfigError, match="push on torso"):
        run_scenario(forced_push("torso", math.nan, 0.1, 0.2), SCENARIOS, None)


def test_the_clock_going_backwards_ends_the_run(monkeypatch):
    """Time that does not move forward (a reset without a warning) stops the run."""
    step = MujocoPlant.step

    def stalling(self, n_substeps):
        step(self, n_substeps)
        if self.data.time > 0.2005:
            self.data.time -= 0.0015

    monkeypatch.setattr(MujocoPlant, "step", stalling)
    scenario = ScenarioConfig.model_validate({"name": "stall", "duration": 0.5})
    summary = run_scenario(scenario, SCENARIOS, None).summary
    assert summary.recovered is False and summary.ticks == 201
    assert "the simulation clock went from 0.2 s to 0.1995 s" in summary.error


def test_push_ticks_are_reported():
    scenario = ScenarioConfig.model_validate(
        {
            "name": "ticks",
            "duration": 0.4,
            "pushes": [
                {"body": "torso", "force": [30.0, 0.0, 0.0], "start": 0.1, "duration": 0.1},
                {"body": "pelvis", "force": [0.0, 20.0, 0.0], "start": 0.15, "duration": 0.05},
            ],
        }
    )
    assert run_scenario(scenario, SCENARIOS, None).summary.extra["push_ticks"] == [100, 50]


def test_an_interrupted_rewrite_leaves_no_summary_beside_new_files(tmp_path: Path, monkeypatch):
    """A rerun into a complete directory, interrupted while writing plot.png: the old
    summary is gone (the directory is marked incomplete), every file present is whole."""
    import wbc.runner.plot

    first = ScenarioConfig.model_validate({"name": "first", "duration": 0.3})
    second = first.model_copy(update={"name": "second", "duration": 0.2})
    run_scenario(first, SCENARIOS, tmp_path)
    old = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert set(old) == {"summary.json", "log.npz", "timing.npz", "plot.png"}

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(wbc.runner.plot, "plot_run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_scenario(second, SCENARIOS, tmp_path)
    left = {p.name for p in tmp_path.iterdir()}
    assert left == {"log.npz", "timing.npz", "plot.png"}  # no summary, no temporary file
    assert np.load(tmp_path / "log.npz")["t"].shape == (200,)  # the new log, whole
    assert (tmp_path / "plot.png").read_bytes() == old["plot.png"]


def test_a_failed_write_leaves_the_file_as_it_was(tmp_path: Path):
    from wbc.runner.outputs import write_atomic

    target = tmp_path / "f.txt"
    target.write_text("old\n")

    def half_then_fail(path: Path) -> None:
        path.write_text("new, but not all of it")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        write_atomic(target, half_then_fail)
    assert target.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["f.txt"]


@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="names fds through /proc")
def test_a_write_reaches_the_disk_before_its_rename_and_the_rename_after(
    tmp_path: Path, monkeypatch
):
    """The file's bytes are fsynced under their temporary name, before the rename makes
    them the file; then the directory, which holds the rename."""
    import os

    from wbc.runner import outputs

    events: list[str] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        events.append("fsync " + Path(os.readlink(f"/proc/self/fd/{fd}")).name)
        real_fsync(fd)

    def replace(source, target) -> None:
        events.append("rename")
        real_replace(source, target)

    monkeypatch.setattr(outputs.os, "fsync", fsync)
    monkeypatch.setattr(outputs.os, "replace", replace)
    outputs.write_text_atomic(tmp_path / "summary.json", "{}\n")
    temporary = outputs.temporary_name(tmp_path / "summary.json").name
    assert events == [f"fsync {temporary}", "rename", f"fsync {tmp_path.name}"]
    assert (tmp_path / "summary.json").read_text() == "{}\n"
