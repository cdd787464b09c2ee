"""The sweep file (YAML): a base scenario and what to vary; resolved into one scenario per
(variant, direction, impulse)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, ValidationError, field_validator, model_validator

from wbc.config import limits
from wbc.config.loading import deep_merge, format_validation_error, load_yaml_model
from wbc.config.robot import Frozen, load_robot
from wbc.config.scenario import (
    DistributionKind,
    PointCoordinate,
    PushConfig,
    ScenarioConfig,
    Span,
    Time,
    load_scenario,
)
from wbc.errors import ConfigError
from wbc.sweep.bisection import DIGITS, RESOLUTION_FLOOR, smallest_probe

Vector3 = tuple[PointCoordinate, PointCoordinate, PointCoordinate]
"""A push point, body frame, each coordinate in [-1, 1] [m]."""

MAX_IMPULSE_NS = 1e5
"""Largest impulse bound of a sweep [N s]."""

Angle = Annotated[float, Field(ge=-360.0, le=360.0)]
"""A push direction, [-360, 360] [deg]."""


class PushSpec(Frozen):
    """The push applied in every run; its horizontal direction and impulse are swept."""

    body: str | None = None
    """A body of the robot model (not the world); null: the robot's `torso_body`."""
    point: Vector3 = (0.0, 0.0, 0.0)
    """On that body, body frame [m]."""
    start: Time = 1.0
    """[s]"""
    vary: Literal["force", "duration"] = "force"
    """'force': the force magnitude varies at a fixed `duration`; 'duration': the duration
    varies at a fixed `force`. Either way the swept quantity is the impulse J [N s]."""
    duration: Span = 0.2
    """Push duration when vary = force [s]."""
    force: Annotated[float, Field(gt=0.0, le=limits.MAX_PUSH_FORCE_N)] | None = None
    """Force magnitude when vary = duration [N]."""

    @model_validator(mode="after")
    def _force_given(self) -> PushSpec:
        if self.vary == "duration" and self.force is None:
            raise ValueError("force is required when vary is 'duration'")
        return self


class ImpulseSpec(Frozen):
    """Bisection bounds and resolution of the impulse [N s]."""

    lower: float = Field(0.0, ge=0.0, le=MAX_IMPULSE_NS)
    """Lower bound; taken as recovered without a run when 0, else run first (after upper)."""
    upper: float = Field(gt=0.0, le=MAX_IMPULSE_NS)
    """Upper bound; run first. If it recovers, the envelope is censored at it."""
    resolution: float = Field(2.0, gt=0.0, le=MAX_IMPULSE_NS)
    """Bisection stops once first failing - largest recovered <= resolution; at least
    RESOLUTION_FLOOR, ten times the rounding of the probes, so that every midpoint is a
    new impulse."""
    monotonicity_checks: int = Field(default=0, ge=0, le=100)

    @field_validator("resolution")
    @classmethod
    def _above_the_rounding(cls, resolution: float) -> float:
        if resolution < RESOLUTION_FLOOR:
            raise ValueError(
                f"{resolution:g} N s is below the floor of {RESOLUTION_FLOOR:g} N s: probes "
                f"are rounded to {10.0**-DIGITS:g} N s, so a finer bisection would repeat them"
            )
        return resolution

    """After bisection, also run this many evenly spaced impulses below the largest
    recovered one; a failure there is reported as non-monotone evidence."""

    @model_validator(mode="after")
    def _ordered(self) -> ImpulseSpec:
        if not self.lower < self.upper:
            raise ValueError("lower must be below upper")
        return self


class VariantConfig(Frozen):
    """One curve of the envelope: changes to the base scenario."""

    name: str = Field(min_length=1, max_length=limits.MAX_NAME_LENGTH)
    stepping: bool | None = None
    """controller.stepping.enabled; null: as in the base scenario."""
    distribution: DistributionKind | None = None
    """controller.distribution; null: as in the base scenario."""
    body: str | None = None
    """Push body; null: the sweep's push.body."""
    point: Vector3 | None = None
    """Push point; null: the sweep's push.point."""
    overrides: dict[str, Any] = Field(default_factory=dict)
    """Nested mapping merged into the scenario (e.g. controller.balance gains, floor.friction),
    validated like a scenario file."""


