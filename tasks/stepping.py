"""Stepping controller, Section III-B, and the phases of Fig. 1.

Double support -> (trigger, III-C) single support on the loaded foot while the other foot
swings to its placement (the capture-point law, or the paper's Symmetric Walking Control,
eq. 20) -> touchdown (measured contact on the swing foot) -> double support on the new
polygon. Balancing runs all the time; its target is the centre of the current support.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numba
import numpy as np

from tasks.attitude import AttitudeGains, yaw_rotation
from tasks.balance import GRAVITY, MIN_COM_HEIGHT
from tasks.step_choice import ChoiceNumbers, StepChoice
from tasks.swing import (
    CrossoverRule,
    FootGuard,
    capture_point_swing,
    guard_numbers,
    signed_stride,
    swc_foot_target,
    swing_height,
)
from tasks.trigger import StepTrigger, TriggerSettings

_NO_PLANNED_TARGET = np.empty(0)
"""`capture_point_swing`'s `planned` while the touchdown target is re-planned every tick."""


class Placement(enum.StrEnum):
    """Where the swing foot is sent."""

    SWC = "swc"
    """The paper's Symmetric Walking Control, eq. (20): mirror the CoP through the CoM and
    touch down at the design stride."""
    CAPTURE_POINT = "capture-point"
    """Not in the paper: the LIPM capture point at the planned touchdown plus a landing
    margin, on a minimum-jerk path in time (docs/equations.md, "Where to step")."""


class Phase(enum.IntEnum):
    """The stepping phase, logged per tick as `phase` (in double support a foot may be
    released already, between the capture-point gate and the trigger: docs/equations.md)."""

    DOUBLE_SUPPORT = 0
    LEFT_SUPPORT = 1  # right foot swinging
    RIGHT_SUPPORT = 2  # left foot swinging


@dataclass(frozen=True)
class SwingGains:
    """Task-space PD of the swing foot through the swing leg's Jacobian transpose
    (tasks/swing_leg.py), plain (`frequency` None) or inertia-shaped (`frequency` set).

    Attributes:
        kp, kd: position gains of the plain form [N/m], [N s/m].
        kp_rot, kd_rot: orientation gains of the plain form [N m/rad], [N m s/rad].
        frequency: natural frequency omega of the inertia-shaped form [rad/s].
        damping_ratio: zeta of the inertia-shaped form.
        max_mass: cap on the task-space inertia near a stretched leg (regularisation of
            Lambda) [kg]; the rotational block is capped at max_mass x (0.1 m)^2.
    """

    kp: float
    kd: float
    kp_rot: float
    kd_rot: float
    frequency: float | None = None
    damping_ratio: float = 1.0
    max_mass: float = 30.0


