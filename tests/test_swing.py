"""SWC swing-foot geometry (eq. 20), the stride-height curve, the feet guard, the phases."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from stepping_settings import stepping_settings

from tasks.balance import GRAVITY
from tasks.stepping import Phase, Placement, SteppingController, SteppingSettings, SwingState
from tasks.swing import FootGuard, signed_stride, swc_foot_target, swing_height


def test_swc_target_mirrors_the_cop_through_the_com():
    rng = np.random.default_rng(0)
    for _ in range(100):
        com, cop = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        target = swc_foot_target(com, cop)
        r_p, r_q = cop - com, target - com  # vectors from the CoM, as in eq. (20)
        assert np.allclose(r_p + r_q, 0.0, atol=1e-12)


def test_signed_stride_is_negative_while_the_foot_trails():
    heading = np.array([-1.0, 0.0])  # moving backward
    cop = np.array([-0.075, 0.04])
    assert signed_stride(np.array([0.1, -0.09]), cop, heading) == pytest.approx(-0.175)
    assert signed_stride(np.array([-0.475, -0.09]), cop, heading) == pytest.approx(0.4)


def test_swing_height_starts_and_ends_at_zero_with_the_apex_half_way():
    start, stride, apex = -0.2, 0.4, 0.06
    assert swing_height(start, start, stride, apex) == 0.0
    assert swing_height(stride, start, stride, apex) == pytest.approx(0.0, abs=1e-18)
    assert swing_height(0.1, start, stride, apex) == pytest.approx(apex)
    assert swing_height(0.9, start, stride, apex) == pytest.approx(0.0, abs=1e-18)
    assert swing_height(-0.5, start, stride, apex) == 0.0
    s = np.linspace(start, stride, 201)
    h = np.array([swing_height(x, start, stride, apex) for x in s])
    assert np.all(h >= 0.0) and np.all(h <= apex + 1e-15)
    # Smooth: zero slope at both ends (finite difference).
    ds = s[1] - s[0]
    assert abs(h[1] - h[0]) / ds < 1e-2 and abs(h[-1] - h[-2]) / ds < 1e-2


GUARD = FootGuard(min_lateral_gap=0.16, max_reach=0.5)


def test_guard_keeps_the_swing_foot_on_its_side():
    stance = np.array([0.0, 0.09])  # left foot stands; right foot swings (side -1)
    crossing = np.array([-0.2, 0.25])  # target beyond the left foot
    guarded = GUARD.apply(crossing, stance, 0.0, swing_side=-1.0)
    assert guarded[1] == pytest.approx(0.09 - 0.16)
    assert guarded[0] == pytest.approx(-0.2)


def test_guard_works_in_the_stance_foot_frame():
    yaw = np.deg2rad(30.0)
    stance = np.array([0.3, -0.1])
    target = stance + np.array([0.0, 0.0])  # on top of the stance foot
    guarded = GUARD.apply(target, stance, yaw, swing_side=1.0)
    left_axis = np.array([-np.sin(yaw), np.cos(yaw)])
    assert (guarded - stance) @ left_axis == pytest.approx(0.16)


def test_guard_limits_the_reach():
    stance = np.array([0.0, 0.0])
    far = np.array([-2.0, -0.3])
    guarded = GUARD.apply(far, stance, 0.0, swing_side=-1.0)
    assert np.linalg.norm(guarded - stance) == pytest.approx(0.5)
    assert guarded[1] == pytest.approx(-0.3)  # the lateral part is kept
    assert guarded[0] < 0.0


def test_guard_rejects_inconsistent_numbers():
    with pytest.raises(ValueError):
        FootGuard(min_lateral_gap=0.6, max_reach=0.5)


def settings() -> SteppingSettings:
    """The paper's SWC with the dataclass defaults for everything beyond it."""
    return stepping_settings(
        guard=GUARD,
        placement=Placement.SWC,
        landing_margin=0.0,
        max_step_from_com=0.3,
        crossover=None,
        crouch=0.0,
    )


