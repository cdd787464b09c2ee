"""A scenario: robot, stance, pushes, controller options, expected outcome (YAML)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, NonNegativeFloat, PositiveFloat, model_validator

from wbc.config.loading import load_yaml_model
from wbc.config.robot import Frozen, StanceConfig

Vector3 = tuple[float, float, float]


class DistributionKind(StrEnum):
    """How the desired GAF is split over the contact points."""

    CLOSED_FORM = "closed-form"  # eqs. (13)-(15)
    QP = "qp"


class CopLimit(StrEnum):
    """Where the desired CoP of eq. (19) is limited to."""

    REALISABLE = "realisable"
    """What the chosen distribution can realise without pulling on the floor: the
    closed-form-nonnegative region for the closed form, the support polygon for the QP."""
    SUPPORT_POLYGON = "support-polygon"
    """The paper's literal choice: the supporting convex hull."""
    CLOSED_FORM_NONNEGATIVE = "closed-form-nonnegative"
    """The CoPs for which eq. (14) gives a non-negative normal force at every point."""


class PushConfig(Frozen):
    """An external push: a force at a point of a body, for a while."""

    body: str
    point: Vector3 = (0.0, 0.0, 0.0)
    """On the body, body frame [m]."""
    force: Vector3
    """World frame [N]."""
    start: NonNegativeFloat
    """[s]"""
    duration: PositiveFloat
    """[s]"""


class BalanceConfig(Frozen):
    """Eq. (17) gains, as multiples of the total mass (the paper's "x 93")."""

    kp_per_mass: Vector3 = (100.0, 100.0, 50.0)
    """K_PC / M for x, y, z [1/s^2]."""
    kd_per_mass: Vector3 = (50.0, 50.0, 5.0)
    """K_DC / M for x, y, z [1/s]."""
    com_height: PositiveFloat | None = None
    """Desired CoM height [m]; default: the robot's nominal stance (0.85 m for CB)."""
    cop_limit: CopLimit = CopLimit.REALISABLE
    """Region the desired CoP is limited to (Section III-A)."""

    @model_validator(mode="after")
    def _positive(self) -> BalanceConfig:
        for name in ("kp_per_mass", "kd_per_mass"):
            if min(getattr(self, name)) <= 0.0:
                raise ValueError(f"{name} must be positive on every axis (K_PC, K_DC > 0)")
        return self


class AttitudeConfig(Frozen):
    """Superimposed upper-body attitude PD; the paper's gains are all 10."""

    kp: NonNegativeFloat = 10.0
    """[N m/rad]"""
    kd: NonNegativeFloat = 10.0
    """[N m s/rad]"""


class SteppingConfig(Frozen):
    """Stepping controller (III-B) and trigger (III-C); forces as fractions of the weight."""

    enabled: bool = False
    design_stride: PositiveFloat = 0.4
    """d-bar_xy: stride at which the swing foot touches down [m]."""
    apex: PositiveFloat = 0.06
    """Swing-foot height half-way [m]."""
    lift_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.03
    """Trigger when a foot's measured normal force falls below this x M g."""
    rearm_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.15
    """A foot re-arms once it carries more than this x M g (hysteresis)."""
    debounce_time: NonNegativeFloat = 0.01
    """The force must stay below the threshold this long [s]."""
    touchdown_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.05
    """Touchdown when the swing foot's measured normal force exceeds this x M g."""
    min_lateral_gap: PositiveFloat = 0.16
    """Least lateral distance between the sole centres, stance-foot frame [m]."""
    max_reach: PositiveFloat = 0.5
    """Largest distance between the sole centres [m]."""
    kp: PositiveFloat = 3000.0
    """Swing-foot position gain [N/m]."""
    kd: NonNegativeFloat = 100.0
    """[N s/m]"""
    kp_rot: PositiveFloat = 200.0
    """Swing-foot orientation gain [N m/rad]."""
    kd_rot: NonNegativeFloat = 10.0
    """[N m s/rad]"""
    min_swing_time: NonNegativeFloat = 0.1
    """[s]"""
    max_swing_time: PositiveFloat = 1.0
    """[s]"""
    descent_speed: PositiveFloat = 1.0
    """Speed at which the foot is pressed down once the stride is reached [m/s]."""
    placement: Literal["swc", "capture-point"] = "swc"
    """Foot placement: the paper's SWC (eq. 20) or the LIPM capture point (not in the paper)."""
    swing_time: PositiveFloat = 0.3
    """Planned swing duration of the capture-point law [s]."""

    @model_validator(mode="after")
    def _ordered(self) -> SteppingConfig:
        if not self.lift_fraction < self.rearm_fraction:
            raise ValueError("lift_fraction must be below rearm_fraction (hysteresis)")
        if not self.min_lateral_gap < self.max_reach:
            raise ValueError("min_lateral_gap must be below max_reach")
        if not self.min_swing_time < self.max_swing_time:
            raise ValueError("min_swing_time must be below max_swing_time")
        return self


class ControllerConfig(Frozen):
    """Controller options and gain overrides."""

    distribution: DistributionKind = DistributionKind.CLOSED_FORM
    balance: BalanceConfig = BalanceConfig()
    attitude: AttitudeConfig = AttitudeConfig()
    stepping: SteppingConfig = SteppingConfig()
    damping: dict[str, NonNegativeFloat] = Field(default_factory=dict)
    """Override D of eq. (10) per joint group of the robot config [N m s/rad]."""


class FloorConfig(Frozen):
    friction: PositiveFloat = 1.0
    """Coulomb coefficient mu, known to the controller too."""


class ExpectConfig(Frozen):
    """What the smoke test asserts about the outcome of this scenario."""

    recovered: bool
    steps: Annotated[int, Field(ge=0)] | None = None


class ScenarioConfig(Frozen):
    """One run."""

    name: str | None = None
    """Default: the file's stem."""
    description: str = ""
    robot: str = "cb"
    """A built-in robot name or a path to a robot.yaml (relative to the scenario)."""
    duration: PositiveFloat
    """Simulated time [s]."""
    control_period: PositiveFloat = 0.001
    """[s]"""
    physics_substeps: Annotated[int, Field(ge=1)] = 1
    """Physics steps per control period."""
    stance: StanceConfig | None = None
    """Initial double-support stance; default: the robot's nominal stance."""
    floor: FloorConfig = FloorConfig()
    pushes: tuple[PushConfig, ...] = ()
    controller: ControllerConfig = ControllerConfig()
    expect: ExpectConfig | None = None


def load_scenario(path: Path) -> ScenarioConfig:
    """Parse and validate a scenario file; the name defaults to the file's stem."""
    scenario = load_yaml_model(path, ScenarioConfig)
    if scenario.name is None:
        scenario = scenario.model_copy(update={"name": path.stem})
    return scenario
