"""Rotor inertia a URDF cannot carry: `wbc robot import --armature REGEX=VALUE`.

A geared motor adds its rotor's inertia times the gear ratio squared to its joint (MuJoCo's
joint `armature`, pinocchio's `model.armature`, both read from the MJCF: the mass matrices
of the two models keep agreeing). A URDF has no field for it. Without it a light link
behind a geared joint, a foot behind its ankle roll, is far lighter about its axis than the
real one, and a tick's joint damping of eq. (10) can outrun it: the explicit term
-d q' of a 1 ms tick is stable only while d < 2 I / dt, I the joint's inertia (the G1's ankle
roll without its motor: 0.0002 kg m^2, 0.4 N m s/rad; with it, 0.0074 kg m^2).
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco

from wbc.urdf_import.welds import require_matches

MAX_ARMATURE = 10.0
"""[kg m^2] the largest armature taken (a typo guard: a humanoid's are below 0.1)."""


def parse_armature(entries: tuple[str, ...]) -> tuple[tuple[str, float], ...]:
    """`REGEX=VALUE` entries as (pattern, armature [kg m^2]) pairs, in the order given.

    Raises:
        ValueError: an entry without `=`, a bad expression, or a value outside [0, 10].
    """
    pairs = []
    for entry in entries:
        pattern, sep, text = entry.rpartition("=")
        if not sep or not pattern:
            raise ValueError(f"{entry!r} is not REGEX=VALUE")
        try:
            re.compile(pattern)
        except re.error as err:
            raise ValueError(f"{pattern!r} is not a regular expression: {err}") from None
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{entry!r}: {text!r} is not a number") from None
        if not 0.0 <= value <= MAX_ARMATURE:
            raise ValueError(f"{entry!r}: the armature must lie in [0, {MAX_ARMATURE}] kg m^2")
        pairs.append((pattern, value))
    return tuple(pairs)


def set_armature(
    spec: mujoco.MjSpec, pairs: tuple[tuple[str, float], ...], urdf: Path
) -> dict[str, float]:
    """Give each joint the armature of the first pattern that matches its name
    (`re.search`); the joints given one.

    Raises:
        ConfigError: a pattern matches no joint (the message lists the joints).
    """
    joints = [j for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
    require_matches("--armature", tuple(p for p, _ in pairs), [j.name for j in joints], urdf)
    given = {}
    for joint in joints:
        value = next((v for p, v in pairs if re.search(p, joint.name)), None)
        if value is not None:
            joint.armature = value
            given[joint.name] = value
    return given
