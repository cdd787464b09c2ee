"""Stepping beyond the paper's SWC: capture-point placement, timed swing, gate, release, crouch.

Unit tests of the pieces in tasks/swing.py, tasks/stepping.py, tasks/step_choice.py and
tasks/swing_leg.py, plus the MuJoCo leg-collision count. The closed-loop outcomes are in
tests/test_scenarios.py (every file in scenarios/ with its `expect`).
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import mujoco
import numpy as np
import pytest
import references as ref
from stepping_settings import stepping_settings

from tasks.balance import GRAVITY
from tasks.step_choice import StepChoice, step_choice
from tasks.stepping import Phase, SteppingController, SwingState, SwingTarget
from tasks.swing import (
    CrossoverRule,
    FootGuard,
    guard_numbers,
    min_jerk,
    place_foot,
    predict_lipm,
    swing_height_in_time,
    touchdown_point,
)
from tasks.swing_leg import saturation_scale
from wbc.config.robot import load_robot
from wbc.plant.mujoco_plant import MujocoPlant

OMEGA = float(np.sqrt(GRAVITY / 0.85))
GUARD = FootGuard(min_lateral_gap=0.16, max_reach=0.8)
CROSS = CrossoverRule(clearance=0.2, lateral_delay=0.4)


settings = partial(stepping_settings, guard=GUARD, crossover=CROSS)


SOLES = np.array([[0.0, 0.09, 0.0], [0.1, -0.09, 0.0]])  # left, right


def lift_right(stepping: SteppingController, vel=(-0.5, 0.0), start: float = 0.0) -> float:
    """Unload the right foot with a step needed until the trigger fires; its time."""
    for n in range(50):
        t = start + n * 1e-3
        stepping.update_phase(
            t,
            {"left": 900.0, "right": 0.0},
            SOLES,
            np.zeros(2),
            np.array(vel),
            np.array([-0.075, 0.09]),
            step_needed=True,
        )
        if stepping.phase is not Phase.DOUBLE_SUPPORT:
            return t
    raise AssertionError("no trigger")


# --- LIPM: capture point and prediction ---------------------------------------------


def test_prediction_solves_the_linear_inverted_pendulum():
    x0, v0, p = np.array([0.02, -0.01]), np.array([-0.9, 0.2]), np.array([-0.07, 0.05])
    x, v, dt = x0.copy(), v0.copy(), 1e-5
    for _ in range(int(0.3 / dt)):  # x'' = omega^2 (x - p), semi-implicit Euler
        v = v + OMEGA**2 * (x - p) * dt
        x = x + v * dt
    predicted = np.array(predict_lipm(*x0, *v0, *p, OMEGA, 0.3))  # x, y, vx, vy
    assert np.allclose(predicted[:2], x, atol=1e-4) and np.allclose(predicted[2:], v, atol=1e-3)


def test_cop_on_the_capture_point_brings_the_com_to_rest_there():
    x0, v0 = np.array([0.0, 0.0]), np.array([-1.0, 0.3])
    xi = x0 + v0 / OMEGA  # the capture point
    x, y, vx, vy = predict_lipm(*x0, *v0, *xi, OMEGA, 3.0)
    assert np.linalg.norm([x - xi[0], y - xi[1]]) < 1e-4 and np.linalg.norm([vx, vy]) < 1e-3
    # A CoP short of the capture point lets the CoM run away.
    _, _, vx, vy = predict_lipm(*x0, *v0, xi[0] + 0.05, xi[1], OMEGA, 3.0)
    assert np.linalg.norm([vx, vy]) > 1.0


def test_min_jerk_starts_and_ends_at_rest_and_its_derivatives_are_consistent():
    assert min_jerk(0.0) == (0.0, 0.0, 0.0)
    assert min_jerk(1.0) == (1.0, 0.0, 0.0)
    assert min_jerk(-0.5)[0] == 0.0 and min_jerk(2.0)[0] == 1.0
    s, h = np.linspace(0.01, 0.99, 99), 1e-6
    for u in s:
        f, df, ddf = min_jerk(u)
        assert (min_jerk(u + h)[0] - min_jerk(u - h)[0]) / (2 * h) == pytest.approx(df, abs=1e-6)
        assert (min_jerk(u + h)[1] - min_jerk(u - h)[1]) / (2 * h) == pytest.approx(ddf, abs=1e-5)
        assert 0.0 <= f <= 1.0


def test_timed_height_rises_to_the_apex_and_aims_below_the_floor_at_touchdown():
    duration, apex, depth = 0.3, 0.06, 0.02
    assert swing_height_in_time(0.0, duration, apex, depth) == (0.0, 0.0, 0.0)
    z, dz, _ = swing_height_in_time(duration / 2, duration, apex, depth)
    assert z == pytest.approx(apex) and dz == pytest.approx(0.0, abs=1e-12)
    z, dz, _ = swing_height_in_time(duration, duration, apex, depth)
    assert z == pytest.approx(-depth) and dz == pytest.approx(0.0, abs=1e-12)
    t = np.linspace(1e-4, duration - 1e-4, 400)
    z = np.array([swing_height_in_time(x, duration, apex, depth)[0] for x in t])
    dz = np.array([swing_height_in_time(x, duration, apex, depth)[1] for x in t])
    assert np.all(z <= apex + 1e-12) and np.all(z >= -depth - 1e-12)
    assert np.allclose(np.gradient(z, t)[1:-1], dz[1:-1], atol=2e-3)  # rate matches, no jump
    # It crosses the floor before the planned touchdown, moving down.
    crossing = t[np.argmax((t > duration / 2) & (z < 0.0))]
    assert duration / 2 < crossing < duration
    assert swing_height_in_time(crossing, duration, apex, depth)[1] < -0.1


def test_timed_height_meets_the_floor_on_time_at_the_press_speed():
    """With an end speed v (`descent_speed`) and no depth, the height curve stays above the
    floor until the planned touchdown T and meets it there moving down at v with no
    acceleration: the press after T (z = -v (t - T)) continues it without a jump in
    position, rate or acceleration, and the horizontal path, at rest at T, has ended."""
    duration, apex, speed = 0.25, 0.06, 0.3
    z, dz, ddz = swing_height_in_time(duration, duration, apex, 0.0, speed)
    assert z == pytest.approx(0.0, abs=1e-12)
    assert dz == pytest.approx(-speed) and ddz == pytest.approx(0.0, abs=1e-9)
    t = np.linspace(1e-4, duration - 1e-4, 2000)
    curve = np.array([swing_height_in_time(x, duration, apex, 0.0, speed) for x in t])
    assert np.all(curve[:, 0] > 0.0) and np.all(curve[:, 0] <= apex + 1e-12)
    assert np.allclose(np.gradient(curve[:, 0], t)[1:-1], curve[1:-1, 1], atol=2e-3)
    descent = t > duration / 2 + 1e-3  # the sin^2 rise's acceleration ends at T / 2
    rate_gradient = np.gradient(curve[descent, 1], t[descent])
    assert np.allclose(rate_gradient[2:-2], curve[descent, 2][2:-2], atol=0.5)
    assert swing_height_in_time(duration / 2, duration, apex, 0.0, speed)[0] == pytest.approx(apex)


# --- foot placement ------------------------------------------------------------------


STANCE = (0.0, 0.09, 0.0, -1.0)  # (sx, sy, yaw, side): the left foot stands, the right swings


def test_target_on_the_own_side_keeps_the_lateral_gap():
    x, y, crosses = place_foot(-0.4, 0.0, *STANCE, *guard_numbers(GUARD, CROSS))
    assert not crosses
    assert y == pytest.approx(0.09 - 0.16) and x == pytest.approx(-0.4)


def test_crossing_target_is_moved_ahead_of_the_stance_foot():
    x, y, crosses = place_foot(0.05, 0.3, *STANCE, *guard_numbers(GUARD, CROSS))
    assert crosses
    assert x == pytest.approx(0.2) and y == pytest.approx(0.3)


def test_crossing_behind_the_stance_leg_is_clamped_to_the_own_side():
    _, y, crosses = place_foot(-0.4, 0.3, *STANCE, *guard_numbers(GUARD, CROSS))
    assert not crosses and y == pytest.approx(0.09 - 0.16)
    _, y, crosses = place_foot(0.05, 0.3, *STANCE, *guard_numbers(GUARD, None))
    assert not crosses and y == pytest.approx(0.09 - 0.16)


def touchdown_target(stepping: SteppingController, state: SwingState):
    """The capture-point law's touchdown target of the step begun (`touchdown_point` with
    the stepping settings, as `capture_point_swing` plans it)."""
    s, step = stepping.settings, stepping.steps[-1]
    side = 1.0 if step.foot == stepping.feet[0] else -1.0
    x, y, crosses = touchdown_point(
        *state.com_xy, *state.com_vel_xy, *state.cop_xy, state.com_height,
        max(s.swing_time - (state.time - step.trigger_time), 0.0),
        *state.stance_xy, state.stance_yaw, side, s.landing_margin, s.max_step_from_com,
        *guard_numbers(s.guard, step.crossover),
    )  # fmt: skip
    return np.array([x, y]), crosses


def test_capture_point_target_lies_beyond_the_predicted_capture_point():
    stepping = SteppingController(("left", "right"), settings())
    trigger = lift_right(stepping, vel=(-0.5, 0.0))
    com, vel, cop = np.array([0.0, -0.02]), np.array([-0.5, 0.0]), np.array([-0.075, -0.02])
    target, crosses = touchdown_target(
        stepping, SwingState(trigger, com, vel, cop, SOLES[0][:2], 0.0, 0.85)
    )
    x_td, v_td = np.split(np.array(predict_lipm(*com, *vel, *cop, OMEGA, 0.3)), 2)
    xi_td = x_td + v_td / OMEGA
    assert not crosses
    assert target[0] == pytest.approx(xi_td[0] - 0.08, abs=1e-9)  # margin along -x
    assert target[1] == pytest.approx(0.09 - 0.16)  # lateral gap to the stance foot
    # A faster CoM asks for more than the leg reaches: limited to 0.4 m from the CoM.
    fast = np.array([-1.0, 0.0])
    far, _ = touchdown_target(
        stepping, SwingState(trigger, com, fast, cop, SOLES[0][:2], 0.0, 0.85)
    )
    x_td, v_td = np.split(np.array(predict_lipm(*com, *fast, *cop, OMEGA, 0.3)), 2)
    assert np.linalg.norm(v_td / OMEGA) + 0.08 > 0.4
    assert np.linalg.norm(far - x_td) == pytest.approx(0.4, abs=0.01)


def test_landing_margin_lies_along_the_motion_not_per_axis():
    # A sideways push with a small drift backward: per axis, the drift would get half the
    # margin too and the foot would land 0.04 m back, leaving the CoM on the edge of the
    # wide new hull. Along the motion it gets only its share of the velocity's direction.
    stepping = SteppingController(("left", "right"), settings())
    vel = np.array([-0.05, -0.4])
    trigger = lift_right(stepping, vel=tuple(vel))
    com, cop = np.array([0.0, 0.0]), np.array([0.0, 0.05])
    target, _ = touchdown_target(
        stepping, SwingState(trigger, com, vel, cop, SOLES[0][:2], 0.0, 0.85)
    )
    x_td, v_td = np.split(np.array(predict_lipm(*com, *vel, *cop, OMEGA, 0.3)), 2)
    xi_td = x_td + v_td / OMEGA
    along = v_td / np.linalg.norm(v_td)
    assert np.linalg.norm(xi_td + 0.08 * along - x_td) < 0.4  # within reach: not limited
    np.testing.assert_allclose(target, xi_td + 0.08 * along, atol=1e-12)
    assert abs(target[0] - xi_td[0]) < 0.015  # per axis it was 0.04 m


def test_timed_reference_goes_from_lift_off_to_the_target_and_lands_at_rest():
    stepping = SteppingController(("left", "right"), settings())
    trigger = lift_right(stepping)
    args = (np.zeros(2), np.array([-0.5, 0.0]), np.array([-0.075, 0.09]), SOLES[0][:2])

    def target_at(time: float) -> SwingTarget:
        return stepping.swing_target(SwingState(time, *args, 0.0, 0.85), SOLES[1][:2])

    start = target_at(trigger)
    assert np.allclose(start.position[:2], SOLES[1][:2])
    assert start.position[2] == pytest.approx(0.0)
    middle = target_at(trigger + 0.15)
    assert middle.position[2] == pytest.approx(0.06)
    assert middle.velocity[0] < -1.0  # moving back fast half-way
    end = target_at(trigger + 0.3)
    target = stepping.steps[-1].final_target_xy
    assert target is not None and np.allclose(end.position[:2], target)
    assert np.allclose(end.velocity[:2], 0.0)  # no horizontal speed at touchdown
    later = target_at(trigger + 0.4)
    assert np.allclose(later.position[:2], target)  # frozen after the planned swing
    assert later.position[2] == pytest.approx(-0.02 - 0.1)  # pressed down at 1 m/s


# --- phases: gate, release, recovery ---------------------------------------------------


def test_unloaded_foot_does_not_step_while_balancing_can_stop_the_com():
    stepping = SteppingController(("left", "right"), settings())
    for n in range(100):
        stepping.update_phase(
            n * 1e-3,
            {"left": 900.0, "right": 0.0},
            SOLES,
            np.zeros(2),
            np.zeros(2),
            np.zeros(2),
            step_needed=False,
        )
    assert stepping.phase is Phase.DOUBLE_SUPPORT and not stepping.steps
    # The debounce has already run: once a step is needed it fires at once.
    stepping.update_phase(
        0.1, {"left": 900.0, "right": 0.0}, SOLES, np.zeros(2), np.zeros(2), np.zeros(2)
    )
    assert stepping.phase is Phase.LEFT_SUPPORT and stepping.recovering


def test_released_foot_is_armed_even_if_it_just_landed():
    stepping = SteppingController(("left", "right"), settings())
    stepping.trigger.reset(armed=("left",))  # right just landed, lightly loaded
    forces = {"left": 900.0, "right": 0.0}
    for n in range(20):
        stepping.update_phase(n * 1e-3, forces, SOLES, np.zeros(2), np.zeros(2), np.zeros(2))
    assert stepping.phase is Phase.DOUBLE_SUPPORT  # not armed: never triggers
    for n in range(20, 40):
        stepping.update_phase(
            n * 1e-3, forces, SOLES, np.zeros(2), np.zeros(2), np.zeros(2), released="right"
        )
    assert stepping.phase is Phase.LEFT_SUPPORT and stepping.steps[-1].foot == "right"


def test_touchdown_ends_the_swing_and_the_crouch_ends_once_settled():
    stepping = SteppingController(("left", "right"), settings())
    trigger = lift_right(stepping)
    # The CoM target goes down at crouch_rate, not at once, and says how fast.
    assert stepping.crouch_depth(trigger) == pytest.approx((0.0, 0.5))
    assert stepping.crouch_depth(trigger + 0.1) == pytest.approx((0.05, 0.5))
    assert stepping.crouch_depth(trigger + 0.5) == pytest.approx((0.1, 0.0))  # there: at rest
    # Early contact is lift-off noise; later contact is the touchdown.
    soles = np.array([SOLES[0], [-0.45, -0.09, 0.0]])
    args = (soles, np.zeros(2), np.array([-0.3, 0.0]), np.zeros(2))
    stepping.update_phase(trigger + 0.05, {"left": 900.0, "right": 80.0}, *args)
    assert stepping.phase is Phase.LEFT_SUPPORT
    stepping.update_phase(trigger + 0.3, {"left": 600.0, "right": 300.0}, *args)
    assert stepping.phase is Phase.DOUBLE_SUPPORT
    assert stepping.steps[-1].length == pytest.approx(0.55)
    assert stepping.recovering  # still moving at 0.3 m/s
    stepping.update_phase(
        trigger + 0.6,
        {"left": 450.0, "right": 450.0},
        soles,
        np.zeros(2),
        np.array([0.02, 0.0]),
        np.zeros(2),
        step_needed=False,
    )
    assert not stepping.recovering
    assert stepping.crouch_depth(trigger + 0.6) == pytest.approx((0.05, -0.5))  # rising again


def test_the_recovery_does_not_end_while_the_cop_is_at_its_limit():
    """Captured and slow, but the balance law's CoP still at its limit: the crouch stays
    down (rising would ask more of a CoP that has no more to give); once it is free the
    recovery ends."""
    stepping = SteppingController(("left", "right"), settings())
    trigger = lift_right(stepping)
    stepping.crouch_depth(trigger)
    soles = np.array([SOLES[0], [-0.45, -0.09, 0.0]])
    args = (soles, np.zeros(2), np.array([-0.3, 0.0]), np.zeros(2))
    stepping.update_phase(trigger + 0.3, {"left": 600.0, "right": 300.0}, *args)
    assert stepping.phase is Phase.DOUBLE_SUPPORT
    at_rest = (soles, np.zeros(2), np.array([0.02, 0.0]), np.zeros(2))
    forces = {"left": 450.0, "right": 450.0}
    stepping.update_phase(trigger + 0.6, forces, *at_rest, step_needed=False, cop_limited=True)
    assert stepping.recovering
    assert stepping.crouch_depth(trigger + 0.6) == pytest.approx((0.1, 0.0))  # held down
    stepping.update_phase(trigger + 0.7, forces, *at_rest, step_needed=False)
    assert not stepping.recovering


def test_standing_has_no_crouch_and_a_crouch_starts_from_the_last_tick():
    """Before any recovery the CoM target is not lowered, and the crouch clock still
    follows the ticks: the first recovering tick lowers it by crouch_rate times the time
    since the last tick, not since the first."""
    stepping = SteppingController(("left", "right"), settings())
    for n in range(200):
        assert stepping.crouch_depth(n * 1e-3) == (0.0, 0.0)
    trigger = lift_right(stepping, start=0.2)
    assert stepping.recovering
    rate = stepping.settings.crouch_rate
    depth, _ = stepping.crouch_depth(trigger + 0.01)
    assert depth == pytest.approx(rate * (trigger + 0.01 - 0.199))


# --- which foot steps: the capture test of both steps --------------------------------


CORNERS = np.array([[0.075, 0.05], [0.075, -0.05], [-0.075, -0.05], [-0.075, 0.05]])


class Foot(NamedTuple):
    """A sole on the floor as the step choice sees it (support frame)."""

    points_xy: np.ndarray
    centre_xy: np.ndarray
    yaw: float


def support_feet(left=(-0.05, 0.09), right=(0.05, -0.09), right_yaw=0.0) -> dict[str, Foot]:
    """The paper's stance in the support frame (right foot 0.10 m ahead): 0.15 x 0.10 soles."""
    feet = {}
    for name, centre, yaw in (("left", left, 0.0), ("right", right, right_yaw)):
        c, s_ = np.cos(yaw), np.sin(yaw)
        turn = np.array([[c, -s_], [s_, c]])
        feet[name] = Foot(np.asarray(centre) + CORNERS @ turn.T, np.asarray(centre), yaw)
    return feet


