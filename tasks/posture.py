"""The posture objective: the floating base (pelvis) and the torso turned back upright,
in the null space of the balance task (docs/equations.md, "Posture").

Eqs. (16)-(19) leave the pelvis' attitude free: with both soles fixed and the CoM on its
target, the pelvis can still turn (the hips and the torso joints take it), and the
gravity-compensated torques of eq. (16) do no work along that motion. The paper's attitude
PD acts on the torso through the torso joints, so on pelvis and torso tilting as one its
moment and its reaction cancel: after a push that tilt stays.

In double support the objective is a spring and damper on the tilts of pelvis and torso,
theta = (theta_pelvis, theta_torso) per horizontal axis: the generalized force
Q = -K theta - C theta'. The torso joints carry Q_torso (a moment on the torso, its
reaction on the pelvis); the supporting legs carry Q_pelvis + Q_torso as a pure couple on
the pelvis, by virtual work with their soles fixed (`pelvis_couple_torques`). A couple
carried down the legs reaches the floor as a couple: the GAF and the distribution's
request are unchanged; only the CoP moves, by the couple over the normal force.

K and C follow from the tilts' inertia M and the damping D of eq. (10) on them at the
nominal stance (`tilt_model`) and a time constant T (`posture_gains`): C the least
damping, positive semi-definite, that makes D + C >= 2 M / T, and K = (D + C)/T - M/T^2.
Then with s = z - 1/T the closed loop M z^2 + (D + C - 2 M/T) z + (K - (D + C)/T + M/T^2)
has a positive semi-definite damping and zero stiffness: every tilt mode decays at least
as e^(-t/T). K and C are symmetric and positive definite, so the objective is passive.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin

from tasks.attitude import rotation_vector
from tasks.swing_leg import solve
from wbc import kernel_cache
from wbc.model.robot_model import RobotModel


@dataclass(frozen=True)
class PostureSettings:
    """The posture objective's one number.

    Attributes:
        time_constant: every tilt mode of pelvis and torso decays at least as
            e^(-t / time_constant) [s].
    """

    time_constant: float


class TiltModel(NamedTuple):
    """The tilts of pelvis and torso about the world x and y axes (index 0, 1) with both
    soles fixed and the CoM held, the rest of the robot moving with the least kinetic
    energy; per axis a 2 x 2 block over (pelvis, torso).

    Attributes:
        inertia: (2, 2, 2) M: kinetic energy x 2 = theta'^T M theta' [kg m^2].
        damping: (2, 2, 2) D of eq. (10) on the tilts: its power = theta'^T D theta'
            [N m s/rad].
    """

    inertia: np.ndarray
    damping: np.ndarray


class PostureGains(NamedTuple):
    """The objective's generalized spring and damper, Q = -K theta - C theta', per axis of
    the support's heading frame (index 0, 1) over (pelvis, torso).

    Attributes:
        stiffness: (2, 2, 2) K [N m/rad].
        damping: (2, 2, 2) C [N m s/rad].
    """

    stiffness: np.ndarray
    damping: np.ndarray


def tilt_model(robot: RobotModel, q: np.ndarray, damping: np.ndarray) -> TiltModel:
    """The `TiltModel` at configuration q.

    Args:
        q: (nq,) pinocchio configuration, e.g. the nominal stance.
        damping: (n_a,) the diagonal of D in eq. (10) [N m s/rad].
    """
    model = robot.model
    data = model.createData()
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    constraints = np.vstack(
        [
            *(pin.getFrameJacobian(model, data, sole, world) for sole in robot.sole_frames),
            pin.jacobianCenterOfMass(model, data, q),
        ]
    )
    _, singular, rows = np.linalg.svd(constraints)
    basis = rows[np.count_nonzero(singular > 1e-9 * singular[0]) :].T  # motions keeping them
    bodies = (robot.base_frame, robot.torso_frame)
    rates = [pin.getFrameJacobian(model, data, body, world)[3:] for body in bodies]
    tilt_rate = np.vstack([rates[b][axis] for axis in range(2) for b in range(2)]) @ basis
    inverse_inertia = np.linalg.inv(basis.T @ mass @ basis)
    inertia = np.linalg.inv(tilt_rate @ inverse_inertia @ tilt_rate.T)
    modes = basis @ inverse_inertia @ tilt_rate.T @ inertia  # (nv, 4): unit tilt rate each
    joint_damping = np.zeros(robot.nv)
    joint_damping[robot.actuated_v] = damping
    tilt_damping = modes.T @ (joint_damping[:, None] * modes)
    blocks = [slice(0, 2), slice(2, 4)]
    return TiltModel(
        inertia=np.array([inertia[a, a] for a in blocks]),
        damping=np.array([tilt_damping[a, a] for a in blocks]),
    )


def posture_gains(model: TiltModel, time_constant: float) -> PostureGains:
    """K and C that make every tilt mode decay at least as e^(-t / time_constant) (module
    docstring): C = the positive part of 2 M / T - D, K = (D + C) / T - M / T^2."""
    T = time_constant
    stiffness, damping = np.empty((2, 2, 2)), np.empty((2, 2, 2))
    for axis in range(2):
        inertia, joint = model.inertia[axis], model.damping[axis]
        values, vectors = np.linalg.eigh(2.0 * inertia / T - joint)
        damping[axis] = vectors @ np.diag(np.maximum(values, 0.0)) @ vectors.T
        stiffness[axis] = (joint + damping[axis]) / T - inertia / T**2
    return PostureGains(stiffness=stiffness, damping=damping)


@numba.njit(cache=True)
def posture_moments(
    base_rotation: np.ndarray,
    base_omega: np.ndarray,
    torso_rotation: np.ndarray,
    torso_omega: np.ndarray,
    heading: float,
    stiffness: np.ndarray,
    damping: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The objective's moments (world) on the pelvis through the legs and on the torso
    through the torso joints: Q = -K theta - C theta' in the heading frame, the torso's
    Q_torso, the pelvis' Q_pelvis + Q_torso (module docstring).

    Args:
        base_rotation, torso_rotation: (3, 3) body to world.
        base_omega, torso_omega: (3,) world angular velocities [rad/s].
        heading: the support's yaw; upright is the rotation by it about z [rad].
        stiffness, damping: (2, 2, 2) K, C (`PostureGains`).
    """
    c, s = math.cos(heading), math.sin(heading)
    theta, rate = np.empty((2, 2)), np.empty((2, 2))  # [axis, body], heading frame
    for b in range(2):
        rotation = base_rotation if b == 0 else torso_rotation
        omega = base_omega if b == 0 else torso_omega
        error_rotation = np.empty((3, 3))  # R R_des^T
        for i in range(3):
            error_rotation[i, 0] = rotation[i, 0] * c - rotation[i, 1] * s
            error_rotation[i, 1] = rotation[i, 0] * s + rotation[i, 1] * c
            error_rotation[i, 2] = rotation[i, 2]
        error = rotation_vector(error_rotation)
        theta[0, b], theta[1, b] = c * error[0] + s * error[1], -s * error[0] + c * error[1]
        rate[0, b], rate[1, b] = c * omega[0] + s * omega[1], -s * omega[0] + c * omega[1]
    local = np.zeros((2, 2))  # [body, axis] the moments, heading frame
    for axis in range(2):
        force = np.empty(2)
        for i in range(2):
            force[i] = 0.0
            for j in range(2):
                force[i] -= stiffness[axis, i, j] * theta[axis, j]
                force[i] += -damping[axis, i, j] * rate[axis, j]
        local[0, axis] = force[0] + force[1]
        local[1, axis] = force[1]
    pelvis, torso = np.zeros(3), np.zeros(3)
    pelvis[0], pelvis[1] = c * local[0, 0] - s * local[0, 1], s * local[0, 0] + c * local[0, 1]
    torso[0], torso[1] = c * local[1, 0] - s * local[1, 1], s * local[1, 0] + c * local[1, 1]
    return pelvis, torso


