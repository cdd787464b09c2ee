"""The posture objective (tasks/posture.py): the couple on the pelvis by virtual work, the
gains' time constant, and the pelvis upright after a side push."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tasks.attitude import yaw_rotation
from tasks.posture import (
    PostureGains,
    pelvis_couple_torques,
    posture_gains,
    posture_moments,
    tilt_model,
)
from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import run_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def tilted_state(robot, stance_q, rng):
    q = stance_q.copy()
    q[robot.actuated_q] += rng.normal(scale=0.1, size=len(robot.actuated_q))
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    q[3:7] = pin.Quaternion(rotation @ pin.exp3(rng.normal(scale=0.2, size=3))).coeffs()
    return q


@pytest.mark.parametrize("foot", [0, 1])
def test_couple_is_the_asked_moment_on_the_pelvis(robot, stance_q, foot):
    """With the sole fixed, the leg's torques equal a pure couple m on the pelvis: S^T tau
    = [0; R^T m] + J_sole^T lambda for a sole wrench lambda, so along every motion that
    keeps the sole still they do the work of m on the pelvis' world angular velocity."""
    rng = np.random.default_rng(7)
    model, data = robot.model, robot.model.createData()
    leg_v = robot.actuated_v[robot.leg_rows[foot]]
    for _ in range(5):
        q = tilted_state(robot, stance_q, rng)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jacobian = pin.getFrameJacobian(model, data, robot.sole_frames[foot], LWA)
        rotation = data.oMf[robot.base_frame].rotation
        moment = rng.normal(scale=20.0, size=3)
        tau = pelvis_couple_torques(jacobian, leg_v, rotation, moment)
        generalized = np.zeros(robot.nv)
        generalized[leg_v] = tau
        generalized[3:6] -= rotation.T @ moment
        wrench, *_ = np.linalg.lstsq(jacobian.T, generalized, rcond=None)
        np.testing.assert_allclose(jacobian.T @ wrench, generalized, atol=1e-9)
        _, singular, rows = np.linalg.svd(jacobian)
        for v in rows[np.count_nonzero(singular > 1e-9) :]:  # the sole stays still
            omega = rotation @ v[3:6]
            assert tau @ v[leg_v] == pytest.approx(moment @ omega, abs=1e-9)
        assert np.linalg.norm(tau) > 1.0


def test_gains_put_every_tilt_mode_at_the_time_constant(robot, stance_q):
    """Per axis, M s^2 + (D + C) s + K = 0 has every root's real part at or below -1/T and
    the slowest at -1/T, with K and C symmetric and positive (semi-)definite: a passive
    spring and damper. Any less stiffness, and some mode is slower."""
    T = 0.5
    model = tilt_model(robot, stance_q, robot.damping)
    gains = posture_gains(model, T)
    for axis in range(2):
        inertia, damping = model.inertia[axis], model.damping[axis]
        stiffness, added = gains.stiffness[axis], gains.damping[axis]
        for matrix in (stiffness, added):
            np.testing.assert_allclose(matrix, matrix.T, atol=1e-12)
        assert np.linalg.eigvalsh(stiffness).min() > 0.0
        assert np.linalg.eigvalsh(added).min() > -1e-9
        slowest = max(pole.real for pole in quadratic_poles(inertia, damping + added, stiffness))
        assert slowest == pytest.approx(-1.0 / T, abs=1e-6)
        weaker = quadratic_poles(inertia, damping + added, 0.9 * stiffness)
        assert max(pole.real for pole in weaker) > -1.0 / T
    # D alone damps the pelvis beyond 2 M / T: C adds no damping along some direction.
    assert min(np.linalg.eigvalsh(gains.damping[axis]).min() for axis in range(2)) < 1e-9


def quadratic_poles(inertia, damping, stiffness) -> np.ndarray:
    """The roots s of det(M s^2 + C s + K) = 0."""
    n = len(inertia)
    state = np.block(
        [
            [np.zeros((n, n)), np.eye(n)],
            [-np.linalg.solve(inertia, stiffness), -np.linalg.solve(inertia, damping)],
        ]
    )
    return np.linalg.eigvals(state)