def paper_choice(**changes) -> SteppingController:
    """Scenario defaults that matter here: 0.2 m lateral gap, no crossing (side steps)."""
    guard = FootGuard(min_lateral_gap=0.2, max_reach=0.8)
    base = dict(guard=guard, crossover=CROSS, cross_kept_leg=False, capture_tolerance=0.03)
    base.update(changes)
    return SteppingController(("left", "right"), stepping_settings(**base))


def distance_outside(points_xy: np.ndarray, point: np.ndarray, closed_form: bool = False) -> float:
    """How far `point` lies from the CoP region of the points [m] (the gate's excess)."""
    return float(np.linalg.norm(point - ref.project_cop(points_xy, point, closed_form, 0.0)))


def choice_of(stepping, feet, com, vel, height, closed_form=False) -> StepChoice:
    omega = float(np.sqrt(GRAVITY / height))
    return step_choice(
        (feet["left"].points_xy, feet["right"].points_xy),
        (feet["left"].centre_xy, feet["right"].centre_xy),
        (feet["left"].yaw, feet["right"].yaw),
        np.asarray(com, float),
        np.asarray(vel, float),
        omega,
        stepping.choice_numbers,
        closed_form,
        0.0,
    )


def gate(stepping, com, vel, height, feet, closed_form=False) -> str | None:
    """`foot_to_keep` on the capture point of (com, vel) against the region of both feet."""
    com, vel = np.asarray(com, float), np.asarray(vel, float)
    capture = com + vel / float(np.sqrt(GRAVITY / height))
    both = np.vstack([foot.points_xy for foot in feet.values()])
    excess = distance_outside(both, capture, closed_form)
    return stepping.foot_to_keep(
        0.0, excess, lambda: choice_of(stepping, feet, com, vel, height, closed_form)
    )