class SweepConfig(Frozen):
    """A push-recovery envelope sweep."""

    name: Annotated[str | None, AfterValidator(limits.check_name)] = None
    """Default: the file's stem. A plain name: it names the output directory."""
    description: str = ""
    base: Path
    """Base scenario YAML, relative to the sweep file. Its own pushes are replaced."""
    duration: Span | None = None
    """Simulated time of each run [s]; null: the base scenario's."""
    directions: (
        Annotated[int, Field(ge=1, le=360)] | Annotated[tuple[Angle, ...], Field(max_length=360)]
    ) = 16
    """Number of evenly spaced horizontal directions from 0 deg, or a list of angles [deg];
    0 deg pushes towards +x (forward), 90 deg towards +y (left)."""
    push: PushSpec = PushSpec()
    impulse: ImpulseSpec
    criterion: Literal["recovered", "clean", "upright"] = "recovered"
    """What counts as recovered: 'recovered' is the run summary's `recovered` (complete,
    not fallen, CoM settled inside the support at the end); 'clean' its `clean` (recovered,
    and what a real robot survives: joints in range, torques within limits, feet that do
    not slide, posture restored; the base scenario's `clean` bounds); 'upright' only asks
    that the robot did not fall within the run (still moving at the end counts)."""
    variants: tuple[VariantConfig, ...] = Field(min_length=1, max_length=64)

    @model_validator(mode="after")
    def _check(self) -> SweepConfig:
        if isinstance(self.directions, tuple):
            if not self.directions:
                raise ValueError("directions must not be empty")
            if len(set(self.directions)) != len(self.directions):
                raise ValueError("directions must be distinct")
        names = [v.name for v in self.variants]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise ValueError(f"variant names must be unique, repeated: {duplicated}")
        return self

    def direction_angles(self) -> tuple[float, ...]:
        """Push directions [deg]."""
        if isinstance(self.directions, int):
            return tuple(round(360.0 * k / self.directions, 9) for k in range(self.directions))
        return tuple(float(a) for a in self.directions)


