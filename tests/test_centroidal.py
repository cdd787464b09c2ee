"""The centroidal moment (tasks/centroidal.py): its gains, the moment the balance law asks of
the ground, and the pelvis it keeps upright."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from controller_settings import controller_settings

from tasks.balance import GRAVITY
from tasks.centroidal import (
    centroidal_gains,
    centroidal_inertia,
    pendulum_time_constant,
)
from tasks.controller import DisturbanceRejectionController
from tasks.tick import balance, support
from wbc.config.scenario import CentroidalScope, CopLimit, DistributionKind, load_scenario
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
SCOPE = {False: CentroidalScope.FREE, True: CentroidalScope.STEPPING}


def test_the_gains_put_both_poles_of_the_tilt_at_minus_one_over_two_t(robot, stance_q):
    """I theta'' + D I theta' + K theta = 0 with D = 1/T, K = I / (4 T^2): a double pole
    at -1/(2 T), per axis, with I the centroidal inertia's diagonal."""
    inertia = centroidal_inertia(robot, stance_q)
    np.testing.assert_allclose(inertia, inertia.T, atol=1e-12)
    assert 5.0 < inertia[0, 0] < 30.0 and 5.0 < inertia[1, 1] < 30.0  # a 93 kg, 1.6 m body
    T = 0.15
    gains = centroidal_gains(inertia, T)
    for axis in range(2):
        poles = np.roots([inertia[axis, axis], gains.kd * inertia[axis, axis], gains.kp[axis]])
        np.testing.assert_allclose(poles, -1.0 / (2.0 * T), rtol=1e-6)
    assert pendulum_time_constant(0.85) == pytest.approx(0.5 / math.sqrt(GRAVITY / 0.85))
    with pytest.raises(ValueError):
        centroidal_gains(inertia, 0.0)


def controller(robot, stance_q, T: float | None) -> DisturbanceRejectionController:
    """The balance law alone (no stepping), with the centroidal moment of T, or without."""
    settings = controller_settings(
        robot,
        mu=0.8,
        cop_limit=CopLimit.SUPPORT_POLYGON,
        cop_margin=0.01,
        centroidal=None if T is None else centroidal_gains(centroidal_inertia(robot, stance_q), T),
    )
    return DisturbanceRejectionController(robot, ClosedFormDistribution(), settings, None)


def test_the_ground_is_asked_the_moment_that_turns_the_pelvis_back(robot, stance_q):
    """The pelvis pitched back 4 mrad and rolled 2 mrad (the CoP still inside its limit,
    where the moment acts), the body turning further back: the GAF's moment about the CoM
    at the desired CoP is m = -K theta - D k, of the sign that turns it forward, with the
    CoP and the vertical GAF as without the moment."""
    T = 0.15
    tilt = np.array([0.002, -0.004, 0.0])  # world rotation vector: roll, pitch back
    q = stance_q.copy()
    rotation = pin.exp3(tilt) @ pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    q[3:7] = pin.Quaternion(rotation).coeffs()
    k = np.array([0.2, -0.4, 0.1])  # angular momentum [N m s]
    results = {}
    for on in (False, True):
        tick = controller(robot, stance_q, T if on else None)._tick
        tick.q[:], tick.v[:] = q, 0.0
        pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
        support(tick.ctx, 0, True)  # k = 0 at v = 0: the one asked for instead
        tick.buffers["angular_momentum"][:] = k
        assert not balance(tick.ctx, 0, 0.85, 0.0)  # the CoP inside its limit
        b = tick.buffers
        results[on] = (b["gaf_des"].copy(), b["cop_des"].copy(), b["moment_des"].copy())
        com = b["com_local"].copy()
    gains = centroidal_gains(centroidal_inertia(robot, stance_q), T)
    gaf, cop, moment = results[True]
    gaf_off, cop_off, moment_off = results[False]
    np.testing.assert_array_equal(moment_off, 0.0)
    # The pelvis' own tilt, as the kernel measures it (upright at the pelvis' yaw).
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    base = data.oMf[robot.base_frame].rotation
    yaw = math.atan2(base[1, 0], base[0, 0])
    theta = pin.log3(base @ pin.rpy.rpyToMatrix(0.0, 0.0, yaw).T)
    expected = -gains.kp * theta[:2] - gains.kd * k[:2]
    np.testing.assert_allclose(moment[:2], expected, rtol=1e-9)
    assert moment[1] > 0.0  # back-pitched and turning back: the moment pitches it forward
    np.testing.assert_array_equal(cop, cop_off)
    assert gaf[2] == gaf_off[2]
    lever = np.array([cop[0], cop[1], 0.0]) - com  # support frame: the CoP on the floor
    realised = np.cross(lever, gaf) - np.cross(lever, gaf_off)
    np.testing.assert_allclose(realised[:2], moment[:2], rtol=1e-9, atol=1e-9)


