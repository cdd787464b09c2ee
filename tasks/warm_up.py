"""Load every compiled kernel a controller's ticks can reach, before the first real tick.

numba compiles or loads a kernel at its first call, tens of milliseconds: at 1 kHz, in the
middle of a step, a fall. `warm_up` ticks a twin of the controller (the same robot model
and settings, a fresh distribution and stepping state) through every phase on one reading
of the robot standing; the controller is left as it was (the robot model's pinocchio Data
is rewritten, as by any tick). Call it once before the first tick, then `gc.freeze()`
(the runner does both; docs/performance.md).
"""

from __future__ import annotations

import numpy as np

from tasks.controller import Distribution, DisturbanceRejectionController
from tasks.stepping import Phase, Step
from wbc.sensors import SensorReading

STEP_DECISION_SPEEDS = (0.5, 1.0, 2.0, 4.0)
"""CoM speeds tried backward for the step decision [m/s]: the first whose capture point
leaves the support's CoP region makes the step gate choose a foot."""


def warm_up(
    controller: DisturbanceRejectionController,
    reading: SensorReading,
    normal_force: dict[str, float],
    distribution: Distribution,
) -> int:
    """Tick a twin of `controller` through every phase (double support, a step decision
    and the released foot, a swing of either foot just begun, half-way and past its
    planned time); the number of twin ticks.

    Args:
        controller: the controller to warm up (left unchanged).
        reading: the robot's sensors, standing in double support.
        normal_force: the measured vertical GRF per foot [N] of that reading.
        distribution: the twin's distribution, a fresh one of the controller's kind.
    """
    stepping = controller.stepping
    twin = DisturbanceRejectionController(
        controller.robot,
        distribution,
        controller.settings,
        None if stepping is None else stepping.settings,
    )
    ticks = [twin.step(reading, normal_force) for _ in range(2)]
    stepping = twin.stepping
    if stepping is None:
        return len(ticks)
    for speed in STEP_DECISION_SPEEDS:  # the step gate chooses a foot, then releases it
        pushed = reading._replace(base_linear_velocity=np.array([-speed, 0.0, 0.0]))
        ticks.append(twin.step(pushed, normal_force))
        if stepping._kept is not None:
            ticks.append(twin.step(pushed, normal_force))  # the released foot's tick
            break
    settings, feet = stepping.settings, twin.robot.foot_names
    soles = ticks[0].soles.copy()
    weight = sum(normal_force.values())
    for phase, swing in ((Phase.LEFT_SUPPORT, 1), (Phase.RIGHT_SUPPORT, 0)):
        stepping.phase = phase
        stepping.steps.append(
            Step(
                foot=feet[swing],
                trigger_time=reading.time,
                lift_off_xy=soles[swing, :2].copy(),
                ground_z=float(soles[swing, 2]),
                heading=np.array([1.0, 0.0]),
                crossover=settings.crossover,
            )
        )
        # The swing foot carries nothing: no touchdown ends the step.
        normal = {foot: (0.0 if n == swing else weight) for n, foot in enumerate(feet)}
        for elapsed in (0.0, 0.5 * settings.swing_time, 1.2 * settings.swing_time):
            ticks.append(twin.step(reading._replace(time=reading.time + elapsed), normal))
    return len(ticks)
