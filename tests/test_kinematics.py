"""The one-pass kinematics of RobotModel.update against pinocchio's per-frame calls."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading, rotate_into_frame, to_configuration


def test_points_and_contact_jacobian_match_per_frame_pinocchio(robot):
    rng = np.random.default_rng(3)
    frames = [f for feet in robot.contact_frames for f in feet]
    for _ in range(20):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        v = rng.normal(size=robot.nv)
        kin = robot.update(q, v)
        pin.computeJointJacobians(robot.model, robot.data, q)
        pin.updateFramePlacements(robot.model, robot.data)
        com_jac = pin.jacobianCenterOfMass(robot.model, robot.data, q, False)
        points = np.array([robot.data.oMf[f].translation for f in frames])
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        jac = np.vstack(
            [pin.getFrameJacobian(robot.model, robot.data, f, lwa)[:3] - com_jac for f in frames]
        )
        np.testing.assert_allclose(kin.points, points, atol=1e-12)
        np.testing.assert_allclose(kin.contact_jacobian, jac, atol=1e-12)
        np.testing.assert_allclose(kin.com_vel, com_jac @ v, atol=1e-12)
        for i, frame in enumerate(robot.sole_frames):
            sole = robot.data.oMf[frame]
            np.testing.assert_allclose(kin.soles[i], sole.translation, atol=1e-12)
            yaw = np.arctan2(sole.rotation[1, 0], sole.rotation[0, 0])
            assert abs(np.angle(np.exp(1j * (kin.sole_yaw[i] - yaw)))) < 1e-12


def test_torso_orientation_is_pinocchios_frame_rotation_and_angular_jacobian(robot):
    """`RobotModel.torso_orientation` (data.J and the torso joint's placement, compiled) is
    what pinocchio's frame calls give, bit for bit, at random configurations: the staged
    and the compiled tick take the torso's attitude this way and must match the calls they
    replaced."""
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for seed in range(20):
        rng = np.random.default_rng(seed)
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        robot.update(q, rng.normal(size=robot.nv))
        rotation, angular = robot.torso_orientation()
        expected_rotation = robot.frame_rotation(robot.torso_frame)
        expected_angular = pin.getFrameJacobian(robot.model, robot.data, robot.torso_frame, lwa)
        np.testing.assert_array_equal(rotation, expected_rotation)
        np.testing.assert_array_equal(angular, expected_angular[3:])


def test_support_rows_pick_the_supporting_feet(robot, stance_q):
    kin = robot.update(stance_q, np.zeros(robot.nv))
    right = robot.support_rows(("right",))
    assert right.points.tolist() == np.flatnonzero(robot.point_foot == 1).tolist()
    per_point = kin.contact_jacobian.reshape(len(robot.point_foot), 3, robot.nv)
    np.testing.assert_array_equal(
        kin.contact_jacobian.take(right.jacobian, 0),
        per_point[right.points].reshape(-1, robot.nv),
    )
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
