"""The robot.yaml an import writes: the schema of wbc/config/robot.py, with a comment on
every value that was guessed, saying how, so that it can be checked and edited.

Written as text (a YAML library drops comments); `load_robot` validates it afterwards.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import NamedTuple

from wbc.urdf_import.soles import Sole
from wbc.urdf_import.structure import KNEE_SEED_RAD, Structure

LEG_DAMPING = 2.0
"""D of eq. (10) for the leg joints [N m s/rad]: the paper's value for CB (93 kg)."""

TORSO_DAMPING = 8.0
"""D of eq. (10) for the torso joints [N m s/rad]: the paper's value for CB."""

_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")


class Stance(NamedTuple):
    """A nominal stance: sole centres [x, y, yaw_deg] and CoM height [m]."""

    left_foot: tuple[float, float, float]
    right_foot: tuple[float, float, float]
    com_height: float


class FootSites(NamedTuple):
    """The sites an import added to one foot."""

    sole_site: str
    contact_sites: tuple[str, ...]


def robot_yaml_text(
    name: str,
    model_file: str,
    urdf: Path,
    structure: Structure,
    soles: dict[str, Sole],
    sites: dict[str, FootSites],
    effort_limits: dict[str, float],
    stance: Stance,
    locked: tuple[str, ...],
    held: dict[str, float],
) -> str:
    """The robot.yaml of an imported robot."""
    feet_how = (
        "guessed: the lowest jointed leaf link on each side (y > 0: left)"
        if structure.feet_guessed
        else "given (--left-foot, --right-foot)"
    )
    lines = [
        f"# Written by `wbc robot import` from {urdf.name}; check what is marked guessed",
        "# (docs/robots.md says how each guess is made and what to edit).",
        f"name: {_text(name)}",
        f"model: {_text(model_file)}",
        f"base_body: {_text(structure.base_body)}  # the URDF's root link: the floating base",
        f"torso_body: {_text(structure.torso_body)}  # guessed: the heaviest jointed branch "
        "above the base that is not a leg",
        f"torso_joints: {_list(structure.torso_joints, 14)}",
        f"feet:  # {feet_how}",
    ]
    for side in ("left", "right"):
        sole = soles[side]
        length, width = sole.size
        lines += [
            f"  {side}:",
            f"    body: {_text(structure.feet[side])}",
            f"    sole_site: {_text(sites[side].sole_site)}",
            f"    # contact points: the {sole.source}, {length:.3f} x {width:.3f} m",
            f"    contact_sites: {_list(sites[side].contact_sites, 19)}",
        ]
    groups = [
        ("legs", [j for side in ("left", "right") for j in structure.legs[side]], LEG_DAMPING),
        ("torso", list(structure.torso_joints), TORSO_DAMPING),
        ("other", list(structure.other_joints), LEG_DAMPING),
    ]
    lines.append("joint_groups:  # D of eq. (10) [N m s/rad]: the paper's values for CB, to tune")
    for group, joints, damping in groups:
        if joints:
            lines += [f"  {group}:", f"    joints: {_list(joints, 12)}", f"    damping: {damping}"]
    lines.append("effort_limits:  # [N m] the URDF's <limit effort>, the motors' ctrlrange")
    for _, joints, _ in groups:
        lines += [f"  {_text(j)}: {effort_limits[j]!r}" for j in joints]
    lines += [
        "nominal_stance:  # guessed: the soles as at the zero pose, the CoM as high as in the seed",
        f"  left_foot: {_numbers(stance.left_foot)}  # sole centre x, y [m], yaw [deg]",
        f"  right_foot: {_numbers(stance.right_foot)}",
        f"  com_height: {stance.com_height!r}  # [m] above the soles",
    ]
    if structure.seed:
        lines.append(
            f"stance_seed:  # guessed: knees bent {KNEE_SEED_RAD} rad forward, soles flat [rad]"
        )
        lines += [f"  {_text(j)}: {a!r}" for j, a in structure.seed.items()]
    if held:
        lines.append(
            "held_joints:  # [rad] held by the MJCF's position servos (--hold), zero clipped "
            "into range"
        )
        lines += [f"  {_text(j)}: {a!r}" for j, a in held.items()]
    if locked:
        lines.append("# Locked at zero (welded, in neither model): " + ", ".join(locked))
    return "\n".join(lines) + "\n"


_YAML_WORDS = frozenset({"y", "n", "yes", "no", "on", "off", "true", "false", "null"})
"""Plain words YAML 1.1 reads as booleans or null: a name spelt so is quoted."""

LINE_LENGTH = 96
"""A flow list longer than this goes on to further lines."""


def _text(value: str) -> str:
    """A YAML scalar for a name: plain when it can be, JSON-quoted otherwise."""
    if _PLAIN.fullmatch(value) and value.lower() not in _YAML_WORDS:
        return value
    return json.dumps(value)


def _list(values: tuple[str, ...] | list[str], column: int) -> str:
    """A YAML flow list of names whose `[` stands at `column`, wrapped at LINE_LENGTH, its
    further lines aligned under the first item."""
    lines, line = [], " " * column + "["
    for n, value in enumerate(values):
        item = _text(value) + ("," if n + 1 < len(values) else "")
        if len(line) + len(item) > LINE_LENGTH and not line.endswith("["):
            lines.append(line.rstrip())
            line = " " * (column + 1)
        line += item + " "
    return "\n".join([*lines, line.rstrip() + "]"])[column:]


def _numbers(values) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"