def test_backward_exit_the_front_foot_steps_as_in_the_paper():
    stepping = paper_choice()
    # Capture point 0.18 m behind the CoM, straight back: the rear (left) foot is nearest.
    assert gate(stepping, (0.0, 0.0), (-0.6, 0.0), 0.85, support_feet()) == "left"


def test_the_other_foot_steps_when_the_far_feet_step_cannot_capture():
    # 200 N backward with the QP (scenarios/push_back_40Ns_qp.yaml): the capture point
    # creeps behind the rear heel and sideways, towards the front foot's side (the CoP on
    # the rear heel's inner corner). The front (right) foot is then the nearest; the rear
    # one, stepping back, must stay 0.2 m on its own side of the front one, far from it.
    stepping = paper_choice()
    feet = support_feet()
    com, vel = np.array([-0.07, -0.035]), np.array([-0.14, -0.08])
    choice = choice_of(stepping, feet, com, vel, 0.844)
    capture = com + vel / float(np.sqrt(GRAVITY / 0.844))
    distances = [distance_outside(feet[name].points_xy, capture) for name in ("left", "right")]
    np.testing.assert_allclose(choice.sole_distance, distances, rtol=1e-12)
    assert distances[1] < distances[0]  # the right foot is the near one
    assert choice.residual[1] > 0.0  # the left foot, kept at y >= 0.11, misses
    assert choice.residual[0] == 0.0  # the right foot lands beyond the capture point
    assert gate(stepping, com, vel, 0.844, feet) == "left"


