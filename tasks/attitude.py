"""Superimposed upper-body attitude PD (Section III-A, last paragraph).

A low-gain PD on the world attitude of the torso, mapped onto the torso joints through
the torso's angular Jacobian and added to the torques of eq. (16).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class AttitudeGains:
    """kp [N m/rad], kd [N m s/rad]; the paper uses 10 for all."""

    kp: float
    kd: float


def yaw_rotation(yaw: float) -> np.ndarray:
    """(3, 3) rotation about world z [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def attitude_torques(
    rotation: np.ndarray,
    angular_jacobian_torso_joints: np.ndarray,
    angular_velocity: np.ndarray,
    rotation_des: np.ndarray,
    gains: AttitudeGains,
) -> np.ndarray:
    """Torso joint torques that pull the torso's world attitude towards `rotation_des`.

    Args:
        rotation: (3, 3) torso rotation, world.
        angular_jacobian_torso_joints: (3, n_torso) columns of the torso angular
            Jacobian (world) for the torso joints.
        angular_velocity: (3,) torso angular velocity, world [rad/s].
        rotation_des: (3, 3) desired torso rotation (upright, heading of the support).
        gains: PD gains.

    Returns:
        (n_torso,) joint torques [N m].
    """
    error_world = pin.log3(rotation @ rotation_des.T)  # rotation vector desired -> actual
    moment = -gains.kp * error_world - gains.kd * angular_velocity
    return angular_jacobian_torso_joints.T @ moment
