"""Everything the controller needs to know about one robot, from its robot.yaml.

No robot-specific name or number lives in controller code: a new robot is a new
MJCF (or URDF converted to MJCF) plus one of these files.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

from wbc.config.loading import load_yaml_model
from wbc.errors import ConfigError


class Frozen(BaseModel):
    """Base of every config object: immutable, unknown keys rejected, every float finite
    (NaN and infinities rejected at any depth)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class FootConfig(Frozen):
    """One foot: its body, the site at the sole centre and the sole's contact sites."""

    body: str
    sole_site: str
    contact_sites: Annotated[tuple[str, ...], Field(min_length=3)]


MAX_DAMPING = 1000.0
"""Largest joint damping d of eq. (10) [N m s/rad] (CB: 2 for the legs, 8 for the torso)."""

Damping = Annotated[float, Field(ge=0.0, le=MAX_DAMPING)]
"""A joint damping d of eq. (10), [0, MAX_DAMPING] [N m s/rad]."""


class JointGroup(Frozen):
    """Joints sharing one damping coefficient d of eq. (10) [N m s/rad]."""

    joints: Annotated[tuple[str, ...], Field(min_length=1)]
    damping: Damping


FloorCoordinate = Annotated[float, Field(ge=-2.0, le=2.0)]
"""A sole centre's x or y on the floor, world frame, [-2, 2] [m]."""

Yaw = Annotated[float, Field(ge=-180.0, le=180.0)]
"""A sole's heading about the vertical, [-180, 180] [deg]."""

FootPlacement = tuple[FloorCoordinate, FloorCoordinate, Yaw]
"""Sole centre x, y [m] and yaw [deg], world frame."""

CoMHeight = Annotated[float, Field(gt=0.0, le=2.0)]
"""A CoM height above the soles, (0, 2] [m] (CB: 0.85 m)."""


class StanceConfig(Frozen):
    """Initial double-support stance: where the soles are and how high the CoM is."""

    left_foot: FootPlacement
    right_foot: FootPlacement
    com_height: CoMHeight


class RobotSizesConfig(Frozen):
    """Robot-sized numbers of stepping and of the distribution; null derives one from the
    model (wbc/model/robot_numbers.py, docs/robots.md). A scenario may override each."""

    trunk_kp: Annotated[float, Field(ge=0.0, le=1e5)] | None = None
    """Single support: the trunk hold's stiffness [N m/rad]."""
    trunk_kd: Annotated[float, Field(ge=0.0, le=1e4)] | None = None
    """[N m s/rad]"""
    pelvis_kp: Annotated[float, Field(ge=0.0, le=1e5)] | None = None
    """Single support: the pelvis yaw hold's stiffness [N m/rad]."""
    pelvis_kd: Annotated[float, Field(ge=0.0, le=1e4)] | None = None
    """[N m s/rad]"""
    min_lateral_gap: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    """Least lateral distance between the sole centres [m]."""
    max_step_from_com: Annotated[float, Field(gt=0.0, le=2.0)] | None = None
    """Largest touchdown distance from the predicted CoM [m]."""
    max_reach: Annotated[float, Field(gt=0.0, le=2.0)] | None = None
    """Largest distance between the sole centres [m]."""
    f_min: Annotated[float, Field(ge=0.0, le=500.0)] | None = None
    """The QP's least normal force per supporting point [N]."""


