"""The posture objective: the floating base (pelvis) and the torso turned back upright,
in the null space of the balance task (docs/equations.md, "Posture"): Q = -K theta -
C theta' on the attitudes of pelvis and torso, Q_torso through the torso joints,
Q_pelvis + Q_torso as a couple on the pelvis through the supporting legs; each supporting
leg's joint held off its stops (`stop_torque`), the ankles' excepted.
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

from tasks.attitude import heading_error
from tasks.balance import GRAVITY
from tasks.swing_leg import solve
from wbc import kernel_cache
from wbc.model.robot_model import RobotModel


@dataclass(frozen=True)
class PostureSettings:
    """The posture objective's one number: every attitude mode of pelvis and torso decays
    at least as e^(-t / time_constant), time_constant [s]."""

    time_constant: float


def lipm_time_constant(com_height: float) -> float:
    """1 / omega = sqrt(z_C / g), the linear inverted pendulum's time constant [s] (0.294 s
    at CB's 0.85 m): the rate at which the CoM diverges and the step recovers."""
    return math.sqrt(com_height / GRAVITY)


class AttitudeModel(NamedTuple):
    """The rotations of pelvis and torso about the world axes with both soles fixed and
    the CoM held: theta, 6 coordinates ordered (pelvis x, torso x, pelvis y, torso y,
    pelvis z, torso z) (dependent, M singular, with fewer than 3 torso joints).

    Attributes:
        inertia: (6, 6) M: kinetic energy x 2 = theta'^T M theta' [kg m^2].
        damping: (6, 6) D of eq. (10) on them: its power = theta'^T D theta'
            [N m s/rad].
    """

    inertia: np.ndarray
    damping: np.ndarray


class PostureGains(NamedTuple):
    """The objective's generalized spring and damper, Q = -K theta - C theta' on the
    `AttitudeModel`'s coordinates in the support's heading frame: stiffness K (6, 6)
    [N m/rad], damping C (6, 6) [N m s/rad]."""

    stiffness: np.ndarray
    damping: np.ndarray


def attitude_model(robot: RobotModel, q: np.ndarray, damping: np.ndarray) -> AttitudeModel:
    """The `AttitudeModel` at configuration q.

    Args:
        q: (nq,) pinocchio configuration, e.g. the nominal stance.
        damping: (n_a,) the diagonal of D in eq. (10) [N m s/rad].
    """
    model, data = robot.model, robot.model.createData()
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    soles = [pin.getFrameJacobian(model, data, sole, world) for sole in robot.sole_frames]
    constraints = np.vstack([*soles, pin.jacobianCenterOfMass(model, data, q)])
    _, singular, rows = np.linalg.svd(constraints)
    basis = rows[np.count_nonzero(singular > 1e-9 * singular[0]) :].T  # motions keeping them
    bodies = (robot.base_frame, robot.torso_frame)
    rates = [pin.getFrameJacobian(model, data, body, world)[3:] for body in bodies]
    body_rate = np.vstack([rates[b][axis] for axis in range(3) for b in range(2)]) @ basis
    inverse_inertia = np.linalg.inv(basis.T @ mass @ basis)
    mobility = body_rate @ inverse_inertia @ body_rate.T
    if np.linalg.matrix_rank(mobility) < len(mobility):
        # Dependent coordinates (a torso joined to the pelvis about fewer than 3 axes):
        # the inertia of the motions they can take.
        inertia = np.linalg.pinv(mobility, hermitian=True)
    else:
        inertia = np.linalg.inv(mobility)
    modes = basis @ inverse_inertia @ body_rate.T @ inertia  # (nv, 6): unit rate each
    joint_damping = np.zeros(robot.nv)
    joint_damping[robot.actuated_v] = damping
    return AttitudeModel(inertia=inertia, damping=modes.T @ (joint_damping[:, None] * modes))


STOP_ZONE = math.radians(5.0)
"""How near the end of its range a supporting leg's joint is pushed back (`stop_torque`)
[rad] (docs/equations.md, "Posture")."""


def stop_gains(robot: RobotModel, q: np.ndarray, time_constant: float) -> np.ndarray:
    """(n_a, 2): each actuated joint's (K, D) of `stop_torque`, (I / T^2, 2 I / T) [N m/rad],
    [N m s/rad], I its entry of the joint-space inertia at configuration q (the nominal
    stance) [kg m^2], T = time_constant [s]; zeros for the ankles' joints (`ankle_rows`)."""
    mass = pin.crba(robot.model, robot.model.createData(), q)
    inertia = np.array([mass[v, v] for v in robot.actuated_v])
    inertia[ankle_rows(robot, q)] = 0.0
    return np.stack([inertia / time_constant**2, 2.0 * inertia / time_constant], axis=1)