@dataclass(frozen=True)
class SteppingSettings:
    """Numbers of the stepping controller.

    Attributes:
        trigger, guard, gains, placement: the III-C trigger, the feet's guard, the swing
            foot's PD, the foot-placement law.
        design_stride: d-bar_xy, the stride at which the swing foot touches down [m].
        apex: swing-foot height half-way through the step [m].
        touchdown_force: measured normal force on the swing foot that ends the swing [N].
        min_swing_time: no touchdown is accepted earlier (lift-off transients) [s].
        max_swing_time: after this the foot is set down where it is [s].
        descent_speed: speed the target sinks at once the stride is reached [m/s].
        swing_time: planned swing duration for the capture-point law [s].
        landing_margin: the capture-point law's landing beyond the capture point, along the
            motion [m].
        max_step_from_com: largest distance of the touchdown from the predicted CoM [m].
        capture_tolerance: a step is needed only with the capture point farther than this
            from the balance law's CoP region [m].
        crossover: how a foot crosses the stance foot; None clamps it to its own side.
        pelvis, trunk: single-support PDs holding the pelvis upright through the stance
            leg and the torso joints at zero; None leaves them to damping and attitude PD.
        crouch: the CoM target is lowered by this from the first trigger until settled [m].
        cross_kept_leg: whether a step chosen by `foot_to_keep` may cross the kept leg.
        crouch_rate: speed at which the CoM target goes down and up [m/s].
        settle_speed: below this CoM speed in double support, the capture point inside
            the support and the CoP off its limit, the recovery is over and the crouch
            ends [m/s].
        gated: the step gate decides when a step is needed; False: the paper's trigger as
            written (III-C), any unloaded foot steps.
        landing_depth: the timed swing aims this far below the floor at touchdown [m].
        landing_time: a landed foot's share of the load grows from 0 to 1 over this [s]; 0: at
            once.
        swing_ranges: the inertia-shaped swing keeps its leg's joints in their ranges
            (`tasks.swing_leg.within_ranges`).
        yaw_momentum_time: T of the torso's yaw moment -k_z / T in single support [s]; 0: off.
        footprint_hold: in double support a supporting foot off its footprint is pulled
            back onto it by the swing's PD (`tasks.tick._footing`).
        touchdown_height: below this height above the floor the swing foot is held at rest
            across it [m]; 0: off.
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
    landing_margin: float = 0.0
    max_step_from_com: float = 0.3
    capture_tolerance: float = 0.0
    crossover: CrossoverRule | None = None
    landing_depth: float = 0.02
    pelvis: AttitudeGains | None = None
    trunk: AttitudeGains | None = None
    crouch: float = 0.0
    crouch_rate: float = 0.5
    cross_kept_leg: bool = True
    settle_speed: float = 0.1
    gated: bool = True
    landing_time: float = 0.0
    swing_ranges: bool = False
    yaw_momentum_time: float = 0.0
    footprint_hold: bool = False
    touchdown_height: float = 0.0


@dataclass
class Step:
    """One step, from trigger to touchdown (world positions of the sole centre);
    `crossover`: how it may cross the stance foot (None: never)."""

    foot: str
    trigger_time: float
    lift_off_xy: np.ndarray
    touchdown_time: float | None = None
    touchdown_xy: np.ndarray | None = None
    ground_z: float = 0.0
    stride_start: float = 0.0
    heading: np.ndarray = field(default_factory=lambda: np.zeros(2))
    descending_since: float | None = None
    crosses: bool = False
    final_target_xy: np.ndarray | None = None
    frame_yaw: float | None = None
    crossover: CrossoverRule | None = None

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
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))


class SwingState(NamedTuple):
    """What the swing foot's target follows, one tick of a step (world, horizontal).

    Attributes:
        time: [s].
        com_xy, com_vel_xy: the CoM and its velocity [m], [m/s].
        cop_xy: the balance law's desired CoP [m].
        stance_xy, stance_yaw: the stance sole's centre [m] and heading [rad].
        com_height: the CoM height above the stance sole [m] (capture-point law only).
    """

    time: float
    com_xy: np.ndarray
    com_vel_xy: np.ndarray
    cop_xy: np.ndarray
    stance_xy: np.ndarray
    stance_yaw: float
    com_height: float


class SteppingController:
    """The phase machine, the step gate and the swing foot's target; the balance law
    does the rest."""

    def __init__(self, feet: tuple[str, ...], settings: SteppingSettings) -> None:
        if len(feet) != 2:
            raise ValueError(f"stepping needs exactly two feet, got {feet}")
        self.feet, self.settings = feet, settings
        self.trigger = StepTrigger(feet, settings.trigger)
        self.phase = Phase.DOUBLE_SUPPORT
        self.steps: list[Step] = []
        self.recovering = False
        self._crouch = 0.0
        self._crouch_time: float | None = None
        self._kept: str | None = None

    def crouch_depth(self, time: float) -> tuple[float, float]:
        """How far the CoM target is lowered now [m], and how fast [m/s]: towards `crouch`
        while recovering, back to 0 after, at `crouch_rate` (a step in the target would
        unload the feet); the rate is 0 once there."""
        if not self.recovering and self._crouch == 0.0:
            self._crouch_time = time
            return 0.0, 0.0  # standing: no crouch, none to undo (what the law below gives)
        s = self.settings
        dt = 0.0 if self._crouch_time is None else max(time - self._crouch_time, 0.0)
        self._crouch_time = time
        goal = s.crouch if self.recovering else 0.0
        step = s.crouch_rate * dt
        self._crouch += min(max(goal - self._crouch, -step), step)
        rate = 0.0 if self._crouch == goal else math.copysign(s.crouch_rate, goal - self._crouch)
        return self._crouch, rate

    def _since_landing(self, time: float) -> float | None:
        """Time since the last step's touchdown at `time` [s], in the double support after it
        and with a landing ramp (`landing_time` > 0); None otherwise."""
        if self.phase is not Phase.DOUBLE_SUPPORT or not self.steps:
            return None
        landed = self.steps[-1].touchdown_time
        if landed is None or self.settings.landing_time <= 0.0:
            return None
        return time - landed

    def landing(self, time: float) -> tuple[int, float]:
        """The foot that landed last (its index, -1 if none is landing) and the share of the
        load it may carry at `time`: (time - touchdown) / landing_time, up to 1."""
        since = self._since_landing(time)
        if since is None:
            return -1, 1.0
        share = since / self.settings.landing_time
        return (self.feet.index(self.steps[-1].foot), share) if share < 1.0 else (-1, 1.0)

    @property
    def supporting(self) -> tuple[str, ...]:
        standing = {Phase.LEFT_SUPPORT: self.feet[:1], Phase.RIGHT_SUPPORT: self.feet[1:]}
        return standing.get(self.phase, self.feet)

    def update_phase(
        self,
        time: float,
        normal_force: dict[str, float],
        soles: np.ndarray,
        com_xy: np.ndarray,
        com_vel_xy: np.ndarray,
        cop_xy: np.ndarray,
        step_needed: bool = True,
        released: str | None = None,
        captured: bool | None = None,
        cop_limited: bool = False,
    ) -> None:
        """Advance the phase from the measured normal forces [N] (trigger and touchdown).

        Args:
            soles: (F, 3) every sole centre, world, feet in `feet` order [m].
            com_xy, com_vel_xy, cop_xy: the CoM, its velocity and the last desired CoP
                (world) [m], [m/s].
            step_needed: whether an unloaded foot starts a step: the step gate's verdict
                that balancing alone cannot stop the CoM, or always ungated (`gated` False).
            released: a foot the controller has taken out of the distribution for a step;
                armed at once (a released foot is never loaded to re-arm).
            captured: whether the capture point is inside the support, for the end of
                the recovery; None: not step_needed.
            cop_limited: whether the balance law's CoP was at its limit on the last tick:
                the recovery does not end while it is (docs/equations.md, "Single support").
        """
        s = self.settings
        captured = not step_needed if captured is None else captured
        if self.phase is Phase.DOUBLE_SUPPORT:
            # Settled: the capture point inside, or no step needed and no foot released, and
            # the balance law's CoP off its limit.
            settled = (captured or (not step_needed and released is None)) and not cop_limited
            if self.recovering and settled and np.linalg.norm(com_vel_xy) < s.settle_speed:
                self.recovering = False
            if released is not None:
                self.trigger.arm(released)
            foot = self.trigger.update(time, normal_force)
            if foot is None or not step_needed:
                return
            if released is not None and foot != released:
                return  # the kept foot bounced off the floor: it carries the step
            self.recovering = True
            self.phase = Phase.RIGHT_SUPPORT if foot == self.feet[0] else Phase.LEFT_SUPPORT
            heading = heading_of(com_vel_xy, com_xy - cop_xy)
            lift_off_xy = soles[self.feet.index(foot), :2].copy()
            self.steps.append(
                Step(
                    foot=foot,
                    trigger_time=time,
                    lift_off_xy=lift_off_xy,
                    ground_z=float(soles[self.feet.index(foot), 2]),
                    stride_start=min(signed_stride(lift_off_xy, cop_xy, heading), 0.0),
                    heading=heading,
                    # A step chosen by `foot_to_keep` follows its crossing rule; one the
                    # trigger starts without the gate's choice may cross by `crossover`.
                    crossover=s.crossover if self._kept is None else self.choice_crossover,
                )
            )
        elif self.touches_down(time, normal_force):
            self.land(time, soles[self.feet.index(self.steps[-1].foot)])

    def land(self, time: float, swing_sole_world: np.ndarray) -> None:
        """End the step at `time` [s]: its foot is down (`touches_down` holds), its sole
        centre at `swing_sole_world` (world [m]); double support again, the trigger armed
        for the stance foot only (the foot just landed waits to be loaded)."""
        step = self.steps[-1]
        step.touchdown_time, step.touchdown_xy = time, swing_sole_world[:2].copy()
        self.phase = Phase.DOUBLE_SUPPORT
        self.trigger.reset(armed=tuple(f for f in self.feet if f != step.foot))

    def touches_down(self, time: float, normal_force: dict[str, float]) -> bool:
        """In single support, whether the swing foot touches down now (nothing changes): it
        has swung `min_swing_time` and its measured normal force exceeds `touchdown_force`."""
        s, step = self.settings, self.steps[-1]
        elapsed = time - step.trigger_time
        return elapsed >= s.min_swing_time and normal_force[step.foot] > s.touchdown_force

    def swing_target(self, state: SwingState, swing_xy: np.ndarray) -> SwingTarget:
        """Target of the swing foot by the placement law, guarded, with its height curve.

        Args:
            state: the tick's CoM, CoP and stance sole.
            swing_xy: where the swing sole is now [m].
        """
        s, step = self.settings, self.steps[-1]
        time, com_xy, com_vel_xy, cop_xy, stance_xy = state[:5]
        step.heading = heading_of(com_vel_xy, step.heading)
        elapsed = time - step.trigger_time
        if step.frame_yaw is None:
            # The stance foot's yaw at lift-off frames the whole step: a stance foot that
            # twists on the floor during the swing must not swing the target around.
            step.frame_yaw = state.stance_yaw
        stance_yaw = step.frame_yaw
        if s.placement is not Placement.SWC:
            return self._capture_point_reference(state, stance_yaw)
        # Eq. (20) throughout the swing; the stride d_xy is the measured swing foot's
        # distance to the CoP along the heading, so the height curve ends, and the foot
        # is pressed down, only once the real foot has reached d-bar_xy.
        target_xy = swc_foot_target(com_xy, cop_xy)
        target_vel = 2.0 * com_vel_xy  # the CoP is held still by the balance law's limit
        omega2 = GRAVITY / max(state.com_height, MIN_COM_HEIGHT)
        target_acc = 2.0 * omega2 * (com_xy - cop_xy)  # LIPM: x'' = omega^2 (x - p)
        guarded = s.guard.apply(target_xy, stance_xy, stance_yaw, self._swing_side(step))
        # The guard's frame turn rounds off even a target it leaves alone: compare to 1 nm.
        if np.any(np.abs(guarded - target_xy) > 1e-9):
            target_vel, target_acc = np.zeros(2), np.zeros(2)
        stride = signed_stride(swing_xy, cop_xy, step.heading)
        reached = stride >= s.design_stride or elapsed >= s.max_swing_time
        if reached and step.descending_since is None:
            step.descending_since = time
        if step.descending_since is None:
            height, z_vel = swing_height(stride, step.stride_start, s.design_stride, s.apex), 0.0
        else:  # d_xy >= d-bar_xy: height zero, pressed onto the floor
            height, z_vel = -s.descent_speed * (time - step.descending_since), -s.descent_speed
        # The floor is where the swing foot left it (flat ground).
        position = np.array([guarded[0], guarded[1], step.ground_z + height])
        velocity = np.array([target_vel[0], target_vel[1], z_vel])
        acceleration = np.array([target_acc[0], target_acc[1], 0.0])
        return SwingTarget(position, velocity, yaw_rotation(stance_yaw), acceleration)

    def _capture_point_reference(self, state: SwingState, stance_yaw: float) -> SwingTarget:
        """Swing-foot reference of the capture-point law (world), framed by `stance_yaw`:
        `tasks.swing.capture_point_swing`, the step's state (crossing, frozen target,
        descent) kept here."""
        s, step, time = self.settings, self.steps[-1], state.time
        elapsed = time - step.trigger_time
        descending = elapsed >= s.swing_time
        if descending and step.descending_since is None:
            step.descending_since = time
        planning = step.final_target_xy is None
        crossover = step.crossover
        target, crosses, position, velocity, acceleration, rotation = capture_point_swing(
            state.com_xy,
            state.com_vel_xy,
            state.cop_xy,
            state.com_height,
            state.stance_xy,
            stance_yaw,
            elapsed,
            _NO_PLANNED_TARGET if planning else step.final_target_xy,
            step.lift_off_xy,
            step.ground_z,
            self._swing_side(step),
            step.crosses,
            0.0 if crossover is None else crossover.lateral_delay,
            time - step.descending_since if descending else 0.0,
            (s.swing_time, s.apex, s.landing_depth, s.descent_speed),
            s.landing_margin,
            s.max_step_from_com,
            *guard_numbers(s.guard, crossover),
        )
        if planning:
            step.crosses = crosses
            if descending:
                step.final_target_xy = target
        return SwingTarget(position, velocity, rotation, acceleration)

    def _swing_side(self, step: Step) -> float:
        """+1 for a step of `feet[0]` (it swings on the stance foot's left), else -1."""
        return 1.0 if step.foot == self.feet[0] else -1.0

    def settling(self, time: float) -> bool:
        """Whether the foot that landed last, its load ramped in (`landing_time` > 0), has
        been down for less than the trigger's debounce time at `time` [s]: not yet a
        contact to hand the whole weight to."""
        since = self._since_landing(time)
        return since is not None and since < self.settings.trigger.debounce_time

    def foot_to_keep(
        self, time: float, excess: float, choose: Callable[[], StepChoice]
    ) -> str | None:
        """The step gate (III-C's trigger needs it): in double support, the foot that keeps
        the weight when a step is needed; None when none is, a foot swings already, or the
        foot that landed last is `settling` at `time` [s].

        A step is needed when the LIPM capture point lies farther than `capture_tolerance`
        from the balance law's CoP region. The paper's far foot steps, unless its step
        cannot capture and the other one can (`choose`); if neither can, the one leaving
        the capture point nearer the new region, the paper's unless the other is nearer by
        more than `capture_tolerance`. The choice holds while the capture point stays
        outside the region (docs/equations.md, "Which foot steps").

        Args:
            excess: the capture point's distance from the CoP region of both feet [m].
            choose: the step choice's distances, called only when a new choice is needed.
        """
        if self.phase is not Phase.DOUBLE_SUPPORT:
            self._kept = None
            return None
        if self.settling(time):
            return None
        if self._kept is not None and excess > 0.0:
            return self._kept  # chosen in this double support: both feet are in it
        tolerance = self.settings.capture_tolerance
        if excess <= tolerance:
            self._kept = None
            return None
        choice = choose()
        near, far = (0, 1) if choice.sole_distance[0] <= choice.sole_distance[1] else (1, 0)
        r_near, r_far = choice.residual[near], choice.residual[far]
        overrule = (r_near > 0.0 and r_far <= 0.0) or r_far < r_near - tolerance
        self._kept = self.feet[far if overrule else near]
        return self._kept

    @property
    def choice_numbers(self) -> ChoiceNumbers:
        """The settings the step choice takes (`tasks.step_choice.step_choice`)."""
        s = self.settings
        law = (s.swing_time, s.landing_margin, s.max_step_from_com)
        return ChoiceNumbers(*law, *guard_numbers(s.guard, self.choice_crossover))

    @property
    def choice_crossover(self) -> CrossoverRule | None:
        """How a step chosen by `foot_to_keep` may cross the kept foot: by `crossover`
        if `cross_kept_leg`, else not at all."""
        s = self.settings
        return s.crossover if s.cross_kept_leg else None


@numba.njit(cache=True, no_cfunc_wrapper=True)
def heading_of(com_vel_xy: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Unit direction of the CoM's horizontal motion; `fallback`'s direction when slow."""
    speed = math.hypot(com_vel_xy[0], com_vel_xy[1])
    if speed > 0.05:
        return com_vel_xy / speed
    norm = math.hypot(fallback[0], fallback[1])
    return fallback / norm if norm > 0.0 else np.array([1.0, 0.0])
