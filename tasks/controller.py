"""The disturbance-rejection controller of Fig. 1: balancing, stepping and the trigger.

One tick, the same for every phase (docs/equations.md, "One tick"): pinocchio's pass, the
support and the step gate (tasks/tick.py), the decisions in Python (III-C; the phase
machine of tasks/stepping.py) that pick the tick's support layout (tasks/support.py), the
balance law (17)-(19) and the superimposed torques (III-A, III-B), the distribution
(eq. 15 or the QP), the torques (16).
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple, Protocol

import numpy as np
import pinocchio as pin

from tasks.balance import GRAVITY, MIN_COM_HEIGHT, BalanceCommand
from tasks.settings import ControllerSettings
from tasks.step_choice import StepChoice, step_choice
from tasks.stepping import Phase, SteppingController, SteppingSettings, SwingState, SwingTarget
from tasks.support import SupportLayout, support_layouts
from tasks.tick import Tick, balance, posture, support, torques
from wbc.config.scenario import CopLimit
from wbc.distribution.types import DistributionRequest, ForceDistribution
from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading, write_configuration


class Distribution(Protocol):
    """Anything that turns a DistributionRequest into contact forces."""

    name: str

    def solve(self, request: DistributionRequest) -> ForceDistribution: ...


class ControlOutput(NamedTuple):
    """Everything one tick decided, for the plant and the log (world frame unless said).
    Its arrays are the controller's buffers, rewritten by the next `step`: copy what you keep.

    Attributes:
        tau, tau_commanded: (n_a,) the torques sent and those asked, eq. (16) with the trunk
            hold: equal, within the effort limits by construction (`tasks.tick.torques`) [N m].
        com_world, com_vel, com_des_world: (3,) the CoM, its velocity and the balance
            target [m], [m/s].
        supporting, support_centre: the feet the distribution used and (3,) their centre,
            the origin of the support frame [m].
        balance, distribution, request: the balance command (support frame), the forces of
            eq. (15) or the QP, what the distribution was asked (eq. (16)'s map inside).
        phase, swing_target: the stepping phase; the swing foot's target, if one swings.
        points, soles: (K, 3) every foot's contact points, (F, 3) every sole centre [m].
        angular_momentum: (3,) the centroidal angular momentum k about the CoM [N m s], as
            the centroidal moment or the yaw moment reads it; NaN where neither does.
        moment_des: (3,) the centroidal moment asked of the ground (tasks/centroidal.py)
            [N m]; zero when it is off or gives way.
        distribution_call_s: wall time of the distribution call [s] (timing only).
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
    """Balancing always on (III-A); stepping (III-B) when the trigger (III-C) fires. Takes
    the `robot`'s model, the `distribution` (eq. 15 or the QP), the balance `settings` and
    the `stepping` ones (None: balancing alone)."""

    def __init__(
        self,
        robot: RobotModel,
        distribution: Distribution,
        settings: ControllerSettings,
        stepping: SteppingSettings | None = None,
    ) -> None:
        if settings.cop_limit is CopLimit.REALISABLE:
            raise ValueError("resolve CopLimit.REALISABLE for the distribution first")
        self.robot, self.distribution, self.settings = robot, distribution, settings
        self.stepping = None if stepping is None else SteppingController(robot.foot_names, stepping)
        self.layouts = support_layouts(robot, stepping is not None)
        self._closed_form_region = settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE
        # The swing's inertia shaping and the torso's yaw brake read M in single support.
        self._needs_mass_matrix = stepping is not None and (
            stepping.yaw_momentum_time > 0.0 or stepping.gains.frequency is not None
        )
        self._tick = Tick(robot, self.layouts, settings, stepping)
        b = self._tick.buffers
        self._soles, self._com, self._com_vel = b["soles"], b["com"], b["com_vel"]
        self._com_xy, self._com_vel_xy = b["com"][:2], b["com_vel"][:2]
        self._com_local, self._last_cop = b["com_local"], b["cop_des_world"]
        self._centre, self._yaw, self._landing = b["support_centre"], b["yaw"], b["landing"]
        # ControlOutput's first five and last four fields, the tick's buffers
        self._head = (b["tau"], b["tau_commanded"], b["com"], b["com_vel"], b["com_des_world"])
        self._tail = (b["points"], b["soles"], b["angular_momentum"], b["moment_des"])
        self._has_cop = False  # no desired CoP yet: the phase machine takes the CoM's
        self._cop_limited = False  # the balance law's CoP at its limit on the last tick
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
        write_configuration(reading, robot.sensed_q, robot.sensed_v, tick.q, tick.v)
        pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
        if clock is not None:
            clock.append(time.perf_counter_ns())
        if stepping is None:
            layout = self.layouts[0]
            support(ctx, 0, True)
            if clock is not None:
                clock += [time.perf_counter_ns()] * 2
            com_des_height, com_des_rate = self.settings.com_height, 0.0
        else:
            if measured_normal_force is None:
                raise ValueError("stepping needs the measured normal force of each foot")
            layout = self._phase_layout[stepping.phase]
            landing = self._landing
            landing[0], landing[1] = stepping.landing(now)
            excess = support(ctx, layout.index, True)
            if clock is not None:
                clock.append(time.perf_counter_ns())
            decided = self._decide(now, measured_normal_force, excess)
            if decided is not layout:
                layout = decided
                landing[0], landing[1] = stepping.landing(now)
                support(ctx, layout.index, False)
            depth, rate = stepping.crouch_depth(now)
            com_des_height, com_des_rate = self.settings.com_height - depth, -rate
            if clock is not None:
                clock.append(time.perf_counter_ns())
        s, target = layout.index, None
        self._cop_limited = balance(ctx, s, com_des_height, com_des_rate)
        if layout.swing >= 0:
            target = self._swing_target(layout, now)
            tick.set_swing_target(target)
            tick.dynamics_pass(self._needs_mass_matrix)
        elif tick.holding[0]:  # the footprint hold's PD needs the leg's inertia
            tick.dynamics_pass(True)
        posture(ctx, s, stepping is not None and stepping.recovering)
        if clock is not None:
            clock.append(time.perf_counter_ns())
        view = views[s]
        call_start = time.perf_counter()
        distribution = self.distribution.solve(view.request)
        call_s = time.perf_counter() - call_start
        if clock is not None:
            clock.append(time.perf_counter_ns())
        torques(ctx, s, distribution.forces)
        self._has_cop = True
        head = (*self._head, layout.supporting, self._centre, view.balance, distribution)
        out = ControlOutput._make((*head, view.request, layout.phase, target, *self._tail, call_s))
        if clock is not None:
            clock.append(time.perf_counter_ns())
        return out

    def _decide(self, now: float, normal: dict[str, float], excess: float) -> SupportLayout:
        """The step gate and the phase machine (III-C) on this tick's support, `excess` the
        capture point's distance from its CoP region [m]; the layout the rest of the tick
        uses."""
        stepping = self.stepping
        assert stepping is not None
        cop = self._last_cop if self._has_cop else self._com_xy
        gated, keep, released = stepping.settings.gated, None, None
        if gated:
            keep = stepping.foot_to_keep(now, excess, self._step_choice)
            released = None if keep is None else next(f for f in stepping.supporting if f != keep)
        needed = keep is not None or not gated  # ungated: the paper's trigger (III-C)
        captured = None if gated else excess <= stepping.settings.capture_tolerance
        stepping.update_phase(
            now,
            normal,
            self._soles,
            self._com_xy,
            self._com_vel_xy,
            cop,
            step_needed=needed,
            released=released,
            captured=captured,
            cop_limited=self._cop_limited,
        )
        if keep is not None and stepping.phase is Phase.DOUBLE_SUPPORT:
            # A step is needed: the far foot is released from the distribution (zero desired
            # force); it unloads, and the measured-force trigger (III-C) lifts it.
            return self._kept_layout[keep]
        return self._phase_layout[stepping.phase]

    def _step_choice(self) -> StepChoice:
        """The step choice's distances for both feet on the double support's geometry
        (support frame), as `SteppingController.foot_to_keep` asks for them."""
        stepping, layout = self.stepping, self.layouts[0]
        assert stepping is not None
        local, centre, yaw = self._tick.views[0].request.contact_points, self._centre, self._yaw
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
        stepping, soles, stance = self.stepping, self._soles, layout.stance
        assert stepping is not None
        yaw, height = float(self._yaw[stance]), float(self._com[2] - self._centre[2])
        state = SwingState(
            now, self._com_xy, self._com_vel_xy, self._last_cop, soles[stance, :2], yaw, height
        )
        return stepping.swing_target(state, soles[layout.swing, :2])
