"""What `wbc robot import` is asked to do, validated before any file is read."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

from pydantic import AfterValidator, Field, ValidationError, field_validator, model_validator

from wbc.config import limits
from wbc.config.robot import Frozen
from wbc.errors import ConfigError
from wbc.urdf_import.armature import parse_armature

SoleSide = Annotated[float, Field(gt=0.0, le=1.0)]
"""A sole's length or width, (0, 1] [m]."""

_OPTION_OF_FIELD = {
    "urdf": "URDF",
    "name": "--name",
    "out": "--out",
    "lock": "--lock",
    "hold": "--hold",
    "left_foot": "--left-foot",
    "right_foot": "--right-foot",
    "sole": "--sole",
    "meshes": "--meshes",
    "armature": "--armature",
}
"""The command-line spelling of each field, for the error messages."""


class ImportOptions(Frozen):
    """The command line of `wbc robot import`."""

    urdf: Path
    """The URDF file."""
    name: Annotated[str, AfterValidator(limits.check_name)]
    """The robot's name: `name` in robot.yaml and the MJCF file `<out>/<name>.xml`."""
    out: Path
    """The directory to write the MJCF and robot.yaml into (created if missing)."""
    lock: tuple[str, ...] = ()
    """Regular expressions (`re.search`): the joints any of them matches are welded at
    their zero angle (clipped into their range) and leave both models."""
    hold: tuple[str, ...] = ()
    """Regular expressions (`re.search`): the joints any of them matches (never a leg's)
    get a position servo holding them at their zero angle (clipped into their range), stay
    in both models and are sensed, not driven (wbc/urdf_import/servos.py)."""
    left_foot: str | None = None
    """The left foot's link; None: guessed from the kinematic structure."""
    right_foot: str | None = None
    sole: tuple[SoleSide, SoleSide] | None = None
    """Length (x) and width (y) of a rectangular sole [m]; None: the contact points come
    from the foot's own collision geometry."""
    meshes: bool = False
    """Keep each collision mesh as a visual geom beside the primitive fitted to it (the MJCF
    then names the mesh files by their absolute paths); False: no mesh in the MJCF."""
    armature: tuple[tuple[str, float], ...] = ()
    """(regular expression, rotor inertia [kg m^2]) pairs, given as `REGEX=VALUE`: each
    joint gets the armature of the first that matches its name (wbc/urdf_import/armature.py);
    the others none."""

    @field_validator("armature", mode="before")
    @classmethod
    def _armature_entries(cls, entries: object) -> object:
        if isinstance(entries, tuple) and all(isinstance(e, str) for e in entries):
            return parse_armature(entries)
        return entries

    @field_validator("lock", "hold")
    @classmethod
    def _regular_expressions(cls, patterns: tuple[str, ...]) -> tuple[str, ...]:
        for pattern in patterns:
            try:
                re.compile(pattern)
            except re.error as err:
                raise ValueError(f"{pattern!r} is not a regular expression: {err}") from None
        return patterns

    @model_validator(mode="after")
    def _both_feet_or_none(self) -> ImportOptions:
        if (self.left_foot is None) != (self.right_foot is None):
            raise ValueError("--left-foot and --right-foot go together: give both or neither")
        return self


def parse_import_options(**values: object) -> ImportOptions:
    """`ImportOptions(**values)`, a failure as one line naming the option.

    Raises:
        ConfigError: an option is malformed.
    """
    try:
        return ImportOptions(**values)
    except ValidationError as err:
        first = err.errors()[0]
        option = _OPTION_OF_FIELD.get(str(first["loc"][0]), "") if first["loc"] else ""
        message = first["msg"].removeprefix("Value error, ")
        raise ConfigError(f"{option}: {message}" if option else message) from None
