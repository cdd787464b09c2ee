"""The centroidal moment of the balance law (not in the paper), m = -K theta - D k about the
CoM (theta the pelvis' tilt, k the angular momentum), realised by `tasks/tick.py:balance`
through the horizontal GAF (docs/equations.md, "Centroidal moment")."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tasks.balance import GRAVITY
from wbc.config.scenario import CentroidalScope
from wbc.model.robot_model import RobotModel


@dataclass(frozen=True)
class CentroidalGains:
    """The centroidal moment's gains: kp (2,) K about the world x and y axes [N m/rad], kd
    D on the angular momentum [1/s], time_constant T [s] (both poles at -1/(2 T))."""

    kp: np.ndarray
    kd: float
    time_constant: float
    scope: CentroidalScope = CentroidalScope.FREE
    """Where it acts beyond the free double support (`tasks/tick.py:balance`): nowhere
    (FREE), where a step is coming or under way (STEPPING: single support, and the CoP
    limit once the capture point has left the CoP region), everywhere (ALWAYS)."""


def pendulum_time_constant(com_height: float) -> float:
    """T = 1 / (2 omega), omega = sqrt(g / z_C): the attitude's poles at the pendulum's
    rate [s]."""
    return 0.5 / math.sqrt(GRAVITY / com_height)


def centroidal_inertia(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """(3, 3) the centroidal inertia I_C at configuration q, world axes [kg m^2]."""
    data = robot.model.createData()
    pin.ccrba(robot.model, data, q, np.zeros(robot.nv))
    return np.array(data.Ig.inertia)


def centroidal_gains(
    inertia: np.ndarray, time_constant: float, scope: CentroidalScope = CentroidalScope.FREE
) -> CentroidalGains:
    """K = I_C / (4 T^2) about x and y (the diagonal of I_C), D = 1/T; `scope` as
    `CentroidalGains.scope`.

    Raises:
        ValueError: T is not a positive time.
    """
    if not (math.isfinite(time_constant) and time_constant > 0.0):
        raise ValueError(f"centroidal time constant must be > 0 s, got {time_constant}")
    diagonal = np.diag(inertia)[:2].astype(float)
    return CentroidalGains(
        kp=diagonal / (4.0 * time_constant**2),
        kd=1.0 / time_constant,
        time_constant=time_constant,
        scope=scope,
    )
