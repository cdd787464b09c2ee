"""The posture objective (tasks/posture.py): the couple on the pelvis by virtual work, the
gains' time constant, the supporting legs held off their stops, and the pelvis upright
after a side push, the CoM back at its height after a wide side step."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from paper_stance import paper_stance_push

from tasks.attitude import yaw_rotation
from tasks.posture import (
    STOP_ZONE,
    PostureGains,
    ankle_rows,
    attitude_model,
    pelvis_couple_torques,
    posture_gains,
    posture_moments,
    stop_gains,
    stop_torque,
)
from wbc.config.robot import load_robot
from wbc.config.scenario import DistributionKind, PostureConfig, load_scenario
from wbc.runner.run import posture_settings, run_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def turned_state(robot, stance_q, rng):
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
        q = turned_state(robot, stance_q, rng)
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


def test_gains_put_every_mode_at_the_time_constant(robot, stance_q):
    """M s^2 + (D + C) s + K = 0 has every root's real part at or below -1/T and the
    slowest at -1/T, with K and C symmetric and positive (semi-)definite: a passive
    spring and damper. Any less stiffness, and some mode is slower."""
    T = 0.5
    model = attitude_model(robot, stance_q, robot.damping)
    gains = posture_gains(model, T)
    for matrix in (gains.stiffness, gains.damping):
        np.testing.assert_allclose(matrix, matrix.T, atol=1e-9)
    assert np.linalg.eigvalsh(gains.stiffness).min() > 0.0
    assert np.linalg.eigvalsh(gains.damping).min() > -1e-9
    # D alone damps some direction beyond 2 M / T: C adds nothing along it.
    assert np.linalg.eigvalsh(gains.damping).min() < 1e-9
    poles = quadratic_poles(model.inertia, model.damping + gains.damping, gains.stiffness)
    assert poles.real.max() == pytest.approx(-1.0 / T, abs=1e-6)
    weaker = quadratic_poles(model.inertia, model.damping + gains.damping, 0.9 * gains.stiffness)
    assert weaker.real.max() > -1.0 / T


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
    gains = PostureGains(rng.normal(size=(6, 6)), rng.normal(size=(6, 6)))
    for _ in range(5):
        heading = rng.uniform(-np.pi, np.pi)
        upright = yaw_rotation(heading)
        errors = rng.normal(scale=0.2, size=(2, 3))  # [body, axis] in the heading frame
        rates = rng.normal(size=(2, 3))  # world angular velocities
        rotations = [pin.exp3(upright @ error) @ upright for error in errors]
        m_p, m_t = posture_moments(rotations[0], rates[0], rotations[1], rates[1], heading, *gains)
        theta, theta_rate = errors.T.ravel(), (rates @ upright).T.ravel()  # heading frame
        power = (-gains.stiffness @ theta - gains.damping @ theta_rate) @ theta_rate
        assert (m_p - m_t) @ rates[0] + m_t @ rates[1] == pytest.approx(power, rel=1e-9)


def test_closed_loop_attitudes_decay_with_the_time_constant(robot, stance_q):
    """The whole robot linearized at the stance, both soles and the CoM held (the balance
    task): with the couple as a moment on the base and the torso moment through the torso
    joints, every remaining mode decays at least as e^(-t/T)."""
    T = 0.5
    gains = posture_gains(attitude_model(robot, stance_q, robot.damping), T)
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
        ]
    )
    _, singular, rows = np.linalg.svd(held)
    basis = rows[np.count_nonzero(singular > 1e-9 * singular[0]) :].T
    torso_joints = np.zeros_like(torso)
    torso_v = robot.actuated_v[robot.torso_joint_rows]
    torso_joints[:, torso_v] = torso[:, torso_v]
    # theta' = rates v, theta ordered (pelvis x, torso x, pelvis y, ...); Q -> generalized
    # force: the couple Q_p + Q_t on the base, Q_t through the torso joints
    rates = np.vstack([body[axis] for axis in range(3) for body in (pelvis, torso)])
    to_force = np.zeros((robot.nv, 6))
    for axis in range(3):
        to_force[:, 2 * axis] = pelvis[axis]
        to_force[:, 2 * axis + 1] = pelvis[axis] + torso_joints[axis]
    stiffness = to_force @ gains.stiffness @ rates
    damping = to_force @ gains.damping @ rates
    damping[robot.actuated_v, robot.actuated_v] += robot.damping
    poles = quadratic_poles(
        basis.T @ mass @ basis, basis.T @ damping @ basis, basis.T @ stiffness @ basis
    )
    assert len(poles) == 12  # pelvis' rotation and torso joints, position and rate
    assert poles.real.max() == pytest.approx(-1.0 / T, abs=1e-6)


def test_default_time_constant_is_the_pendulums():
    """Unset, T is the linear inverted pendulum's sqrt(z_C / g), at the controller's CoM
    height (0.294 s at CB's 0.85 m): a mode of e^(-t / T) keeps pace with the CoM's
    divergence e^(t / T); set, it is the scenario's."""
    default = posture_settings(PostureConfig(), 0.85).time_constant
    assert default == pytest.approx(math.sqrt(0.85 / 9.81), rel=1e-12)
    assert posture_settings(PostureConfig(time_constant=0.4), 0.85).time_constant == 0.4
    assert posture_settings(PostureConfig(enabled=False), 0.85) is None


def pelvis_tilt_after(posture: bool, after_s: float, kind: DistributionKind) -> float:
    """The largest tilt of the pelvis from after_s past the side push's end to 0.2 s
    later [deg], the posture objective on or off and the centroidal moment off (the
    objective alone: tests/test_centroidal.py has the moment alone)."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path)
    ctrl = scenario.controller
    controller = ctrl.model_copy(
        update={
            "posture": ctrl.posture.model_copy(update={"enabled": posture}),
            "balance": ctrl.balance.model_copy(update={"centroidal_moment": False}),
        }
    )
    push_end = scenario.pushes[0].start + scenario.pushes[0].duration
    scenario = scenario.model_copy(
        update={"duration": push_end + after_s + 0.2, "controller": controller}
    )
    result = run_scenario(scenario, path.parent, None, kind)
    t = result.log["t"]
    quaternion = result.log["qpos"][:, 3:7]  # MuJoCo's w, x, y, z
    later = t >= push_end + after_s
    w, x, y = quaternion[later, 0], quaternion[later, 1], quaternion[later, 2]
    z_axis_z = 1.0 - 2.0 * (x * x + y * y) / (w * w + x * x + y * y + quaternion[later, 3] ** 2)
    return float(np.degrees(np.arccos(np.clip(z_axis_z, -1.0, 1.0))).max())


@pytest.mark.parametrize("kind", [DistributionKind.QP, DistributionKind.CLOSED_FORM])
def test_side_push_pelvis_upright_two_seconds_after(kind):
    """Fig. 11's side push at the hip: with the posture objective the pelvis is within 3 deg
    of upright 2 s after the push; without it, the push's roll stays in it."""
    assert pelvis_tilt_after(True, 2.0, kind) < 3.0
    assert pelvis_tilt_after(False, 2.0, kind) > 10.0


def test_stop_gains_return_a_joint_critically_damped_at_the_time_constant(robot, stance_q):
    """K = I / T^2 and D = 2 I / T: I q'' = -K q - D q' has its double pole at -1 / T; the
    ankles' joints (the two nearest each sole, CB's ankle pitch and roll) get none."""
    T = 0.3
    gains = stop_gains(robot, stance_q, T)
    mass = pin.crba(robot.model, robot.model.createData(), stance_q)
    inertia = np.array([mass[v, v] for v in robot.actuated_v])
    ankles = ankle_rows(robot, stance_q)
    assert sorted(robot.actuated_joints[a] for a in ankles) == sorted(
        f"{side}_ankle_{axis}" for side in ("left", "right") for axis in ("pitch", "roll")
    )
    inertia[ankles] = 0.0
    np.testing.assert_allclose(gains[:, 0], inertia / T**2, rtol=1e-12)
    np.testing.assert_allclose(gains[:, 1], 2.0 * inertia / T, rtol=1e-12)
    for (k, d), i in zip(gains, inertia, strict=True):
        if i > 0.0:
            np.testing.assert_allclose(np.roots([i, d, k]), [-1.0 / T, -1.0 / T], rtol=1e-6)


def test_stop_torque_pushes_back_into_the_range_and_damps_the_approach():
    """A knee (range [0, 140] deg) stretched onto its extension stop is bent back, harder
    the deeper; the damper brakes only the motion towards the stop; nothing acts outside
    the zone; the upper end alike with the signs turned."""
    lower, upper, k, d = 0.0, math.radians(140.0), 7.0, 4.0
    assert stop_torque(0.0, 0.0, lower, upper, k, d) == pytest.approx(k * STOP_ZONE)
    assert stop_torque(-0.01, 0.0, lower, upper, k, d) == pytest.approx(k * (STOP_ZONE + 0.01))
    assert stop_torque(0.02, -0.5, lower, upper, k, d) == pytest.approx(
        k * (STOP_ZONE - 0.02) + d * 0.5
    )
    assert stop_torque(0.02, 0.5, lower, upper, k, d) == pytest.approx(k * (STOP_ZONE - 0.02))
    assert stop_torque(STOP_ZONE + 1e-6, -3.0, lower, upper, k, d) == 0.0
    assert stop_torque(upper, 0.5, lower, upper, k, d) == pytest.approx(-k * STOP_ZONE - d * 0.5)


def test_a_wide_side_step_leaves_no_knee_on_its_stop():
    """A 52.5 N s push to the right in the paper's stance (the stepping sweep's 270 deg
    cell, QP): after the side step the kept (left) leg lands straight. Held off its stop
    by the objective, its knee bends within 1 s of the touchdown and the posture (pelvis
    and torso within 3 deg, CoM within 1 cm of its height) is back within 2 s; without the
    hold the knee stayed on its stop and the CoM 1.2 cm high for about 4 s."""
    controller = {"distribution": "qp", "stepping": {"enabled": True}}
    scenario = paper_stance_push(270.0, 52.5, 4.5, controller)
    result = run_scenario(scenario, SCENARIOS, None)
    summary = result.summary
    assert summary.recovered and summary.steps == 1
    assert summary.extra["stepping_feet"] == ["right"]
    back = summary.survival.posture_back_after_s
    assert back is not None and back < 2.0
    model = mujoco.MjModel.from_xml_path(str(load_robot("cb").model))
    address = model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")]
    t, knee = result.log["t"], result.log["qpos"][:, address]
    later = t >= summary.touchdown_times_s[0] + 1.0
    assert knee[later].min() > 0.5 * STOP_ZONE


def test_the_crouch_stays_down_until_the_cop_is_free():
    """A 72.5 N s push forward and to the left (22.5 deg) in the paper's stance, QP: one
    step, after which the CoM comes to rest near the edge of the diagonal support with the
    balance law's CoP at its limit until 0.55 s after the touchdown. The recovery (the
    crouch, the pelvis' damping) lasts until that CoP is free: the pelvis stays within 20
    deg. Ended at rest with the CoP still at its limit, the CoM rose at 0.5 m/s and the
    pelvis tipped 21 deg."""
    controller = {"distribution": "qp", "stepping": {"enabled": True}}
    result = run_scenario(paper_stance_push(22.5, 72.5, 3.0, controller), SCENARIOS, None)
    summary = result.summary
    assert summary.recovered and summary.steps == 1
    assert summary.survival.max_base_tilt_deg < 20.0
    log, touchdown = result.log, summary.touchdown_times_s[0]
    limited = np.any(np.abs(log["cop_des"] - log["cop_des_unlimited"]) > 1e-9, axis=1)
    free = np.flatnonzero((log["t"] > touchdown) & ~limited)[0]
    # the CoM target still crouched (0.1 m below 0.85 m) when the CoP comes free
    assert log["com_des"][free, 2] - log["support_centre"][free, 2] < 0.76


def test_at_the_cop_limit_the_torso_joints_hold_the_pelvis(robot):
    """`side_push_step` (QP): after the touchdown the CoM comes to rest over the new left
    foot's outer edge with the balance law's CoP at its limit for 0.3 s, where neither the
    free objective nor the centroidal moment acts. The torso joints carry the pelvis' share
    of the objective against the torso (its reaction turns the pelvis back, and neither the
    CoP nor the floor sees it): the pelvis stays within 20 deg (17.0) and every torso joint
    within its range. Without the hold the pelvis rolled over that foot to 20.5 deg while the
    paper's attitude PD held the torso at 10 deg."""
    scenario = load_scenario(SCENARIOS / "side_push_step.yaml")
    result = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    assert result.summary.recovered and result.summary.steps == 1
    assert result.summary.survival.max_base_tilt_deg < 20.0
    torso = result.log["qpos"][:, robot.actuated_q[robot.torso_joint_rows]]
    assert np.all(torso >= robot.lower_limit[robot.torso_joint_rows])
    assert np.all(torso <= robot.upper_limit[robot.torso_joint_rows])