@numba.njit(cache=True)
def pelvis_couple_torques(
    sole_jacobian: np.ndarray, leg_v: np.ndarray, base_rotation: np.ndarray, moment: np.ndarray
) -> np.ndarray:
    """A leg's torques that put the world moment `moment` on the pelvis, its sole fixed.

    With the sole fixed, 0 = J_fb V_b + J_fl q'_leg (base and leg columns of the sole
    Jacobian), so by virtual work the leg torques that apply the generalized base force
    W_b are tau = -J_fl^T J_fb^-T W_b, here W_b = [0, R^T m]. J_fb, the sole's motion
    under the base's, is invertible in any posture; J_fl is not inverted, so a stretched
    leg is no singularity.

    Args:
        sole_jacobian: (6, nv) world-aligned Jacobian of the sole (linear rows first).
        leg_v: velocity indices of the leg's joints.
        base_rotation: (3, 3) pelvis to world.
        moment: (3,) the couple on the pelvis, world [N m].
    """
    wrench = np.zeros((6, 1))
    for i in range(3):  # R^T m, the couple in the pelvis frame
        wrench[3 + i, 0] = (
            base_rotation[0, i] * moment[0]
            + base_rotation[1, i] * moment[1]
            + base_rotation[2, i] * moment[2]
        )
    base_columns_t = np.empty((6, 6))
    for r in range(6):
        for c in range(6):
            base_columns_t[c, r] = sole_jacobian[r, c]
    dual = solve(base_columns_t, wrench)  # J_fb^-T W_b
    out = np.zeros(leg_v.shape[0])
    for n in range(leg_v.shape[0]):
        for r in range(6):
            out[n] -= sole_jacobian[r, leg_v[n]] * dual[r, 0]
    return out


KERNELS = (posture_moments, pelvis_couple_torques)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    sorted({Path(inspect.getfile(f.py_func)).resolve() for f in (solve, rotation_vector)})
)
"""Source files of the kernels elsewhere that `KERNELS` call."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