def test_the_choice_holds_until_the_capture_point_is_back_inside():
    stepping = paper_choice()
    feet = support_feet()
    assert gate(stepping, np.zeros(2), (-0.6, 0.0), 0.85, feet) == "left"
    # Now nearer the right sole, outside by less than the tolerance or by more: kept.
    for vel in ((-0.25, -0.35), (-0.4, -0.3)):
        capture = np.array(vel) / OMEGA  # the CoM at the origin
        assert distance_outside(feet["right"].points_xy, capture) < distance_outside(
            feet["left"].points_xy, capture
        )
        assert gate(stepping, np.zeros(2), vel, 0.85, feet) == "left"
    # Back inside: no step needed, and the next exit is decided afresh (behind and far
    # to the left: the right foot cannot get there on its own side, the left steps out).
    assert gate(stepping, np.zeros(2), np.zeros(2), 0.85, feet) is None
    assert gate(stepping, np.zeros(2), (-0.6, 0.6), 0.85, feet) == "right"


def test_the_gate_is_the_region_the_balance_law_may_use():
    feet = support_feet()
    vel = np.array([-0.3, 0.0])  # capture point 0.09 m behind the CoM: inside the hull
    assert gate(paper_choice(), np.zeros(2), vel, 0.85, feet) is None
    # Eq. (14)'s non-negative region does not reach the heels: balancing cannot stop it.
    assert gate(paper_choice(), np.zeros(2), vel, 0.85, feet, closed_form=True) == "left"


