"""A run keeps what it computed when it stops early, and is deterministic."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from wbc.config.scenario import ScenarioConfig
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
