"""The compiled tick (tasks/tick.py) against plain numpy references (tests/references.py).

Every kernel of the tick on random states of the robot near its stance, in every support
layout: the kinematics and the support with the step gate's capture-point distance, the
balance law of eqs. (17)-(19), the posture (attitude PD, swing leg PD, pelvis and trunk
holds) with eq. (16)'s map, and the torques.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import references as ref
from controller_settings import controller_settings
from stepping_settings import stepping_settings

from tasks.attitude import AttitudeGains
from tasks.balance import GRAVITY
from tasks.controller import DisturbanceRejectionController
from tasks.cop_region import project_cop
from tasks.posture import STOP_ZONE, PostureGains, PostureSettings
from tasks.stepping import Phase, SwingGains, SwingTarget
from tasks.tick import balance, posture, support, torques
from wbc.config.scenario import CopLimit
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.distribution.hull import hull_vertices
from wbc.sensors import SensorReading

PLAIN = SwingGains(kp=3000.0, kd=100.0, kp_rot=200.0, kd_rot=10.0)
SHAPED = SwingGains(kp=0.0, kd=0.0, kp_rot=0.0, kd_rot=0.0, frequency=25.0, max_mass=12.0)


def make_controller(
    robot,
    closed_form: bool,
    gains: SwingGains = SHAPED,
    margin: float = 0.01,
    posture: PostureSettings | None = None,
):
    settings = controller_settings(
        robot,
        mu=0.8,
        cop_limit=CopLimit.CLOSED_FORM_NONNEGATIVE if closed_form else CopLimit.SUPPORT_POLYGON,
        cop_margin=0.0 if closed_form else margin,
        posture=posture,
    )
    stepping = stepping_settings(
        gains=gains,
        trunk=AttitudeGains(kp=300.0, kd=20.0),
        pelvis=AttitudeGains(kp=150.0, kd=12.0),
    )
    return DisturbanceRejectionController(robot, ClosedFormDistribution(), settings, stepping)


def random_state(robot, stance_q, rng) -> tuple[np.ndarray, np.ndarray]:
    """A configuration near the stance (joints and base tilted) and a velocity."""
    q = stance_q.copy()
    q[robot.actuated_q] += rng.normal(scale=0.05, size=len(robot.actuated_q))
    tilt = pin.exp3(rng.normal(scale=0.05, size=3))
    base = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    q[3:7] = pin.Quaternion(base @ tilt).coeffs()
    v = rng.normal(scale=0.3, size=robot.nv)
    return q, v


def reading_of(robot, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> SensorReading:
    """The sensors of pinocchio's (q, v): base velocity into the world, joints as they are."""
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    return SensorReading(
        time=t,
        joint_position=q[robot.actuated_q].copy(),
        joint_velocity=v[robot.actuated_v].copy(),
        base_quaternion_wxyz=np.array([q[6], q[3], q[4], q[5]]),
        base_angular_velocity=v[3:6].copy(),
        base_position=q[:3].copy(),
        base_linear_velocity=rotation @ v[:3],
    )


def pass_of(controller, q, v) -> None:
    """What the tick does before its kernels: (q, v) in place and pinocchio's pass."""
    tick = controller._tick
    tick.q[:], tick.v[:] = q, v
    pin.jacobianCenterOfMass(controller.robot.model, controller.robot.data, tick.q, False)


STATES = 12


@pytest.mark.parametrize("closed_form", [False, True])
def test_support_is_the_reference(robot, stance_q, closed_form):
    controller = make_controller(robot, closed_form)
    rng = np.random.default_rng(1)
    b = controller._tick.buffers
    for _ in range(STATES):
        q, v = random_state(robot, stance_q, rng)
        for layout in controller.layouts:
            pass_of(controller, q, v)
            excess = support(controller._tick.ctx, layout.index, True)
            points, _, soles, com, com_vel = ref.assert_contact_kinematics(b, robot, q, v)
            centre = soles[layout.feet].mean(axis=0)
            np.testing.assert_allclose(b["support_centre"], centre, atol=1e-12)
            local = points[layout.points] - centre
            request = controller._tick.views[layout.index].request
            np.testing.assert_allclose(request.contact_points, local, atol=1e-12)
            com_local = com - centre
            omega = np.sqrt(GRAVITY / (com_local[2] - local[:, 2].mean()))
            capture = com_local[:2] + com_vel[:2] / omega
            region = ref.project_cop(local[:, :2], capture, closed_form, 0.01)
            assert excess == pytest.approx(np.linalg.norm(capture - region), abs=1e-12)