def test_the_choice_is_asked_for_only_when_a_step_is_needed():
    stepping = paper_choice()

    def no_choice() -> StepChoice:
        raise AssertionError("the gate needed no choice: the capture point is inside")

    assert stepping.foot_to_keep(1.0, 0.0, no_choice) is None
    assert stepping.foot_to_keep(1.0, 0.02, no_choice) is None  # within capture_tolerance
    assert stepping.foot_to_keep(1.0, 0.05, lambda: StepChoice((0.1, 0.0), (0.0, 0.0))) == "right"
    assert stepping.foot_to_keep(1.0, 0.01, no_choice) == "right"  # held while outside
    stepping.phase = Phase.LEFT_SUPPORT
    assert stepping.foot_to_keep(1.0, 0.05, no_choice) is None  # a foot swings: no gate


def test_no_foot_is_released_before_the_landed_foot_is_down_for_the_debounce_time():
    """A step that lands with the capture point still outside needs the next at once, but
    with a landing ramp the kept foot is released only once the landed one has been down
    for the trigger's debounce time: released in the touchdown's tick, the landed leg
    takes the weight in one impact (Fig. 6: 2.06 x the weight within 3 ms). Without a
    ramp (the closed form's) the release is immediate."""

    def needed() -> StepChoice:
        return StepChoice((0.1, 0.0), (0.0, 0.0))  # keep the right foot: the left steps

    for ramp in (0.05, 0.0):
        stepping = paper_choice(landing_time=ramp)
        trigger = lift_right(stepping)
        soles = np.array([SOLES[0], [-0.45, -0.09, 0.0]])
        args = (soles, np.zeros(2), np.array([-1.0, 0.0]), np.zeros(2))
        stepping.update_phase(trigger + 0.3, {"left": 600.0, "right": 300.0}, *args)
        assert stepping.phase is Phase.DOUBLE_SUPPORT
        landed = stepping.steps[-1].touchdown_time
        debounce = stepping.settings.trigger.debounce_time
        assert debounce > 0.0
        for dt in (0.0, 0.5 * debounce, 0.999 * debounce):
            assert stepping.settling(landed + dt) is (ramp > 0.0)
            keep = stepping.foot_to_keep(landed + dt, 0.2, needed)
            assert keep == (None if ramp > 0.0 else "right")
        assert not stepping.settling(landed + debounce)
        assert stepping.foot_to_keep(landed + debounce, 0.2, needed) == "right"