def test_moments_do_the_work_of_the_generalized_force():
    """The couple m_p on the pelvis and the torso-joint moment m_t (reaction -m_t on the
    pelvis) do the power Q . theta' with Q = -K theta - C theta' in the heading frame."""
    rng = np.random.default_rng(5)
    gains = PostureGains(rng.normal(size=(2, 2, 2)), rng.normal(size=(2, 2, 2)))
    for _ in range(5):
        heading = rng.uniform(-np.pi, np.pi)
        upright = yaw_rotation(heading)
        tilts = rng.normal(scale=0.1, size=(2, 2))  # [body, axis] in the heading frame
        rates = rng.normal(size=(2, 3))  # world angular velocities
        rotations = [pin.exp3(upright @ np.r_[tilt, 0.0]) @ upright for tilt in tilts]
        m_p, m_t = posture_moments(rotations[0], rates[0], rotations[1], rates[1], heading, *gains)
        assert m_p[2] == 0.0 and m_t[2] == 0.0
        local = rates @ upright  # heading-frame rates, rows per body
        power = 0.0
        for axis in range(2):
            theta, theta_rate = tilts[:, axis], local[:, axis]
            force = -gains.stiffness[axis] @ theta - gains.damping[axis] @ theta_rate
            power += force @ theta_rate
        assert (m_p - m_t) @ rates[0] + m_t @ rates[1] == pytest.approx(power, rel=1e-9)


def test_closed_loop_tilts_decay_with_the_time_constant(robot, stance_q):
    """The whole robot linearized at the stance, both soles and the CoM held (the balance
    task) and the yaws still: with the couple as a moment on the base and the torso moment
    through the torso joints, every remaining mode decays at least as e^(-t/T)."""
    T = 0.5
    gains = posture_gains(tilt_model(robot, stance_q, robot.damping), T)
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, stance_q)
    pin.updateFramePlacements(model, data)
    mass = pin.crba(model, data, stance_q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    pelvis = pin.getFrameJacobian(model, data, robot.base_frame, LWA)[3:]
    torso = pin.getFrameJacobian(model, data, robot.torso_frame, LWA)[3:]
    held = np.vstack(
        [
            *(pin.getFrameJacobian(model, data, sole, LWA) for sole in robot.sole_frames),
            pin.jacobianCenterOfMass(model, data, stance_q),
            pelvis[2],
            torso[2],
        ]
    )
    _, singular, rows = np.linalg.svd(held)
    basis = rows[np.count_nonzero(singular > 1e-9 * singular[0]) :].T
    torso_joints = np.zeros_like(torso)
    torso_v = robot.actuated_v[robot.torso_joint_rows]
    torso_joints[:, torso_v] = torso[:, torso_v]
    stiffness = np.zeros((robot.nv, robot.nv))
    damping = np.zeros((robot.nv, robot.nv))
    damping[robot.actuated_v, robot.actuated_v] = robot.damping
    for axis in range(2):
        tilt = np.vstack([pelvis[axis], torso[axis]])  # v -> (pelvis, torso) tilt rates
        # Q -> generalized force: the couple Q_p + Q_t on the base, Q_t on the torso joints
        unit = np.eye(3)[axis]
        to_force = pelvis.T @ np.outer(unit, [1.0, 1.0]) + torso_joints.T @ np.outer(
            unit, [0.0, 1.0]
        )
        stiffness += to_force @ gains.stiffness[axis] @ tilt
        damping += to_force @ gains.damping[axis] @ tilt
    poles = quadratic_poles(
        basis.T @ mass @ basis, basis.T @ damping @ basis, basis.T @ stiffness @ basis
    )
    assert len(poles) == 8  # two tilts of two bodies, position and rate
    assert poles.real.max() <= -1.0 / T + 1e-6


def pelvis_tilt_after(posture: bool, after_s: float) -> float:
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path)
    controller = scenario.controller.model_copy(
        update={"posture": scenario.controller.posture.model_copy(update={"enabled": posture})}
    )
    push_end = scenario.pushes[0].start + scenario.pushes[0].duration
    scenario = scenario.model_copy(
        update={"duration": push_end + after_s + 0.2, "controller": controller}
    )
    result = run_scenario(scenario, path.parent, None, DistributionKind.QP)
    t = result.log["t"]
    quaternion = result.log["qpos"][:, 3:7]  # MuJoCo's w, x, y, z
    later = t >= push_end + after_s
    w, x, y = quaternion[later, 0], quaternion[later, 1], quaternion[later, 2]
    z_axis_z = 1.0 - 2.0 * (x * x + y * y) / (w * w + x * x + y * y + quaternion[later, 3] ** 2)
    return float(np.degrees(np.arccos(np.clip(z_axis_z, -1.0, 1.0))).max())


def test_side_push_pelvis_upright_two_seconds_after():
    """Fig. 11's side push at the hip: with the posture objective the pelvis is within 3 deg
    of upright 2 s after the push; without it, the push's roll stays in it."""
    assert pelvis_tilt_after(True, 2.0) < 3.0
    assert pelvis_tilt_after(False, 2.0) > 10.0