def test_phase_machine_goes_double_single_double():
    stepping = SteppingController(("left", "right"), settings())
    soles = np.array([[0.0, 0.09, 0.0], [0.1, -0.09, 0.0]])  # left, right
    com, vel, cop = np.array([0.0, 0.0]), np.array([-0.5, 0.0]), np.array([-0.075, 0.05])

    def tick(time, left, right):
        stepping.update_phase(time, {"left": left, "right": right}, soles, com, vel, cop)

    for n in range(20):
        tick(n * 1e-3, 800.0, 100.0)
    assert stepping.phase is Phase.DOUBLE_SUPPORT
    for n in range(20, 40):
        tick(n * 1e-3, 900.0, 5.0)
    assert stepping.phase is Phase.LEFT_SUPPORT and stepping.steps[-1].foot == "right"
    assert stepping.supporting == ("left",)
    trigger_time = stepping.steps[-1].trigger_time
    assert trigger_time == pytest.approx(0.025)
    # Contact right after lift-off (within min_swing_time) is not a touchdown.
    tick(trigger_time + 0.05, 900.0, 80.0)
    assert stepping.phase is Phase.LEFT_SUPPORT
    soles[1] = (-0.45, -0.09, 0.0)
    tick(trigger_time + 0.3, 600.0, 300.0)
    assert stepping.phase is Phase.DOUBLE_SUPPORT
    step = stepping.steps[-1]
    assert step.touchdown_time == pytest.approx(trigger_time + 0.3)
    assert step.length == pytest.approx(0.55)
    # The foot that carried the step may trigger again; the landed one must rearm.
    assert stepping.trigger.armed("left") and not stepping.trigger.armed("right")


def test_swc_stride_is_measured_on_the_real_foot_and_ends_the_swing_at_d_bar():
    """Section III-B: the swing follows eq. (20) throughout, and its height is a curve of
    d_xy, the distance of the swing foot (the real one, not its target) from the CoP: a
    lagging foot keeps swinging though its target lies past d-bar_xy, and is pressed
    down, still following eq. (20), only once it has reached d-bar_xy itself."""
    long_reach = FootGuard(min_lateral_gap=0.16, max_reach=0.8)
    stepping = SteppingController(
        ("left", "right"), dataclasses.replace(settings(), guard=long_reach)
    )
    soles = np.array([[0.0, 0.09, 0.0], [0.1, -0.09, 0.0]])  # left, right
    cop, vel = np.array([-0.075, 0.05]), np.array([-0.5, 0.0])
    for n in range(10):
        stepping.update_phase(n * 1e-3, {"left": 900.0, "right": 0.0}, soles, np.zeros(2), vel, cop)
    assert stepping.steps[-1].foot == "right"
    step = stepping.steps[-1]
    assert step.stride_start == pytest.approx(-0.175)  # lift-off foot 0.175 m ahead of the CoP

    def target(time: float, com_x: float, foot_x: float):
        state = SwingState(time, np.array([com_x, 0.0]), vel, cop, soles[0, :2], 0.0, 0.85)
        return stepping.swing_target(state, np.array([foot_x, -0.09]))

    lift_off = target(0.02, -0.05, 0.1)
    assert lift_off.position[0] == pytest.approx(2 * -0.05 - cop[0])  # eq. (20)
    assert lift_off.position[1] == pytest.approx(0.09 - 0.16)  # guarded: no crossing
    assert lift_off.position[2] == pytest.approx(0.0)  # the curve starts at zero
    # The CoM far back puts the target 0.45 m past the CoP, beyond d-bar = 0.4 m; the foot
    # itself is half-way (d_xy = 0.1125 m): at the apex, not descending.
    lagging = target(0.2, -0.3, cop[0] - 0.1125)
    assert lagging.position[0] == pytest.approx(2 * -0.3 - cop[0])
    assert lagging.position[2] == pytest.approx(0.06)
    assert step.descending_since is None
    # The foot at d-bar: pressed down, following eq. (20) rather than held where it is.
    reached = target(0.3, -0.32, cop[0] - 0.4)
    later = target(0.35, -0.34, cop[0] - 0.4)
    assert step.descending_since == pytest.approx(0.3)
    assert later.position[0] == pytest.approx(2 * -0.34 - cop[0])
    assert later.position[2] < reached.position[2] <= 0.0