def test_sideways_exit_the_near_foot_steps_out_instead_of_crossing():
    feet = support_feet(left=(0.0, 0.09), right=(0.0, -0.09))
    vel = np.array([0.0, 1.0])  # capture point 0.3 m to the left
    stepping = paper_choice()
    assert gate(stepping, np.zeros(2), vel, 0.85, feet) == "right"
    own_side = choice_of(stepping, feet, np.zeros(2), vel, 0.85)
    # Keeping the near (left) foot, the right one could not get there on its own side.
    assert own_side.residual[1] < own_side.residual[0] - 0.03
    # Crossing allowed: the far foot crosses in front and gets nearer the capture point.
    crossing = paper_choice(cross_kept_leg=True)
    crossed = choice_of(crossing, feet, np.zeros(2), vel, 0.85)
    assert crossed.residual[0] < own_side.residual[0] - 0.03
    assert gate(crossing, np.zeros(2), vel, 0.85, feet) == "left"


def test_a_step_chosen_by_the_capture_test_never_crosses():
    stepping = paper_choice()
    feet = support_feet(left=(0.0, 0.09), right=(0.1, -0.09))
    com, vel = np.array([0.0, 0.0]), np.array([-0.6, -0.2])
    assert gate(stepping, com, vel, 0.85, feet) == "left"
    lift_right(stepping, vel=tuple(vel))
    assert stepping.steps[-1].crossover is None
    # A step the trigger starts without the gate's choice may cross by `crossover`.
    ungated = paper_choice()
    lift_right(ungated, vel=tuple(vel))
    assert ungated.steps[-1].crossover is CROSS


