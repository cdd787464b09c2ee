"""What a URDF does not say, guessed from the kinematic tree at the zero configuration.

A URDF's zero pose has the robot upright, x forward, y left (REP 103). On that tree, with
the locked joints gone:

* feet: the lowest leaves of the jointed tree, one with y > 0 (left), one with y < 0;
* legs: the joints from the floating base to each foot;
* torso: from the base, the heaviest jointed branch that is not a leg, followed while it
  carries at least half of what is left; its joints are the torso joints;
* a knee-bent seed for the stance inverse kinematics: per leg, the joints whose axis is
  lateral are hip, knee and ankle pitch, bent so that the knee moves forward and the
  sole stays flat.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np

from wbc.errors import ConfigError

SIDES = ("left", "right")

LATERAL_AXIS_COSINE = 0.9
"""A joint whose world axis has at least this cosine with the base's y axis pitches."""

TORSO_SHARE = 0.5
"""The torso branch is followed while it carries at least this share of the mass left."""

KNEE_SEED_RAD = 0.6
"""How far the seed bends each knee (34 deg): deep enough for the IK to stay on the
knee-forward branch, shallow enough for any leg."""

RANGE_MARGIN_RAD = 0.05
"""A seed stays this far inside its joint's range."""


class Structure(NamedTuple):
    """The guessed (or given) roles of the links and joints.

    Attributes:
        base_body: the floating base (the URDF's root link).
        feet: left and right foot body, each the jointed body that carries the foot link.
        legs: per side, the joints from the base to the foot, hip first.
        torso_body: the body held upright by the attitude PD.
        torso_joints: the joints between the base and the torso body.
        other_joints: the actuated joints that are neither leg nor torso joints.
        seed: joint angles of the knee-bent stance seed [rad].
        feet_guessed: whether the feet were guessed (not given).
    """

    base_body: str
    feet: dict[str, str]
    legs: dict[str, tuple[str, ...]]
    torso_body: str
    torso_joints: tuple[str, ...]
    other_joints: tuple[str, ...]
    seed: dict[str, float]
    feet_guessed: bool


def guess_structure(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    feet: dict[str, str] | None,
    urdf: Path,
) -> Structure:
    """The structure of `model` (its first joint free, kinematics of qpos0 in `data`).

    Args:
        feet: the links given as left and right foot, or None to guess them.

    Raises:
        ConfigError: a given foot is no link, the feet cannot be guessed, or a joint type
            is neither a hinge nor a slide.
    """
    base = model.jnt_bodyid[0]
    for j in range(1, model.njnt):
        if int(model.jnt_type[j]) not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            raise ConfigError(
                f"{urdf}: joint {model.joint(j).name!r} is neither revolute nor prismatic: "
                "lock it (--lock)"
            )
    foot_bodies = _given_feet(model, feet, urdf) if feet else _guess_feet(model, data, urdf)
    legs = {side: _chain_joints(model, body) for side, body in foot_bodies.items()}
    torso_body, torso_joints = _torso(model, foot_bodies.values())
    taken = {j for chain in legs.values() for j in chain} | set(torso_joints)
    other = tuple(model.joint(j).name for j in range(1, model.njnt) if j not in taken)
    seed: dict[str, float] = {}
    for side, body in foot_bodies.items():
        seed.update(_knee_bent_seed(model, data, legs[side], body, base))
    return Structure(
        base_body=model.body(base).name,
        feet={side: model.body(b).name for side, b in foot_bodies.items()},
        legs={side: tuple(model.joint(j).name for j in chain) for side, chain in legs.items()},
        torso_body=model.body(torso_body).name,
        torso_joints=tuple(model.joint(j).name for j in torso_joints),
        other_joints=other,
        seed=seed,
        feet_guessed=feet is None,
    )


def _given_feet(model: mujoco.MjModel, feet: dict[str, str], urdf: Path) -> dict[str, int]:
    """The jointed body that carries each given link."""
    bodies = {}
    for side, link in feet.items():
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link)
        if body <= 0:
            links = ", ".join(model.body(b).name for b in range(1, model.nbody))
            raise ConfigError(
                f"--{side}-foot {link!r}: no link of that name in {urdf}; links: {links}"
            )
        weld = int(model.body_weldid[body])
        if weld == model.jnt_bodyid[0]:
            raise ConfigError(f"--{side}-foot {link!r}: welded to the base, no leg joint moves it")
        bodies[side] = weld
    if bodies["left"] == bodies["right"]:
        raise ConfigError("--left-foot and --right-foot are on one rigid body")
    return bodies


