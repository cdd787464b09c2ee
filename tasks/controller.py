"""The disturbance-rejection controller of Fig. 1: balancing, stepping and the trigger.

One tick, the same for every phase: sensors -> pinocchio's pass -> every contact point
and J_S, the support of the current phase and the step gate (tasks/tick.py: `support`)
-> the decisions in Python (step gate, trigger, touchdown: III-C; the phase machine of
tasks/stepping.py), which pick the tick's support layout (tasks/support.py) -> balance
law (17)-(19), torso attitude PD, swing leg PD and holds (III-A, III-B), eq. (16)'s map
with the damping of (10) (`balance`, `posture`) -> distribution, eq. (15) or the QP ->
torques (16).
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple, Protocol

import numpy as np
import pinocchio as pin

from tasks.balance import GRAVITY, BalanceCommand
from tasks.settings import ControllerSettings
from tasks.step_choice import StepChoice, step_choice
from tasks.stepping import Phase, SteppingController, SteppingSettings, SwingState, SwingTarget
from tasks.support import SupportLayout, support_layouts
from tasks.tick import MIN_COM_HEIGHT, Tick, balance, posture, support, torques
from wbc.config.scenario import CopLimit
from wbc.distribution.types import DistributionRequest, ForceDistribution
from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading, write_configuration


class Distribution(Protocol):
    """Anything that turns a DistributionRequest into contact forces."""

    name: str

    def solve(self, request: DistributionRequest) -> ForceDistribution: ...


class ControlOutput(NamedTuple):
    """Everything one tick decided, for the plant and the log.

    Attributes:
        tau: (n_a,) torques sent to the actuators, within the effort limits [N m].
        tau_commanded: (n_a,) what the controller asks: eq. (16) with the trunk hold, within
            the effort limits by construction (`tasks.tick.torques`), so equal to `tau`;
            the audit and the survival metrics check it [N m].
        com_world, com_vel: (3,) CoM and its velocity, world [m], [m/s].
        com_des_world: (3,) balance target, world [m].
        supporting: the feet the distribution used.
        support_centre: (3,) their centre, the origin of the support frame, world [m].
        balance: the balance command (support frame).
        distribution: the forces of eq. (15) or the QP.
        request: what the distribution was asked (support frame), eq. (16)'s map inside.
        phase: the stepping phase.
        swing_target: the swing foot's target this tick, if one swings.
        points: (K, 3) every foot's contact points, world [m].
        soles: (F, 3) every sole centre, world [m].
        angular_momentum: (3,) the centroidal angular momentum k about the CoM, world
            [N m s], as the centroidal moment reads it; NaN when that is off.
        moment_des: (3,) the centroidal moment asked of the ground (tasks/centroidal.py),
            world [N m]; zero when it is off or gives way.
        distribution_call_s: wall time of the distribution call [s] (timing only).

    Its arrays are the controller's buffers, rewritten by the next `step`: copy what you
    keep.
    """

    tau: np.ndarray
    tau_commanded: np.ndarray
    com_world: np.ndarray
    com_vel: np.ndarray
    com_des_world: np.ndarray
    supporting: tuple[str, ...]
    support_centre: np.ndarray
    balance: BalanceCommand
    distribution: ForceDistribution
    request: DistributionRequest
    phase: Phase
    swing_target: SwingTarget | None
    points: np.ndarray
    soles: np.ndarray
    angular_momentum: np.ndarray
    moment_des: np.ndarray
    distribution_call_s: float = 0.0


STAGES = ("sense", "support", "decisions", "command", "distribution", "torques")
"""The parts of a tick `DisturbanceRejectionController.step` can time (its `clock`)."""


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
        self.layouts = support_layouts(robot, stepping is not None)
        self._closed_form_region = settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE
        self._inertia_shaped = stepping is not None and stepping.gains.frequency is not None
        self._tick = Tick(robot, self.layouts, settings, stepping)
        b = self._tick.buffers
        self._soles, self._com, self._com_vel = b["soles"], b["com"], b["com_vel"]
        self._com_xy, self._com_vel_xy = b["com"][:2], b["com_vel"][:2]
        self._com_local, self._last_cop = b["com_local"], b["cop_des_world"]
        self._angular_momentum, self._moment_des = b["angular_momentum"], b["moment_des"]
        if settings.centroidal is None:
            self._angular_momentum[:] = np.nan  # not computed: the log says so
        self._torques = (b["tau"], b["tau_commanded"], b["com"], b["com_vel"], b["com_des_world"])
        self._support_centre, self._points = b["support_centre"], b["points"]
        self._has_cop = False  # no desired CoP yet: the phase machine takes the CoM's
        by_phase = {layout.phase: layout for layout in self.layouts if layout.swing >= 0}
        self._phase_layout = {Phase.DOUBLE_SUPPORT: self.layouts[0], **by_phase}
        self._kept_layout = {
            layout.supporting[0]: layout
            for layout in self.layouts[1:]
            if layout.phase is Phase.DOUBLE_SUPPORT
        }

    @property
    def phase(self) -> Phase:
        return self.stepping.phase if self.stepping is not None else Phase.DOUBLE_SUPPORT

    def step(
        self,
        reading: SensorReading,
        measured_normal_force: dict[str, float] | None = None,
        clock: list[int] | None = None,
    ) -> ControlOutput:
        """One control tick (module docstring).

        Args:
            reading: the robot's sensors.
            measured_normal_force: measured vertical GRF per foot [N], used only by the
                trigger and the touchdown detection; required when stepping.
            clock: if given, time.perf_counter_ns() is appended after each of `STAGES`.
        """
        tick, robot, stepping, now = self._tick, self.robot, self.stepping, reading.time
        ctx, views = tick.ctx, tick.views
        write_configuration(reading, robot.actuated_q, robot.actuated_v, tick.q, tick.v)
        pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
        if clock is not None:
            clock.append(time.perf_counter_ns())
        if stepping is None:
            layout = self.layouts[0]
            support(ctx, 0, True)
            if clock is not None:
                clock += [time.perf_counter_ns()] * 2
            com_des_height = self.settings.com_height
        else:
            if measured_normal_force is None:
                raise ValueError("stepping needs the measured normal force of each foot")
            layout = self._phase_layout[stepping.phase]
            excess = support(ctx, layout.index, True)
            if clock is not None:
                clock.append(time.perf_counter_ns())
            decided = self._decide(now, measured_normal_force, excess)
            if decided is not layout:
                layout = decided
                support(ctx, layout.index, False)
            com_des_height = self.settings.com_height - stepping.crouch_depth(now)
            if clock is not None:
                clock.append(time.perf_counter_ns())
        s = layout.index
        target = None
        limited = balance(ctx, s, com_des_height)
        if layout.swing >= 0:
            target = self._swing_target(layout, now)
            tick.set_swing_target(target)
            tick.dynamics_pass(self._inertia_shaped)
        posture(ctx, s)
        if clock is not None:
            clock.append(time.perf_counter_ns())
        view = views[s]
        call_start = time.perf_counter()
        distribution = self.distribution.solve(view.request)
        distribution_call_s = time.perf_counter() - call_start
        if clock is not None:
            clock.append(time.perf_counter_ns())
        torques(ctx, s, distribution.forces)
        self._has_cop = True
        tau, tau_commanded, com, com_vel, com_des = self._torques
        output = ControlOutput(
            tau,
            tau_commanded,
            com,
            com_vel,
            com_des,
            layout.supporting,
            self._support_centre,
            view.balance[limited],
            distribution,
            view.request,
            layout.phase,
            target,
            self._points,
            self._soles,
            self._angular_momentum,
            self._moment_des,
            distribution_call_s,
        )
        if clock is not None:
            clock.append(time.perf_counter_ns())
        return output

    def _decide(self, now: float, normal: dict[str, float], excess: float) -> SupportLayout:
        """The step gate and the phase machine (III-C) on this tick's support; the layout
        the rest of the tick uses.

        Args:
            excess: the capture point's distance from the current support's CoP region [m].
        """
        stepping = self.stepping
        assert stepping is not None
        cop = self._last_cop if self._has_cop else self._com_xy
        keep = released = None
        if stepping.settings.gated:
            keep = stepping.foot_to_keep(excess, self._step_choice)
            released = None if keep is None else next(f for f in stepping.supporting if f != keep)
        stepping.update_phase(
            now,
            normal,
            self._soles,
            self._com_xy,
            self._com_vel_xy,
            cop,
            # Ungated, the paper's trigger (III-C): any unloaded foot steps.
            step_needed=keep is not None or not stepping.settings.gated,
            released=released,
            captured=None
            if stepping.settings.gated
            else excess <= stepping.settings.capture_tolerance,
        )
        if keep is not None and stepping.phase is Phase.DOUBLE_SUPPORT:
            # A step is needed: the far foot is released from the distribution (zero
            # desired force, what the QP gives it anyway with the CoP on the near foot's
            # edge; the closed form would pull on it). It unloads, and the measured-force
            # trigger (III-C) lifts it.
            return self._kept_layout[keep]
        return self._phase_layout[stepping.phase]

    def _step_choice(self) -> StepChoice:
        """The step choice's distances for both feet on the double support's geometry
        (support frame), as `SteppingController.foot_to_keep` asks for them."""
        stepping, layout = self.stepping, self.layouts[0]
        assert stepping is not None
        local = self._tick.views[0].request.contact_points
        centre = self._tick.buffers["support_centre"]
        yaw = self._tick.buffers["yaw"]
        height = float(self._com_local[2]) - float(local[:, 2].mean())
        omega = math.sqrt(GRAVITY / max(height, MIN_COM_HEIGHT))
        points = tuple(np.ascontiguousarray(local[layout.foot_of_point == n, :2]) for n in range(2))
        return step_choice(
            points,  # type: ignore[arg-type]
            tuple(self._soles[f, :2] - centre[:2] for f in range(2)),  # type: ignore[arg-type]
            (float(yaw[0]), float(yaw[1])),
            self._com_local[:2].copy(),
            self._com_vel[:2].copy(),
            omega,
            stepping.choice_numbers,
            self._closed_form_region,
            self.settings.cop_margin,
        )

    def _swing_target(self, layout: SupportLayout, now: float) -> SwingTarget:
        """The swing foot's target by the placement law (tasks/stepping.py), from this
        tick's CoM, desired CoP and stance sole."""
        stepping = self.stepping
        assert stepping is not None
        soles, centre = self._soles, self._tick.buffers["support_centre"]
        return stepping.swing_target(
            SwingState(
                now,
                self._com_xy,
                self._com_vel_xy,
                self._last_cop,
                soles[layout.stance, :2],
                float(self._tick.buffers["yaw"][layout.stance]),
                float(self._com[2] - centre[2]),
            ),
            soles[layout.swing, :2],
        )