# --- swing-leg and stance-leg torques --------------------------------------------------


def test_saturation_scale_keeps_every_joint_within_its_limit():
    base, extra, limit = np.array([100.0, -50.0, 0.0]), np.array([300.0, -30.0, 10.0]), 250.0
    scale = saturation_scale(base, extra, np.full(3, limit))
    assert scale == pytest.approx(0.5)
    assert np.all(np.abs(base + scale * extra) <= limit + 1e-9)
    assert saturation_scale(base, 0.1 * extra, np.full(3, limit)) == 1.0


def test_a_round_off_push_on_a_saturated_joint_does_not_zero_the_rest():
    """A joint whose base sits exactly at its limit (a torso joint clipped there) and whose
    share of the distribution is zero but for round-off (1e-14 N m) leaves the others'
    torques whole (it once zeroed a single support's forces on Talos); a real push on it
    (1e-3 N m) still scales everything to 0."""
    limit = np.array([78.0, 160.0])
    base = np.array([78.0, 10.0])
    assert saturation_scale(base, np.array([1e-14, 50.0]), limit) == 1.0
    assert saturation_scale(base, np.array([1e-3, 50.0]), limit) == 0.0


# --- MuJoCo: legs touching -----------------------------------------------------------------


def test_leg_contacts_reports_crossed_legs_only():
    config = load_robot("cb")
    plant = MujocoPlant(
        config.model,
        config.actuated_joints,
        tuple(f.body for f in config.feet.values()),
        friction=1.0,
        timestep=0.001,
    )
    model = plant.model
    key = model.key("stand").id
    plant.reset(model.key_qpos[key].copy())
    assert plant.leg_contacts() == []
    qpos = model.key_qpos[key].copy()
    for joint, angle in (("left_hip_roll", -0.45), ("right_hip_roll", 0.45)):
        qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)]] = angle
    plant.reset(qpos)
    pairs = plant.leg_contacts()
    assert pairs and all(a.startswith("left_") and b.startswith("right_") for a, b in pairs)


