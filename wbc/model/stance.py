"""Initial stance by inverse kinematics: soles flat at given placements, CoM above their centre."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wbc.config.robot import StanceConfig
from wbc.errors import ConfigError
from wbc.model.robot_model import RobotModel


def sole_placement(x: float, y: float, yaw_deg: float) -> pin.SE3:
    """Sole frame on the floor (z = 0), heading `yaw_deg`."""
    yaw = np.deg2rad(yaw_deg)
    rotation = pin.utils.rpyToMatrix(0.0, 0.0, yaw)
    return pin.SE3(rotation, np.array([x, y, 0.0]))


def solve_stance(
    robot: RobotModel, stance: StanceConfig, max_iterations: int = 200, tolerance: float = 1e-10
) -> np.ndarray:
    """Configuration q (pinocchio) of a double-support stance.

    Residuals: both sole frames at their placements (6 each), CoM horizontally at the
    centre of the soles and at `stance.com_height` (3), base upright with the mean
    heading of the feet (3). Unknowns: base (6) and leg joints; every other joint stays
    where the seed puts it (torso and arms at 0, held joints at their angles).

    Raises:
        ConfigError: the stance is unreachable (no convergence, or a joint limit crossed).
    """
    model, data = robot.model, robot.data
    left = sole_placement(*stance.left_foot)
    right = sole_placement(*stance.right_foot)
    heading = 0.5 * np.deg2rad(stance.left_foot[2] + stance.right_foot[2])
    base_rotation = pin.utils.rpyToMatrix(0.0, 0.0, heading)
    centre = 0.5 * (left.translation + right.translation)
    com_target = centre + np.array([0.0, 0.0, stance.com_height])
    legs = np.concatenate([robot.actuated_v[rows] for rows in robot.leg_rows])
    free = np.concatenate([np.arange(6), np.unique(legs)])

    q = pin.neutral(model)
    q[:3] = com_target - np.array([0.0, 0.0, 0.05])
    q[3:7] = pin.Quaternion(base_rotation).coeffs()
    # The robot config's seed picks the branch (knees bent forward, not backward).
    for name, angle in robot.config.stance_seed.items():
        q[robot.actuated_q[robot.actuated_joints.index(name)]] = angle
    q[robot.held_q] = robot.held_angles
    targets = (left, right)
    sole_frames = robot.sole_frames
    residual = np.inf
    for _ in range(max_iterations):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jcom = pin.jacobianCenterOfMass(model, data, q, False)
        rows, jacs = [], []
        for frame, target in zip(sole_frames, targets, strict=True):
            error = pin.log6(target.actInv(data.oMf[frame])).vector
            rows.append(error)
            jlocal = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL)
            jacs.append(pin.Jlog6(target.actInv(data.oMf[frame])) @ jlocal)
        rows.append(data.com[0] - com_target)
        jacs.append(jcom)
        base_error = pin.log3(base_rotation.T @ data.oMf[robot.base_frame].rotation)
        rows.append(base_error)
        jbase = pin.getFrameJacobian(model, data, robot.base_frame, pin.ReferenceFrame.LOCAL)[3:]
        jacs.append(pin.Jlog3(base_rotation.T @ data.oMf[robot.base_frame].rotation) @ jbase)
        error = np.concatenate(rows)
        residual = float(np.linalg.norm(error))
        if residual < tolerance:
            break
        jac = np.vstack(jacs)[:, free]
        step = np.linalg.lstsq(jac, -error, rcond=None)[0]
        dv = np.zeros(robot.nv)
        dv[free] = step
        q = pin.integrate(model, q, dv)
    if residual > 1e-8:
        raise ConfigError(
            f"stance: no configuration reaches it (IK residual {residual:.2e}); "
            "check the feet placement and com_height"
        )
    joints = q[robot.actuated_q]
    outside = [
        robot.actuated_joints[i]
        for i in np.flatnonzero((joints < robot.lower_limit) | (joints > robot.upper_limit))
    ]
    if outside:
        raise ConfigError(f"stance: reaching it needs joints beyond their range: {outside}")
    return q


def to_mujoco_qpos(q: np.ndarray) -> np.ndarray:
    """Pinocchio q to MuJoCo qpos: quaternion (x, y, z, w) -> (w, x, y, z)."""
    qpos = q.copy()
    qpos[3:7] = [q[6], q[3], q[4], q[5]]
    return qpos
