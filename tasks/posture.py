"""The posture objective: the floating base (pelvis) turned back upright, in the null
space of the balance task (docs/equations.md, "Posture").

Eqs. (16)-(19) leave the pelvis' attitude free: with both soles fixed and the CoM on its
target, the pelvis can still turn (the hips and the torso joints take it), and the
gravity-compensated torques of eq. (16) do no work along that motion. The objective is a
pure couple on the pelvis, m = -kp log(R R_des^T) - kd omega (world), put on it by the
supporting legs through virtual work with their soles fixed, about the horizontal axes
only (a yaw couple would turn the feet on the floor). A couple carried down the
legs reaches the floor as a couple: the GAF is unchanged, and so is what the
distribution is asked for; only the CoP moves, by the couple over the normal force.

The torso tilts back through the paper's attitude PD on the torso joints, whose reaction on
the pelvis the couple takes; while the objective acts, the PD's tilt stiffness is raised to
what the same time constant needs. Both stiffnesses follow from the bodies' tilt modes at
the nominal stance (`tilt_modes`): their inertia and the damping D of eq. (10) puts on them,
from which `tilt_gains` sets kp for the chosen time constant.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin

from tasks.attitude import AttitudeGains
from tasks.swing_leg import solve
from wbc import kernel_cache
from wbc.model.robot_model import RobotModel


@dataclass(frozen=True)
class PostureSettings:
    """The posture objective's one number.

    Attributes:
        time_constant: the slowest tilt of the pelvis and of the torso decays as
            e^(-t / time_constant) [s].
    """

    time_constant: float


class TiltModes(NamedTuple):
    """A body's rotation about the world x and y axes (its tilt) with both soles fixed, the
    CoM held and some other motion held, each the least-kinetic-energy motion of the rest
    of the robot for a unit rate of the body.

    Attributes:
        inertia: (2,) the motion's kinetic energy x 2 per (rad/s)^2 [kg m^2].
        damping: (2,) the power D of eq. (10) takes from it per (rad/s)^2 [N m s/rad].
    """

    inertia: np.ndarray
    damping: np.ndarray


class PostureGains(NamedTuple):
    """The posture objective's tilt gains.

    Attributes:
        pelvis: the couple on the pelvis through the supporting legs.
        torso: the torso attitude PD's tilt gains while the objective acts (never below
            the paper's: kp is the larger of the two).
    """

    pelvis: AttitudeGains
    torso: AttitudeGains


def tilt_modes(
    robot: RobotModel, q: np.ndarray, damping: np.ndarray, body: int, held: np.ndarray
) -> TiltModes:
    """The tilt modes of frame `body` at configuration q, with both soles on the floor, the
    CoM fixed and the velocities `held` @ v zero.

    Args:
        q: (nq,) pinocchio configuration, e.g. the nominal stance.
        damping: (n_a,) the diagonal of D in eq. (10) [N m s/rad].
        body: pinocchio frame index (the pelvis or the torso).
        held: (r, nv) rows of what else stays still (`torso_locked`, `frame_held`).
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
            held,
        ]
    )
    _, singular, rows = np.linalg.svd(constraints)
    basis = rows[np.count_nonzero(singular > 1e-9 * singular[0]) :].T  # motions keeping them
    tilt_rate = pin.getFrameJacobian(model, data, body, world)[3:5] @ basis
    inverse_inertia = np.linalg.inv(basis.T @ mass @ basis)
    inertia = np.linalg.inv(tilt_rate @ inverse_inertia @ tilt_rate.T)
    modes = basis @ inverse_inertia @ tilt_rate.T @ inertia  # (nv, 2): unit tilt rate each
    joint_damping = np.zeros(robot.nv)
    joint_damping[robot.actuated_v] = damping
    return TiltModes(
        inertia=np.diag(inertia).copy(),
        damping=np.einsum("ia,i,ia->a", modes, joint_damping, modes),
    )


def torso_locked(robot: RobotModel) -> np.ndarray:
    """(n_torso, nv) rows of the torso joints' velocities: pelvis and torso turn as one."""
    rows = np.zeros((len(robot.torso_joint_rows), robot.nv))
    rows[np.arange(len(rows)), robot.actuated_v[robot.torso_joint_rows]] = 1.0
    return rows


def frame_held(robot: RobotModel, q: np.ndarray, frame: int) -> np.ndarray:
    """(3, nv) rows of a frame's world angular velocity at configuration q."""
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    return pin.getFrameJacobian(robot.model, data, frame, world)[3:]


def tilt_gains(modes: TiltModes, time_constant: float, kd: float = 0.0) -> AttitudeGains:
    """The least stiffness and damping added to `kd` that make every tilt mode decay at
    least as fast as e^(-t / time_constant).

    A mode I th'' + c th' + kp th = 0, c = d + kd with d from eq. (10) and kd a PD's, has
    both poles' real parts at or below -1/T when, with s = z - 1/T, both coefficients of
    I z^2 + (c - 2 I/T) z + (kp - c/T + I/T^2) are non-negative (Routh): c >= 2 I/T and
    kp >= c/T - I/T^2. The damping added is the least that meets the first on each axis,
    kp the least that then meets the second; a mode with c = 2 I/T is critically damped
    at -1/T, one with more damping has its slower pole there.
    """
    inertia, T = modes.inertia, time_constant
    damping = modes.damping + kd
    added = float(np.max(np.maximum(2.0 * inertia / T - damping, 0.0)))
    kp = float(np.max((damping + added) / T - inertia / T**2))
    return AttitudeGains(kp=kp, kd=kd + added)


def posture_gains(
    robot: RobotModel,
    q: np.ndarray,
    damping: np.ndarray,
    attitude: AttitudeGains,
    settings: PostureSettings,
) -> PostureGains:
    """The posture objective's gains from the tilt modes at configuration q.

    The torso attitude PD acts through the torso joints, so on pelvis and torso turning as
    one its moment and its reaction cancel: that mode (the torso joints locked) has only
    the couple, which sets the pelvis' gains. The torso turning on a held pelvis (the
    couple holds it) has the attitude PD, whose kd adds to D.

    Args:
        q: (nq,) the robot's nominal stance.
        damping: (n_a,) D of eq. (10) [N m s/rad].
        attitude: the paper's torso attitude PD (its kd damps the torso's tilt).
    """
    pelvis, torso = robot.base_frame, robot.torso_frame
    T = settings.time_constant
    together = tilt_modes(robot, q, damping, pelvis, torso_locked(robot))
    on_pelvis = tilt_modes(robot, q, damping, torso, frame_held(robot, q, pelvis))
    torso_gains = tilt_gains(on_pelvis, T, attitude.kd)
    return PostureGains(
        pelvis=tilt_gains(together, T),
        torso=AttitudeGains(kp=max(torso_gains.kp, attitude.kp), kd=torso_gains.kd),
    )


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


KERNELS = (pelvis_couple_torques,)
"""The compiled kernels of this module."""

CALLEE_FILES = (Path(inspect.getfile(solve.py_func)).resolve(),)
"""Source files of the kernels elsewhere that `KERNELS` call."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