# --- controller: the capture-point gate and which foot keeps the weight -------------------


def stance_controller(robot):
    from tasks.controller import DisturbanceRejectionController
    from wbc.config.scenario import ScenarioConfig
    from wbc.distribution.closed_form import ClosedFormDistribution
    from wbc.runner.run import (
        DistributionKind,
        controller_settings,
        robot_sizes,
        stepping_settings,
    )

    scenario = ScenarioConfig(duration=1.0)
    config = load_robot("cb")
    weight = robot.total_mass * GRAVITY
    sizes = robot_sizes(config, robot, scenario)
    return DisturbanceRejectionController(
        robot,
        ClosedFormDistribution(),
        controller_settings(scenario, config, robot, DistributionKind.CLOSED_FORM),
        stepping_settings(scenario.controller.stepping, weight, sizes),
    )


@pytest.mark.parametrize(
    ("velocity", "kept"),
    [
        ((0.2, 0.0), None),  # capture point 0.06 m ahead: inside eq. (14)'s region
        # 0.13 m sideways: inside the hull, outside eq. (14)'s region (0.076 m): step out left
        ((0.0, 0.45), "right"),
        # Behind, 0.07 m to the left: the right foot, kept 0.2 m right of the left one, cannot
        # get beyond the capture point; the left foot steps back (and symmetrically).
        ((-0.6, 0.25), "right"),
        ((-0.6, -0.25), "left"),
        ((0.0, 0.9), "right"),  # far to the left: the left foot steps out, no crossing
        ((0.0, -0.9), "left"),  # far to the right: the right foot steps out
    ],
)
def test_gate_and_kept_foot_from_the_capture_point(robot, stance_q, velocity, kept):
    """One tick of the controller at the stance, the base moving at `velocity`: the step
    gate keeps the expected foot and the tick's support is that foot alone."""
    from wbc.sensors import SensorReading

    controller = stance_controller(robot)
    reading = SensorReading(
        time=0.0,
        joint_position=stance_q[robot.actuated_q],
        joint_velocity=np.zeros(len(robot.actuated_q)),
        base_quaternion_wxyz=np.array([stance_q[6], *stance_q[3:6]]),
        base_angular_velocity=np.zeros(3),
        base_position=stance_q[:3],
        base_linear_velocity=np.array([velocity[0], velocity[1], 0.0]),
    )
    out = controller.step(reading, {"left": 450.0, "right": 450.0})
    assert controller.stepping._kept == kept
    assert out.supporting == (robot.foot_names if kept is None else (kept,))


def test_default_f_min_keeps_a_supporting_foot_above_the_lift_threshold(robot, robot_config):
    """The QP's least normal force for CB (robot.yaml's, the scenario leaving it null),
    summed over a foot's contact points, exceeds the force below which the trigger reads
    that foot as lifting: a foot kept in support is never left where the trigger (or the
    rolling pelvis) takes it off the floor."""
    from wbc.config.scenario import QPConfig, SteppingConfig

    assert QPConfig().f_min is None
    least_per_foot = robot_config.sizes.f_min * np.bincount(robot.point_foot).min()
    lift_force = SteppingConfig().lift_fraction * robot.total_mass * GRAVITY
    assert least_per_foot > lift_force


def test_inertia_shaped_swing_law_is_its_formula():
    """The compiled J^T (J M^-1 J^T + C)^-1 a of the swing PD is the numpy formula: random
    leg inertias (SPD) and sole Jacobians, to 1e-12 relative."""
    from tasks.swing_leg import inertia_shaped

    rng = np.random.default_rng(11)
    for _ in range(50):
        root = rng.normal(size=(6, 6))
        mass = root @ root.T + 0.5 * np.eye(6)
        jacobian = rng.normal(size=(6, 6))
        acc = rng.normal(size=6)
        max_mass = rng.uniform(2.0, 20.0)
        cap = np.diag(np.r_[np.full(3, 1.0 / max_mass), np.full(3, 1.0 / (0.01 * max_mass))])
        expected = (
            jacobian.T @ np.linalg.inv(jacobian @ np.linalg.solve(mass, jacobian.T) + cap) @ acc
        )
        got = inertia_shaped(jacobian, mass, acc, max_mass)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
