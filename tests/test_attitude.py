"""The torso attitude PD (Section III-A): the compiled law against pinocchio's log3."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from tasks.attitude import AttitudeGains, _attitude_torques, rotation_vector, yaw_rotation


def random_rotations(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = [
        pin.Quaternion(q / np.linalg.norm(q)).toRotationMatrix() for q in rng.normal(size=(n, 4))
    ]
    # near the identity and near a half turn, where log is delicate
    for angle in (1e-9, 1e-6, 0.3, np.pi - 1e-6, np.pi):
        axis = rng.normal(size=3)
        out.append(pin.exp3(angle * axis / np.linalg.norm(axis)))
    return out


def test_rotation_vector_is_log3():
    rng = np.random.default_rng(11)
    for rotation in random_rotations(rng, 500):
        expected = pin.log3(rotation)
        got = rotation_vector(rotation)
        if np.linalg.norm(expected) > np.pi - 1e-5:  # a half turn: +-axis are both right
            np.testing.assert_allclose(pin.exp3(got), rotation, atol=1e-9)
        else:
            np.testing.assert_allclose(got, expected, atol=1e-9)


def test_attitude_torques_are_the_pd_moment_through_the_jacobian():
    rng = np.random.default_rng(12)
    gains = AttitudeGains(kp=10.0, kd=10.0)
    torso_v = np.array([6, 7, 8])
    for rotation in random_rotations(rng, 100):
        jacobian = rng.normal(size=(3, 21))
        v = rng.normal(size=21)
        heading = rng.uniform(-np.pi, np.pi)
        error = pin.log3(rotation @ yaw_rotation(heading).T)
        moment = -gains.kp * error - gains.kd * (jacobian @ v)
        expected = jacobian[:, torso_v].T @ moment
        got = _attitude_torques(
            rotation, jacobian, v, torso_v, heading, gains.kp, gains.kd, np.zeros(3)
        )
        if np.linalg.norm(error) < np.pi - 1e-5:
            np.testing.assert_allclose(got, expected, atol=1e-8)


def test_upright_at_the_heading_gives_no_torque():
    gains = AttitudeGains(kp=10.0, kd=10.0)
    jacobian, torso_v = np.eye(3, 21, 6), np.array([6, 7, 8])
    torques = _attitude_torques(
        yaw_rotation(0.4), jacobian, np.zeros(21), torso_v, 0.4, gains.kp, gains.kd, np.zeros(3)
    )
    np.testing.assert_allclose(torques, 0.0, atol=1e-12)