def ankle_rows(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """The actuated rows of each leg's ankle at configuration q: the leg's joint nearest its
    sole and every joint of the leg within that joint's distance from the sole of it. The
    sole's contact takes an ankle's torque directly, so a push off an ankle's stop would
    move the foot's CoP, not bend the leg."""
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    joint_of_v = {model.joints[j].idx_v: j for j in range(1, model.njoints)}
    rows = []
    for leg, sole_frame in zip(robot.leg_rows, robot.sole_frames, strict=True):
        sole = data.oMf[sole_frame].translation
        origins = [data.oMi[joint_of_v[robot.actuated_v[row]]].translation for row in leg]
        gaps = [float(np.linalg.norm(p - sole)) for p in origins]
        nearest = origins[int(np.argmin(gaps))]
        rows += [
            int(r)
            for r, p in zip(leg, origins, strict=True)
            if np.linalg.norm(p - nearest) <= min(gaps)
        ]
    return np.array(rows, dtype=np.int64)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def stop_torque(
    q: float, v: float, lower: float, upper: float, stiffness: float, damping: float
) -> float:
    """The torque that holds a supporting leg's joint off its stops [N m]: within
    `STOP_ZONE` of an end of [lower, upper] (or past it), K (STOP_ZONE - gap) back into the
    range and -D q' while it moves towards that end; 0 elsewhere."""
    below, above = q - lower, upper - q
    if below < STOP_ZONE and below <= above:
        return stiffness * (STOP_ZONE - below) - (damping * v if v < 0.0 else 0.0)
    if above < STOP_ZONE:
        return -stiffness * (STOP_ZONE - above) - (damping * v if v > 0.0 else 0.0)
    return 0.0


def posture_gains(model: AttitudeModel, time_constant: float) -> PostureGains:
    """K and C that make every mode decay at least as e^(-t / time_constant): C the
    positive part of 2 M / T - D, K = (D + C) / T - M / T^2 (docs/equations.md, "Posture")."""
    T = time_constant
    lacking = 2.0 * model.inertia / T - model.damping
    if not np.isfinite(lacking).all():  # a non-finite D (past the loader) stays non-finite
        return PostureGains(stiffness=np.full((6, 6), np.nan), damping=np.full((6, 6), np.nan))
    values, vectors = np.linalg.eigh(lacking)
    damping = vectors @ np.diag(np.maximum(values, 0.0)) @ vectors.T
    stiffness = (model.damping + damping) / T - model.inertia / T**2
    return PostureGains(stiffness=stiffness, damping=damping)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def posture_moments(
    base_rotation: np.ndarray,
    base_omega: np.ndarray,
    torso_rotation: np.ndarray,
    torso_omega: np.ndarray,
    heading: float,
    stiffness: np.ndarray,
    damping: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The objective's moments (world) [N m] on the pelvis through the legs and on the
    torso through the torso joints: Q = -K theta - C theta' in the frame of `heading`
    (the support's yaw, upright the rotation by it about z [rad]), the torso's Q_torso,
    the pelvis' Q_pelvis + Q_torso; rotations (3, 3) body to world, world angular
    velocities (3,) [rad/s], K and C of `PostureGains`."""
    c, s = math.cos(heading), math.sin(heading)
    theta, rate = np.empty(6), np.empty(6)  # (pelvis x, torso x, ...), heading frame
    for b in range(2):
        error = heading_error(base_rotation if b == 0 else torso_rotation, heading)
        omega = base_omega if b == 0 else torso_omega
        theta[b], theta[2 + b] = c * error[0] + s * error[1], -s * error[0] + c * error[1]
        rate[b], rate[2 + b] = c * omega[0] + s * omega[1], -s * omega[0] + c * omega[1]
        theta[4 + b], rate[4 + b] = error[2], omega[2]
    force = np.zeros(6)
    for i in range(6):
        for j in range(6):
            force[i] -= stiffness[i, j] * theta[j] + damping[i, j] * rate[j]
    pelvis, torso = np.empty(3), np.empty(3)
    for b in range(2):
        out = pelvis if b == 0 else torso
        x, y = force[1], force[3]  # Q_torso
        if b == 0:
            x, y = x + force[0], y + force[2]  # Q_pelvis + Q_torso
        out[0], out[1] = c * x - s * y, s * x + c * y
        out[2] = force[5] + (force[4] if b == 0 else 0.0)
    return pelvis, torso


@numba.njit(cache=True, no_cfunc_wrapper=True)
def pelvis_couple_torques(
    sole_jacobian: np.ndarray, leg_v: np.ndarray, base_rotation: np.ndarray, moment: np.ndarray
) -> np.ndarray:
    """A leg's torques that put the world moment `moment` on the pelvis, its sole fixed:
    with 0 = J_fb V_b + J_fl q'_leg (base and leg columns of the sole Jacobian), by
    virtual work tau = -J_fl^T J_fb^-T W_b, W_b = [0, R^T m]. J_fb is invertible in any
    posture; J_fl is not inverted, so a stretched leg is no singularity.

    Args:
        sole_jacobian: (6, nv) world-aligned Jacobian of the sole (linear rows first).
        leg_v: velocity indices of the leg's joints.
        base_rotation: (3, 3) pelvis to world.
        moment: (3,) the couple on the pelvis, world [N m].
    """
    wrench, r = np.zeros((6, 1)), base_rotation
    for i in range(3):  # R^T m, the couple in the pelvis frame
        wrench[3 + i, 0] = r[0, i] * moment[0] + r[1, i] * moment[1] + r[2, i] * moment[2]
    dual = solve(np.ascontiguousarray(sole_jacobian[:, :6].T), wrench)  # J_fb^-T W_b
    out = np.zeros(leg_v.shape[0])
    for n in range(leg_v.shape[0]):
        for r in range(6):
            out[n] -= sole_jacobian[r, leg_v[n]] * dual[r, 0]
    return out


KERNELS = (posture_moments, pelvis_couple_torques, stop_torque)
_FILES = {Path(inspect.getfile(f.py_func)).resolve() for f in (solve, heading_error)}
CALLEE_FILES = tuple(sorted(_FILES))
"""Source files of the kernels elsewhere that this module's `KERNELS` call."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