class RobotConfig(Frozen):
    """A robot as the controller sees it (see wbc/robots/cb/robot.yaml)."""

    name: str
    model: Path
    base_body: str
    torso_body: str
    torso_joints: tuple[str, ...]
    feet: dict[str, FootConfig]
    joint_groups: dict[str, JointGroup]
    effort_limits: dict[str, Annotated[float, Field(gt=0.0, le=1e4)]]
    """Largest torque of each joint, (0, 1e4] [N m]."""
    nominal_stance: StanceConfig
    sizes: RobotSizesConfig = RobotSizesConfig()
    """Robot-sized numbers; what is left out is derived from the model."""
    stance_seed: dict[str, Annotated[float, Field(ge=-math.tau, le=math.tau)]] = Field(
        default_factory=dict
    )
    """Joint angles [rad] the stance inverse kinematics starts from (picks the branch),
    each within one turn, [-2 pi, 2 pi]."""
    held_joints: dict[str, Annotated[float, Field(ge=-math.tau, le=math.tau)]] = Field(
        default_factory=dict
    )
    """Joints a position servo of the plant holds (the MJCF's position actuator named as
    the joint), each at its angle [rad]: sensed, modelled at their measured angles, never
    commanded by the controller and fixed in the stance inverse kinematics."""

    @model_validator(mode="after")
    def _check_names(self) -> RobotConfig:
        if set(self.feet) != {"left", "right"}:
            raise ValueError(f"feet must name exactly 'left' and 'right', got {sorted(self.feet)}")
        grouped = [j for g in self.joint_groups.values() for j in g.joints]
        duplicated = sorted({j for j in grouped if grouped.count(j) > 1})
        if duplicated:
            raise ValueError(f"joints in more than one joint group: {duplicated}")
        missing = sorted(set(self.effort_limits) ^ set(grouped))
        if missing:
            raise ValueError(
                f"effort_limits and joint_groups must name the same joints; differing: {missing}"
            )
        stray = sorted(set(self.torso_joints) - set(grouped))
        if stray:
            raise ValueError(f"torso_joints not in any joint group: {stray}")
        unknown = sorted(set(self.stance_seed) - set(grouped))
        if unknown:
            raise ValueError(f"stance_seed names joints in no joint group: {unknown}")
        both = sorted(set(self.held_joints) & set(grouped))
        if both:
            raise ValueError(f"held_joints also in a joint group (held or driven): {both}")
        return self

    @property
    def actuated_joints(self) -> tuple[str, ...]:
        """Every actuated joint, in joint-group order."""
        return tuple(j for g in self.joint_groups.values() for j in g.joints)

    @property
    def sensed_joints(self) -> tuple[str, ...]:
        """Every joint the encoders read: the actuated ones, then the held ones."""
        return (*self.actuated_joints, *self.held_joints)

    def damping_of(self, joint: str) -> float:
        """Damping d of eq. (10) for one joint [N m s/rad]."""
        for group in self.joint_groups.values():
            if joint in group.joints:
                return group.damping
        raise ConfigError(f"joint {joint!r} is in no joint group")


BUILTIN_ROBOTS = {
    entry.name: Path(str(entry / "robot.yaml"))
    for entry in sorted(resources.files("wbc").joinpath("robots").iterdir(), key=str)
    if entry.joinpath("robot.yaml").is_file()
}
"""The shipped robots by name: each directory of wbc/robots/ with a robot.yaml."""


def resolve_robot_path(name_or_path: str, relative_to: Path | None = None) -> Path:
    """A built-in robot name (a directory of wbc/robots/, e.g. 'cb') or a path to a
    robot.yaml."""
    if name_or_path in BUILTIN_ROBOTS:
        return BUILTIN_ROBOTS[name_or_path]
    path = Path(name_or_path)
    if not path.is_absolute() and relative_to is not None:
        path = relative_to / path
    if not _is_file(path):
        raise ConfigError(
            f"robot: {name_or_path!r} is neither a built-in robot "
            f"({', '.join(sorted(BUILTIN_ROBOTS))}) nor an existing file"
        )
    return path


def load_robot(name_or_path: str, relative_to: Path | None = None) -> RobotConfig:
    """Load and validate a robot config; the model path becomes absolute."""
    path = resolve_robot_path(name_or_path, relative_to)
    config = load_yaml_model(path, RobotConfig)
    model = config.model if config.model.is_absolute() else path.parent / config.model
    if not _is_file(model):
        raise ConfigError(f"{path}: model: file not found: {model}")
    return config.model_copy(update={"model": model.resolve()})


def _is_file(path: Path) -> bool:
    """Whether `path` is an existing file; False, not an exception, for a name the system
    refuses (too long, a NUL inside)."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False
