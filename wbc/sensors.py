"""What the controller may read: the real robot's sensors, plus the simulator's base state.

Joint encoders give positions and rates, the IMU gives the base attitude and angular
rate. A real robot would estimate the base position and velocity; here the simulator
supplies them (see docs/plant.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np


class SensorReading(NamedTuple):
    """One sample of the robot's sensors.

    Attributes:
        time: [s].
        joint_position: (n_s,) the sensed joints (`RobotConfig.sensed_joints`: the
            actuated ones in robot-config order, then the held ones) [rad].
        joint_velocity: (n_s,) [rad/s].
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
    reading: SensorReading, nq: int, nv: int, sensed_q: np.ndarray, sensed_v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (q, v) from a reading: quaternion as (x, y, z, w), base velocity in base
    frame; `sensed_q`, `sensed_v` the coordinates of the reading's joints."""
    q, v = np.empty(nq), np.empty(nv)
    write_configuration(reading, sensed_q, sensed_v, q, v)
    return q, v


def write_configuration(
    reading: SensorReading,
    sensed_q: np.ndarray,
    sensed_v: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
) -> None:
    """`to_configuration` into the caller's (nq,) q and (nv,) v."""
    _configuration(
        reading.base_position,
        reading.base_quaternion_wxyz,
        reading.joint_position,
        reading.base_linear_velocity,
        reading.base_angular_velocity,
        reading.joint_velocity,
        sensed_q,
        sensed_v,
        q,
        v,
    )


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _configuration(
    position: np.ndarray,
    wxyz: np.ndarray,
    joint_position: np.ndarray,
    linear_velocity: np.ndarray,
    angular_velocity: np.ndarray,
    joint_velocity: np.ndarray,
    sensed_q: np.ndarray,
    sensed_v: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
) -> None:
    """Fill q and v (see `to_configuration`); the base velocity rotated by R^T."""
    w, x, y, z = wxyz[0], wxyz[1], wxyz[2], wxyz[3]
    q[0], q[1], q[2] = position[0], position[1], position[2]
    q[3], q[4], q[5], q[6] = x, y, z, w
    v[0], v[1], v[2] = rotate_into_frame(
        (w, x, y, z), (linear_velocity[0], linear_velocity[1], linear_velocity[2])
    )
    v[3], v[4], v[5] = angular_velocity[0], angular_velocity[1], angular_velocity[2]
    for i in range(sensed_q.shape[0]):
        q[sensed_q[i]] = joint_position[i]
        v[sensed_v[i]] = joint_velocity[i]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def rotate_into_frame(
    quaternion_wxyz: tuple[float, float, float, float], vector: tuple[float, float, float]
) -> tuple[float, float, float]:
    """R^T a for the rotation R of a unit quaternion: a world vector in the body frame.

    With u the quaternion's vector part, R^T a = a - 2 w (u x a) + 2 u x (u x a).
    Scalar arithmetic: for one 3-vector it is cheaper than building R. Compiled, so that
    `_configuration` calls it too.
    """
    w, x, y, z = quaternion_wxyz
    a_x, a_y, a_z = vector
    t_x, t_y, t_z = y * a_z - z * a_y, z * a_x - x * a_z, x * a_y - y * a_x  # u x a
    s_x, s_y, s_z = y * t_z - z * t_y, z * t_x - x * t_z, x * t_y - y * t_x  # u x (u x a)
    return (
        a_x - 2.0 * (w * t_x - s_x),
        a_y - 2.0 * (w * t_y - s_y),
        a_z - 2.0 * (w * t_z - s_z),
    )
