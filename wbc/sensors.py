"""What the controller may read: the real robot's sensors, plus the simulator's base state.

Joint encoders give positions and rates, the IMU gives the base attitude and angular
rate. A real robot would estimate the base position and velocity; here the simulator
supplies them (see docs/plant.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class SensorReading:
    """One sample of the robot's sensors.

    Attributes:
        time: [s].
        joint_position: (n_a,) actuated joints, robot-config order [rad].
        joint_velocity: (n_a,) [rad/s].
        base_quaternion_wxyz: (4,) IMU attitude, base to world.
        base_angular_velocity: (3,) IMU gyro, base frame [rad/s].
        base_position: (3,) world [m] (simulator).
        base_linear_velocity: (3,) world [m/s] (simulator).
    """

    time: float
    joint_position: np.ndarray
    joint_velocity: np.ndarray
    base_quaternion_wxyz: np.ndarray
    base_angular_velocity: np.ndarray
    base_position: np.ndarray
    base_linear_velocity: np.ndarray


def to_configuration(
    reading: SensorReading, nq: int, nv: int, actuated_q: np.ndarray, actuated_v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (q, v) from a reading: quaternion as (x, y, z, w), base velocity in base frame."""
    q = np.zeros(nq)
    v = np.zeros(nv)
    w, x, y, z = reading.base_quaternion_wxyz
    quat = np.array([x, y, z, w])
    q[:3] = reading.base_position
    q[3:7] = quat
    q[actuated_q] = reading.joint_position
    rotation = pin.Quaternion(quat).toRotationMatrix()
    v[:3] = rotation.T @ reading.base_linear_velocity
    v[3:6] = reading.base_angular_velocity
    v[actuated_v] = reading.joint_velocity
    return q, v
