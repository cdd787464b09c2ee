"""Superimposed upper-body attitude PD (Section III-A, last paragraph), compiled: a low-gain
PD on the torso's world attitude, through its angular Jacobian onto the torso joints."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class AttitudeGains:
    """kp [N m/rad], kd [N m s/rad]; the paper uses 10 for all."""

    kp: float
    kd: float


def yaw_rotation(yaw: float) -> np.ndarray:
    """(3, 3) rotation about world z [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@numba.njit(cache=True, no_cfunc_wrapper=True)
def mean_angle(angles: np.ndarray, which: np.ndarray) -> float:
    """Circular mean of angles[which], e.g. the heading of the supporting soles [rad]."""
    if which.shape[0] == 1:
        return angles[which[0]]
    sin_sum = cos_sum = 0.0
    for i in which:
        sin_sum += math.sin(angles[i])
        cos_sum += math.cos(angles[i])
    return math.atan2(sin_sum, cos_sum)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def rotation_vector(r: np.ndarray) -> np.ndarray:
    """log(R) as a rotation vector theta * axis, theta in [0, pi] (like pinocchio's log3).

    Through the unit quaternion (Shepperd's method, which divides by its largest
    component), taken with w >= 0: theta = 2 atan2(|u|, w), axis = u / |u|.
    """
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        w, x = 0.25 * s, (r[2, 1] - r[1, 2]) / s
        y, z = (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w, x = (r[2, 1] - r[1, 2]) / s, 0.25 * s
        y, z = (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w, x = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s
        y, z = 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w, x = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s
        y, z = (r[1, 2] + r[2, 1]) / s, 0.25 * s
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    norm = math.sqrt(x * x + y * y + z * z)
    out = np.empty(3)
    # theta / |u| = 2 atan2(|u|, w) / |u|, which tends to 2 / w as |u| -> 0
    scale = 2.0 / w if norm < 1e-12 else 2.0 * math.atan2(norm, w) / norm
    out[0], out[1], out[2] = scale * x, scale * y, scale * z
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def heading_error(rotation: np.ndarray, heading: float) -> np.ndarray:
    """log(R R_des^T) (3,), R (3, 3) body to world, R_des the rotation by `heading` about z
    [rad]: the rotation from upright at `heading` to R, as a rotation vector."""
    c, s = math.cos(heading), math.sin(heading)
    error_rotation = np.empty((3, 3))
    for i in range(3):
        error_rotation[i, 0] = rotation[i, 0] * c - rotation[i, 1] * s
        error_rotation[i, 1] = rotation[i, 0] * s + rotation[i, 1] * c
        error_rotation[i, 2] = rotation[i, 2]
    return rotation_vector(error_rotation)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _attitude_torques(
    rotation: np.ndarray,
    angular_jacobian: np.ndarray,
    v: np.ndarray,
    torso_v: np.ndarray,
    heading: float,
    kp: float,
    kd: float,
    added: np.ndarray,
) -> np.ndarray:
    """Torso joint torques (n_torso,) [N m] that pull the torso's world attitude towards
    upright at `heading`: moment = added - kp log(R R_des^T) - kd omega (world),
    tau = J_torso^T moment.

    Args:
        rotation: (3, 3) torso rotation, world.
        angular_jacobian: (3, nv) the torso's world angular-velocity Jacobian.
        v: (nv,) generalized velocity (omega = angular_jacobian @ v).
        torso_v: (n_torso,) velocity indices of the torso joints.
        heading: desired yaw, that of the support [rad].
        kp, kd: `AttitudeGains`'.
        added: (3,) a world moment on the torso besides [N m].
    """
    error = heading_error(rotation, heading)
    moment = np.empty(3)
    for i in range(3):
        omega = 0.0
        for col in range(v.shape[0]):
            omega += angular_jacobian[i, col] * v[col]
        moment[i] = added[i] - kp * error[i] - kd * omega
    torques = np.zeros(torso_v.shape[0])
    for n in range(torso_v.shape[0]):
        for i in range(3):
            torques[n] += angular_jacobian[i, torso_v[n]] * moment[i]
    return torques
