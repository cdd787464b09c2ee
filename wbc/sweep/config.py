"""The sweep file (YAML): a base scenario and what to vary; resolved into one scenario per
(variant, direction, impulse)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, NonNegativeFloat, PositiveFloat, ValidationError, model_validator

from wbc.config.loading import format_validation_error, load_yaml_model
from wbc.config.robot import Frozen
from wbc.config.scenario import DistributionKind, PushConfig, ScenarioConfig, load_scenario
from wbc.errors import ConfigError

Vector3 = tuple[float, float, float]


class PushSpec(Frozen):
    """The push applied in every run; its horizontal direction and impulse are swept."""

    body: str = "torso"
    """A body of the robot model."""
    point: Vector3 = (0.0, 0.0, 0.0)
    """On that body, body frame [m]."""
    start: NonNegativeFloat = 1.0
    """[s]"""
    vary: Literal["force", "duration"] = "force"
    """'force': the force magnitude varies at a fixed `duration`; 'duration': the duration
    varies at a fixed `force`. Either way the swept quantity is the impulse J [N s]."""
    duration: PositiveFloat = 0.2
    """Push duration when vary = force [s]."""
    force: PositiveFloat | None = None
    """Force magnitude when vary = duration [N]."""

    @model_validator(mode="after")
    def _force_given(self) -> PushSpec:
        if self.vary == "duration" and self.force is None:
            raise ValueError("force is required when vary is 'duration'")
        return self


class ImpulseSpec(Frozen):
    """Bisection bounds and resolution of the impulse [N s]."""

    lower: NonNegativeFloat = 0.0
    """Lower bound; taken as recovered without a run when 0, else run first (after upper)."""
    upper: PositiveFloat
    """Upper bound; run first. If it recovers, the envelope is censored at it."""
    resolution: PositiveFloat = 2.0
    """Bisection stops once first failing - largest recovered <= resolution."""
    monotonicity_checks: int = Field(default=0, ge=0)
    """After bisection, also run this many evenly spaced impulses below the largest
    recovered one; a failure there is reported as non-monotone evidence."""

    @model_validator(mode="after")
    def _ordered(self) -> ImpulseSpec:
        if not self.lower < self.upper:
            raise ValueError("lower must be below upper")
        return self


class VariantConfig(Frozen):
    """One curve of the envelope: changes to the base scenario."""

    name: str = Field(min_length=1)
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

    name: str | None = None
    """Default: the file's stem."""
    description: str = ""
    base: Path
    """Base scenario YAML, relative to the sweep file. Its own pushes are replaced."""
    duration: PositiveFloat | None = None
    """Simulated time of each run [s]; null: the base scenario's."""
    directions: int | tuple[float, ...] = 16
    """Number of evenly spaced horizontal directions from 0 deg, or a list of angles [deg];
    0 deg pushes towards +x (forward), 90 deg towards +y (left)."""
    push: PushSpec = PushSpec()
    impulse: ImpulseSpec
    criterion: Literal["recovered", "upright"] = "recovered"
    """What counts as recovered: 'recovered' is the run summary's `recovered` (complete,
    not fallen, CoM settled inside the support at the end); 'upright' only asks that the
    robot did not fall within the run (still moving at the end counts)."""
    variants: tuple[VariantConfig, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _check(self) -> SweepConfig:
        if isinstance(self.directions, int) and self.directions < 1:
            raise ValueError("directions must be at least 1")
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


def deep_merge(base: dict, update: dict) -> dict:
    """`base` with `update` merged in, mappings recursively."""
    out = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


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
        if config.duration is not None:
            self.base = self.base.model_copy(update={"duration": config.duration})
        end = config.push.start + self.max_push_duration()
        if end > self.base.duration:
            raise ConfigError(
                f"{path}: push: ends at {end:g} s, after the run ({self.base.duration:g} s)"
            )
        self.variants = {
            v.name: self._variant_scenario(n, v) for n, v in enumerate(config.variants)
        }

    def max_push_duration(self) -> float:
        push = self.config.push
        if push.vary == "force":
            return push.duration
        assert push.force is not None
        return self.config.impulse.upper / push.force

    def _variant_scenario(self, n: int, variant: VariantConfig) -> ScenarioConfig:
        scenario = self.base
        if variant.overrides:
            data = deep_merge(scenario.model_dump(mode="json"), variant.overrides)
            try:
                scenario = ScenarioConfig.model_validate(data)
            except ValidationError as err:
                message = format_validation_error(err, str(self.path))
                src, _, rest = message.partition(": ")
                raise ConfigError(f"{src}: variants.{n}.overrides.{rest}") from None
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
        v = next(v for v in self.config.variants if v.name == variant)
        return (v.body or self.config.push.body, v.point or self.config.push.point)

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
