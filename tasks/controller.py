"""The disturbance-rejection controller of Fig. 1: balancing, stepping and the trigger.

One tick: sensors -> kinematics -> phase (trigger / touchdown, III-C) -> contact set of the
supporting feet -> balance law (17)-(19) -> distribution (15) or the QP -> torques (16) +
damping (10) + torso attitude PD + swing-foot PD (III-B).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numba
import numpy as np
import pinocchio as pin

from tasks.attitude import (
    AttitudeGains,
    attitude_torques,
    mean_angle,
    rotation_vector,
    yaw_rotation,
)
from tasks.balance import BalanceCommand, BalanceGains, CopRegion, balance_command
from tasks.cop_region import CopLimitRule
from tasks.stepping import (
    Phase,
    SteppingController,
    SteppingSettings,
    SupportFoot,
    SwingState,
    SwingTarget,
    swing_torques,
)
from wbc.config.scenario import CopLimit
from wbc.contact.contact_set import ContactSet, build_contact_set
from wbc.distribution.polygon import Polygon, support_polygon
from wbc.distribution.types import DistributionRequest, ForceDistribution, TorqueMap
from wbc.model.mass_matrix import symmetric_block
from wbc.model.robot_model import KinematicState, RobotModel
from wbc.sensors import SensorReading, to_configuration
from wbc.torque_map import build_torque_map, limited_joint_torques


class Distribution(Protocol):
    """Anything that turns a DistributionRequest into contact forces."""

    name: str

    def solve(self, request: DistributionRequest) -> ForceDistribution: ...


@dataclass(frozen=True)
class ControllerSettings:
    """Numbers of the balance controller (paper defaults in the scenario schema).

    Attributes:
        gains: K_PC, K_DC of eq. (17) [N/m], [N s/m].
        com_height: desired CoM height above the support [m].
        attitude: superimposed torso attitude PD.
        mu: floor friction the distribution may assume.
        damping: (n_a,) diagonal of D in eq. (10) [N m s/rad].
        cop_limit: the support polygon (the paper) or the part of it where eq. (14)
            gives no pulling force; REALISABLE must be resolved before (runner).
        cop_margin: the support polygon is shrunk by this before limiting the CoP, so
            the desired CoP is one the distribution can realise (the QP's own margin) [m].
    """

    gains: BalanceGains
    com_height: float
    attitude: AttitudeGains
    mu: float
    damping: np.ndarray
    cop_limit: CopLimit
    cop_margin: float = 0.0


class ControlOutput(NamedTuple):
    """Everything one tick decided, for the plant and the log (support frame unless noted).

    Attributes:
        tau: (n_a,) torques sent to the actuators, within the effort limits [N m].
        tau_commanded: (n_a,) eq. (16) before saturation [N m].
        com_world, com_vel: (3,) CoM and its velocity, world [m], [m/s].
        com_des_world: (3,) balance target, world [m].
        contacts: the supporting contact set (world positions inside).
        balance: the balance command (support frame).
        distribution: the forces of eq. (15) or the QP.
        torque_map: the affine map used for eq. (16).
        phase: which feet were in support.
        swing_target: the swing foot's target this tick, if one swings.
        kinematics: the tick's kinematics (every foot's contact points and soles).
        request: what the distribution was asked (support frame).
        distribution_call_s: wall time of the whole distribution call (for the QP: build,
            solve, post-check) [s]; timing only, never logged in log.npz.

    Its arrays hold until the next `step` of the controller, which may write the next
    tick into the same arrays (the compiled double-support tick does, as pinocchio's
    Data and MuJoCo's MjData are rewritten in place): copy what you keep.
    """

    tau: np.ndarray
    tau_commanded: np.ndarray
    com_world: np.ndarray
    com_vel: np.ndarray
    com_des_world: np.ndarray
    contacts: ContactSet
    balance: BalanceCommand
    distribution: ForceDistribution
    torque_map: TorqueMap
    phase: Phase
    swing_target: SwingTarget | None
    kinematics: KinematicState
    request: DistributionRequest
    distribution_call_s: float = 0.0


class Support(NamedTuple):
    """The supporting feet of one tick and their polygon, support frame (Sigma_W).

    Attributes:
        contacts: the supporting contact set (world positions, J_S).
        points_local: (k, 3) contact points relative to the support centre [m].
        polygon: their convex hull in x, y: the support polygon.
        com: (3,) CoM relative to the support centre [m].
        region: where the balance law may put the desired CoP (the step gate's test too).
    """

    contacts: ContactSet
    points_local: np.ndarray
    polygon: Polygon
    com: np.ndarray
    region: CopRegion


def support_of(
    robot: RobotModel,
    kin: KinematicState,
    supporting: tuple[str, ...],
    region_of: Callable[[np.ndarray, Polygon], CopRegion],
) -> Support:
    """The contact set, local points, polygon and CoP region of the feet `supporting`."""
    contacts = build_contact_set(robot, kin, supporting)
    local = contacts.points_local
    polygon = support_polygon(local[:, :2])
    region = region_of(local[:, :2], polygon)
    return Support(contacts, local, polygon, kin.com - contacts.support_centre, region)


class Posture(NamedTuple):
    """Torques superimposed on the distribution's, and the chain the distribution drives.

    Attributes:
        extra: (n_a,) added inside eq. (16)'s bias: attitude PD, swing leg [N m].
        after_distribution: (n_a,) added after the distribution (trunk hold), or None.
        contacts: the supporting set, a swinging leg's columns zeroed.
        swing_target: the swing foot's target, if one swings.
    """

    extra: np.ndarray
    after_distribution: np.ndarray | None
    contacts: ContactSet
    swing_target: SwingTarget | None


STAGES = (
    "sense",
    "kinematics",
    "support",
    "balance",
    "posture",
    "torque map",
    "distribution",
    "torques",
)
"""The stages of `DisturbanceRejectionController.step`, in order (see its `clock`)."""


def _no_mark() -> None:
    """Stage clock when none is asked for."""


@numba.njit(cache=True)
def saturation_scale(base: np.ndarray, extra: np.ndarray, limit: np.ndarray) -> float:
    """Largest a in [0, 1] with |base + a extra| <= limit in every joint.

    Scaling the swing PD as a whole, instead of clipping joint by joint, keeps the
    direction of the commanded foot force when a joint saturates: per-joint clipping
    of the hip alone turns a backward pull into a lift and a yaw of the foot.
    """
    scale = 1.0
    for i in range(base.shape[0]):
        b, e, lim = base[i], extra[i], limit[i]
        if e == 0.0:
            continue
        bound = (lim - b) / e if e > 0.0 else (-lim - b) / e
        scale = min(scale, max(bound, 0.0))
    return scale


def pelvis_hold_torques(
    sole_jacobian: np.ndarray,
    leg_v: np.ndarray,
    base_rotation: np.ndarray,
    base_angular_velocity_local: np.ndarray,
    rotation_des: np.ndarray,
    gains: AttitudeGains,
) -> np.ndarray:
    """Stance-leg torques that put a yaw PD moment on the pelvis, foot on the ground.

    In single support nothing in eqs. (16)-(19) holds the pelvis: the CoM force leaves its
    rotation about the stance hip free, and the swing leg's reaction (its foot pulled back
    0.09 m beside the pelvis centre) yaws the light trunk. With the
    sole fixed, 0 = J_fb V_b + J_fl q'_leg (base and leg columns of the sole Jacobian), so
    by virtual work the leg torques that apply the generalized base force W_b are
    tau = -J_fl^T J_fb^-T W_b, with W_b = [0, R^T M] for a world moment M.

    Args:
        sole_jacobian: (6, nv) world-aligned Jacobian of the stance sole (linear first).
        leg_v: velocity indices of the stance leg's joints.
        base_rotation: (3, 3) pelvis to world.
        base_angular_velocity_local: (3,) pelvis angular velocity, pelvis frame (gyro).
        rotation_des: desired pelvis orientation (upright at the stance heading).
        gains: PD gains [N m/rad], [N m s/rad].
    """
    # log3 compiled (`rotation_vector`), called from here: a kernel of this file calling
    # one of tasks/attitude.py's would keep a stale copy of it in numba's cache.
    error = rotation_vector(base_rotation @ rotation_des.T)
    return pelvis_yaw_torques(
        sole_jacobian,
        leg_v,
        base_rotation,
        base_angular_velocity_local,
        -gains.kp * error[2],
        gains.kd,
    )


@numba.njit(cache=True)
def pelvis_yaw_torques(
    sole_jacobian: np.ndarray,
    leg_v: np.ndarray,
    base_rotation: np.ndarray,
    base_angular_velocity_local: np.ndarray,
    proportional: float,
    kd: float,
) -> np.ndarray:
    """`pelvis_hold_torques` after the orientation error: the yaw moment
    proportional - kd w_z (world), as the base wrench W_b = [0, R^T M], mapped to the leg
    by -J_fl^T J_fb^-T W_b."""
    omega_z = 0.0
    for j in range(3):
        omega_z += base_rotation[2, j] * base_angular_velocity_local[j]
    # About the vertical only: a yaw moment is taken by the sole's friction without
    # moving the CoP, whereas pitch and roll moments would tip the stance foot.
    moment_z = proportional - kd * omega_z
    wrench = np.zeros(6)
    for i in range(3):
        wrench[3 + i] = base_rotation[2, i] * moment_z  # R^T (0, 0, M_z)
    base_columns = np.ascontiguousarray(sole_jacobian[:, :6].T)
    return -(sole_jacobian[:, leg_v].T @ np.linalg.solve(base_columns, wrench))


class DisturbanceRejectionController:
    """Balancing always on (III-A); stepping (III-B) when the trigger (III-C) fires.

    Args:
        robot: the controller's model.
        distribution: closed form (eq. 15) or the QP.
        settings: balance numbers.
        stepping: stepping numbers, or None for balancing alone.
    """

    def __init__(
        self,
        robot: RobotModel,
        distribution: Distribution,
        settings: ControllerSettings,
        stepping: SteppingSettings | None = None,
    ) -> None:
        if settings.cop_limit is CopLimit.REALISABLE:
            raise ValueError("resolve CopLimit.REALISABLE for the distribution first")
        self.robot = robot
        self.distribution = distribution
        self.settings = settings
        self.stepping = (
            SteppingController(robot.foot_names, stepping) if stepping is not None else None
        )
        self._torso_v = robot.actuated_v[robot.torso_joint_rows]
        self._leg_v = tuple(robot.actuated_v[rows] for rows in robot.leg_rows)
        self._last_cop_world: np.ndarray | None = None
        #: Where the balance law may put the desired CoP on a set of points (x, y,
        #: support frame), as `support_of` and the step choice ask it.
        self._cop_region = CopLimitRule(
            settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE, settings.cop_margin
        )
        self._com_des = np.array([0.0, 0.0, settings.com_height])
        self._inertia_data = robot.model.createData()  # the swing law's own mass matrix
        # The common case compiled (it imports this module, hence here).
        from tasks.double_support_tick import DoubleSupportTick
        from tasks.single_support_tick import SingleSupportTick

        self._double_support_tick = DoubleSupportTick(self)
        # A step's ticks compiled, for a biped's inertia-shaped swing law (the default).
        self._single_support_tick = (
            SingleSupportTick(self)
            if stepping is not None
            and stepping.gains.frequency is not None
            and len(robot.foot_names) == 2
            else None
        )

    def _foot_to_keep(
        self,
        support: Support,
        com_vel: np.ndarray,
        soles: np.ndarray,
        sole_yaw: tuple[float, ...],
    ) -> str | None:
        """In double support, the foot that keeps the weight when a step is needed; None
        when no step is needed or a foot is already swinging. The stepping layer decides
        (`SteppingController.foot_to_keep`): the capture point against the region the
        balance law limits the CoP to (`_cop_region`), and which foot steps.

        Args:
            support: the supporting feet.
            com_vel: CoM velocity [m/s].
            soles: (F, 3) every sole centre, world [m].
            sole_yaw: (F,) every sole's heading [rad].
        """
        assert self.stepping is not None
        contacts, local = support.contacts, support.points_local

        def feet_of() -> dict[str, SupportFoot]:
            rows = self.robot.support_rows(contacts.supporting)
            centre_xy = contacts.support_centre[:2]
            return {
                name: SupportFoot(
                    points_xy=local.take(points, 0)[:, :2],
                    centre_xy=soles[i][:2] - centre_xy,
                    yaw=sole_yaw[i],
                )
                for name, i, points in zip(
                    contacts.supporting, rows.feet.tolist(), rows.points_of_foot, strict=True
                )
            }

        # Both feet: built only if a step is needed (rarely). One foot: no step to choose,
        # and `foot_to_keep` needs no foot to say so (an empty mapping, nothing built).
        feet = feet_of if len(contacts.supporting) > 1 else {}
        height = float(support.com[2]) - float(local[:, 2].sum()) / len(local)
        return self.stepping.foot_to_keep(
            support.com[:2],
            com_vel[:2],
            height,
            feet,
            self._cop_region,
            region=support.region,
        )

    @property
    def phase(self) -> Phase:
        return self.stepping.phase if self.stepping is not None else Phase.DOUBLE_SUPPORT

    def sense(self, reading: SensorReading) -> tuple[np.ndarray, np.ndarray]:
        """Stage 1: pinocchio's (q, v) from the sensors."""
        robot = self.robot
        return to_configuration(reading, robot.nq, robot.nv, robot.actuated_q, robot.actuated_v)

    def support(
        self, kin: KinematicState, time: float, measured_normal_force: dict[str, float] | None
    ) -> Support:
        """Stage 3: which feet support (trigger and touchdown, III-C) and their polygon."""
        robot, stepping = self.robot, self.stepping
        supporting = robot.foot_names if stepping is None else stepping.supporting
        support = support_of(robot, kin, supporting, self._cop_region)
        if stepping is None:
            return support
        if measured_normal_force is None:
            raise ValueError("stepping needs the measured normal force of each foot")
        keep = self._foot_to_keep(support, kin.com_vel, kin.soles, kin.sole_yaw)
        self.advance_phase(time, measured_normal_force, kin.soles, kin.com, kin.com_vel, keep)
        if keep is not None and len(stepping.supporting) > 1:
            # A step is needed: the far foot is released from the distribution (zero
            # desired force, what the QP gives it anyway with the CoP on the near
            # foot's edge; the closed form would pull on it). It unloads, and the
            # measured-force trigger (III-C) lifts it.
            supporting = (keep,)
        else:
            supporting = stepping.supporting
        if supporting == support.contacts.supporting:
            return support
        return support_of(robot, kin, supporting, self._cop_region)

    def advance_phase(
        self,
        time: float,
        measured_normal_force: dict[str, float],
        soles: np.ndarray,
        com: np.ndarray,
        com_vel: np.ndarray,
        keep: str | None,
    ) -> None:
        """Stage 3's phase machine (`SteppingController.update_phase`, III-C): a step is
        needed when the step gate keeps a foot, and the other supporting foot is released.

        Args:
            time: now [s].
            measured_normal_force: measured vertical GRF per foot [N].
            soles: (F, 3) every sole centre, world [m].
            com, com_vel: r_C and its velocity, world [m], [m/s].
            keep: the foot the step gate keeps (`_foot_to_keep`), or None.
        """
        stepping = self.stepping
        assert stepping is not None
        cop = com[:2] if self._last_cop_world is None else self._last_cop_world
        stepping.update_phase(
            time,
            measured_normal_force,
            dict(zip(self.robot.foot_names, soles, strict=True)),
            com[:2],
            com_vel[:2],
            cop,
            step_needed=keep is not None,
            released=None if keep is None else next(f for f in stepping.supporting if f != keep),
        )

    def balance(self, kin: KinematicState, support: Support, time: float) -> BalanceCommand:
        """Stage 4: the balance law, eqs. (17)-(19), with the CoP limited to its region."""
        settings = self.settings
        com_des = self._com_des.copy()
        if self.stepping is not None:
            # Crouch while stepping: a lower hip lets the swing leg reach further.
            com_des[2] -= self.stepping.crouch_depth(time)
        return balance_command(
            support.com,
            kin.com_vel,
            com_des,
            self.robot.total_mass,
            settings.gains,
            support.region,
        )

    def posture(
        self,
        reading: SensorReading,
        q: np.ndarray,
        v: np.ndarray,
        kin: KinematicState,
        support: Support,
        command: BalanceCommand,
    ) -> Posture:
        """Stage 5: torques superimposed on eq. (16): the torso attitude PD (III-A) and,
        while a foot swings, its PD (III-B), its gravity and the trunk and pelvis holds."""
        robot, settings, stepping = self.robot, self.settings, self.stepping
        feet = robot.support_rows(support.contacts.supporting).feet.tolist()
        heading = mean_angle(np.array([kin.sole_yaw[i] for i in feet]))
        extra = np.zeros(len(robot.actuated_joints))
        extra[robot.torso_joint_rows] = attitude_torques(
            *robot.torso_orientation(),
            v,
            self._torso_v,
            heading,
            settings.attitude,
        )
        if stepping is None or stepping.swing_foot is None:
            return Posture(extra, None, support.contacts, None)
        superimposed = np.zeros(len(robot.actuated_joints))
        origin = support.contacts.support_centre
        swing = robot.foot_names.index(stepping.swing_foot)
        stance = feet[0]
        swing_frame = robot.sole_frames[swing]
        swing_target = stepping.swing_target(
            SwingState(
                time=reading.time,
                com_xy=kin.com[:2],
                com_vel_xy=kin.com_vel[:2],
                cop_xy=command.cop_des + origin[:2],
                stance_xy=kin.soles[stance][:2],
                stance_yaw=heading,
                com_height=kin.com[2] - origin[2],
            ),
            kin.soles[swing][:2],
        )
        jacobian = robot.frame_jacobian(swing_frame)
        leg_v = self._leg_v[swing]
        leg_mass = None
        if stepping.settings.gains.frequency is not None:
            mass = pin.crba(robot.model, self._inertia_data, q)  # upper triangle
            leg_mass = symmetric_block(mass, leg_v)
        pd = swing_torques(
            swing_target,
            kin.soles[swing],
            robot.frame_rotation(swing_frame),
            jacobian[:, leg_v],
            jacobian @ v,
            stepping.settings.gains,
            leg_mass,
        )
        # The swing leg is not part of the supporting chain: its joints get their own
        # gravity compensation and the swing PD, not the distribution's torques.
        rows = robot.leg_rows[swing]
        gravity = robot.gravity(q)[leg_v]
        base = extra[rows] + gravity - settings.damping[rows] * reading.joint_velocity[rows]
        extra[rows] = (
            gravity + extra[rows] + pd * saturation_scale(base, pd, robot.effort_limit[rows])
        )
        trunk = stepping.settings.trunk
        if trunk is not None:
            # Stiffen the torso joints: the swing hip's reaction then turns the whole
            # trunk (torso + pelvis) instead of the light pelvis alone. Superimposed
            # after the distribution, like the attitude PD in the paper, so that the
            # QP does not bend the contact forces to make room for it in the torso's
            # effort limits.
            torso_rows = robot.torso_joint_rows
            superimposed[torso_rows] = -trunk.kp * reading.joint_position[torso_rows] - (
                trunk.kd * reading.joint_velocity[torso_rows]
            )
        pelvis = stepping.settings.pelvis
        if pelvis is not None:
            stance_v = self._leg_v[stance]
            extra[robot.leg_rows[stance]] += pelvis_hold_torques(
                robot.frame_jacobian(robot.sole_frames[stance]),
                stance_v,
                robot.frame_rotation(robot.base_frame),
                v[3:6],
                yaw_rotation(heading),
                pelvis,
            )
        return Posture(extra, superimposed, support.contacts.without_columns(leg_v), swing_target)

    def _after_support_change(
        self, reading: SensorReading, measured_normal_force: dict[str, float] | None
    ) -> ControlOutput | None:
        """The rest of a tick whose support stage changed the phase, or in which the step
        gate kept a foot, on a compiled tick (its phase machine not run again)."""
        one_foot = self._single_support_tick
        if self.phase is not Phase.DOUBLE_SUPPORT:  # the trigger lifted a foot
            if one_foot is None:
                return None
            return one_foot.step(self, reading, measured_normal_force, phase_updated=True)
        if self.stepping is not None and self.stepping._kept is not None:  # a foot released
            if one_foot is None:
                return None
            return one_foot.released(self, reading, measured_normal_force, phase_updated=True)
        return self._double_support_tick.step(  # a touchdown
            self, reading, measured_normal_force, phase_updated=True
        )

    def step(
        self,
        reading: SensorReading,
        measured_normal_force: dict[str, float] | None = None,
        clock: list[int] | None = None,
    ) -> ControlOutput:
        """One control tick: the stages above in order, then eq. (16) and the limits.

        Args:
            reading: the robot's sensors.
            measured_normal_force: measured vertical GRF per foot [N], used only by the
                trigger and the touchdown detection; required when stepping.
            clock: if given, time.perf_counter_ns() is appended after each of `STAGES`
                (benchmarks/tick.py times the stages of real ticks with it); the tick
                then always takes the staged path.
        """
        robot, settings = self.robot, self.settings
        if clock is None:
            # Double support and no step needed (a touchdown too, when the new double
            # support needs no step): the same tick in two compiled calls
            # (tasks/double_support_tick.py); a foot swinging: tasks/single_support_tick.py;
            # None: the staged path below.
            fast = self._double_support_tick.step(self, reading, measured_normal_force)
            if fast is not None:
                return fast
            if self._single_support_tick is not None:
                # A foot swings; or one keeps the weight while the other, released for a
                # step, unloads (the same tick's stages with both feet down).
                one_foot = self._single_support_tick
                fast = one_foot.step(self, reading, measured_normal_force)
                if fast is None:
                    fast = one_foot.released(self, reading, measured_normal_force)
                if fast is not None:
                    return fast
            mark = _no_mark
        else:

            def mark() -> None:
                clock.append(time.perf_counter_ns())

        mark()
        q, v = self.sense(reading)
        mark()
        kin = robot.update(q, v)
        mark()
        stepping = self.stepping
        phase, kept = self.phase, None if stepping is None else stepping._kept
        support = self.support(kin, reading.time, measured_normal_force)
        released = stepping is not None and kept is None and stepping._kept is not None
        if clock is None and (self.phase is not phase or released):
            # The trigger lifted a foot, the swing foot touched down, or the step gate
            # released a foot, in this tick's support stage: the rest of the tick is a
            # step's first tick, a double support's or a released foot's, which the
            # compiled ticks make (their stages are the staged path's, the same bits;
            # None if they cannot, the state untouched).
            fast = self._after_support_change(reading, measured_normal_force)
            if fast is not None:
                return fast
        mark()
        command = self.balance(kin, support, reading.time)
        mark()
        posture = self.posture(reading, q, v, kin, support, command)
        mark()
        torque_map = build_torque_map(
            posture.contacts,
            robot.actuated_v,
            reading.joint_velocity,
            settings.damping,
            robot.effort_limit,
            posture.extra,
        )
        mark()
        request = DistributionRequest(
            contact_points=support.points_local,
            foot_of_point=support.contacts.foot_of_point,
            gaf_des=command.gaf_des,
            cop_des=command.cop_des,
            mu=settings.mu,
            torque_map=torque_map,
        )
        call_start = time.perf_counter()
        distribution = self.distribution.solve(request)
        distribution_call_s = time.perf_counter() - call_start
        mark()
        tau_commanded, tau = limited_joint_torques(
            torque_map, distribution.forces, posture.after_distribution
        )
        origin = support.contacts.support_centre
        self._last_cop_world = command.cop_des + origin[:2]
        output = ControlOutput(
            tau=tau,
            tau_commanded=tau_commanded,
            com_world=kin.com,
            com_vel=kin.com_vel,
            com_des_world=origin + command.com_des,
            contacts=posture.contacts,
            balance=command,
            distribution=distribution,
            torque_map=torque_map,
            phase=self.phase,
            swing_target=posture.swing_target,
            kinematics=kin,
            request=request,
            distribution_call_s=distribution_call_s,
        )
        mark()
        return output
