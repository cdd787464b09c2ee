"""The bounds that keep a run's size known before it starts, and the run-name rule.

Every number of a scenario, robot or sweep file is finite (`Frozen` rejects NaN and
infinities) and lies in a physical range stated beside its field; the bounds here are the
ones that several fields share or that tie fields together (docs/scenarios.md, "Limits").
"""

from __future__ import annotations

import math

MAX_DURATION_S = 120.0
"""Longest simulated time of a run [s]."""

MIN_CONTROL_PERIOD_S = 1e-4
"""Shortest control period [s] (10 kHz)."""

MAX_CONTROL_PERIOD_S = 1e-2
"""Longest control period [s] (100 Hz)."""

MAX_PHYSICS_SUBSTEPS = 100
"""Most physics steps per control period."""

MIN_PHYSICS_TIMESTEP_S = 1e-5
"""Shortest physics step, control_period / physics_substeps [s]."""

MAX_TICKS = 120_000
"""Most control ticks of a run (120 s at 1 ms): the log holds every tick in memory, about
1.3 kB a tick for CB (162 floats, 4 integers, 3 timings), so at most about 160 MB."""

MAX_PHYSICS_STEPS = 1_200_000
"""Most physics steps of a run, ticks x physics_substeps."""

MAX_PUSH_FORCE_N = 1e5
"""Largest magnitude of each component of a push force [N] (about 110 times the
robot's weight; the paper's pushes are 550 and 650 N)."""

MAX_PUSH_POINT_M = 1.0
"""Largest magnitude of each coordinate of a push point, body frame [m]."""

MAX_NAME_LENGTH = 100
"""Longest run or sweep name (it names a directory)."""


def tick_count(duration: float, control_period: float) -> int:
    """Control ticks of a run: ceil(duration / control_period), the quotient rounded to 9
    digits first so that 0.3 / 0.001 is 300 ticks, not 301."""
    return math.ceil(round(duration / control_period, 9))


def run_size_problem(duration: float, control_period: float, substeps: int) -> str | None:
    """Why a run of this length, period and substeps is refused, naming the field and the
    limit; None if it is within the limits."""
    timestep = control_period / substeps
    if timestep < MIN_PHYSICS_TIMESTEP_S * (1.0 - 1e-9):
        return (
            f"physics_substeps: control_period / physics_substeps = {timestep:g} s is below "
            f"the shortest physics step, {MIN_PHYSICS_TIMESTEP_S:g} s"
        )
    ticks = tick_count(duration, control_period)
    if ticks > MAX_TICKS:
        return (
            f"duration: {duration:g} s at control_period {control_period:g} s is {ticks} "
            f"control ticks, above the limit of {MAX_TICKS} (every tick is logged in memory)"
        )
    if ticks * substeps > MAX_PHYSICS_STEPS:
        return (
            f"physics_substeps: {ticks} ticks x {substeps} substeps is {ticks * substeps} "
            f"physics steps, above the limit of {MAX_PHYSICS_STEPS}"
        )
    return None


def check_name(name: str | None) -> str | None:
    """`name` if it may name an output directory (or is None); else ValueError saying why
    (a pydantic AfterValidator of the scenario's and the sweep's `name`)."""
    if name is not None and (problem := name_problem(name)):
        raise ValueError(problem)
    return name


def name_problem(name: str) -> str | None:
    """Why `name` cannot name an output directory (runs/<name>), or None.

    A name is one plain path component: not empty, not '.' or '..', without a path
    separator, a NUL or a control character, at most MAX_NAME_LENGTH characters; so it
    cannot leave the output root.
    """
    if not name:
        return "must not be empty"
    if len(name) > MAX_NAME_LENGTH:
        return f"longer than the limit of {MAX_NAME_LENGTH} characters"
    if name in (".", ".."):
        return f"{name!r} is not a directory name of its own"
    if any(c in "/\\" or ord(c) < 32 or ord(c) == 127 for c in name):
        return (
            f"{name!r} must be a plain name (no '/', '\\' or control characters): "
            "it names the output directory"
        )
    return None
