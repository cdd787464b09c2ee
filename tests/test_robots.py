"""Every shipped robot (wbc/robots/*/robot.yaml) stands and takes a small push at its base
without a step, cleanly, with either distribution: no robot name in the test."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wbc.config.robot import BUILTIN_ROBOTS, load_robot
from wbc.config.scenario import DistributionKind, ScenarioConfig
from wbc.model.robot_model import RobotModel
from wbc.runner.run import run_scenario

CHANGE_OF_SPEED = 0.2
"""The push's change of CoM velocity [m/s] (side_push_hip_20Ns's on CB: 20 N s / 93 kg)."""
PUSH_TIME = 0.2


def test_every_robot_directory_is_a_built_in_robot() -> None:
    shipped = sorted(p.parent.name for p in Path(__file__).parents[1].glob("wbc/robots/*/*.yaml"))
    assert sorted(BUILTIN_ROBOTS) == shipped and len(shipped) >= 2


@pytest.mark.parametrize("distribution", list(DistributionKind))
@pytest.mark.parametrize("robot", sorted(BUILTIN_ROBOTS))
def test_stands_and_takes_a_side_push_at_the_base(
    robot: str, distribution: DistributionKind, tmp_path: Path
) -> None:
    config = load_robot(robot)
    mass = RobotModel(config).total_mass
    force = CHANGE_OF_SPEED * mass / PUSH_TIME
    push = {"body": config.base_body, "point": [0.0, 0.0, 0.0], "force": [0.0, -force, 0.0]}
    scenario = ScenarioConfig.model_validate(
        {
            "robot": robot,
            "duration": 3.0,
            "pushes": [{**push, "start": 1.0, "duration": PUSH_TIME}],
            "controller": {"distribution": distribution.value},
        }
    )
    result = run_scenario(scenario, tmp_path, tmp_path / "out")
    summary = result.summary
    assert summary.error is None and summary.recovered and summary.steps == 0
    assert summary.clean, summary.clean_failures
    # Standing before the push: the CoM held to 1 mm.
    before = result.log["t"] < 1.0
    com = result.log["com"][before]
    assert np.max(np.linalg.norm(com - com[0], axis=1)) < 1e-3
    # The push moved the CoM, and the balance brought it back.
    assert 1e-3 < summary.max_com_error_m < 0.05
    assert summary.final_com_error_m < 5e-3
    # The measured GRF carries the weight at the end.
    grf_z = result.log["grf_left"][-1, 2] + result.log["grf_right"][-1, 2]
    assert grf_z == pytest.approx(mass * 9.81, rel=0.02)
