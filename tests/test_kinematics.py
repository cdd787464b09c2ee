"""The tick's one-pass kinematics and the sensors' conversion against pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import references as ref

from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading, rotate_into_frame, to_configuration


def test_points_and_contact_jacobian_match_per_frame_pinocchio(robot):
    """The tick's kinematics (`place_feet_into` on the pass's data.J and the feet's joint
    placements) at random configurations, far from any stance: pinocchio's frame calls."""
    from test_tick import make_controller, pass_of

    from tasks.tick import support

    controller = make_controller(robot, closed_form=False)
    b = controller._tick.buffers
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        v = rng.normal(size=robot.nv)
        pass_of(controller, q, v)
        support(controller._tick.ctx, 0, True)
        ref.assert_contact_kinematics(b, robot, q, v)
        for i, frame in enumerate(robot.sole_frames):
            rotation = robot.data.oMf[frame].rotation
            yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
            assert abs(np.angle(np.exp(1j * (b["yaw"][i] - yaw)))) < 1e-12


def test_frame_orientation_is_pinocchios_frame_rotation_and_angular_jacobian(robot):
    """`frame_orientation` (the parent joint's placement after the pass and data.J) of
    the torso is what pinocchio's frame calls give, bit for bit, at random configurations."""
    from wbc.model.frame_kinematics import frame_orientation

    model, data = robot.model, robot.data
    joint = model.frames[robot.torso_frame].parentJoint
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(robot.nq), np.ones(robot.nq))
        pin.jacobianCenterOfMass(model, data, q, False)
        placement = data.oMi[joint].homogeneous
        rotation, angular = frame_orientation(
            placement, robot.torso_in_joint, data.J, robot.torso_chain
        )
        pin.updateFramePlacements(model, data)
        expected = pin.getFrameJacobian(model, data, robot.torso_frame, ref.LWA)
        np.testing.assert_array_equal(rotation, data.oMf[robot.torso_frame].rotation)
        np.testing.assert_array_equal(angular, expected[3:])


def test_support_rows_pick_the_supporting_feet(robot):
    right = robot.support_rows(("right",))
    assert right.points.tolist() == np.flatnonzero(robot.point_foot == 1).tolist()
    assert right.jacobian.tolist() == [3 * p + i for p in right.points for i in range(3)]
    swapped = robot.support_rows(("right", "left"))
    assert swapped.foot_of_point.tolist() == [0] * 4 + [1] * 4
    assert robot.support_rows(robot.foot_names).every_foot


def test_world_velocity_into_the_base_frame():
    rng = np.random.default_rng(5)
    for _ in range(100):
        wxyz = rng.normal(size=4)
        wxyz /= np.linalg.norm(wxyz)
        a = rng.normal(size=3)
        rotation = pin.Quaternion(wxyz[0], *wxyz[1:]).toRotationMatrix()
        np.testing.assert_allclose(
            rotate_into_frame(tuple(wxyz), tuple(a.tolist())), rotation.T @ a
        )


def test_configuration_from_sensors(robot, stance_q):
    n_a = len(robot.actuated_joints)
    rng = np.random.default_rng(0)
    reading = SensorReading(
        time=0.0,
        joint_position=stance_q[robot.actuated_q],
        joint_velocity=rng.normal(size=n_a),
        base_quaternion_wxyz=np.array([stance_q[6], *stance_q[3:6]]),
        base_angular_velocity=rng.normal(size=3),
        base_position=stance_q[:3],
        base_linear_velocity=rng.normal(size=3),
    )
    q, v = to_configuration(reading, robot.nq, robot.nv, robot.actuated_q, robot.actuated_v)
    np.testing.assert_array_equal(q, stance_q)
    rotation = pin.Quaternion(stance_q[3:7]).toRotationMatrix()
    np.testing.assert_allclose(v[:3], rotation.T @ reading.base_linear_velocity, atol=1e-15)
    np.testing.assert_array_equal(v[robot.actuated_v], reading.joint_velocity)


def test_symmetric_block_is_the_mass_matrix_block(robot: RobotModel, stance_q: np.ndarray):
    """symmetric_block of pinocchio's crba (upper triangle only) is the block of the whole
    mass matrix, for the legs' velocity indices and for a shuffled set."""
    from wbc.model.mass_matrix import symmetric_block

    rng = np.random.default_rng(3)
    data = robot.model.createData()
    for _ in range(5):
        q = pin.integrate(robot.model, stance_q, rng.normal(0.0, 0.3, robot.nv))
        upper = pin.crba(robot.model, data, q).copy()
        full = np.triu(upper) + np.triu(upper, 1).T
        np.testing.assert_allclose(full, full.T)
        for leg in (robot.actuated_v[rows] for rows in robot.leg_rows):
            assert np.array_equal(symmetric_block(upper, leg), full[np.ix_(leg, leg)])
        shuffled = rng.permutation(robot.nv)[:9]
        assert np.array_equal(symmetric_block(upper, shuffled), full[np.ix_(shuffled, shuffled)])


def test_one_pass_gives_the_joint_jacobians_of_compute_joint_jacobians(robot):
    """The tick's one pinocchio call (jacobianCenterOfMass with q) leaves data.J, the
    joint placements and the CoM as computeJointJacobians then jacobianCenterOfMass do,
    bit for bit."""
    model = robot.model
    one, two = model.createData(), model.createData()
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(robot.nq), np.ones(robot.nq))
        com_jacobian = pin.jacobianCenterOfMass(model, one, q, False)
        pin.computeJointJacobians(model, two, q)
        assert com_jacobian.tobytes() == pin.jacobianCenterOfMass(model, two, False).tobytes()
        assert one.J.tobytes() == two.J.tobytes()
        assert one.com[0].tobytes() == two.com[0].tobytes()
        for joint in range(model.njoints):
            assert one.oMi[joint].homogeneous.tobytes() == two.oMi[joint].homogeneous.tobytes()