@pytest.mark.parametrize("stance_yaw", [0.0, 0.3, -1.1])
def test_swc_target_moves_with_the_com_unless_guarded(stance_yaw):
    """Eq. (20) differentiated with the CoP held: the target 2 r_C - r_P moves at 2 v_C and
    accelerates at 2 omega^2 (r_C - r_P) (LIPM), in any stance heading (the guard turns the
    target into the stance frame and back, which rounds it off: that must not count as a
    clamp and zero the rates); a target the guard does clamp is still (rates zero)."""
    stepping = SteppingController(("left", "right"), settings())
    soles = np.array([[0.0, 0.09, 0.0], [0.1, -0.09, 0.0]])  # left, right
    cop, vel = np.array([-0.075, 0.05]), np.array([-0.5, 0.0])
    for n in range(10):
        stepping.update_phase(n * 1e-3, {"left": 900.0, "right": 0.0}, soles, np.zeros(2), vel, cop)
    assert stepping.steps[-1].foot == "right"
    c, s = np.cos(stance_yaw), np.sin(stance_yaw)
    back, right = -np.array([c, s]), np.array([s, -c])  # in the stance foot's frame
    stance = soles[0, :2]
    com = stance + 0.1 * back + 0.15 * right  # target 0.2 m back, 0.25 m right: unguarded
    cop = stance + 0.05 * right
    state = SwingState(0.05, com, 0.8 * back, cop, stance, stance_yaw, 0.85)
    stepping.steps[-1].frame_yaw = stance_yaw
    free = stepping.swing_target(state, stance + 0.2 * right)
    np.testing.assert_allclose(free.position[:2], 2 * com - cop, atol=1e-12)
    np.testing.assert_allclose(free.velocity[:2], 2 * 0.8 * back, atol=1e-12)
    np.testing.assert_allclose(free.acceleration[:2], 2 * GRAVITY / 0.85 * (com - cop))
    crossing = state._replace(com_xy=stance + 0.1 * back - 0.1 * right)  # target across
    held = stepping.swing_target(crossing, stance + 0.2 * right)
    assert np.all(held.velocity[:2] == 0.0) and np.all(held.acceleration == 0.0)