def _guess_feet(model: mujoco.MjModel, data: mujoco.MjData, urdf: Path) -> dict[str, int]:
    """The lowest jointed leaf on each side of the base."""
    base = model.jnt_bodyid[0]
    welds = _jointed_bodies(model)
    parents = {int(_parent_weld(model, w)) for w in welds}
    leaves = [w for w in welds if w not in parents and w != base]
    base_rotation = data.xmat[base].reshape(3, 3)
    lateral = {w: float((data.xpos[w] - data.xpos[base]) @ base_rotation[:, 1]) for w in leaves}
    bodies = {}
    for side, sign in zip(SIDES, (1.0, -1.0), strict=True):
        candidates = [w for w in leaves if sign * lateral[w] > 0.0]
        if not candidates:
            raise ConfigError(
                f"{urdf}: no jointed leaf link on the {side} (y {'>' if sign > 0 else '<'} 0 "
                "at the zero pose) to be its foot: give --left-foot and --right-foot"
            )
        bodies[side] = min(candidates, key=lambda w: data.xpos[w][2])
    heights = [data.xpos[b][2] for b in bodies.values()]
    if heights[0] >= data.xpos[base][2] or heights[1] >= data.xpos[base][2]:
        raise ConfigError(
            f"{urdf}: the lowest jointed leaves are not below the base: "
            "give --left-foot and --right-foot"
        )
    return bodies


def _jointed_bodies(model: mujoco.MjModel) -> list[int]:
    """The bodies with a joint of their own (each heads one rigid group)."""
    return [b for b in range(1, model.nbody) if model.body_jntnum[b] > 0]


def _parent_weld(model: mujoco.MjModel, body: int) -> int:
    """The jointed body (or the world, 0) that the body's parent is welded to."""
    return int(model.body_weldid[model.body_parentid[body]])


def _chain_joints(model: mujoco.MjModel, body: int) -> list[int]:
    """The joints from the base (excluded) down to `body`, nearest the base first."""
    chain: list[int] = []
    b = body
    base = model.jnt_bodyid[0]
    while b not in (0, base):
        adr, n = model.body_jntadr[b], model.body_jntnum[b]
        chain[:0] = range(adr, adr + n)
        b = _parent_weld(model, b)
    return chain


def _torso(model: mujoco.MjModel, feet) -> tuple[int, list[int]]:
    """The torso body and its joints (module docstring); the base and none if the base has
    no jointed branch but the legs."""
    base = int(model.jnt_bodyid[0])
    on_legs = set()
    for foot in feet:
        b = int(foot)
        while b not in (0, base):
            on_legs.add(b)
            b = _parent_weld(model, b)
    welds = _jointed_bodies(model)
    mass = model.body_subtreemass
    current = base
    while True:
        kids = [w for w in welds if _parent_weld(model, w) == current and w not in on_legs]
        if not kids:
            break
        left = mass[current] - sum(
            mass[w] for w in welds if _parent_weld(model, w) == current and w in on_legs
        )
        heaviest = max(kids, key=lambda w: mass[w])
        if mass[heaviest] < TORSO_SHARE * left:
            break
        current = heaviest
    return current, _chain_joints(model, current) if current != base else []


def _knee_bent_seed(
    model: mujoco.MjModel, data: mujoco.MjData, chain: list[int], foot: int, base: int
) -> dict[str, float]:
    """Hip, knee and ankle pitch angles that bend the knee forward by about
    KNEE_SEED_RAD with the sole parallel to its zero pose; {} without three pitch joints."""
    rotation = data.xmat[base].reshape(3, 3)
    forward, lateral = rotation[:, 0], rotation[:, 1]
    pitch = [
        j
        for j in chain
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        and abs(data.xaxis[j] @ lateral) >= LATERAL_AXIS_COSINE
    ]
    if len(pitch) < 3:
        return {}
    hip, ankle = pitch[0], pitch[-1]
    knee = max(
        pitch[1:-1],
        key=lambda j: min(
            np.linalg.norm(data.xanchor[j] - data.xanchor[hip]),
            np.linalg.norm(data.xanchor[j] - data.xanchor[ankle]),
        ),
    )
    # The knee bends so that the foot moves back, the hip so that the knee moves forward.
    knee_motion = np.cross(data.xaxis[knee], data.xpos[foot] - data.xanchor[knee]) @ forward
    hip_motion = np.cross(data.xaxis[hip], data.xanchor[knee] - data.xanchor[hip]) @ forward
    knee_angle = _inside(model, knee, -np.sign(knee_motion) * KNEE_SEED_RAD)
    hip_angle = _inside(model, hip, np.sign(hip_motion) * 0.5 * abs(knee_angle))
    # The sole keeps its zero-pose attitude: the pitch rotations about y cancel.
    turn = (data.xaxis[hip] @ lateral) * hip_angle + (data.xaxis[knee] @ lateral) * knee_angle
    ankle_angle = _inside(model, ankle, -turn / (data.xaxis[ankle] @ lateral))
    return {
        model.joint(j).name: round(float(a), 4)
        for j, a in ((hip, hip_angle), (knee, knee_angle), (ankle, ankle_angle))
    }


def _inside(model: mujoco.MjModel, joint: int, angle: float) -> float:
    """`angle` clipped to RANGE_MARGIN_RAD inside the joint's range (if limited)."""
    if not model.jnt_limited[joint]:
        return float(angle)
    lower, upper = model.jnt_range[joint]
    return float(np.clip(angle, lower + RANGE_MARGIN_RAD, upper - RANGE_MARGIN_RAD))