@pytest.mark.parametrize("closed_form", [False, True])
def test_balance_is_eqs_17_to_19(robot, stance_q, closed_form):
    controller = make_controller(robot, closed_form)
    tick, rng = controller._tick, np.random.default_rng(2)
    settings = controller.settings
    limited_seen = 0
    for n in range(STATES):
        q, v = random_state(robot, stance_q, rng)
        v[:3] *= 3.0  # fast enough that the CoP leaves its region now and then
        rate = (-0.5, 0.0, 0.5)[n % 3]  # the crouch lowering the target, at rest, raising it
        for layout in controller.layouts:
            pass_of(controller, q, v)
            support(tick.ctx, layout.index, True)
            limited = balance(tick.ctx, layout.index, 0.83, rate)
            b, view = tick.buffers, tick.views[layout.index]
            com_local = b["com"] - b["support_centre"]
            f_u, gaf, cop, cop_des = ref.balance_law(
                com_local, b["com_vel"], np.array([0.0, 0.0, 0.83]), robot.total_mass,
                settings.gains.kp, settings.gains.kd, view.request.contact_points[:, :2],
                closed_form, settings.cop_margin, rate,
            )  # fmt: skip
            np.testing.assert_allclose(b["f_u"], f_u, rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(b["cop_unlimited"], cop, atol=1e-12)
            np.testing.assert_allclose(b["cop_des"], cop_des, atol=1e-12)
            np.testing.assert_allclose(b["gaf_des"], gaf, rtol=1e-10, atol=1e-8)
            assert limited == bool(np.any(np.abs(cop_des - cop) > 1e-12))
            np.testing.assert_allclose(b["cop_des_world"], cop_des + b["support_centre"][:2])
            # (18): the line of the GAF through the CoM meets the ground at the desired CoP.
            line = com_local[:2] - com_local[2] * b["gaf_des"][:2] / b["gaf_des"][2]
            np.testing.assert_allclose(line, b["cop_des"], atol=1e-12)
            limited_seen += limited
    assert limited_seen > 5  # the limit was exercised


def swing_target(robot, foot: int, rng) -> SwingTarget:
    """A target a few centimetres from the sole, moving, turned a little."""
    sole = robot.data.oMf[robot.sole_frames[foot]]
    return SwingTarget(
        position=sole.translation + rng.normal(scale=0.03, size=3),
        velocity=rng.normal(scale=0.2, size=3),
        rotation=pin.exp3(rng.normal(scale=0.05, size=3)),
        acceleration=rng.normal(scale=1.0, size=3),
    )


def within_cop_region(tick, s: int, moment: np.ndarray, margin: float) -> np.ndarray:
    """The couple on the pelvis cut to what moves the CoP, by (-m_y, m_x) / f_zP, no
    further than the edge of the support polygon shrunk by `margin` (`project_cop`)."""
    request = tick.views[s].request
    f_z, cop = request.gaf_des[2], request.cop_des
    xy = np.ascontiguousarray(request.contact_points[:, :2])
    hull, polygon = np.zeros(len(xy), dtype=np.intp), np.zeros((len(xy), 5))
    m = hull_vertices(xy, hull, polygon)
    x, y = project_cop(
        False, xy, hull, polygon, m, margin, cop[0] - moment[1] / f_z, cop[1] + moment[0] / f_z
    )
    return np.array([f_z * (y - cop[1]), -f_z * (x - cop[0]), moment[2]])


@pytest.mark.parametrize("gains", [PLAIN, SHAPED], ids=["plain", "inertia-shaped"])
def test_posture_and_map_are_the_reference(robot, stance_q, gains):
    """Attitude PD, swing PD with its gravity and saturation, the pelvis couple (the posture
    objective in double support, at the CoP limit the pelvis held against the torso within
    the torso joints' ranges and its damping of the pelvis alone while a step recovery is
    under way, the yaw hold in single support, shared by the last tick's
    loads), the objective's hold of the supporting legs off their stops, the trunk hold,
    and eq. (16)'s map with the swing leg's columns zeroed, in every layout."""
    controller = make_controller(robot, False, gains, posture=PostureSettings(0.5))
    objective = controller._tick.posture_gains
    tick, rng = controller._tick, np.random.default_rng(3)
    n_a = len(robot.actuated_v)
    torso = robot.torso_joint_rows
    swings, yielded = 0, {False: 0, True: 0}  # double-support layouts: limited or not
    damped = 0  # limited while recovering
    damping_only = PostureGains(np.zeros_like(objective.stiffness), objective.damping)
    stop_gains, held_off = tick.values["stop_gains"], 0  # supporting joints near a stop
    near_stops = np.random.default_rng(4)
    for n in range(STATES):
        q, v = random_state(robot, stance_q, rng)
        if n % 2:  # every other state slow, so that the balance law's CoP is not limited
            q = stance_q + 0.1 * (q - stance_q)
            v *= 0.01
            q[3:7] /= np.linalg.norm(q[3:7])
        for a in near_stops.choice(np.concatenate(robot.leg_rows), size=n % 3, replace=False):
            # leg joints near an end of their ranges, or past it (the stops' hold)
            end = robot.lower_limit[a] if near_stops.random() < 0.5 else robot.upper_limit[a]
            inward = 1.0 if end == robot.lower_limit[a] else -1.0
            q[robot.actuated_q[a]] = end + inward * near_stops.uniform(-0.01, 2.0 * STOP_ZONE)
        for layout in controller.layouts:
            pass_of(controller, q, v)
            s = layout.index
            support(tick.ctx, s, True)
            balance(tick.ctx, s, 0.85, 0.0)
            _, jacobian, _, _, _ = ref.contact_kinematics(robot, q, v)
            yaw = [np.arctan2(*robot.data.oMf[f].rotation[[1, 0], 0]) for f in robot.sole_frames]
            heading = np.arctan2(np.sin(yaw)[layout.feet].sum(), np.cos(yaw)[layout.feet].sum())
            target = swing_target(robot, max(layout.swing, 0), rng)
            tick.dynamics_pass(mass_matrix=True)
            joint_q, joint_v = q[robot.actuated_q], v[robot.actuated_v]
            loads = np.maximum(tick.buffers["foot_load"], 0.0)[layout.feet]
            weights = np.zeros(len(robot.foot_names))
            weights[layout.feet] = loads / loads.sum() if loads.sum() > 0 else 1 / len(loads)
            tick.set_swing_target(target)
            recovering = n % 4 < 2
            posture(tick.ctx, s, recovering)
            b = tick.buffers
            extra = np.zeros(n_a)
            limited = np.any(tick.buffers["cop_des"] != tick.buffers["cop_unlimited"])
            both = len(layout.feet) == len(robot.foot_names)
            if both:
                yielded[bool(limited)] += 1
            if both and not limited:  # the posture objective, in the attitude PD's stead
                pelvis, torso_moment = ref.posture_moments(robot, v, heading, objective)
                extra += ref.pelvis_couple(robot, weights, within_cop_region(tick, s, pelvis, 0.01))
                attitude = ref.attitude_torques(robot, v, heading, 0.0, 0.0, torso_moment)
            elif both:  # the CoP at its limit: the PD, the objective's torso yaw moment
                _, torso_moment = ref.posture_moments(robot, v, heading, objective)
                attitude = ref.attitude_torques(
                    robot, v, heading, 10.0, 10.0, torso_moment * [0.0, 0.0, 1.0]
                )  # and the pelvis held against the torso
                attitude += ref.pelvis_hold(robot, q, v, heading, objective, stop_gains)
                if recovering:  # and the pelvis' own damping, within the region
                    damped += 1
                    on_pelvis, on_torso = ref.posture_moments(robot, v, heading, damping_only)
                    couple = (on_pelvis - on_torso) * [1.0, 1.0, 0.0]
                    extra += ref.pelvis_couple(
                        robot, weights, within_cop_region(tick, s, couple, 0.01)
                    )
            else:
                attitude = ref.attitude_torques(robot, v, heading, 10.0, 10.0)
            extra[torso] = attitude
            superimposed = np.zeros(n_a)
            if layout.swing >= 0:
                swings += 1
                rows, leg_v = (
                    robot.leg_rows[layout.swing],
                    robot.actuated_v[robot.leg_rows[layout.swing]],
                )
                pd = ref.swing_pd(robot, q, v, layout.swing, target, gains)
                gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
                base = extra[rows] + gravity[leg_v] - robot.damping[rows] * joint_v[rows]
                bounds = [
                    ((lim - b_) / e if e > 0 else (-lim - b_) / e)
                    for b_, e, lim in zip(base, pd, robot.effort_limit[rows], strict=True)
                    if e != 0.0
                ]
                scale = min([1.0, *(max(x, 0.0) for x in bounds)])
                extra[rows] = gravity[leg_v] + extra[rows] + scale * pd
                hold = ref.pelvis_yaw_hold(robot, v, heading, 150.0, 12.0)
                extra += ref.pelvis_couple(robot, weights, hold)
                superimposed[torso] = -300.0 * joint_q[torso] - 20.0 * joint_v[torso]
            stops = ref.stop_torques(robot, q, v, layout.feet, stop_gains, STOP_ZONE)
            extra += stops
            held_off += np.count_nonzero(stops)
            np.testing.assert_allclose(b["extra"], extra, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(b["superimposed"], superimposed, atol=1e-12)
            expected_map = -jacobian[np.ravel(3 * layout.points[:, None] + np.arange(3))][
                :, robot.actuated_v
            ].T
            expected_map[layout.zero_v[robot.actuated_v]] = 0.0
            request = tick.views[s].request
            np.testing.assert_allclose(request.torque_map.force_to_torque, expected_map, atol=1e-12)
            np.testing.assert_allclose(
                request.torque_map.tau_bias,
                np.clip(extra - robot.damping * joint_v, -robot.effort_limit, robot.effort_limit),
                rtol=1e-9,
                atol=1e-9,
            )
            forces = rng.normal(scale=100.0, size=(len(layout.points), 3))
            asked = forces.copy()
            torques(tick.ctx, s, forces)
            limit, bias = robot.effort_limit, request.torque_map.tau_bias
            np.testing.assert_array_less(np.abs(bias), limit + 1e-12)
            # The forces scaled as a whole into the limits, the trunk hold into what is left.
            total = expected_map @ asked.ravel()
            with np.errstate(divide="ignore", invalid="ignore"):
                bounds = np.where(total > 0, (limit - bias) / total, (-limit - bias) / total)
            sigma = min(1.0, *np.maximum(bounds[total != 0.0], 0.0))
            np.testing.assert_allclose(forces, sigma * asked, rtol=1e-12, atol=1e-12)
            below = bias + sigma * total
            hold = np.clip(superimposed, -limit - below, limit - below)
            np.testing.assert_allclose(b["tau_commanded"], below + hold, rtol=1e-9, atol=1e-8)
            np.testing.assert_array_equal(b["tau"], b["tau_commanded"])
            assert np.all(np.abs(b["tau"]) <= limit)
    assert swings == 2 * STATES
    assert yielded[False] > 0 and yielded[True] > 0  # the objective acted, and it yielded
    assert damped > 0
    assert held_off > 0


def test_a_step_runs_through_every_layout_on_the_one_tick():
    """A push that needs a step: the ticks use the double support, the released foot's
    layout, the swing's, and the double support again, each on the same kernels, and the
    output names the layout's feet and phase."""
    from pathlib import Path

    from wbc.config.scenario import DistributionKind, load_scenario
    from wbc.runner.run import make_setup, normal_forces

    path = Path(__file__).resolve().parents[1] / "scenarios" / "side_push_step.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 2.2})
    setup = make_setup(scenario, path.parent, DistributionKind.QP)
    robot, controller, plant = setup.robot, setup.controller, setup.plant
    seen = []
    for _ in range(round(scenario.duration / scenario.control_period)):
        reading = plant.read_sensors()
        contact, _ = plant.contacts()
        out = controller.step(reading, normal_forces(contact, robot))
        key = (out.phase, out.supporting)
        if not seen or seen[-1] != key:
            seen.append(key)
        plant.apply(out.tau, reading.time)
        plant.step(scenario.physics_substeps)
    both = (Phase.DOUBLE_SUPPORT, robot.foot_names)
    kept = (Phase.DOUBLE_SUPPORT, ("right",))
    swing = (Phase.RIGHT_SUPPORT, ("right",))
    assert seen[:4] == [both, kept, swing, both], seen


def test_a_request_beyond_the_limits_cannot_reach_the_plant(robot, stance_q):
    """Forces of 10 kN a point and a trunk bent 0.6 rad at 5 rad/s ask many times the
    effort limits: what the tick sends stays within them, the forces scaled as a whole
    (the CoP and each force's direction kept), the trunk hold saturated at the limit in
    its own direction rather than dropped."""
    controller = make_controller(robot, False)
    tick = controller._tick
    torso = robot.torso_joint_rows
    q, v = stance_q.copy(), np.zeros(robot.nv)
    q[robot.actuated_q[torso]] = 0.6
    v[robot.actuated_v[torso]] = 5.0
    layout = next(lay for lay in controller.layouts if lay.swing >= 0)
    pass_of(controller, q, v)
    support(tick.ctx, layout.index, True)
    tick.dynamics_pass(mass_matrix=True)
    target = swing_target(robot, layout.swing, np.random.default_rng(0))
    tick.set_swing_target(target)
    posture(tick.ctx, layout.index, False)
    k = len(layout.points)
    asked = np.tile([1500.0, -800.0, 10000.0], (k, 1)) * np.linspace(0.5, 1.5, k)[:, None]
    forces = asked.copy()
    torques(tick.ctx, layout.index, forces)
    b, limit = tick.buffers, robot.effort_limit
    assert np.all(np.abs(b["tau"]) <= limit) and np.all(np.abs(b["tau_commanded"]) <= limit)
    sigma = forces[0, 2] / asked[0, 2]
    assert 0.0 < sigma < 0.2
    np.testing.assert_allclose(forces, sigma * asked, rtol=1e-12)
    points = tick.views[layout.index].request.contact_points[:, :2]
    cop = lambda f: points.T @ f[:, 2] / f[:, 2].sum()  # noqa: E731
    np.testing.assert_allclose(cop(forces), cop(asked), atol=1e-12)
    np.testing.assert_allclose(b["tau"][torso], -limit[torso])  # the hold, at the limit
