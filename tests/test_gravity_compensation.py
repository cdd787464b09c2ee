"""Section II: at rest, eq. (16) with f_P = M g is exact gravity compensation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import references as ref
from controller_settings import controller_settings

from tasks.balance import GRAVITY
from tasks.controller import DisturbanceRejectionController
from wbc.distribution.closed_form import ClosedFormDistribution, closed_form_forces
from wbc.distribution.types import DistributionRequest
from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading


def static_residual(
    robot: RobotModel, q: np.ndarray, tau: np.ndarray, forces, frames
) -> np.ndarray:
    """g(q) - S^T tau - sum_j J_j^T f_j: zero iff (q, tau, forces) is a static equilibrium."""
    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    pin.computeJointJacobians(robot.model, robot.data, q)
    pin.updateFramePlacements(robot.model, robot.data)
    generalized = np.zeros(robot.nv)
    generalized[robot.actuated_v] = tau
    for frame, force in zip(frames, forces, strict=True):
        generalized += ref.frame_jacobian(robot, frame)[:3].T @ force
    return gravity - generalized


def closed_form_at_rest(robot, q, support_force: float):
    """Eq. (15) then eq. (16) at rest for a vertical f_P, CoP under the CoM.

    Returns:
        (tau, forces, residual of the static equilibrium).
    """
    points, jacobian, soles, com, _ = ref.contact_kinematics(robot, q, np.zeros(robot.nv))
    centre = soles.mean(axis=0)  # both feet support: the support frame's origin
    request = DistributionRequest(
        contact_points=points - centre,
        foot_of_point=robot.point_foot,
        gaf_des=np.array([0.0, 0.0, support_force]),
        cop_des=(com - centre)[:2],  # CoM above the centre
        mu=1.0,
    )
    forces = closed_form_forces(request)
    # Eq. (16) at rest: tau = -J_S[:, actuated]^T f (reaction convention), no damping.
    tau = -jacobian[:, robot.actuated_v].T @ forces.ravel()
    frames = [f for feet in robot.contact_frames for f in feet]
    return tau, forces, static_residual(robot, q, tau, forces, frames)


def test_closed_form_torques_are_gravity_torques_at_rest(robot, stance_q):
    # f_P = f_u + M g with f_u = 0.
    tau, _, residual = closed_form_at_rest(robot, stance_q, robot.total_mass * GRAVITY)
    # Joint rows: the commanded torques are pinocchio's gravity torques net of the contact
    # forces; base rows: the contact forces balance the weight and its moment.
    assert np.max(np.abs(residual[6:])) < 1e-6
    assert np.max(np.abs(residual[:6])) < 1e-6
    # Not trivially zero: the legs carry real gravity torques.
    assert np.max(np.abs(tau)) > 10.0


def test_wrong_support_force_breaks_equilibrium(robot, stance_q):
    """The same check fails when f_P is not the weight: the test can fail."""
    _, _, residual = closed_form_at_rest(robot, stance_q, 0.9 * robot.total_mass * GRAVITY)
    assert abs(residual[2]) > 50.0  # vertical base row: 10 % of the weight unbalanced


def test_balance_controller_at_rest_commands_gravity_compensation(robot, stance_q):
    """The whole tick (balance law, distribution, torque map, attitude) at the stance."""
    n_a = len(robot.actuated_joints)
    settings = controller_settings(robot)
    controller = DisturbanceRejectionController(robot, ClosedFormDistribution(), settings)
    q = stance_q
    reading = SensorReading(
        time=0.0,
        joint_position=q[robot.actuated_q],
        joint_velocity=np.zeros(n_a),
        base_quaternion_wxyz=np.array([q[6], q[3], q[4], q[5]]),
        base_angular_velocity=np.zeros(3),
        base_position=q[:3],
        base_linear_velocity=np.zeros(3),
    )
    out = controller.step(reading)
    assert np.allclose(out.balance.f_u, 0.0, atol=1e-4)  # stance IK put the CoM on target
    frames = [f for feet in robot.contact_frames for f in feet]
    residual = static_residual(robot, q, out.tau_commanded, out.distribution.forces, frames)
    assert np.max(np.abs(residual)) < 1e-3  # f_u ~ 1e-5 N leaves ~1e-5 N m
    assert np.allclose(out.tau, out.tau_commanded)  # no saturation at rest
