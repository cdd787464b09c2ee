"""The controller tick of a step, compiled: single support, the swing foot in the air.

While a foot swings (Section III-B), `DisturbanceRejectionController.step` runs its
stages (tasks/controller.py: `STAGES`) as a hundred small Python calls: the staged
single-support tick took 250-320 us, ten times a double-support one, and in runs that
step it was most of the controller's time (docs/performance.md). `SingleSupportTick`
runs the same tick, with the same arithmetic, as the compiled double-support tick does
(tasks/double_support_tick.py), in two compiled calls around what stays Python:

1. `stance_support`, the stages kinematics and support: every contact point and J_S
   (`place_feet_into`: the log and the touchdown need both feet), the stance sole as the
   support (its centre the origin of Sigma_W, its points relative to it, their polygon),
   and the torso attitude PD of Section III-A towards the stance sole's heading;
2. then, in Python as in the staged path: the crouch, the balance law (the double-support
   tick's `balance_law`, on this tick's buffer), the swing foot's target
   (`SteppingController.swing_target`, the placement law with its state) and pinocchio's
   swing- and stance-sole Jacobians and rotations, mass matrix and gravity;
3. `swing_and_map`, the rest of stage posture and the torque map: the swing leg's
   inertia-shaped PD (`swing_torques`) with its gravity and saturation, the trunk and
   pelvis holds, the swing leg's columns out of J_S, and eq. (16)'s map with the joint
   damping of eq. (10).

The swing law here is the inertia-shaped one (`SwingGains.frequency` set, the default);
with the plain PD the staged path runs. The outputs are views of one buffer per stance
foot (`TickViews`, as in double support): they hold until the next tick
(`ControlOutput`).

The ticks before a step, while the foot released by the step gate unloads (double
support, the other foot keeping the weight: `SingleSupportTick.released`), have the same
support: the kept foot's, with the released leg's columns of J_S kept (it still stands).
They run `stance_support` on a context of their own per kept foot, after the step gate's
excess on both feet (`support_and_posture`, the double-support tick's), then the phase
machine, `balance_law`, eq. (16)'s map and the distribution; the tick the trigger lifts
the foot in goes on as the step's first tick.

When the tick is not that case, `SingleSupportTick.step` returns None before it has
changed any state of the controller, and the staged path runs instead: double support, a
touchdown this tick (`SteppingController.touches_down`: the double-support tick's when
the new double support needs no step, else the staged path's), a support polygon the
compiled projections do not handle. A test replays real stepping runs through both paths
(tests/test_single_support_tick.py), and the runs log the same bytes either way.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numba
import numpy as np
import pinocchio as pin
from numba.experimental import structref

from tasks import double_support_tick
from tasks.attitude import rotation_vector
from tasks.balance import BalanceCommand
from tasks.controller import (
    ControlOutput,
    DisturbanceRejectionController,
    pelvis_yaw_torques,
    saturation_scale,
)
from tasks.double_support_tick import (
    BALANCE_FIELDS,
    KINEMATICS_FIELDS,
    balance_law,
    feet_pass,
    kinematics_fields,
    region_handled,
    support_and_posture,
    tick_buffer_size,
    tick_views,
    torso_attitude_into,
)
from tasks.stepping import Phase, SwingState, SwingTarget, inertia_shaped
from wbc import kernel_cache
from wbc.config.scenario import CopLimit
from wbc.contact.contact_set import ContactSet
from wbc.distribution.hull import monotone_chain
from wbc.distribution.types import DistributionRequest, TorqueMap
from wbc.kernel_context import ContextType, KernelContext
from wbc.model.mass_matrix import symmetric_block
from wbc.model.robot_model import KinematicState
from wbc.sensors import SensorReading, write_configuration
from wbc.torque_map import force_to_torque_and_bias_into, write_limited_joint_torques


@structref.register
class SingleSupportBoundType(ContextType):
    """numba type of `SingleSupportBound`."""


class SingleSupportBound(KernelContext):
    """The arrays and settings of `stance_support`, `balance_law` and `swing_and_map` for
    one stance foot, bound once (`wbc.kernel_context`), by `bind_single_support`.

    Fields (those `balance_law` reads as `DoubleSupportBound` names them):
        joint_frames, placements, joint_jacobian, com_world, v, feet, torso: as in
            `DoubleSupportBound`.
        all_points, all_jacobian: (K, 3) every contact point, world, and (3 K, nv) their
            J_S (`place_feet_into`; shared by both stance feet's contexts).
        stance: (the stance foot's index, its points' indices (k,), the centre weights of
            the support (F,): 1 on the stance sole).
        legs: (swing leg's velocity indices, its actuated rows, the stance leg's
            velocity indices, its actuated rows).
        posture_and_map: (actuated_v, damping (n_a,) [N m s/rad], effort_limit (n_a,)
            [N m], the attitude PD's kp [N m/rad] and kd [N m s/rad]).
        swing_law: (frequency [rad/s], damping ratio, max_mass [kg]) of `swing_torques`.
        holds: (trunk on, its kp [N m/rad], kd [N m s/rad], pelvis on, its kp, kd).
        torso_rows: the torso joints' actuated rows (the trunk hold).
        region: (closed_form_region, cop_margin [m]) of `project_cop`.
        hull, polygon, balance, cop_margin, work, dims, last_cop_world: as in
            `DoubleSupportBound`, for the k stance points.
        extra, superimposed: (n_a,) the torques inside eq. (16)'s bias and those added
            after the distribution (`Posture`), written every tick.
    """

    __slots__ = ()


_SINGLE_SUPPORT_FIELDS = [
    *KINEMATICS_FIELDS,
    "all_points",
    "all_jacobian",
    "stance",
    "legs",
    "posture_and_map",
    "swing_law",
    "holds",
    "torso_rows",
    "region",
    *BALANCE_FIELDS,
    "extra",
    "superimposed",
]
structref.define_proxy(SingleSupportBound, SingleSupportBoundType, _SINGLE_SUPPORT_FIELDS)


@numba.njit(cache=True)
def bind_single_support(*fields):
    """The `SingleSupportBound` of `fields`, in the order of `_SINGLE_SUPPORT_FIELDS` (a
    cached constructor: see wbc.kernel_context)."""
    return SingleSupportBound(*fields)


@numba.njit(cache=True)
def stance_support(bound: SingleSupportBound, com_jacobian: np.ndarray) -> tuple[int, bool]:
    """Stages kinematics and support of a single-support tick, and the attitude PD.

    - kinematics: `place_feet_into` for every foot (contact points, J_S, soles, sole
      yaws, CoM velocity) into `all_points`, `all_jacobian` and the buffer;
    - support (`support_of` with the stance foot alone): the support centre (the
      stance sole, its `centre_weights`), the stance points and their J_S rows with the
      swing leg's columns zeroed (`ContactSet.without_columns`), the points and the CoM
      relative to the centre, the polygon (`monotone_chain`);
    - the torso attitude PD (`_attitude_torques`) towards the stance sole's heading,
      into `extra` (zero elsewhere).

    Args:
        bound: the stance foot's `SingleSupportBound`.
        com_jacobian: (3, nv) J_C.

    Returns:
        m: the polygon's vertex count (its table's valid rows);
        region_ok: whether `project_cop` can project onto the CoP region (else the
            staged path's Python fallbacks are needed).
    """
    stance, stance_points, centre_weights = bound.stance
    swing_v = bound.legs[0]
    attitude_kp, attitude_kd = bound.posture_and_map[3], bound.posture_and_map[4]
    closed_form_region, cop_margin = bound.region
    hull, polygon, extra = bound.hull, bound.polygon, bound.extra
    out = tick_views(bound.work, bound.dims)
    soles = out.soles
    all_points, all_jacobian = bound.all_points, bound.all_jacobian
    feet_pass(bound, com_jacobian, all_points, all_jacobian, soles, out.yaw, out.com_vel)
    support_centre, com, com_local = out.support_centre, out.com, out.com_local
    points, points_local, contact_jacobian = out.points, out.points_local, out.contact_jacobian
    support_centre[:] = 0.0
    for f in range(soles.shape[0]):  # rows.centre_weights @ soles
        for i in range(3):
            support_centre[i] += centre_weights[f] * soles[f, i]
    nv = contact_jacobian.shape[1]
    for n in range(stance_points.shape[0]):
        j = stance_points[n]
        for i in range(3):
            points[n, i] = all_points[j, i]
            points_local[n, i] = points[n, i] - support_centre[i]
            for col in range(nv):
                contact_jacobian[3 * n + i, col] = all_jacobian[3 * j + i, col]
        for col in swing_v:  # the swing leg is not part of the supporting chain
            for i in range(3):
                contact_jacobian[3 * n + i, col] = 0.0
    for i in range(3):
        com[i] = bound.com_world[i]
        com_local[i] = com[i] - support_centre[i]
    m = monotone_chain(points_local[:, 0:2], hull, polygon)
    region_ok = region_handled(closed_form_region, polygon, m, cop_margin)
    # The heading: `mean_angle` of the one supporting sole's yaw.
    torso_attitude_into(bound, out.yaw[stance], attitude_kp, attitude_kd, extra)
    return m, region_ok


@numba.njit(cache=True)
def swing_and_map(
    bound: SingleSupportBound,
    target_position: np.ndarray,
    target_velocity: np.ndarray,
    target_acceleration: np.ndarray,
    target_rotation: np.ndarray,
    swing_jacobian: np.ndarray,
    swing_rotation: np.ndarray,
    mass_upper: np.ndarray,
    gravity: np.ndarray,
    stance_jacobian: np.ndarray,
    base_rotation: np.ndarray,
    joint_position: np.ndarray,
    joint_velocity: np.ndarray,
) -> None:
    """The rest of stage posture in single support, and stage torque map.

    In the staged path's order (`DisturbanceRejectionController.posture`):

    - the swing leg: the inertia-shaped PD of `swing_torques` towards the target, J_leg^T
      Lambda a with a = a_ref + w^2 e + 2 z w e-dot (position) and -w^2 log(R R_ref^T) -
      2 z w omega (orientation); its gravity and the PD scaled as a whole to the effort
      limits (`saturation_scale`), instead of the distribution's torques;
    - the trunk hold (torso joints to zero, added after the distribution) and the
      pelvis yaw hold through the stance leg (`pelvis_hold_torques`);
    - the torque map: -J_S[:, actuated]^T and the bias extra - D q-dot, eqs. (10), (16).

    Args:
        bound: the stance foot's `SingleSupportBound` (`stance_support` has run).
        target_position .. target_rotation: the swing foot's `SwingTarget` (world).
        swing_jacobian, swing_rotation: (6, nv) world-aligned Jacobian (linear rows
            first) and (3, 3) rotation of the swing sole (pinocchio's).
        mass_upper: (nv, nv) pinocchio's crba (its upper triangle is read).
        gravity: (nv,) generalized gravity g(q).
        stance_jacobian: (6, nv) world-aligned Jacobian of the stance sole.
        base_rotation: (3, 3) the pelvis's rotation, world.
        joint_position, joint_velocity: (n_a,) the actuated joints' q, q-dot.
    """
    swing_v, swing_rows, stance_v, stance_rows = bound.legs
    actuated_v, damping, effort_limit = (
        bound.posture_and_map[0],
        bound.posture_and_map[1],
        bound.posture_and_map[2],
    )
    frequency, damping_ratio, max_mass = bound.swing_law
    trunk, trunk_kp, trunk_kd, pelvis, pelvis_kp, pelvis_kd = bound.holds
    extra, superimposed, v = bound.extra, bound.superimposed, bound.v
    out = tick_views(bound.work, bound.dims)
    swing = 1 - bound.stance[0]
    position = out.soles[swing]

    # swing_torques, inertia shaped, as numpy evaluates it there.
    twist = swing_jacobian @ v
    rot_error = rotation_vector(swing_rotation @ target_rotation.T)
    ww, zw = frequency * frequency, 2.0 * damping_ratio * frequency
    acc = np.empty(6)
    for i in range(3):
        e_pos = target_position[i] - position[i]
        e_vel = target_velocity[i] - twist[i]
        acc[i] = target_acceleration[i] + ww * e_pos + zw * e_vel
        acc[3 + i] = -frequency * frequency * rot_error[i] - zw * twist[3 + i]
    n_leg = swing_v.shape[0]
    # jacobian[:, leg_v] as numpy lays it out (Fortran order), for the same BLAS calls.
    jacobian_leg = np.empty((n_leg, 6)).T
    for r in range(6):
        for c in range(n_leg):
            jacobian_leg[r, c] = swing_jacobian[r, swing_v[c]]
    leg_mass = symmetric_block(mass_upper, swing_v)
    pd = inertia_shaped(jacobian_leg, leg_mass, acc, max_mass)

    # Its gravity compensation, and the PD scaled to the effort limits.
    base = np.empty(n_leg)
    for n in range(n_leg):
        a = swing_rows[n]
        base[n] = extra[a] + gravity[swing_v[n]] - damping[a] * joint_velocity[a]
    limit = np.empty(n_leg)
    for n in range(n_leg):
        limit[n] = effort_limit[swing_rows[n]]
    scale = saturation_scale(base, pd, limit)
    for n in range(n_leg):
        a = swing_rows[n]
        extra[a] = gravity[swing_v[n]] + extra[a] + pd[n] * scale

    superimposed[:] = 0.0
    if trunk:
        for a in bound.torso_rows:
            superimposed[a] = -trunk_kp * joint_position[a] - trunk_kd * joint_velocity[a]
    if pelvis:
        heading = out.yaw[bound.stance[0]]
        c, s = math.cos(heading), math.sin(heading)
        rotation_des = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # yaw_rotation
        error = rotation_vector(base_rotation @ rotation_des.T)
        hold = pelvis_yaw_torques(
            stance_jacobian, stance_v, base_rotation, v[3:6], -pelvis_kp * error[2], pelvis_kd
        )
        for n in range(stance_rows.shape[0]):
            extra[stance_rows[n]] += hold[n]

    force_to_torque_and_bias_into(
        out.contact_jacobian,
        actuated_v,
        joint_velocity,
        damping,
        extra,
        out.force_to_torque,
        out.tau_bias,
    )


KERNELS = (bind_single_support, stance_support, swing_and_map)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    sorted(
        {
            Path(kernel.py_func.__code__.co_filename).resolve()
            for kernel in (
                rotation_vector,
                monotone_chain,
                force_to_torque_and_bias_into,
                symmetric_block,
                inertia_shaped,
                saturation_scale,
                tick_views,
            )
        }
        # The double-support tick's kernels called here (`feet_pass`, `region_handled`,
        # `torso_attitude_into`) carry theirs.
        | set(double_support_tick.CALLEE_FILES)
    )
)
"""Source files of the kernels elsewhere that `KERNELS` call, directly or through the
double-support tick's (a test keeps it complete)."""


def drop_stale_cache() -> bool:
    """Drop this module's cached kernels if a kernel they call has changed; whether it did
    (`wbc.kernel_cache.drop_stale_cache`)."""
    return kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)


drop_stale_cache()


class _Stance:
    """One stance foot's context, buffer and the objects built on its views.

    With `released`, the context of a foot that keeps the weight in double support while
    the other, released for a step, unloads: the other leg is still on the floor and part
    of the supporting chain, so its columns of J_S stay (`stance_support` zeroes none).
    """

    def __init__(
        self,
        tick: SingleSupportTick,
        controller: DisturbanceRejectionController,
        stance: int,
        released: bool = False,
    ) -> None:
        robot, settings = controller.robot, controller.settings
        gains = controller.stepping.settings  # type: ignore[union-attr]
        swing = 1 - stance
        feet = robot.foot_names
        supporting = (feet[stance],)
        rows = robot.support_rows(supporting)
        k = rows.points.shape[0]
        self.polygon = np.empty((k, 5))
        dims = np.array((k, robot.nv, len(robot.actuated_v), len(feet)), np.int64)
        self.work = np.zeros(tick_buffer_size(*dims.tolist()))
        out = self.views = tick_views(self.work, dims)
        self.com_vel_xy = out.com_vel[:2]
        self.last_cop_world = np.zeros(2)
        self.extra = np.zeros(len(robot.actuated_v))
        self.superimposed = np.zeros(len(robot.actuated_v))
        self.torque_map = TorqueMap(out.force_to_torque, out.tau_bias, robot.effort_limit)
        self.request = DistributionRequest(
            out.points_local,
            rows.foot_of_point,
            out.gaf_des,
            out.cop_des,
            settings.mu,
            self.torque_map,
        )
        self.contacts = ContactSet(
            supporting, out.points, rows.foot_of_point, out.support_centre, out.contact_jacobian
        )
        self.balance_commands = tuple(
            BalanceCommand(out.f_u, out.gaf_des, out.cop_des, out.cop_unlimited, lim, out.com_des)
            for lim in (False, True)
        )
        self.stance, self.swing = stance, swing
        self.phase = Phase.LEFT_SUPPORT if stance == 0 else Phase.RIGHT_SUPPORT
        self.swing_frame, self.stance_frame = robot.sole_frames[swing], robot.sole_frames[stance]
        closed_form_region = settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE
        trunk, pelvis = gains.trunk, gains.pelvis
        swing_gains = gains.gains
        self.bound = bind_single_support(
            # A released foot's tick makes the double-support tick's pass (its step
            # gate is that tick's kernel): the context reads that tick's velocity.
            *kinematics_fields(robot, controller._double_support_tick._v if released else tick.v),
            tick.all_points,
            tick.all_jacobian,
            (stance, rows.points, rows.centre_weights),
            (
                np.empty(0, np.intp) if released else controller._leg_v[swing],
                robot.leg_rows[swing],
                controller._leg_v[stance],
                robot.leg_rows[stance],
            ),
            (
                robot.actuated_v,
                settings.damping,
                robot.effort_limit,
                settings.attitude.kp,
                settings.attitude.kd,
            ),
            (swing_gains.frequency, swing_gains.damping_ratio, swing_gains.max_mass),
            (
                trunk is not None,
                0.0 if trunk is None else trunk.kp,
                0.0 if trunk is None else trunk.kd,
                pelvis is not None,
                0.0 if pelvis is None else pelvis.kp,
                0.0 if pelvis is None else pelvis.kd,
            ),
            robot.torso_joint_rows,
            (closed_form_region, settings.cop_margin),
            np.empty(k, dtype=np.intp),
            self.polygon,
            (settings.gains.kp, settings.gains.kd, robot.total_mass, closed_form_region),
            settings.cop_margin,
            self.work,
            dims,
            self.last_cop_world,
            self.extra,
            self.superimposed,
        )


class SingleSupportTick:
    """`DisturbanceRejectionController.step` while a foot swings.

    Built once from a controller that steps with the inertia-shaped swing law; its
    robot and settings (frozen) are read here, its state (the step, the crouch, the last
    CoP, the distribution's) is read and advanced by each `step`, which returns the
    `ControlOutput` the staged path would, or None when this is not the case.

    Args:
        controller: the controller whose ticks this runs.
    """

    def __init__(self, controller: DisturbanceRejectionController) -> None:
        robot, stepping = controller.robot, controller.stepping
        if stepping is None or stepping.settings.gains.frequency is None:
            raise ValueError("SingleSupportTick: needs stepping with the inertia-shaped swing law")
        if len(robot.foot_names) != 2:
            raise ValueError("SingleSupportTick: a biped's two feet")
        self._robot = robot
        k = len(robot.point_foot)
        self.q, self.v = np.zeros(robot.nq), np.zeros(robot.nv)
        self.all_points, self.all_jacobian = np.zeros((k, 3)), np.zeros((3 * k, robot.nv))
        self._stances = (_Stance(self, controller, 0), _Stance(self, controller, 1))
        self._kept = {
            name: _Stance(self, controller, i, released=True)
            for i, name in enumerate(robot.foot_names)
        }
        """The released-foot ticks' context of each foot that keeps the weight."""

    def step(
        self,
        controller: DisturbanceRejectionController,
        reading: SensorReading,
        measured_normal_force: dict[str, float] | None,
        phase_updated: bool = False,
    ) -> ControlOutput | None:
        """One tick of `controller` in single support, or None (state untouched) if it is
        not the case: a foot swings, it does not touch down this tick, and the stance
        sole's polygon is one the compiled projections handle.

        Args:
            controller: the controller this was built from.
            reading: the robot's sensors.
            measured_normal_force: measured vertical GRF per foot [N] (the touchdown).
            phase_updated: the step gate and the phase machine have run in this tick
                already (the staged support stage of the tick the trigger lifts the
                foot in): their state is left as they left it.
        """
        robot, stepping = self._robot, controller.stepping
        if controller.robot is not robot or stepping is None:
            raise ValueError("SingleSupportTick: built from another controller")
        phase = stepping.phase
        if phase is Phase.LEFT_SUPPORT:
            s = self._stances[0]
        elif phase is Phase.RIGHT_SUPPORT:
            s = self._stances[1]
        else:
            return None
        now = reading.time
        if measured_normal_force is None or stepping.touches_down(now, measured_normal_force):
            return None
        # Stages sense and kinematics: pinocchio's pass, as in `RobotModel.update`.
        q, v = self.q, self.v
        write_configuration(reading, robot.actuated_q, robot.actuated_v, q, v)
        model, data = robot.model, robot.data
        com_jacobian = pin.jacobianCenterOfMass(model, data, q, False)
        bound, out = s.bound, s.views
        m, region_ok = stance_support(bound, com_jacobian)
        if not region_ok:
            return None
        # From here on the controller's state changes, as in its stages support (the
        # step gate: no foot to keep in single support; no touchdown) and balance.
        if not phase_updated:
            stepping._kept = None
        settings = controller.settings
        limited = balance_law(bound, settings.com_height - stepping.crouch_depth(now), m)
        # Stage posture: the swing target (the placement law, in Python) and pinocchio's.
        stance_xy = out.soles[s.stance][:2]
        target: SwingTarget = stepping.swing_target(
            SwingState(
                now,
                out.com[:2],
                s.com_vel_xy,
                out.cop_des_world,
                stance_xy,
                float(out.yaw[s.stance]),
                float(out.com[2] - out.support_centre[2]),
            ),
            out.soles[s.swing][:2],
        )
        # The staged posture's calls, in its order (the same arrays, the same bits).
        swing_jacobian = robot.frame_jacobian(s.swing_frame)
        mass = pin.crba(model, controller._inertia_data, q)  # upper triangle
        swing_rotation = robot.frame_rotation(s.swing_frame)
        gravity = robot.gravity(q)
        stance_jacobian = robot.frame_jacobian(s.stance_frame)
        base_rotation = robot.frame_rotation(robot.base_frame)
        swing_and_map(
            bound,
            target.position,
            target.velocity,
            target.acceleration,
            target.rotation,
            swing_jacobian,
            swing_rotation,
            mass,
            gravity,
            stance_jacobian,
            base_rotation,
            reading.joint_position,
            reading.joint_velocity,
        )
        return self._distribute(controller, s, com_jacobian, limited, s.phase, target)

    def _distribute(
        self,
        controller: DisturbanceRejectionController,
        s: _Stance,
        com_jacobian: np.ndarray,
        limited: bool,
        phase: Phase,
        target: SwingTarget | None,
    ) -> ControlOutput:
        """Stages distribution and torques, as in the controller's `step`, on the stance
        context `s` (its request, its torque map, what is superimposed after eq. (16):
        the trunk hold while a foot swings, nothing while it is only released), and the
        tick's output on its views."""
        out, request = s.views, s.request
        call_start = time.perf_counter()
        distribution = controller.distribution.solve(request)
        distribution_call_s = time.perf_counter() - call_start
        tau_commanded, tau = out.tau_commanded, out.tau
        superimposed = s.superimposed if target is not None else None
        write_limited_joint_torques(
            s.torque_map, distribution.forces, tau_commanded, tau, superimposed
        )
        controller._last_cop_world = s.last_cop_world  # state: not the buffer
        return ControlOutput(
            tau,
            tau_commanded,
            out.com,  # com_world
            out.com_vel,
            out.com_des_world,
            s.contacts,
            s.balance_commands[limited],  # balance
            distribution,
            s.torque_map,
            phase,
            target,  # swing_target
            KinematicState(
                out.com,
                out.com_vel,
                com_jacobian,
                self.all_points,
                self.all_jacobian,
                out.soles,
                tuple(out.yaw.tolist()),
            ),
            request,
            distribution_call_s,
        )

    def released(
        self,
        controller: DisturbanceRejectionController,
        reading: SensorReading,
        measured_normal_force: dict[str, float] | None,
        phase_updated: bool = False,
    ) -> ControlOutput | None:
        """One tick of `controller` while a foot released for a step unloads, or None
        (state untouched) if it is not that case.

        The case: double support, the step gate has chosen the foot that keeps the weight
        (`SteppingController._kept`) and the capture point is still outside the CoP region
        of both feet (the gate holds its choice), on polygons the compiled projections
        handle. The staged path's stages, in its order: the step gate's excess on both
        feet (the double-support tick's `support_and_posture`, on its own buffer), the
        kept foot as the support and the attitude PD (`stance_support`, no column of J_S
        zeroed: the released leg still stands), the phase machine (`update_phase`: the
        trigger follows the released foot), then the balance law, eq. (16)'s map with the
        joint damping, the distribution and the torques. If the trigger lifts the foot
        in this tick, the rest of it is the step's first tick (`step(..., phase_updated=True)`).

        Args:
            controller: the controller this was built from.
            reading: the robot's sensors.
            measured_normal_force: measured vertical GRF per foot [N] (the trigger).
            phase_updated: the step gate and the phase machine have run in this tick
                already (the staged support stage of the tick the gate kept the foot
                in): the rest of the tick only.
        """
        robot, stepping = self._robot, controller.stepping
        if controller.robot is not robot or stepping is None:
            raise ValueError("SingleSupportTick: built from another controller")
        kept = stepping._kept
        if kept is None or stepping.phase is not Phase.DOUBLE_SUPPORT:
            return None
        if measured_normal_force is None or not stepping.settings.min_swing_time > 0.0:
            # (With no minimum swing time a foot lifted in this tick could also touch
            # down in it, a tick `step` refuses, after the phase machine has run.)
            return None
        s = self._kept[kept]
        # Stages sense and kinematics: pinocchio's pass, as in `RobotModel.update`, on the
        # double-support tick's (q, v), which both contexts below read.
        both = controller._double_support_tick
        q, v = both._q, both._v
        write_configuration(reading, robot.actuated_q, robot.actuated_v, q, v)
        model, data = robot.model, robot.data
        com_jacobian = pin.jacobianCenterOfMass(model, data, q, False)
        # Stage support: the step gate on both feet (it holds its choice while the
        # capture point is outside their region), the kept foot as the support.
        if not phase_updated:
            _, both_ok, excess = support_and_posture(
                both._bound, com_jacobian, reading.joint_velocity
            )
            if not (both_ok and excess > 0.0):
                return None  # the capture point is back inside: the gate lets the foot go
        m, region_ok = stance_support(s.bound, com_jacobian)
        if not region_ok:
            return None
        # From here on the controller's state changes, as in its stage support: the phase
        # machine, with the released foot armed.
        out = s.views
        now = reading.time
        if not phase_updated:
            controller.advance_phase(
                now, measured_normal_force, out.soles, out.com, out.com_vel, kept
            )
        if stepping.phase is not Phase.DOUBLE_SUPPORT:  # the trigger lifted the foot
            lifted = self.step(controller, reading, measured_normal_force, phase_updated=True)
            if lifted is None:  # unreachable: the same stance polygon, no touchdown yet
                raise RuntimeError("SingleSupportTick: the step's first tick was refused")
            return lifted
        settings = controller.settings
        limited = balance_law(s.bound, settings.com_height - stepping.crouch_depth(now), m)
        # Stage torque map: -J_S^T of the kept foot's points and the bias, attitude PD -
        # D q-dot (eqs. (10), (16)); nothing superimposed.
        force_to_torque_and_bias_into(
            out.contact_jacobian,
            robot.actuated_v,
            reading.joint_velocity,
            settings.damping,
            s.extra,
            out.force_to_torque,
            out.tau_bias,
        )
        return self._distribute(controller, s, com_jacobian, limited, Phase.DOUBLE_SUPPORT, None)