def test_a_side_push_at_the_hip_leaves_the_pelvis_upright():
    """side_push_hip_20Ns: 20 N s at the pelvis, with the QP and the posture objective off
    (so that the moment acts alone): with the moment the pelvis stays within 3 deg of
    upright; without it, it rolls past 20."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    base = load_scenario(path)
    tilts = {}
    for on in (True, False):
        ctrl = base.controller
        controller = ctrl.model_copy(
            update={
                "balance": ctrl.balance.model_copy(update={"centroidal_moment": on}),
                "posture": ctrl.posture.model_copy(update={"enabled": False}),
            }
        )
        scenario = base.model_copy(update={"controller": controller})
        summary = run_scenario(scenario, path.parent, None, DistributionKind.QP).summary
        assert summary.recovered, on
        tilts[on] = summary.survival.max_base_tilt_deg
    assert tilts[True] < 3.0 < 20.0 < tilts[False], tilts


def test_the_angular_momentum_read_follows_the_plants_moments_about_the_com(side_push_hip_qp):
    """Newton-Euler about the CoM on side_push_hip_20Ns (QP, the moment on): the k the
    controller reads from pinocchio changes at the rate of the plant's moments about the
    CoM, (r_P - r_C) x f of MuJoCo's measured GRF at its CoP plus the push's
    (r_push - r_C) x F (horizontal components: the ground's free moment is about z)."""
    scenario, log = side_push_hip_qp
    t, k, com = log["t"], log["angular_momentum"], log["com"]
    force = log["grf_left"] + log["grf_right"]
    cop = np.concatenate([log["cop"], np.zeros((len(t), 1))], axis=1)
    moment = np.cross(cop - com, force)
    (push,) = scenario.pushes
    on = (t >= push.start - 1e-9) & (t < push.start + push.duration - 1e-9)
    push_force = np.where(on[:, None], np.asarray(push.force), 0.0)
    moment += np.cross(log["base_position"] - com, push_force)  # at the pelvis origin
    rate = np.diff(k, axis=0) / np.diff(t)[:, None]
    error = np.abs(rate - moment[:-1])[:, :2]
    during = on[:-1]
    after = t[:-1] > push.start + push.duration + 0.1
    peak = np.abs(moment[:-1][during, :2]).max()
    assert peak > 10.0  # the push does turn the robot
    assert np.median(error[during]) < 0.01 * peak
    assert error[after].max() < 0.01 * np.abs(moment[:-1][after, :2]).max()


def test_stepping_asks_the_moment_at_the_cop_limit_once_a_step_is_coming(robot, stance_q):
    """The CoM running back at 1 m/s puts the CoP at its limit and the capture point out of
    the CoP region: there the default asks no moment (the balance law has all of the CoP),
    `stepping` asks m = -D k (the pelvis upright, theta = 0), by moving the horizontal GAF
    off the CoM: the CoP stays. At 0.2 m/s the CoP is still limited but the capture point
    is inside: balancing alone can stop the CoM, and `stepping` asks nothing either."""
    T = 0.15
    k = np.array([0.0, -6.0, 0.0])  # turning back, as after a push at the chest [N m s]
    inertia = centroidal_inertia(robot, stance_q)
    results = {}
    for speed in (1.0, 0.2):
        for stepping in (False, True):
            settings = controller_settings(
                robot,
                mu=0.8,
                cop_limit=CopLimit.SUPPORT_POLYGON,
                cop_margin=0.01,
                centroidal=centroidal_gains(inertia, T, SCOPE[stepping]),
            )
            controller = DisturbanceRejectionController(
                robot, ClosedFormDistribution(), settings, None
            )
            tick = controller._tick
            tick.q[:], tick.v[:] = stance_q, 0.0
            tick.v[0] = -speed  # base frame = world at the stance
            pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
            excess = support(tick.ctx, 0, True)
            tick.buffers["angular_momentum"][:] = k
            assert balance(tick.ctx, 0, 0.85, 0.0)  # the CoP at its limit
            b = tick.buffers
            results[speed, stepping] = (
                b["gaf_des"].copy(),
                b["cop_des"].copy(),
                b["moment_des"].copy(),
                excess,
            )
            z = b["com_local"][2]
    np.testing.assert_array_equal(results[1.0, False][2], 0.0)
    gaf, cop, moment, excess = results[1.0, True]
    assert excess > 0.0
    np.testing.assert_allclose(moment[:2], -(1.0 / T) * k[:2], atol=1e-9)
    assert moment[1] > 0.0  # turns the body forward
    np.testing.assert_array_equal(cop, results[1.0, False][1])
    # f_x less by m_y / z: the GAF's line passes below the CoM (ground moment +y)
    assert gaf[0] == pytest.approx(results[1.0, False][0][0] - moment[1] / z, abs=1e-9)
    assert results[0.2, True][3] == 0.0  # the capture point inside its region
    np.testing.assert_array_equal(results[0.2, True][2], 0.0)
    np.testing.assert_array_equal(results[0.2, True][0], results[0.2, False][0])
