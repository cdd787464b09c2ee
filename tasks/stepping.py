"""Stepping controller, Section III-B, and the phases of Fig. 1.

Double support -> (trigger, III-C) single support on the loaded foot while the other foot
swings by Symmetric Walking Control (eq. 20) -> touchdown (measured contact on the swing
foot) -> double support on the new polygon. Balancing runs all the time; its target is
always the centre of the current support.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from tasks.balance import GRAVITY
from tasks.swing import FootGuard, signed_stride, swc_foot_target, swing_height
from tasks.trigger import StepTrigger, TriggerSettings


class Placement(enum.StrEnum):
    """Where the swing foot is sent."""

    SWC = "swc"
    """The paper's Symmetric Walking Control, eq. (20): mirror the CoP through the CoM and
    touch down at the design stride. It keeps the orbital energy (Lyapunov-stable
    symmetric orbits, III-B); only the balancing controller removes energy."""
    CAPTURE_POINT = "capture-point"
    """Not in the paper: the instantaneous capture point x_C + v/omega of the linear
    inverted pendulum, predicted to the planned touchdown, with a fixed swing time."""


class Phase(enum.IntEnum):
    """Which feet carry the distribution; logged per tick as `phase`."""

    DOUBLE_SUPPORT = 0
    LEFT_SUPPORT = 1  # right foot swinging
    RIGHT_SUPPORT = 2  # left foot swinging


@dataclass(frozen=True)
class SwingGains:
    """Task-space PD of the swing foot through the swing leg's Jacobian transpose.

    Attributes:
        kp, kd: position gains [N/m], [N s/m].
        kp_rot, kd_rot: orientation gains keeping the sole flat [N m/rad], [N m s/rad].
    """

    kp: float
    kd: float
    kp_rot: float
    kd_rot: float


@dataclass(frozen=True)
class SteppingSettings:
    """Numbers of the stepping controller.

    Attributes:
        trigger: the III-C trigger.
        design_stride: d-bar_xy: the stride at which the swing foot touches down [m].
        apex: swing-foot height half-way through the step [m].
        guard: keeps the feet apart and within reach.
        gains: swing-foot PD.
        touchdown_force: measured normal force on the swing foot that ends the swing [N].
        min_swing_time: no touchdown is accepted earlier (lift-off transients) [s].
        max_swing_time: after this the foot is set down where it is [s].
        descent_speed: speed the target sinks at once the stride is reached [m/s].
        placement: the foot-placement law.
        swing_time: planned swing duration for the capture-point law [s].
    """

    trigger: TriggerSettings
    design_stride: float
    apex: float
    guard: FootGuard
    gains: SwingGains
    touchdown_force: float
    min_swing_time: float
    max_swing_time: float
    descent_speed: float
    placement: Placement = Placement.SWC
    swing_time: float = 0.3


@dataclass
class Step:
    """One step, from trigger to touchdown (world positions of the sole centre)."""

    foot: str
    trigger_time: float
    lift_off_xy: np.ndarray
    touchdown_time: float | None = None
    touchdown_xy: np.ndarray | None = None
    ground_z: float = 0.0
    stride_start: float = 0.0
    heading: np.ndarray = field(default_factory=lambda: np.zeros(2))
    descending_since: float | None = None

    @property
    def length(self) -> float:
        """Horizontal distance the foot travelled [m] (NaN before touchdown)."""
        if self.touchdown_xy is None:
            return float("nan")
        return float(np.linalg.norm(self.touchdown_xy - self.lift_off_xy))


@dataclass(frozen=True)
class SwingTarget:
    """Where the swing foot should be this tick (world)."""

    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray


class SteppingController:
    """Phase machine plus SWC swing-foot targets; the balance controller does the rest."""

    def __init__(self, feet: tuple[str, ...], settings: SteppingSettings) -> None:
        if len(feet) != 2:
            raise ValueError(f"stepping needs exactly two feet, got {feet}")
        self.feet = feet
        self.settings = settings
        self.trigger = StepTrigger(feet, settings.trigger)
        self.phase = Phase.DOUBLE_SUPPORT
        self.steps: list[Step] = []

    @property
    def swing_foot(self) -> str | None:
        if self.phase is Phase.LEFT_SUPPORT:
            return self.feet[1]
        if self.phase is Phase.RIGHT_SUPPORT:
            return self.feet[0]
        return None

    @property
    def supporting(self) -> tuple[str, ...]:
        if self.phase is Phase.LEFT_SUPPORT:
            return (self.feet[0],)
        if self.phase is Phase.RIGHT_SUPPORT:
            return (self.feet[1],)
        return self.feet

    def update_phase(
        self,
        time: float,
        normal_force: dict[str, float],
        sole_world: dict[str, np.ndarray],
        com_xy: np.ndarray,
        com_vel_xy: np.ndarray,
        cop_xy: np.ndarray,
    ) -> None:
        """Advance the phase from the measured normal forces [N] (trigger and touchdown)."""
        s = self.settings
        if self.phase is Phase.DOUBLE_SUPPORT:
            foot = self.trigger.update(time, normal_force)
            if foot is None:
                return
            self.phase = Phase.RIGHT_SUPPORT if foot == self.feet[0] else Phase.LEFT_SUPPORT
            heading = heading_of(com_vel_xy, com_xy - cop_xy)
            target = swc_foot_target(com_xy, cop_xy)
            self.steps.append(
                Step(
                    foot=foot,
                    trigger_time=time,
                    lift_off_xy=sole_world[foot][:2].copy(),
                    ground_z=float(sole_world[foot][2]),
                    stride_start=min(signed_stride(target, cop_xy, heading), 0.0),
                    heading=heading,
                )
            )
            return
        step = self.steps[-1]
        elapsed = time - step.trigger_time
        if elapsed >= s.min_swing_time and normal_force[step.foot] > s.touchdown_force:
            step.touchdown_time = time
            step.touchdown_xy = sole_world[step.foot][:2].copy()
            stance = tuple(f for f in self.feet if f != step.foot)
            self.phase = Phase.DOUBLE_SUPPORT
            self.trigger.reset(armed=stance)

    def swing_target(
        self,
        time: float,
        com_xy: np.ndarray,
        com_vel_xy: np.ndarray,
        cop_xy: np.ndarray,
        stance_xy: np.ndarray,
        stance_yaw: float,
        swing_xy: np.ndarray,
        com_height: float,
    ) -> SwingTarget:
        """Target of the swing foot by the placement law, guarded, with its height curve.

        Args:
            com_height: CoM height above the stance sole [m] (capture-point law only).
        """
        s = self.settings
        step = self.steps[-1]
        step.heading = heading_of(com_vel_xy, step.heading)
        elapsed = time - step.trigger_time
        if s.placement is Placement.SWC:
            target_xy = swc_foot_target(com_xy, cop_xy)
            target_vel = 2.0 * com_vel_xy  # the CoP is held still by the balance law's limit
            stride = signed_stride(target_xy, cop_xy, step.heading)
            reached = stride >= s.design_stride
            progress = (stride, step.stride_start, s.design_stride)
        else:
            omega = np.sqrt(GRAVITY / com_height)
            capture = com_xy + com_vel_xy / omega
            remaining = max(s.swing_time - elapsed, 0.0)
            # The capture point diverges from the CoP as exp(omega t) (LIPM).
            target_xy = cop_xy + (capture - cop_xy) * np.exp(omega * remaining)
            target_vel = np.zeros(2)
            reached = elapsed >= s.swing_time
            progress = (elapsed, 0.0, s.swing_time)
        side = 1.0 if step.foot == self.feet[0] else -1.0
        guarded = s.guard.apply(target_xy, stance_xy, stance_yaw, side)
        if np.any(guarded != target_xy):
            target_vel = np.zeros(2)
        reached = reached or elapsed >= s.max_swing_time
        if reached and step.descending_since is None:
            step.descending_since = time
        if step.descending_since is None:
            height = swing_height(*progress, s.apex)
            z_vel = 0.0
        else:
            # Stride reached: hold the foot where it is and press it down to the floor.
            guarded = swing_xy
            target_vel = np.zeros(2)
            height = -s.descent_speed * (time - step.descending_since)
            z_vel = -s.descent_speed
        # The floor is where the swing foot left it (flat ground).
        position = np.array([guarded[0], guarded[1], step.ground_z + height])
        velocity = np.array([target_vel[0], target_vel[1], z_vel])
        return SwingTarget(position=position, velocity=velocity, rotation=yaw_matrix(stance_yaw))


def heading_of(com_vel_xy: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Unit direction of the CoM's horizontal motion; `fallback`'s direction when slow."""
    speed = float(np.linalg.norm(com_vel_xy))
    if speed > 0.05:
        return com_vel_xy / speed
    norm = float(np.linalg.norm(fallback))
    return fallback / norm if norm > 0.0 else np.array([1.0, 0.0])


def yaw_matrix(yaw: float) -> np.ndarray:
    return pin.utils.rpyToMatrix(0.0, 0.0, yaw)


def swing_torques(
    target: SwingTarget,
    position: np.ndarray,
    rotation: np.ndarray,
    jacobian_leg: np.ndarray,
    velocity_twist: np.ndarray,
    gains: SwingGains,
) -> np.ndarray:
    """Swing-leg joint torques of the task-space PD: J_leg^T [force; moment].

    Args:
        target: desired sole pose and velocity (world).
        position, rotation: sole centre and orientation (world).
        jacobian_leg: (6, n_leg) world-aligned Jacobian of the sole site, leg columns.
        velocity_twist: (6,) sole linear and angular velocity (world-aligned).
        gains: PD gains.
    """
    force = gains.kp * (target.position - position) + gains.kd * (
        target.velocity - velocity_twist[:3]
    )
    rot_error = pin.log3(rotation @ target.rotation.T)
    moment = -gains.kp_rot * rot_error - gains.kd_rot * velocity_twist[3:]
    return jacobian_leg.T @ np.concatenate([force, moment])