class Sweep:
    """A loaded sweep: the config, its base scenario and one scenario per variant."""

    def __init__(self, config: SweepConfig, path: Path) -> None:
        self.config = config
        self.path = path
        self.name = config.name or path.stem
        base_path = path.parent / config.base
        try:
            self.base = load_scenario(base_path)
        except ConfigError as err:
            raise ConfigError(f"base: {err}") from None
        self.scenario_dir = base_path.parent
        self._torso_of_robot: dict[str, str] = {}
        if config.duration is not None:
            data = self.base.model_dump(mode="json")
            self.base = self._validated({**data, "duration": config.duration, "pushes": []}, "")
        self.variants = {
            v.name: self._variant_scenario(n, v) for n, v in enumerate(config.variants)
        }
        for scenario in self.variants.values():
            self._check_pushes(scenario)

    def max_push_duration(self) -> float:
        push = self.config.push
        if push.vary == "force":
            return push.duration
        assert push.force is not None
        return round(self.config.impulse.upper, DIGITS) / push.force

    def _check_pushes(self, scenario: ScenarioConfig) -> None:
        """ConfigError unless every push the bisection can make acts within the run, on at
        least one control tick, with a force within the limit (the bounds' pushes are the
        extremes: the upper bound's is the strongest or the longest, the smallest probe's
        the shortest)."""
        push, impulse = self.config.push, self.config.impulse
        end = push.start + self.max_push_duration()
        if end > scenario.duration * (1.0 + 1e-9):
            raise ConfigError(
                f"{self.path}: push: ends at {end:g} s, after the run ({scenario.duration:g} s)"
            )
        period = scenario.control_period
        upper = round(impulse.upper, DIGITS)
        if push.vary == "force":
            if push.duration < period * (1.0 - 1e-9):
                raise ConfigError(
                    f"{self.path}: push.duration: {push.duration:g} s is shorter than "
                    f"control_period ({period:g} s)"
                )
            if upper / push.duration > limits.MAX_PUSH_FORCE_N:
                raise ConfigError(
                    f"{self.path}: impulse.upper: {upper:g} N s in push.duration "
                    f"{push.duration:g} s is a force of {upper / push.duration:g} N, above "
                    f"the limit of {limits.MAX_PUSH_FORCE_N:g} N"
                )
            return
        assert push.force is not None
        shortest = smallest_probe(
            impulse.lower, impulse.upper, impulse.resolution, impulse.monotonicity_checks
        )
        if shortest / push.force < period * (1.0 - 1e-9):
            raise ConfigError(
                f"{self.path}: push.force: at {push.force:g} N the smallest impulse the "
                f"bisection can probe ({shortest:g} N s) lasts {shortest / push.force:g} s, "
                f"shorter than control_period ({period:g} s); lower the force or raise "
                "impulse.resolution"
            )

    def _validated(self, data: dict, where: str) -> ScenarioConfig:
        """`data` validated as a scenario; ConfigError names the field under `where`."""
        try:
            return ScenarioConfig.model_validate(data)
        except ValidationError as err:
            message = format_validation_error(err, str(self.path))
            src, _, rest = message.partition(": ")
            raise ConfigError(f"{src}: {where}{rest}") from None

    def _variant_scenario(self, n: int, variant: VariantConfig) -> ScenarioConfig:
        scenario = self.base
        if variant.overrides:
            # The base's own pushes are replaced: they are not checked against an overridden
            # duration.
            data = {**scenario.model_dump(mode="json"), "pushes": []}
            data = deep_merge(data, variant.overrides)
            scenario = self._validated(data, f"variants.{n}.overrides.")
        controller = scenario.controller
        if variant.stepping is not None:
            stepping = controller.stepping.model_copy(update={"enabled": variant.stepping})
            controller = controller.model_copy(update={"stepping": stepping})
        if variant.distribution is not None:
            controller = controller.model_copy(update={"distribution": variant.distribution})
        return scenario.model_copy(
            update={"controller": controller, "pushes": (), "name": f"{self.name}-{variant.name}"}
        )

    def push_body(self, variant: str) -> tuple[str, Vector3]:
        """The body and point the variant's pushes act on (the robot's torso body unless
        the variant or the sweep names one).

        Raises:
            ConfigError: the body falls back to the torso, and the robot cannot be loaded.
        """
        v = next(v for v in self.config.variants if v.name == variant)
        body = v.body or self.config.push.body
        if body is None:
            robot = self.variants[variant].robot
            if robot not in self._torso_of_robot:
                config = load_robot(robot, relative_to=self.scenario_dir)
                self._torso_of_robot[robot] = config.torso_body
            body = self._torso_of_robot[robot]
        return (body, v.point or self.config.push.point)

    def scenario(self, variant: str, direction_deg: float, impulse: float) -> ScenarioConfig:
        """The fully resolved scenario of one run (impulse J [N s] along direction_deg)."""
        push = self.config.push
        body, point = self.push_body(variant)
        if push.vary == "force":
            duration = push.duration
            magnitude = impulse / duration
        else:
            assert push.force is not None
            magnitude = push.force
            duration = impulse / push.force
        angle = math.radians(direction_deg)
        force = (magnitude * math.cos(angle), magnitude * math.sin(angle), 0.0)
        pushes = ()
        if impulse > 0.0:
            pushes = (
                PushConfig(
                    body=body, point=point, force=force, start=push.start, duration=duration
                ),
            )
        return self.variants[variant].model_copy(update={"pushes": pushes})


def load_sweep(path: Path) -> Sweep:
    """Parse and validate a sweep file; ConfigError names the bad field."""
    return Sweep(load_yaml_model(path, SweepConfig), path)