@pytest.mark.parametrize("crossing", [False, True])
def test_min_jerk_path_runs_from_rest_to_rest_and_its_rates_are_its_derivatives(crossing):
    """The capture-point law's horizontal reference (`min_jerk_path`): at the start of the
    swing at the lift-off point, at its end at the target, at rest at both ends, with the
    velocity and acceleration it returns the time derivatives of its position; a crossing
    foot moves only along the stance foot's axis until `lateral_delay`."""
    from tasks.swing import min_jerk_path

    start, target = np.array([0.1, -0.09]), np.array([-0.35, 0.25])
    duration, yaw, delay = 0.4, 0.3, 0.35

    def path(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return min_jerk_path(start, target, t, duration, yaw, crossing, delay)

    p0, v0, a0 = path(0.0)
    p1, v1, a1 = path(duration)
    np.testing.assert_allclose(p0, start, atol=1e-15)
    np.testing.assert_allclose(p1, target, atol=1e-15)
    for rate in (v0, a0, v1, a1):
        np.testing.assert_allclose(rate, 0.0, atol=1e-12)
    h = 1e-6
    for t in np.linspace(0.02, duration - 0.02, 23):
        (pm, vm, _), (_, v, a), (pp, vp, _) = path(t - h), path(t), path(t + h)
        np.testing.assert_allclose((pp - pm) / (2 * h), v, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose((vp - vm) / (2 * h), a, rtol=1e-5, atol=1e-5)
    left = np.array([-np.sin(yaw), np.cos(yaw)])  # the stance foot's left axis
    early = [path(t)[0] for t in np.linspace(0.0, delay * duration, 8)]
    sideways = [abs(float((p - start) @ left)) for p in early]
    if crossing:
        assert max(sideways) < 1e-12  # forward first: not across before the delay
    else:
        assert max(sideways) > 1e-3


@pytest.mark.parametrize("crossing", [False, True])
def test_capture_point_swing_is_the_law_of_its_parts(crossing):
    """`capture_point_swing` is `touchdown_point`, `min_jerk_path` and
    `swing_height_in_time` put together, bit for bit: re-planned, frozen, and pressed
    down after the planned swing (with a crossing rule and without)."""
    import math

    from tasks.attitude import yaw_rotation
    from tasks.swing import (
        capture_point_swing,
        min_jerk_path,
        swing_height_in_time,
        touchdown_point,
    )

    rng = np.random.default_rng(11 + crossing)
    swing_time, margin, max_step, gap, reach, clearance = 0.3, 0.08, 0.4, 0.2, 0.8, 0.2
    apex, depth, descent = 0.06, 0.02, 1.0
    for _ in range(200):
        com, vel = rng.uniform(-0.2, 0.2, 2), rng.uniform(-1.0, 1.0, 2)
        cop, stance, lift_off = (
            rng.uniform(-0.1, 0.1, 2),
            rng.uniform(-0.1, 0.1, 2),
            rng.uniform(-0.3, 0.3, 2),
        )
        height, yaw, side = rng.uniform(0.7, 0.9), rng.uniform(-0.5, 0.5), rng.choice([-1.0, 1.0])
        elapsed, ground, sinking = (
            rng.uniform(0.0, 0.5),
            rng.uniform(-0.01, 0.01),
            rng.uniform(0.0, 0.05),
        )
        planned = np.empty(0) if rng.random() < 0.5 else rng.uniform(-0.5, 0.5, 2)
        crosses, delay = bool(rng.random() < 0.5), 0.4 if crossing else 0.0
        got = capture_point_swing(
            com,
            vel,
            cop,
            height,
            stance,
            yaw,
            elapsed,
            planned,
            lift_off,
            ground,
            side,
            crosses,
            delay,
            sinking,
            (swing_time, apex, depth, descent),
            margin,
            max_step,
            gap,
            reach,
            crossing,
            clearance,
        )
        if planned.size == 0:
            x, y, now = touchdown_point(
                *com,
                *vel,
                *cop,
                height,
                max(swing_time - elapsed, 0.0),
                *stance,
                yaw,
                side,
                margin,
                max_step,
                gap,
                reach,
                crossing,
                clearance,
            )
            target, crosses = np.array([x, y]), crosses or now
        else:
            target = planned
        if elapsed < swing_time:
            on = crosses and crossing
            xy, xy_vel, xy_acc = min_jerk_path(
                lift_off, target, elapsed, swing_time, yaw, on, delay if on else 0.0
            )
            z, z_vel, z_acc = swing_height_in_time(elapsed, swing_time, apex, depth, descent)
        else:
            xy, xy_vel, xy_acc = target, np.zeros(2), np.zeros(2)
            z, z_vel, z_acc = -(depth + descent * sinking), -descent, 0.0
        expected = (
            target,
            crosses,
            np.array([xy[0], xy[1], ground + z]),
            np.array([xy_vel[0], xy_vel[1], z_vel]),
            np.array([xy_acc[0], xy_acc[1], z_acc]),
            yaw_rotation(yaw),
        )
        assert got[1] == expected[1]
        for a, b in zip(got[:1] + got[2:], expected[:1] + expected[2:], strict=True):
            assert a.tobytes() == b.tobytes()
    assert math.isfinite(float(got[2][2]))
