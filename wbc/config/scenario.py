"""A scenario: robot, stance, pushes, controller options, expected outcome (YAML)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, ValidationError, model_validator

from wbc.config import limits
from wbc.config.loading import deep_merge, format_validation_error, read_yaml_mapping
from wbc.config.presets import PRESETS, Preset
from wbc.config.robot import CoMHeight, Damping, Frozen, StanceConfig
from wbc.errors import ConfigError

PushComponent = Annotated[float, Field(ge=-limits.MAX_PUSH_FORCE_N, le=limits.MAX_PUSH_FORCE_N)]
"""A push force component, [-1e5, 1e5] [N]."""

PointCoordinate = Annotated[float, Field(ge=-limits.MAX_PUSH_POINT_M, le=limits.MAX_PUSH_POINT_M)]
"""A push point coordinate, body frame, [-1, 1] [m]."""

Time = Annotated[float, Field(ge=0.0, le=limits.MAX_DURATION_S)]
"""An instant of a run, [0, 120] [s]."""

Span = Annotated[float, Field(gt=0.0, le=limits.MAX_DURATION_S)]
"""A length of time within a run, (0, 120] [s]."""

StiffnessPerMass = Annotated[float, Field(gt=0.0, le=1e4)]
"""K_PC / M of one axis, (0, 1e4] [1/s^2]."""

DampingPerMass = Annotated[float, Field(gt=0.0, le=1e3)]
"""K_DC / M of one axis, (0, 1e3] [1/s]."""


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
    """A body of the robot (not the world)."""
    point: tuple[PointCoordinate, PointCoordinate, PointCoordinate] = (0.0, 0.0, 0.0)
    """On the body, body frame [m]."""
    force: tuple[PushComponent, PushComponent, PushComponent]
    """World frame [N]."""
    start: Time
    """[s]; the push must end by the end of the run (ScenarioConfig)."""
    duration: Span
    """[s]; at least one control period (ScenarioConfig), so that it acts on a tick."""


class CentroidalScope(StrEnum):
    """Where the centroidal moment acts (`BalanceConfig.centroidal_scope`)."""

    FREE = "free"
    STEPPING = "stepping"
    ALWAYS = "always"


class BalanceConfig(Frozen):
    """Eq. (17) gains, as multiples of the total mass (the paper's "x 93")."""

    kp_per_mass: tuple[StiffnessPerMass, StiffnessPerMass, StiffnessPerMass] = (
        100.0,
        100.0,
        50.0,
    )
    """K_PC / M for x, y, z [1/s^2]."""
    kd_per_mass: tuple[DampingPerMass, DampingPerMass, DampingPerMass] = (50.0, 50.0, 5.0)
    """K_DC / M for x, y, z [1/s]."""
    com_height: CoMHeight | None = None
    """Desired CoM height [m]; default: the robot's nominal stance (0.85 m for CB)."""
    cop_limit: CopLimit = CopLimit.REALISABLE
    """Region the desired CoP is limited to (Section III-A)."""
    centroidal_moment: bool | None = None
    """The ground's moment about the CoM that takes a push's angular momentum out and turns
    the pelvis back upright, where `centroidal_scope` says (tasks/centroidal.py; not in the
    paper). null: on with the QP, off with the closed form
    (the paper's balance law, the GAF's line through the CoM)."""
    centroidal_scope: CentroidalScope | None = None
    """Where the centroidal moment acts (tasks/centroidal.py): 'free', where every foot
    supports and the CoP is inside its limit; 'stepping', also where a step is coming or
    under way (single support, and the CoP limit once the capture point has left the CoP
    region: balancing alone is as with 'free'); 'always', in every phase and at every CoP
    limit (balancing alone stops less). Beyond 'free' the horizontal GAF trades the CoM's
    deceleration for the angular momentum (docs/equations.md, "Centroidal moment").
    null: 'stepping' with the centroidal moment, 'free' (no moment) without it."""
    torso_strategy: bool = False
    """The torso strategy (tasks/torso_strategy.py; not in the paper): where every foot
    supports and the CoP is at its limit, the horizontal GAF it cannot carry is asked of the
    ground as a moment about the CoM, taken up by the torso's pitch joint within its range
    and effort limit. Needs the centroidal moment. Off by default: with stepping it stores
    momentum a step cannot give back (Fig. 4 falls), and it wants a faster posture
    objective to give the torso back upright in time (docs/sweep.md)."""
    centroidal_time_constant: Annotated[float, Field(ge=0.02, le=10.0)] | None = None
    """T of the centroidal moment [s]: both poles of the pelvis' tilt at -1/(2 T). null:
    1 / (2 omega), omega = sqrt(g / z_C) at the desired CoM height (0.147 s at 0.85 m):
    the tilt settles at the pendulum's own rate."""


class AttitudeConfig(Frozen):
    """Superimposed upper-body attitude PD; the paper's gains are all 10."""

    kp: float = Field(10.0, ge=0.0, le=1e4)
    """[N m/rad]"""
    kd: float = Field(10.0, ge=0.0, le=1e4)
    """[N m s/rad]"""


class PostureConfig(Frozen):
    """The posture objective: where every foot supports, a spring and damper on the
    attitudes of pelvis and torso turns both back upright and to the support's heading,
    the pelvis' through a couple on the supporting legs, in the null space of the balance
    task (docs/equations.md, "Posture")."""

    enabled: bool = True
    """Off: only the joint damping and the torso attitude PD act on pelvis and torso in
    double support, and a push leaves the pelvis tilted (24 deg after
    `side_push_hip_20Ns`)."""
    time_constant: float | None = Field(None, gt=0.0, le=10.0)
    """Every attitude mode of pelvis and torso decays at least as e^(-t / time_constant)
    [s] (tasks/posture.py); null: the linear inverted pendulum's sqrt(z_C / g)
    (`tasks.posture.lipm_time_constant`, 0.294 s at CB's 0.85 m), the rate at which the CoM
    diverges and a step recovers, so that the posture is back with the recovery."""


class SteppingConfig(Frozen):
    """Stepping controller (III-B) and trigger (III-C); forces as fractions of the weight."""

    enabled: bool = True
    """Stepping (III-B, III-C) on; it steps only when the capture point leaves the support."""
    design_stride: float = Field(0.4, gt=0.0, le=2.0)
    """SWC only: d-bar_xy, stride at which the swing foot touches down [m] (about half the
    0.82 m hip height, a normal walking stride)."""
    apex: float = Field(0.06, gt=0.0, le=0.5)
    """Swing-foot height half-way [m]: clears the 0.005 m corner spheres and floor
    unevenness with margin, low enough to land on time."""
    trigger: Literal["gated", "grf"] = "gated"
    """When a step begins. 'gated': when the LIPM capture point leaves the CoP region by
    more than `capture_tolerance`, the step gate releases the far foot from the
    distribution, and the step begins once its measured normal force has fallen below
    `lift_fraction` x M g (not in the paper). 'grf': the paper's trigger as written (III-C),
    a step begins whenever a foot's measured normal force falls below that threshold,
    wherever the capture point is; the distribution itself must unload the foot."""
    lift_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.03
    """Trigger when a foot's measured normal force falls below this x M g (27 N: the paper's
    "close to zero", above the contact solver's noise)."""
    rearm_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.15
    """A foot re-arms once it carries more than this x M g (hysteresis: 5 x the trigger
    level, so a lightly touching foot cannot chatter into a step, the paper's Fig. 12)."""
    debounce_time: float = Field(0.01, ge=0.0, le=1.0)
    """The force must stay below the threshold this long [s] (10 control ticks; the CoM
    moves < 1.5 cm in it even at 1.4 m/s)."""
    touchdown_fraction: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.05
    """Touchdown when the swing foot's measured normal force exceeds this x M g (46 N: a
    real contact, not the swing leg's own weight brushing the floor)."""
    min_lateral_gap: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    """Least lateral distance between the sole centres, stance-foot frame [m]; null: the
    robot's (robot.yaml `sizes`, else derived: wbc/model/robot_numbers.py). CB: 0.2 m; at
    0.16 m its 0.12 m thick thigh capsules (hips 0.18 m apart) touched in tandem stances."""
    max_reach: Annotated[float, Field(gt=0.0, le=2.0)] | None = None
    """Largest distance between the sole centres [m]; null: the robot's (CB: 0.8 m, two
    legs each reaching `max_step_from_com`)."""
    kp: float = Field(3000.0, gt=0.0, le=1e6)
    """Plain swing PD only (`swing_frequency: null`): position gain [N/m], ~27 rad/s on the
    ~4 kg effective mass of the foot."""
    kd: float = Field(100.0, ge=0.0, le=1e5)
    """[N s/m] (damping ratio ~0.45 on that mass)."""
    swing_frequency: Annotated[float, Field(gt=0.0, le=1e3)] | None = 30.0
    """Natural frequency of the inertia-shaped swing PD [rad/s]: period 0.21 s, fast enough to
    follow a 0.3 s swing; null: plain kp, kd gains."""
    swing_damping_ratio: float = Field(1.0, gt=0.0, le=10.0)
    """Damping ratio of the inertia-shaped swing PD (critical: no overshoot into the floor)."""
    swing_max_mass: float = Field(30.0, gt=0.0, le=1e3)
    """Cap on the swing foot's task-space inertia near a stretched leg [kg] (about twice the
    16 kg leg: the singular radial direction would otherwise ask for unbounded force)."""
    crouch: float = Field(0.1, ge=0.0, le=0.5)
    """CoM target lowered by this while recovering: the straight-leg reach from the hip,
    sqrt(0.72^2 - (z_C - 0.16)^2), grows from 0.21 m at z_C = 0.85 to 0.41 m at 0.75 [m]."""
    cross_kept_leg: bool = False
    """Whether a step may cross in front of or behind the leg that keeps the weight (by
    the `crossover` rule). Off: CB's thigh capsules collide in any crossing, so a step that
    would have to cross stays on its own side and, when that cannot capture, the other
    foot steps instead (a sideways push: the near foot steps out)."""
    crouch_rate: float = Field(0.5, gt=0.0, le=10.0)
    """Speed of the CoM target going down/up [m/s]: 0.1 m in 0.2 s, within one swing."""
    landing_time: Annotated[float, Field(ge=0.0, le=1.0)] | None = None
    """After a touchdown the landed foot's share of the load grows from 0 to 1 over this
    time [s]: the CoP region moves over to it, so the distribution does not press a foot
    that has touched with one corner flat onto the floor in one tick, and the other foot
    is released for a next step only once the landed one has been down for
    `debounce_time` (`SteppingController.settling`); 0: at once. null:
    0.05 s with the QP and the capture-point law; 0 with the closed form (eq. (15) has no
    bound to keep a foot's share, and with the region moved it pulls on the other foot)
    and with SWC (its new sole's CoP at the far edge is what takes the orbital energy out,
    from the touchdown on: with the ramp Figs. 4 and 6 fall)."""
    swing_ranges: bool | None = None
    """The inertia-shaped swing keeps every joint of its leg 2 deg inside its range: a joint
    moving towards an end no faster than it can brake to rest with half its effort, the
    others given the sole's rotation first, its position in what is left (a swing hip on
    its stop leaves the sole tilted at the touchdown). null: on where the centroidal moment
    acts in single support (`balance.centroidal_scope` 'stepping' or 'always'), off
    otherwise: the bounded swing reaches less far, and without the moment taking the
    push's angular momentum out in the swing the shorter steps fall (Figs. 4 and 6 with
    the closed form, docs/equations.md, "Joint ranges in the swing")."""
    footprint_hold: bool | None = None
    """Double support, no step needed (the capture point inside its CoP region): a
    supporting foot off its footprint (a point of it more than 3 mm above the floor under
    it: a stretched leg carried up by the pelvis, a sole rolled onto an edge) is set down,
    at rest across and flat, by the swing's task-space PD. Eq. (16) takes every supporting
    foot as flat on the floor; off it, the foot carries next to nothing, goes where the leg
    takes it and, loaded again, lands sliding (docs/equations.md, "Feet on their
    footprints"). null: on with the gated trigger, off with 'grf' (which steps the foot
    that lifts)."""
    touchdown_height: Annotated[float, Field(ge=0.0, le=0.1)] | None = None
    """From this height above the floor down [m] the swing foot goes down at rest across
    it: the swing PD holds the sole's horizontal velocity at zero in place of its position,
    so that a foot lagging its reference (the pelvis moving under it) meets the floor
    without sliding on; 0: off (docs/equations.md, "Feet on their footprints"). null: 0.01
    with the capture-point law and the gated trigger, 0 with SWC (whose target keeps moving
    down to the floor) or the 'grf' trigger."""
    settle_speed: float = Field(0.1, gt=0.0, le=10.0)
    """Recovery (crouch) ends in double support below this CoM speed [m/s] (capture point
    then within 0.03 m of the CoM)."""
    yaw_momentum_time: Annotated[float, Field(ge=0.0, le=1.0)] | None = None
    """Single support: the torso's yaw joints turn the upper body against the robot's yaw
    momentum k_z, a moment -k_z / T about the vertical in place of the trunk hold's yaw
    part and of the pelvis' yaw hold, braked before their ends, so that the swing leg's
    yaw momentum is not the stance foot's to resist [s]; 0: off (docs/equations.md, "Yaw
    momentum in the swing"). null: 0.02 s with the capture-point law, 0 with SWC (with it
    Fig. 6 falls)."""
    trunk_kp: Annotated[float, Field(ge=0.0, le=1e5)] | None = None
    """Single support: torso-joint PD to zero, torso and pelvis as one body [N m/rad]; 0
    disables; null: the robot's (CB: 2000, 0.1 rad of bend under the torso pitch joint's
    200 N m)."""
    trunk_kd: Annotated[float, Field(ge=0.0, le=1e4)] | None = None
    """[N m s/rad]; null: the robot's (CB: 150, damping ratio ~0.75 on the torso's ~5 kg m^2
    about its joint)."""
    pelvis_kp: Annotated[float, Field(ge=0.0, le=1e5)] | None = None
    """Single support: pelvis yaw PD through the stance leg [N m/rad]; 0 disables; null: the
    robot's (CB: 150, 0.3 rad of yaw -> 45 N m, what the sole's friction holds, mu F_z x
    0.05 m)."""
    pelvis_kd: Annotated[float, Field(ge=0.0, le=1e4)] | None = None
    """[N m s/rad]; null: the robot's (CB: 20, damping ratio ~0.8 on the trunk's yaw
    inertia)."""
    kp_rot: float = Field(200.0, gt=0.0, le=1e5)
    """Plain swing PD only: sole orientation gain [N m/rad] (0.05 rad -> 10 N m, a flat sole
    against the foot's ~0.01 kg m^2)."""
    kd_rot: float = Field(10.0, ge=0.0, le=1e4)
    """[N m s/rad]"""
    min_swing_time: float = Field(0.1, ge=0.0, le=10.0)
    """No touchdown is accepted earlier [s]: the lift-off transient of the contact force."""
    max_swing_time: float = Field(1.0, gt=0.0, le=10.0)
    """After this the foot is set down where it is [s] (3 x the planned swing)."""
    landing_depth: float = Field(0.0, ge=0.0, le=0.2)
    """The timed swing's height reference reaches this far below the floor at the planned
    touchdown [m]; 0: it reaches the floor at the planned touchdown, at rest, when the
    horizontal path ends, and `descent_speed` presses the foot down after it. A depth
    makes the foot meet the floor early, still moving: at 0.02 m and an apex of 0.06 m,
    at 0.82 of the swing, 0.8 m/s down and at 0.65 of the path's mean speed across."""
    descent_speed: Annotated[float, Field(gt=0.0, le=10.0)] | None = None
    """Speed at which the foot is pressed down once its swing is over [m/s]: after the
    capture-point law's planned swing, the speed its height curve meets the floor with,
    and that of a foot lagging it; after SWC's stride is reached, from height zero. null:
    0.3 m/s with the capture-point law (a sole landing at 0.3 m/s is stopped within the
    landing ramp at about a tenth of the weight), 1 m/s with SWC (whose touchdown is not
    timed: a slower press lets the CoM run on, and Figs. 4 and 6 fall)."""
    placement: Literal["swc", "capture-point"] = "capture-point"
    """Foot placement: the paper's SWC (eq. 20) or the LIPM capture point (not in the paper)."""
    swing_time: float = Field(0.25, gt=0.0, le=10.0)
    """Planned swing duration of the capture-point law [s], at whose end the foot touches
    down; every 0.1 s longer moves the capture point e^(0.34) = 1.4 x away."""
    landing_margin: float = Field(0.08, ge=0.0, le=0.5)
    """Capture-point law: sole centre this far beyond the predicted capture point, per axis
    along the motion [m] (about the sole's half length: the heel then lies behind it)."""
    max_step_from_com: Annotated[float, Field(gt=0.0, le=2.0)] | None = None
    """Largest touchdown distance from the predicted CoM [m]; null: the robot's (CB: 0.4 m,
    about the straight leg's reach from the hip at the crouched CoM height)."""
    capture_tolerance: float = Field(0.03, ge=0.0, le=0.5)
    """A step is needed once the capture point lies more than this outside the support
    polygon [m]: the CoP tracking error and the torso's share of the momentum."""
    crossover: bool = True
    """Let a foot cross in front of the stance foot (sideways pushes); else clamp it."""
    crossover_clearance: float = Field(0.2, gt=0.0, le=1.0)
    """Least distance ahead of the stance foot for a crossing foot's sole centre [m]: the
    0.15 m sole plus the shank capsules' 0.045 m radius."""
    crossover_lateral_delay: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.4
    """Fraction of the swing time before a crossing foot moves sideways (by then it is ~80 %
    of the way forward, past the stance foot's toe)."""

    @model_validator(mode="after")
    def _ordered(self) -> SteppingConfig:
        if not self.lift_fraction < self.rearm_fraction:
            raise ValueError("lift_fraction must be below rearm_fraction (hysteresis)")
        gap, reach = self.min_lateral_gap, self.max_reach
        if gap is not None and reach is not None and not gap < reach:
            raise ValueError("min_lateral_gap must be below max_reach")
        if not self.min_swing_time < self.max_swing_time:
            raise ValueError("min_swing_time must be below max_swing_time")
        return self


class QPConfig(Frozen):
    """The constrained-QP distribution (used when distribution is 'qp')."""

    solver: str = "daqp_direct"
    """'daqp_direct' (DAQP called directly: active-set, exact, bounded work per tick),
    'proxsuite' (dense object reused with warm start), or any solver qpsolvers knows
    ('daqp', 'quadprog', 'proxqp', 'osqp', ...). daqp is the default because proxsuite's
    worst tick was unbounded here (a 1.3 s solve in a 5 s push run; see docs/qp.md)."""
    mode: Literal["cost", "min_norm"] = "cost"
    """'cost': GAF and CoP tracked in the cost (always feasible); 'min_norm': the paper's
    minimum-norm criterion (eq. 14) with tracking as equalities (falls back when
    infeasible)."""
    f_min: Annotated[float, Field(ge=0.0, le=500.0)] | None = None
    """Least normal force per supporting point [N]; null: the robot's (robot.yaml `sizes`,
    else derived, wbc/model/robot_numbers.py). CB: 10 N: a supporting foot (4 points) keeps
    at least 40 N, above the trigger's lift threshold (`stepping.lift_fraction` x M g, 27 N
    for CB), so a foot the controller keeps in support is never left unloaded, where the
    rolling pelvis lifts it without a step (docs/sweep.md); a foot released for a step is
    out of the supporting set and unloads."""
    friction_faces: int = Field(4, ge=4, le=64)
    """Faces of the inner friction pyramid."""
    friction_share: Annotated[float, Field(gt=0.0, le=1.0)] = 0.7
    """The share of the floor's mu the QP plans with: its pyramid is inscribed in the cone
    of friction_share x mu (the audit keeps the floor's mu). eq. (16) has no leg dynamics,
    so a foot's realised force is off the planned one: where the plan used more than half
    of mu, the realised ratio |f_t| / f_z exceeded the planned by 0.22-0.28 (95th
    percentile, `side_push_back_20Ns.yaml` and Fig. 4 with the full mu), and a lightly
    loaded foot planned at the pyramid's face slid (7 mm, 0.22 m). 0.7 keeps that 95th
    percentile inside mu; it costs the envelope nothing measurable (docs/qp.md, "Why the QP
    is the default")."""
    cop_margin: float = Field(0.01, ge=0.0, le=0.1)
    """The total CoP stays this far inside the support polygon [m]."""
    sole_margin: float = Field(0.005, ge=0.0, le=0.05)
    """Each foot's CoP stays this far inside its sole [m]."""


class ControllerConfig(Frozen):
    """Controller options and gain overrides."""

    distribution: DistributionKind = DistributionKind.QP
    """The contact-force distribution: the constrained QP (docs/qp.md) or the paper's closed
    form, eqs. (13)-(15)."""
    qp: QPConfig = QPConfig()
    balance: BalanceConfig = BalanceConfig()
    attitude: AttitudeConfig = AttitudeConfig()
    posture: PostureConfig = PostureConfig()
    stepping: SteppingConfig = SteppingConfig()
    damping: dict[str, Damping] = Field(default_factory=dict)
    """Override D of eq. (10) per joint group of the robot config [N m s/rad]."""


class FloorConfig(Frozen):
    friction: float = Field(1.0, gt=0.0, le=2.0)
    """Coulomb coefficient mu, known to the controller too, (0, 2]."""
    impratio: float = Field(1.0, ge=1.0, le=100.0)
    """MuJoCo's `impratio`: the friction constraints' impedance over the normal one's. At 1
    (MuJoCo's default) friction is soft and, without `noslip_iterations`, a foot loaded
    well inside its cone creeps (a landed foot at |f_xy| / f_z = 0.4 of mu = 1: 5 cm/s);
    10 holds it (docs/plant.md, "Contact"). The plant only; the controller does not see it."""
    time_constant: float = Field(0.02, ge=0.002, le=0.5)
    """The floor contact's spring-damper time constant [s] (MuJoCo's solref[0]; 0.02 is
    MuJoCo's default, nearly rigid: CB sinks 0.6 mm). Larger is softer, a floor of springs
    and dampers like the paper's (0.1: CB sinks 10 mm). At least 0.002 s, twice MuJoCo's
    step at the default 1 ms control period and 1 substep: MuJoCo itself raises a time
    constant below two of its steps to that (its refsafe rule). The plant only."""
    damping_ratio: float = Field(1.0, gt=0.0, le=10.0)
    """The floor contact's damping ratio (MuJoCo's solref[1]; 1, critical, is MuJoCo's
    default). The plant only."""
    noslip_iterations: int = Field(10, ge=0, le=100)
    """MuJoCo's noslip solver: after the main solve, this many passes over the friction
    forces alone (the normal ones kept) remove what MuJoCo's soft friction lets slip
    inside the cone: 10 leave 0.05 mm of the 6 mm a balancing foot creeps in 2 s with
    none. 0 is MuJoCo's own default (docs/plant.md, "Contact"). The plant only."""


class StepRange(Frozen):
    """A number of steps between two bounds, both included; a plain integer n in YAML is the
    range [n, n]. A range is for a recovery whose count of steps moves with a rounding
    (several small steps, a LIPM "running stop"): the bits of another CPU's BLAS or compiled
    kernels, or a push 0.2 % harder, change it."""

    at_least: Annotated[int, Field(ge=0, le=1000)]
    at_most: Annotated[int, Field(ge=0, le=1000)]

    @model_validator(mode="before")
    @classmethod
    def _exactly(cls, value: object) -> object:
        if isinstance(value, int) and not isinstance(value, bool):
            return {"at_least": value, "at_most": value}
        return value

    @model_validator(mode="after")
    def _ordered(self) -> StepRange:
        if self.at_least > self.at_most:
            raise ValueError(f"at_least ({self.at_least}) exceeds at_most ({self.at_most})")
        return self

    def admits(self, steps: int) -> bool:
        return self.at_least <= steps <= self.at_most


class ExpectConfig(Frozen):
    """What the smoke test asserts about the outcome of this scenario."""

    recovered: bool
    steps: StepRange | None = None
    """None: not asserted."""


class CleanBounds(Frozen):
    """What the `clean` verdict asks of a recovery besides `recovered`: what a real robot
    would survive (wbc/runner/survival.py, docs/outputs.md)."""

    max_joint_excess_deg: float = Field(1.0, ge=0.0, le=180.0)
    """No joint past its range by more than this [deg]."""
    max_torque_ticks: int = Field(0, ge=0, le=10**9)
    """Ticks on which a commanded torque may exceed its effort limit."""
    max_foot_force_over_weight: float = Field(2.0, gt=0.0, le=1e3)
    """Peak measured normal force of one foot / the weight."""
    loaded_share: float = Field(0.1, gt=0.0, lt=1.0)
    """A foot is loaded while it carries more than this share of the weight."""
    max_loaded_slide_m: float = Field(0.01, ge=0.0, le=10.0)
    """Largest slide of a loaded foot [m]."""
    max_base_tilt_deg: float = Field(20.0, ge=0.0, le=180.0)
    """Largest tilt of the floating base from the vertical [deg]."""
    upright_deg: float = Field(3.0, gt=0.0, le=90.0)
    """The posture is back when base and torso are within this of the vertical [deg] ..."""
    com_height_tolerance_m: float = Field(0.01, gt=0.0, le=1.0)
    """... and the CoM within this of its height at the start [m] ..."""
    posture_within_s: float = Field(2.0, ge=0.0, le=limits.MAX_DURATION_S)
    """... at most this long after the last push's end or touchdown, to the end [s]."""


class ScenarioConfig(Frozen):
    """One run."""

    name: Annotated[str | None, AfterValidator(limits.check_name)] = None
    """Default: the file's stem. A plain name (`limits.name_problem`): it names the
    output directory runs/<name>."""
    description: str = ""
    preset: Preset | None = None
    """Values laid under the scenario's own (wbc/config/presets.py): 'paper', the paper's
    controller as written (docs/equations.md); the scenario's own values win."""
    robot: str = "cb"
    """A built-in robot name or a path to a robot.yaml (relative to the scenario)."""
    duration: Span
    """Simulated time [s]; with control_period and physics_substeps within the run-size
    limits (`limits.run_size_problem`)."""
    control_period: float = Field(
        0.001, ge=limits.MIN_CONTROL_PERIOD_S, le=limits.MAX_CONTROL_PERIOD_S
    )
    """[s]"""
    physics_substeps: int = Field(1, ge=1, le=limits.MAX_PHYSICS_SUBSTEPS)
    """Physics steps per control period."""
    stance: StanceConfig | None = None
    """Initial double-support stance; default: the robot's nominal stance."""
    floor: FloorConfig = FloorConfig()
    pushes: tuple[PushConfig, ...] = ()
    controller: ControllerConfig = ControllerConfig()
    clean: CleanBounds = CleanBounds()
    """The bounds of the `clean` verdict (the defaults: what a real robot survives)."""
    expect: ExpectConfig | None = None

    @model_validator(mode="before")
    @classmethod
    def _preset_under(cls, data: object) -> object:
        if isinstance(data, dict) and data.get("preset") in PRESETS:
            return deep_merge(PRESETS[data["preset"]], data)
        return data

    @model_validator(mode="after")
    def _within_limits(self) -> ScenarioConfig:
        problem = limits.run_size_problem(self.duration, self.control_period, self.physics_substeps)
        if problem:
            raise ValueError(problem)
        for n, push in enumerate(self.pushes):
            if push.duration < self.control_period * (1.0 - 1e-9):
                raise ValueError(
                    f"pushes.{n}.duration: {push.duration:g} s is shorter than "
                    f"control_period ({self.control_period:g} s): the push is applied at "
                    "control ticks and would act on none or for longer than written"
                )
            end = push.start + push.duration
            if end > self.duration * (1.0 + 1e-9):
                raise ValueError(
                    f"pushes.{n}: ends at {end:g} s (start + duration), after the end of "
                    f"the run (duration {self.duration:g} s)"
                )
        return self


def load_scenario(path: Path, preset: Preset | None = None) -> ScenarioConfig:
    """Parse and validate a scenario file; the name defaults to the file's stem.

    Args:
        preset: a preset laid over the file's values (`wbc run --preset`): its values win
            over the file's, which fill in the rest; the file's own `preset:` is replaced.

    Raises:
        ConfigError: the file or a field is bad, or the stem cannot name a run.
    """
    data = read_yaml_mapping(path)
    if preset is not None:
        data = {**deep_merge(data, PRESETS[preset]), "preset": str(preset)}
    try:
        scenario = ScenarioConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path))) from None
    if scenario.name is None:
        if problem := limits.name_problem(path.stem):
            raise ConfigError(f"{path}: name: the file's stem {problem}; set `name:`")
        scenario = scenario.model_copy(update={"name": path.stem})
    return scenario
