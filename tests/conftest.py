"""Shared fixtures: the CB robot, its controller model and its nominal stance; one run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wbc.config.robot import RobotConfig, load_robot
from wbc.config.scenario import DistributionKind, ScenarioConfig, load_scenario
from wbc.model.robot_model import RobotModel
from wbc.model.stance import solve_stance
from wbc.runner.log import RunLog
from wbc.runner.run import run_scenario

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"


@pytest.fixture(scope="session")
def robot_config() -> RobotConfig:
    return load_robot("cb")


@pytest.fixture(scope="session")
def robot(robot_config: RobotConfig) -> RobotModel:
    return RobotModel(robot_config)


@pytest.fixture(scope="session")
def stance_q(robot: RobotModel, robot_config: RobotConfig) -> np.ndarray:
    return solve_stance(robot, robot_config.nominal_stance)


@pytest.fixture(scope="session")
def side_push_hip_qp() -> tuple[ScenarioConfig, RunLog]:
    """side_push_hip_20Ns with the QP (the centroidal moment on): the scenario and its log."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path)
    return scenario, run_scenario(scenario, path.parent, None, DistributionKind.QP).log
