"""Lock joints: weld their child links where the joint holds them, in the spec itself.

A locked joint leaves both models (pinocchio and MuJoCo read a jointless body as welded to
its parent), so neither the controller nor the plant ever sees it.
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np

from wbc.errors import ConfigError

_LOCKABLE = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)


def lock_joints(spec: mujoco.MjSpec, patterns: tuple[str, ...], urdf: Path) -> tuple[str, ...]:
    """Weld every hinge or slide joint whose name one of `patterns` matches (`re.search`)
    at its zero position clipped into its range; the names welded, in spec order.

    Raises:
        ConfigError: a pattern matches no joint (the message lists the joints).
    """
    expressions = [re.compile(p) for p in patterns]
    joints = [j for j in spec.joints if j.type in _LOCKABLE]
    require_matches("--lock", patterns, [j.name for j in joints], urdf)
    locked = []
    for joint in joints:
        if any(e.search(joint.name) for e in expressions):
            weld(joint, locked_position(joint))
            locked.append(joint.name)
            spec.delete(joint)
    # A mimic joint's coupling (an equality) goes with either of its joints.
    for equality in list(spec.equalities):
        if equality.name1 in locked or equality.name2 in locked:
            spec.delete(equality)
    return tuple(locked)


def require_matches(option: str, patterns: tuple[str, ...], names: list[str], urdf: Path) -> None:
    """Refuse, in one line listing `names`, a pattern of `option` that matches none of them
    (`re.search`).

    Raises:
        ConfigError: the first pattern that matches no name.
    """
    for pattern in patterns:
        if not any(re.search(pattern, name) for name in names):
            raise ConfigError(
                f"{option} {pattern!r}: matches no joint of {urdf}; joints: {', '.join(names)}"
            )


def locked_position(joint: mujoco.MjsJoint) -> float:
    """Where a locked joint holds its link: zero, clipped into the joint's range when the
    range is limited [rad or m]."""
    lower, upper = joint.range
    if joint.limited == mujoco.mjtLimited.mjLIMITED_FALSE or not lower < upper:
        return 0.0
    return float(np.clip(0.0, lower, upper))


def weld(joint: mujoco.MjsJoint, position: float) -> None:
    """Move the joint's body to where the joint at `position` would hold it (before the
    joint is deleted): a rotation about the joint axis through its anchor, or a
    translation along it."""
    if position == 0.0:
        return
    body = joint.parent
    axis = np.asarray(joint.axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    body_rotation = np.zeros(9)
    mujoco.mju_quat2Mat(body_rotation, np.asarray(body.quat, dtype=float))
    body_rotation = body_rotation.reshape(3, 3)
    if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        body.pos = np.asarray(body.pos) + body_rotation @ (position * axis)
        return
    turn = np.zeros(4)
    mujoco.mju_axisAngle2Quat(turn, axis, position)
    turn_matrix = np.zeros(9)
    mujoco.mju_quat2Mat(turn_matrix, turn)
    anchor = np.asarray(joint.pos, dtype=float)
    body.pos = np.asarray(body.pos) + body_rotation @ (anchor - turn_matrix.reshape(3, 3) @ anchor)
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, np.asarray(body.quat, dtype=float), turn)
    body.quat = quat
