"""Load every compiled kernel a controller's ticks can reach, before the first real tick.

numba compiles a kernel at its first call, or loads it from its cache: 50-110 ms at the
first tick of a run, at the step gate's first step decision and at the first
single-support tick (docs/performance.md, "What is left"). In simulation that is wall
time; on a robot ticking at 1 kHz a 100 ms tick in the middle of a step is a fall.

`warm_up` runs a twin of the controller (the same robot model and settings, a fresh
distribution of the same kind, a stepping state of its own) through every path a tick
takes, on one sensor reading of the robot standing: the compiled double-support tick
(three times: the QP's compiled tick has two ways in), the staged tick, a step decision
(the reading's CoM velocity raised until the capture point leaves the support), a foot
released for that step, and single support on either foot, the swing just begun,
half-way and past its planned time (the compiled single-support tick), then staged.
The controller itself is left as it was: its stepping state, its distribution (warm
starts, last good forces) and its last CoP are not touched. The robot model's pinocchio
Data is rewritten, as by any tick; each tick computes it again from its own reading.

Use: `warm_up(controller, reading, normal_force)` once before the first tick, with the
robot standing, then `gc.freeze()`, so that the garbage collector's passes during the ticks
scan only the objects the ticks make (the runner does both, `wbc.runner.run.run_scenario`;
without the freeze 26 QP ticks of 5000 took 1-6 ms there; the ticks make no reference
cycles, so the collector frees nothing they would leave).
"""

from __future__ import annotations

import numpy as np

from tasks.controller import Distribution, DisturbanceRejectionController
from tasks.stepping import Phase, Step
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.distribution.qp import QPDistribution
from wbc.sensors import SensorReading

STEP_DECISION_SPEEDS = (0.5, 1.0, 2.0, 4.0)
"""CoM speeds tried backward for the step decision [m/s]: the first whose capture point
leaves the support's CoP region makes the step gate choose a foot."""


def fresh_distribution(controller: DisturbanceRejectionController) -> Distribution:
    """A new distribution like the controller's (closed form, or the QP with its settings).

    Raises:
        ValueError: for another kind of distribution; pass one to `warm_up` then.
    """
    own = controller.distribution
    if isinstance(own, QPDistribution):
        return QPDistribution(own.settings)
    if isinstance(own, ClosedFormDistribution):
        return ClosedFormDistribution()
    raise ValueError(f"warm_up: no fresh copy of a {type(own).__name__}; pass distribution=...")


def warm_up(
    controller: DisturbanceRejectionController,
    reading: SensorReading,
    normal_force: dict[str, float],
    distribution: Distribution | None = None,
) -> int:
    """Tick a twin of `controller` through every path; the number of twin ticks.

    Args:
        controller: the controller to warm up (left unchanged).
        reading: the robot's sensors, standing in double support.
        normal_force: the measured vertical GRF per foot [N] of that reading.
        distribution: the twin's distribution; default `fresh_distribution(controller)`.
    """
    twin = DisturbanceRejectionController(
        controller.robot,
        distribution if distribution is not None else fresh_distribution(controller),
        controller.settings,
        None if controller.stepping is None else controller.stepping.settings,
    )
    ticks = 0

    def tick(sample: SensorReading, normal: dict[str, float], staged: bool = False) -> None:
        nonlocal ticks
        twin.step(sample, normal, [] if staged else None)
        ticks += 1

    # The compiled double-support tick, three times: a QP solves the first on its general
    # path, the second on its compiled tick with the request's arrays as arguments, and
    # the third with them bound (`wbc.distribution.qp_tick.CompiledTick.solve`).
    for _ in range(3):
        tick(reading, normal_force)
    tick(reading, normal_force, staged=True)  # the staged one
    stepping = twin.stepping
    if stepping is None:
        return ticks
    for speed in STEP_DECISION_SPEEDS:  # the step gate chooses a foot, then releases it
        pushed = reading._replace(base_linear_velocity=np.array([-speed, 0.0, 0.0]))
        tick(pushed, normal_force)
        if stepping._kept is not None:
            tick(pushed, normal_force)  # the released foot's tick
            break
    settings = stepping.settings
    q, v = twin.sense(reading)
    soles = twin.robot.update(q, v).soles
    feet = twin.robot.foot_names
    weight = sum(normal_force.values())
    for phase, swing in ((Phase.LEFT_SUPPORT, 1), (Phase.RIGHT_SUPPORT, 0)):
        stepping.phase = phase
        stepping.steps.append(
            Step(
                foot=feet[swing],
                trigger_time=reading.time,
                lift_off_xy=soles[swing][:2].copy(),
                ground_z=float(soles[swing][2]),
                heading=np.array([1.0, 0.0]),
                crossover=settings.crossover,
            )
        )
        # The swing foot carries nothing: no touchdown ends the step.
        normal = {foot: (0.0 if n == swing else weight) for n, foot in enumerate(feet)}
        for elapsed in (0.0, 0.5 * settings.swing_time, 1.2 * settings.swing_time):
            tick(reading._replace(time=reading.time + elapsed), normal)
        # The staged single-support tick too: the touchdown's and any the compiled one
        # refuses (tasks/single_support_tick.py).
        tick(reading._replace(time=reading.time + 1.2 * settings.swing_time), normal, staged=True)
    return ticks
