"""Feet on their footprints (tasks/tick.py: `_footing`, `_sole_pd`): a supporting foot
lifted off the floor is pulled back onto its footprint by the swing's PD, and the swing
foot goes down its last centimetre at rest across the floor."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import references as ref
from controller_settings import controller_settings
from paper_stance import paper_stance_push
from stepping_settings import stepping_settings

from tasks.controller import DisturbanceRejectionController
from tasks.stepping import SwingGains, SwingTarget
from tasks.tick import FOOTPRINT_LIFT, balance, posture, support
from wbc.config.scenario import CopLimit
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
SHAPED = SwingGains(kp=0.0, kd=0.0, kp_rot=0.0, kd_rot=0.0, frequency=25.0, max_mass=12.0)


def controller(robot, hold: bool, touchdown: float) -> DisturbanceRejectionController:
    settings = controller_settings(robot, mu=0.8, cop_limit=CopLimit.SUPPORT_POLYGON)
    stepping = stepping_settings(gains=SHAPED, footprint_hold=hold, touchdown_height=touchdown)
    return DisturbanceRejectionController(robot, ClosedFormDistribution(), settings, stepping)


def tick_once(ctl, q, v, layout, target=None) -> np.ndarray:
    """support, balance and posture of one layout at (q, v): the torques beside eq. (16)."""
    tick = ctl._tick
    tick.q[:], tick.v[:] = q, v
    pin.jacobianCenterOfMass(ctl.robot.model, ctl.robot.data, tick.q, False)
    support(tick.ctx, layout.index, True)
    balance(tick.ctx, layout.index, 0.85, 0.0)
    tick.dynamics_pass(mass_matrix=True)
    if target is not None:
        tick.set_swing_target(target)
    posture(tick.ctx, layout.index, False)
    return tick.buffers["extra"].copy()


def lifted_left(robot, stance_q) -> np.ndarray:
    """The stance with the left knee bent 0.15 rad, hip and ankle pitched back by half of
    it each: the left sole about 1 cm up, near level."""
    q = stance_q.copy()
    for joint, change in (("left_knee", 0.15), ("left_hip_pitch", -0.075)):
        q[robot.model.joints[robot.model.getJointId(joint)].idx_q] += change
    q[robot.model.joints[robot.model.getJointId("left_ankle_pitch")].idx_q] -= 0.075
    return q


def test_a_lifted_supporting_foot_is_set_down_on_its_footprint(robot, stance_q):
    """Both feet down at the stance: their footprints are the floor under them and their
    yaws, none lifted. The left sole raised: it is lifted (and only it), and the hold adds
    the swing's PD (the numpy reference) towards the floor below it, at rest across, flat
    at its yaw, to its leg alone; its acceleration points down at the floor. Without the
    hold, or with a step needed (the capture point out of its region), nothing is added."""
    ctl, off = controller(robot, True, 0.0), controller(robot, False, 0.0)
    both = next(lay for lay in ctl.layouts if len(lay.feet) == len(robot.foot_names))
    zero = np.zeros(robot.nv)
    for c in (ctl, off):
        tick_once(c, stance_q, zero, both)
    tick = ctl._tick
    prints, lifted = tick.buffers["footprints"], tick.buffers["lifted"]
    points, _, _, _, _ = ref.contact_kinematics(robot, stance_q, zero)
    for f, frame in enumerate(robot.sole_frames):
        rotation = robot.data.oMf[frame].rotation
        np.testing.assert_allclose(prints[f, 0], points[robot.point_foot == f, 2].min(), atol=1e-12)
        np.testing.assert_allclose(prints[f, 1], np.arctan2(rotation[1, 0], rotation[0, 0]))
    assert not lifted.any()
    q = lifted_left(robot, stance_q)
    held, free = tick_once(ctl, q, zero, both), tick_once(off, q, zero, both)
    left = robot.foot_names.index("left")
    assert lifted[left] == 1.0 and lifted[1 - left] == 0.0 and tick.holding[0] == 1.0
    assert not off._tick.holding[0]
    ref.contact_kinematics(robot, q, zero)
    sole = robot.data.oMf[robot.sole_frames[left]].translation
    assert sole[2] - prints[left, 0] > 2 * FOOTPRINT_LIFT  # the leg's change lifted it
    target = SwingTarget(
        position=np.r_[sole[:2], prints[left, 0]],
        velocity=np.zeros(3),
        rotation=ref.upright(prints[left, 1]),
        acceleration=np.zeros(3),
    )
    expected = np.zeros(len(robot.actuated_v))
    rows = robot.leg_rows[left]
    expected[rows] = ref.swing_pd(robot, q, zero, left, target, SHAPED)
    np.testing.assert_allclose(held - free, expected, rtol=1e-9, atol=1e-9)
    # The sole's acceleration from the hold alone, the leg's inertia: down, to the floor.
    mass = pin.crba(robot.model, robot.model.createData(), q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    leg_v = robot.actuated_v[rows]
    jacobian = ref.frame_jacobian(robot, robot.sole_frames[left])[:, leg_v]
    accel = jacobian @ np.linalg.solve(mass[np.ix_(leg_v, leg_v)], expected[rows])
    assert accel[2] < 0.0
    # Pushed forward at 1 m/s, the capture point 0.3 m ahead: a step is needed, no hold.
    fast = zero.copy()
    fast[0] = 1.0
    tick_once(ctl, q, fast, both)
    assert tick.buffers["gate_excess"][0] > 0.0 and lifted[left] == 1.0
    assert not tick.holding[0]


def test_the_swing_foot_goes_down_its_last_centimetre_at_rest_across(robot, stance_q):
    """A swing foot within the touchdown height of the floor, going down: its PD is the one
    of a target at the sole's own place across, at rest across, without feed-forward there
    (the same kernel without the rule); above that height, or going up, the rule is off."""
    on, off = controller(robot, True, 0.01), controller(robot, True, 0.0)
    swing = next(lay for lay in on.layouts if lay.swing >= 0)
    both = next(lay for lay in on.layouts if len(lay.feet) == len(robot.foot_names))
    zero = np.zeros(robot.nv)
    for c in (on, off):
        tick_once(c, stance_q, zero, both)  # the footprints of the stance
    rng = np.random.default_rng(5)
    frame = robot.sole_frames[swing.swing]
    for rise, down in ((0.004, True), (0.004, False), (0.03, True)):
        q = stance_q.copy()
        v = rng.normal(scale=0.2, size=robot.nv)
        ref.contact_kinematics(robot, q, v)
        jacobian = ref.frame_jacobian(robot, frame)
        # The swing leg's rates that move its sole at (0.4, -0.3, -+0.2) m/s, turning none.
        leg_v = robot.actuated_v[robot.leg_rows[swing.swing]]
        wanted = np.r_[0.4, -0.3, -0.2 if down else 0.2, 0.0, 0.0, 0.0]
        rest = jacobian @ v - jacobian[:, leg_v] @ v[leg_v]
        v[leg_v] = np.linalg.lstsq(jacobian[:, leg_v], wanted - rest, rcond=None)[0]
        q[2] += rise  # the whole robot up: the sole `rise` above the recorded floor
        ref.contact_kinematics(robot, q, v)
        sole = robot.data.oMf[frame].translation.copy()
        target = SwingTarget(
            position=sole + np.array([0.1, 0.05, -0.02]),
            velocity=np.array([0.3, 0.2, -0.1]),
            rotation=np.eye(3),
            acceleration=np.array([2.0, -1.0, 0.5]),
        )
        across = replace(
            target,
            position=np.r_[sole[:2], target.position[2]],
            velocity=np.r_[0.0, 0.0, target.velocity[2]],
            acceleration=np.r_[0.0, 0.0, target.acceleration[2]],
        )
        alighting = rise < 0.01 and down
        got = tick_once(on, q, v, swing, target)
        same = tick_once(off, q, v, swing, across if alighting else target)
        np.testing.assert_allclose(got, same, rtol=1e-9, atol=1e-9)
        if alighting:  # and the rule changed them
            assert not np.allclose(got, tick_once(off, q, v, swing, target))


@pytest.mark.parametrize("hold", [True, False])
def test_the_hold_keeps_the_kept_foot_from_landing_sliding(hold):
    """72.5 N s to the back and right in the paper's stance: after the side step the kept
    (left) foot, carrying next to nothing, rolls off the floor; held onto its footprint it
    slides 6.6 mm once loaded again, without the hold 1.07 cm (the `clean` bound: 1 cm)."""
    stepping = {"enabled": True, "footprint_hold": hold}
    scenario = paper_stance_push(292.5, 72.5, 4.0, {"distribution": "qp", "stepping": stepping})
    result = run_scenario(scenario, SCENARIOS, None)
    survival = result.summary.survival
    assert result.summary.recovered and result.summary.steps == 1
    assert (survival.max_loaded_foot_slide_m < 0.007) == hold
    assert (survival.max_loaded_foot_slide_m > 0.01) == (not hold)


def test_the_swing_foot_meets_the_floor_slower_across():
    """70 N s to the left in the paper's stance: the left foot steps out 0.53 m in 0.25 s
    while the pelvis moves on above it. Going down its last centimetre at rest across, it
    meets the floor at 0.68 m/s across instead of 0.97 and slides 6.5 mm instead of 8.6."""
    speeds = {}
    for height in (0.01, 0.0):
        stepping = {"enabled": True, "touchdown_height": height}
        scenario = paper_stance_push(90.0, 70.0, 4.0, {"distribution": "qp", "stepping": stepping})
        result = run_scenario(scenario, SCENARIOS, None)
        survival = result.summary.survival
        assert result.summary.recovered and result.summary.steps == 1
        assert survival.max_landing_speed_foot == "left"
        speeds[height] = survival.max_landing_speed_m_s
    assert speeds[0.01] < 0.8 * speeds[0.0]
