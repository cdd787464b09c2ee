"""The torso strategy (not in the paper; derived in docs/equations.md, "Torso strategy"):
while every foot supports and the CoP is limited, eq. (17)'s whole f_u,xy is asked at the
limited CoP, and the torso joint whose axis lies nearest the lateral one (pitch) takes the
ground's moment about the CoM, z_C above the CoP, along its world axis u, as a flywheel:

    m = z_C ((f_u - f)_y, -(f_u - f)_x)        (f eq. (18)'s GAF through the CoM),
    I (theta'_min - theta') / h <= m_u <= I (theta'_max - theta') / h,  |m_u| <= (1 - b) tau,
    theta'_max = sqrt(2 a (theta_upper - theta)),  theta'_min = -sqrt(2 a (theta - theta_lower)),

a = b tau / I, h = sqrt(d / (2 a)); theta, theta' the joint's angle and rate, I its
joint-space inertia, tau its effort limit, its range shrunk by d (`swing_leg.range_budget`,
which `tasks/tick.py:balance` applies).
"""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np
import pinocchio as pin

from wbc.errors import ConfigError
from wbc.model.robot_model import RobotModel
from wbc.model.robot_numbers import lateral_torso_joint


@dataclass(frozen=True)
class TorsoStrategy:
    """The torso joint the strategy drives: its actuated `row`, `inertia` I, its diagonal
    entry of the joint-space inertia at the stance [kg m^2], its range `lower`, `upper`
    [rad] and its effort limit tau = `effort` [N m]."""

    row: int
    inertia: float
    lower: float
    upper: float
    effort: float


def torso_strategy(robot: RobotModel, q: np.ndarray) -> TorsoStrategy:
    """The `TorsoStrategy` of the torso joint whose axis at configuration q (the nominal
    stance) lies nearest the world's lateral axis y.

    Raises:
        ConfigError: the robot has no torso joint.
    """
    row = lateral_torso_joint(robot, q)
    if row is None:
        raise ConfigError(
            f"controller.balance.torso_strategy needs a torso joint; {robot.config.name} "
            "names none (robot.yaml torso_joints)"
        )
    col = robot.actuated_v[row]
    inertia = float(pin.crba(robot.model, robot.model.createData(), q)[col, col])
    limits = (robot.lower_limit, robot.upper_limit, robot.effort_limit)
    return TorsoStrategy(row, inertia, *(float(limit[row]) for limit in limits))


def strategy_field(strategy: TorsoStrategy | None) -> tuple[bool, int, float, float, float, float]:
    """The tick context's `strategy`: (on, row, I, lower, upper, tau); off: zeros."""
    if strategy is None:
        return (False, 0, 1.0, 0.0, 0.0, 0.0)
    return (True, *astuple(strategy))
