"""Run one scenario closed loop: plant <-> controller at the control period, log, summarise.

This is the top layer: it is the only place (with the CLI) that imports `tasks`.
"""

from __future__ import annotations

import gc
import itertools
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
from tqdm import tqdm

from tasks.attitude import AttitudeGains
from tasks.balance import GRAVITY, BalanceGains
from tasks.centroidal import (
    CentroidalGains,
    centroidal_gains,
    centroidal_inertia,
    pendulum_time_constant,
)
from tasks.controller import ControllerSettings, Distribution, DisturbanceRejectionController
from tasks.posture import PostureSettings, lipm_time_constant
from tasks.stepping import Placement, Step, SteppingSettings, SwingGains
from tasks.swing import CrossoverRule, FootGuard
from tasks.torso_strategy import torso_strategy
from tasks.trigger import TriggerSettings
from tasks.warm_up import warm_up
from wbc.config.robot import RobotConfig, load_robot
from wbc.config.scenario import (
    CentroidalScope,
    CopLimit,
    DistributionKind,
    PostureConfig,
    QPConfig,
    ScenarioConfig,
    SteppingConfig,
)
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.distribution.types import DistributionStatus
from wbc.errors import ConfigError, DivergenceError
from wbc.model.agreement import controller_frames, require_agreement, require_same_structure
from wbc.model.robot_check import DAMPING_STEP_LIMIT, damping_step
from wbc.model.robot_model import RobotModel, load_pinocchio_model
from wbc.model.robot_numbers import RobotSizes, derived_sizes
from wbc.model.stance import solve_stance, to_mujoco_qpos
from wbc.plant.mujoco_plant import FootContact, MujocoPlant, Push
from wbc.runner.audit import audit_log
from wbc.runner.faults import PhysicsWatch
from wbc.runner.interrupts import caused_by_interrupt
from wbc.runner.log import RunLog, record_tick
from wbc.runner.outputs import write_run_set
from wbc.runner.summary import (
    FAILED,
    INTERRUPTED,
    RECOVERED_SPEED_MPS,
    RunSummary,
    com_inside_support,
    horizontal_speed,
    max_foot_slip,
)
from wbc.runner.survival import Survival, assess, body_tilts_deg, hardware_of, motion_of

NO_TARGET = np.full(3, np.nan)
"""The swing target logged while no foot swings."""

FALL_BASE_HEIGHT_FRACTION = 0.65
"""Below this share of its initial height the base has fallen (CB: 0.65 x 0.769 m =
0.50 m, the pelvis origin at hip-joint height, knees deeply bent)."""

FALLBACK_STATUSES = (DistributionStatus.FALLBACK_LAST_GOOD, DistributionStatus.FALLBACK_PROJECTED)


@dataclass
class RunResult:
    summary: RunSummary
    log: RunLog
    out_dir: Path | None
    failure: Exception | None = None
    """The exception of the code that stopped the run (its summary's `error` begins with
    `FAILED`), for the caller to raise once what was computed is written."""


def make_distribution(kind: DistributionKind, config: QPConfig, sizes: RobotSizes) -> Distribution:
    """The closed form (eq. 15) or the QP configured by `config` (its f_min, if null, the
    robot's `sizes`)."""
    if kind is DistributionKind.CLOSED_FORM:
        return ClosedFormDistribution()
    from wbc.distribution.qp import QPDistribution, available_solvers
    from wbc.distribution.settings import ContactConstraints, QPSettings, TrackingMode

    if config.solver not in available_solvers():
        raise ConfigError(
            f"controller.qp.solver: {config.solver!r} is not available; "
            f"choose one of {', '.join(available_solvers())}"
        )
    constraints = ContactConstraints(
        f_min=sizes.f_min if config.f_min is None else config.f_min,
        n_faces=config.friction_faces,
        friction_share=config.friction_share,
        cop_margin=config.cop_margin,
        sole_margin=config.sole_margin,
    )
    settings = QPSettings(
        solver=config.solver, mode=TrackingMode(config.mode), constraints=constraints
    )
    return QPDistribution(settings)


def resolve_cop_limit(limit: CopLimit, kind: DistributionKind) -> CopLimit:
    """The concrete CoP region for a distribution (see CopLimit.REALISABLE)."""
    if limit is not CopLimit.REALISABLE:
        return limit
    if kind is DistributionKind.CLOSED_FORM:
        return CopLimit.CLOSED_FORM_NONNEGATIVE
    return CopLimit.SUPPORT_POLYGON


def controller_settings(
    scenario: ScenarioConfig, robot_config: RobotConfig, robot: RobotModel, kind: DistributionKind
) -> ControllerSettings:
    ctrl = scenario.controller
    unknown = sorted(set(ctrl.damping) - set(robot_config.joint_groups))
    if unknown:
        raise ConfigError(
            f"controller.damping: unknown joint group(s) {unknown}; "
            f"groups of {robot_config.name}: {sorted(robot_config.joint_groups)}"
        )
    damping_of_group = {
        name: ctrl.damping.get(name, group.damping)
        for name, group in robot_config.joint_groups.items()
    }
    damping = np.array(
        [
            damping_of_group[g]
            for g, group in robot_config.joint_groups.items()
            for _ in group.joints
        ]
    )
    stance = scenario.stance or robot_config.nominal_stance
    com_height = ctrl.balance.com_height or stance.com_height
    gains = BalanceGains.per_unit_mass(
        np.array(ctrl.balance.kp_per_mass), np.array(ctrl.balance.kd_per_mass), robot.total_mass
    )
    centroidal = None
    on = ctrl.balance.centroidal_moment
    scope = ctrl.balance.centroidal_scope
    if on or (on is None and kind is DistributionKind.QP):
        time_constant = ctrl.balance.centroidal_time_constant or pendulum_time_constant(com_height)
        inertia = centroidal_inertia(robot, solve_stance(robot, stance))
        centroidal = centroidal_gains(inertia, time_constant, scope or CentroidalScope.STEPPING)
    elif scope not in (None, CentroidalScope.FREE):
        raise ConfigError(
            f"controller.balance.centroidal_scope: {scope.value!r} needs "
            "the centroidal moment "
            "(controller.balance.centroidal_moment, on by default with the QP)"
        )
    strategy = None
    if ctrl.balance.torso_strategy:
        if centroidal is None:
            raise ConfigError(
                "controller.balance.torso_strategy needs the centroidal moment "
                "(controller.balance.centroidal_moment, on by default with the QP)"
            )
        strategy = torso_strategy(robot, solve_stance(robot, stance))
    return ControllerSettings(
        gains=gains,
        com_height=com_height,
        attitude=AttitudeGains(kp=ctrl.attitude.kp, kd=ctrl.attitude.kd),
        mu=scenario.floor.friction,
        damping=damping,
        cop_limit=resolve_cop_limit(ctrl.balance.cop_limit, kind),
        cop_margin=ctrl.qp.cop_margin if kind is DistributionKind.QP else 0.0,
        posture=posture_settings(ctrl.posture, com_height),
        centroidal=centroidal,
        torso_strategy=strategy,
    )


def posture_settings(config: PostureConfig, com_height: float) -> PostureSettings | None:
    """The posture objective's settings; its time constant by default the pendulum's."""
    if not config.enabled:
        return None
    time_constant = config.time_constant
    if time_constant is None:
        time_constant = lipm_time_constant(com_height)
    return PostureSettings(time_constant=time_constant)


def robot_sizes(
    robot_config: RobotConfig, robot: RobotModel, scenario: ScenarioConfig
) -> RobotSizes:
    """The robot-sized numbers: robot.yaml's `sizes`, the rest derived from the model at
    the nominal stance (wbc/model/robot_numbers.py)."""
    stated = robot_config.sizes.model_dump()
    if None not in stated.values():  # CB's: nothing to derive
        return RobotSizes(**stated)
    stepping = scenario.controller.stepping
    q = solve_stance(robot, robot_config.nominal_stance)
    derived = derived_sizes(robot, q, stepping.crouch, stepping.lift_fraction)
    return RobotSizes(
        *(v if stated[k] is None else stated[k] for k, v in derived._asdict().items())
    )


def stepping_settings(
    config: SteppingConfig,
    weight: float,
    sizes: RobotSizes,
    centroidal: CentroidalGains | None = None,
    kind: DistributionKind = DistributionKind.QP,
) -> SteppingSettings | None:
    """Stepping numbers from the scenario, the robot-sized ones it leaves null from `sizes`,
    `swing_ranges` when null from where the `centroidal` moment acts, `landing_time`,
    `yaw_momentum_time` and `descent_speed` when null from the placement and the
    distribution `kind` (`SteppingConfig`); None when stepping is disabled."""
    if not config.enabled:
        return None
    size = {
        k: v if getattr(config, k) is None else getattr(config, k)
        for k, v in sizes._asdict().items()
        if hasattr(config, k)
    }
    placement = Placement(config.placement)
    swc = placement is Placement.SWC
    if not size["min_lateral_gap"] < size["max_reach"]:
        raise ConfigError(
            f"controller.stepping.min_lateral_gap ({size['min_lateral_gap']}) must be below "
            f"max_reach ({size['max_reach']})"
        )
    return SteppingSettings(
        trigger=TriggerSettings(
            lift_force=config.lift_fraction * weight,
            rearm_force=config.rearm_fraction * weight,
            debounce_time=config.debounce_time,
        ),
        design_stride=config.design_stride,
        apex=config.apex,
        guard=FootGuard(min_lateral_gap=size["min_lateral_gap"], max_reach=size["max_reach"]),
        gains=SwingGains(
            kp=config.kp,
            kd=config.kd,
            kp_rot=config.kp_rot,
            kd_rot=config.kd_rot,
            frequency=config.swing_frequency,
            damping_ratio=config.swing_damping_ratio,
            max_mass=config.swing_max_mass,
        ),
        touchdown_force=config.touchdown_fraction * weight,
        min_swing_time=config.min_swing_time,
        max_swing_time=config.max_swing_time,
        descent_speed=config.descent_speed
        if config.descent_speed is not None
        else (1.0 if swc else 0.3),
        landing_depth=config.landing_depth,
        placement=placement,
        swing_time=config.swing_time,
        landing_margin=config.landing_margin,
        max_step_from_com=size["max_step_from_com"],
        capture_tolerance=config.capture_tolerance,
        crossover=CrossoverRule(
            clearance=config.crossover_clearance,
            lateral_delay=config.crossover_lateral_delay,
        )
        if config.crossover
        else None,
        crouch=config.crouch,
        crouch_rate=config.crouch_rate,
        cross_kept_leg=config.cross_kept_leg,
        settle_speed=config.settle_speed,
        footprint_hold=config.footprint_hold
        if config.footprint_hold is not None
        else config.trigger == "gated",
        touchdown_height=config.touchdown_height
        if config.touchdown_height is not None
        else (0.01 if not swc and config.trigger == "gated" else 0.0),
        landing_time=config.landing_time
        if config.landing_time is not None
        else (0.05 if kind is DistributionKind.QP and not swc else 0.0),
        yaw_momentum_time=config.yaw_momentum_time
        if config.yaw_momentum_time is not None
        else (0.0 if swc else 0.02),
        swing_ranges=config.swing_ranges
        if config.swing_ranges is not None
        else centroidal is not None and centroidal.scope is not CentroidalScope.FREE,
        gated=config.trigger == "gated",
        trunk=AttitudeGains(kp=size["trunk_kp"], kd=size["trunk_kd"])
        if size["trunk_kp"] > 0.0
        else None,
        pelvis=AttitudeGains(kp=size["pelvis_kp"], kd=size["pelvis_kd"])
        if size["pelvis_kp"] > 0.0
        else None,
    )


def normal_forces(contact: FootContact, robot: RobotModel) -> dict[str, float]:
    """The measured vertical GRF of each foot [N], as the trigger and touchdown read it."""
    return dict(zip(robot.foot_names, contact.grf[:, 2].tolist(), strict=True))


class Setup(NamedTuple):
    """Everything a run is made of, before its first tick."""

    robot_config: RobotConfig
    robot: RobotModel
    controller: DisturbanceRejectionController
    plant: MujocoPlant
    q0: np.ndarray
    sizes: RobotSizes


def warm_up_setup(setup: Setup, scenario: ScenarioConfig, kind: DistributionKind) -> int:
    """`tasks.warm_up.warm_up` of the setup's controller on its plant as it stands (before
    the first tick), the twin with a distribution of the scenario's; its ticks."""
    contact, _ = setup.plant.contacts()
    return warm_up(
        setup.controller,
        setup.plant.read_sensors(),
        normal_forces(contact, setup.robot),
        make_distribution(kind, scenario.controller.qp, setup.sizes),
    )


def make_setup(scenario: ScenarioConfig, scenario_dir: Path, kind: DistributionKind) -> Setup:
    """Robot, controller and plant of a scenario, the plant reset to the initial stance."""
    robot_config = load_robot(scenario.robot, relative_to=scenario_dir)
    pin_model = load_pinocchio_model(robot_config.model)
    plant = MujocoPlant(
        robot_config.model,
        robot_config.actuated_joints,
        tuple(f.body for f in robot_config.feet.values()),
        friction=scenario.floor.friction,
        timestep=scenario.control_period / scenario.physics_substeps,
        held=dict(robot_config.held_joints),
        impratio=scenario.floor.impratio,
        noslip_iterations=scenario.floor.noslip_iterations,
        solref=(scenario.floor.time_constant, scenario.floor.damping_ratio),
    )
    # Before any name is looked up: a part of the tree pinocchio dropped is named as such.
    require_same_structure(robot_config.model, plant.model, pin_model)
    robot = RobotModel(robot_config, pin_model)
    settings = controller_settings(scenario, robot_config, robot, kind)
    weight = robot.total_mass * GRAVITY
    sizes = robot_sizes(robot_config, robot, scenario)
    controller = DisturbanceRejectionController(
        robot,
        make_distribution(kind, scenario.controller.qp, sizes),
        settings,
        stepping_settings(scenario.controller.stepping, weight, sizes, settings.centroidal, kind),
    )
    stance = scenario.stance or robot_config.nominal_stance
    q0 = solve_stance(robot, stance)
    # The two readings agree where the run starts (about 1 ms; `wbc robot check` compares
    # them at more configurations).
    require_agreement(
        robot_config.model,
        plant.model,
        pin_model,
        [to_mujoco_qpos(q0)],
        controller_frames(robot_config),
    )
    pushes = []
    for n, p in enumerate(scenario.pushes):
        if not plant.has_body(p.body):
            raise ConfigError(
                f"pushes[{n}].body: {p.body!r} is not a body of {robot_config.name}; "
                f"bodies: {', '.join(plant.body_names())}"
            )
        pushes.append(Push(p.body, np.array(p.point), np.array(p.force), p.start, p.duration))
    plant.set_pushes(pushes)
    plant.reset(to_mujoco_qpos(q0))
    return Setup(robot_config, robot, controller, plant, q0, sizes)


def run_scenario(
    scenario: ScenarioConfig,
    scenario_dir: Path,
    out_dir: Path | None,
    distribution: DistributionKind | None = None,
    progress: bool = False,
    video: bool = False,
) -> RunResult:
    """Simulate `scenario`; write summary.json, log.npz, timing.npz (and plot.png) to out_dir.

    A fall, a non-finite state or an exception of the code (`RunResult.failure`) ends the
    run early; what was computed is kept.
    """
    kind = distribution or scenario.controller.distribution
    setup = make_setup(scenario, scenario_dir, kind)
    robot_config, robot, controller, plant = (
        setup.robot_config,
        setup.robot,
        setup.controller,
        setup.plant,
    )
    dt = scenario.control_period

    n_ticks = math.ceil(round(scenario.duration / dt, 9))
    log = RunLog(
        n_ticks, len(robot.actuated_joints), len(robot.point_foot), plant.model.nq, plant.model.nv
    )
    error: str | None = None
    failure: Exception | None = None
    fallen = False
    leg_collision_ticks = 0
    leg_collision_pairs: set[tuple[str, str]] = set()
    # Every compiled kernel a tick can reach is loaded now, by a twin of the controller,
    # not in the tick that first needs it (tasks/warm_up.py).
    if progress:
        print(
            "warming up the controller (the first run after an install compiles its kernels)",
            file=sys.stderr,
        )
    joint, share = damping_step(robot, setup.q0, dt, controller.settings.damping)
    if share > DAMPING_STEP_LIMIT:
        print(
            f"warning: {joint}'s damping (eq. 10) removes {share:.2f} of its speed per tick "
            "(above 1 it overshoots, above 2 it grows): give its motor's armature or lower "
            "its group's damping (`wbc robot check` prints it; docs/robots.md)",
            file=sys.stderr,
        )
    warm_up_setup(setup, scenario, kind)
    # What exists now lives through the run: out of the collector's sight (until the
    # loop ends), so that a collection in the loop scans only what the ticks make (a
    # collection of the middle generation over everything costs a millisecond or more).
    gc.freeze()
    # The log's row writer holds the plant's arrays it logs: MjData's qpos and qvel, which
    # never move, and the buffers sample() rewrites every tick.
    sampled, sampled_contact, _ = plant.sample()
    bound = log.bind_plant(
        plant.data.qpos,
        plant.data.qvel,
        sampled_contact.grf,
        sampled_contact.cop,
        sampled.base_position,
    )
    watch = PhysicsWatch(plant)  # MuJoCo's warnings and the clock, after every step
    fall_height = FALL_BASE_HEIGHT_FRACTION * float(setup.q0[2])
    wall_start = time.perf_counter()
    ticks = tqdm(range(n_ticks), unit="tick", mininterval=0.5) if progress else range(n_ticks)
    try:
        for i in ticks:
            reading, contact, legs_touching = plant.sample()  # the plant's buffers
            t = reading.time
            if legs_touching:
                leg_collision_ticks += 1
                leg_collision_pairs.update(legs_touching)
            normal = normal_forces(contact, robot)
            tick_start = time.perf_counter_ns()
            out = controller.step(reading, normal)
            tick_ns = time.perf_counter_ns() - tick_start
            plant.apply(out.tau, t)

            distribution, balance = out.distribution, out.balance
            if out.supporting == robot.foot_names:  # every foot, in order
                forces_des = distribution.forces
            else:  # a foot out of support carries no desired force: NaN
                forces_des = np.full((len(robot.point_foot), 3), np.nan)
                forces_des[robot.support_rows(out.supporting).points] = distribution.forces
            log.check_row(
                record_tick(
                    bound,
                    i,
                    t,
                    out.com_world,
                    out.com_vel,
                    out.com_des_world,
                    balance.cop_des,
                    balance.cop_unlimited,
                    balance.gaf_des,
                    forces_des,
                    out.points,
                    out.soles,
                    out.support_centre,
                    NO_TARGET if out.swing_target is None else out.swing_target.position,
                    out.tau,
                    out.tau_commanded,
                    out.angular_momentum,
                    out.moment_des,
                    distribution.slack,
                    int(out.phase),
                    int(distribution.status),
                    distribution.iterations,
                    distribution.active_constraints,
                    tick_ns * 1e-3,
                    distribution.solve_time_s * 1e6,
                    out.distribution_call_s * 1e6,
                )
            )
            log.n = i + 1

            plant.step(scenario.physics_substeps)
            watch.check()
            base_height = plant.base_height()
            if math.isnan(base_height):  # a NaN or an infinity anywhere in qpos
                raise DivergenceError(f"non-finite state at t = {plant.time:.3f} s")
            if base_height < fall_height:
                fallen = True
                raise DivergenceError(
                    f"fell at t = {plant.time:.3f} s: base height {base_height:.4f} m "
                    f"below {fall_height:.3f} m ({FALL_BASE_HEIGHT_FRACTION} x the initial)"
                )
            if contact.other_contact is not None:
                fallen = True
                raise DivergenceError(
                    f"fell at t = {t:.3f} s: {contact.other_contact} touched the floor"
                )
    except DivergenceError as err:
        error = str(err)
    except (KeyboardInterrupt, Exception) as err:
        if caused_by_interrupt(err):  # Ctrl-C, also inside a compiled call (numba's SystemError)
            error = f"{INTERRUPTED} at t = {plant.time:.3f} s"
        else:  # a bug: the ticks so far are kept, the exception goes to the caller
            failure = err
            first = " ".join(str(err).split("\n", 1)[0].split())
            error = f"{FAILED} at t = {plant.time:.3f} s: {type(err).__name__}: {first}"
    finally:
        gc.unfreeze()
    wall = time.perf_counter() - wall_start

    steps = controller.stepping.steps if controller.stepping is not None else []
    signals = {name: log[name] for name in log.signals}
    audit = audit_log(signals, robot.point_foot, scenario.floor.friction, robot.effort_limit)
    hardware = hardware_of(plant.model, robot.effort_limit, robot_config.torso_body)
    tilts = body_tilts_deg(plant.model, signals["qpos"], (hardware.base_body, hardware.torso_body))
    motion = motion_of(signals, hardware, tilts)
    survival = assess(
        motion,
        hardware,
        audit["ticks_torque_beyond_limit"],
        posture_reference(scenario, steps),
        scenario.clean,
    )
    summary = summarise(scenario, robot_config, kind, log, wall, fallen, error, steps, survival)
    summary.extra["leg_collisions"] = leg_collision_ticks
    summary.extra["leg_collision_geoms"] = sorted(f"{a}/{b}" for a, b in leg_collision_pairs)
    summary.extra["push_ticks"] = plant.push_ticks()
    summary.extra.update(audit)
    if out_dir is not None:
        render = None
        if video:
            from wbc.runner.video import render_run  # rendering only when asked

            def render(directory: Path) -> None:
                render_run(plant, log, summary, directory)

        write_run_set(out_dir, summary, log, render, motion)
    return RunResult(summary=summary, log=log, out_dir=out_dir, failure=failure)


def posture_reference(scenario: ScenarioConfig, steps: list[Step]) -> float:
    """The last disturbance's end or touchdown within the run [s], 0 without either: the
    posture is judged from there (`Survival.posture_back_after_s`)."""
    ends = [p.start + p.duration for p in scenario.pushes]
    touchdowns = [step.touchdown_time for step in steps if step.touchdown_time is not None]
    return float(max([0.0, *ends, *touchdowns]))


def summarise(
    scenario: ScenarioConfig,
    robot_config: RobotConfig,
    kind: DistributionKind,
    log: RunLog,
    wall_s: float,
    fallen: bool,
    error: str | None,
    steps: list[Step],
    survival: Survival,
) -> RunSummary:
    n = log.n
    com, com_des, com_vel = log["com"], log["com_des"], log["com_vel"]
    simulated = round(n * scenario.control_period, 9)
    com_error = np.linalg.norm(com[:, :2] - com_des[:, :2], axis=1) if n else np.array([np.nan])
    # A foot is in support while its points carry desired forces (not NaN): this also
    # excludes a foot released from the distribution just before its step (phase still 0).
    sizes = [len(foot.contact_sites) for foot in robot_config.feet.values()]
    bounds = np.cumsum([0, *sizes])
    carrying = ~np.isnan(log["contact_forces_des"][:, :, 2])
    in_support = [carrying[:, a:b].any(axis=1) for a, b in itertools.pairwise(bounds)]
    slip = max(
        max_foot_slip(log["foot_left"][:, :2], in_support[0]),
        max_foot_slip(log["foot_right"][:, :2], in_support[1]),
    )
    final_speed = horizontal_speed(com_vel)
    inside = False
    if n:
        last_points = log["contact_points"][-1]
        loaded = ~np.isnan(log["contact_forces_des"][-1, :, 0])
        inside = com_inside_support(com[-1, :2], last_points[loaded, :2])
    complete = error is None
    recovered = bool(complete and not fallen and final_speed < RECOVERED_SPEED_MPS and inside)
    tick_us = log.timing["controller_tick_us"][:n]
    status = log["distribution_status"]
    return RunSummary(
        scenario=scenario.name or "",
        robot=robot_config.name,
        distribution=kind.value,
        duration_s=scenario.duration,
        simulated_s=simulated,
        fallen=fallen,
        recovered=recovered,
        clean=recovered and not survival.failures,
        steps=sum(1 for step in steps if step.touchdown_time is not None),
        trigger_times_s=[round(step.trigger_time, 6) for step in steps],
        touchdown_times_s=[
            round(step.touchdown_time, 6) for step in steps if step.touchdown_time is not None
        ],
        max_com_error_m=float(np.max(com_error)),
        final_com_error_m=float(com_error[-1]),
        com_drift_m=float(np.linalg.norm(com[-1, :2] - com[0, :2])) if n else float("nan"),
        final_com_speed_mps=final_speed,
        min_base_height_m=float(np.min(log["base_position"][:, 2])) if n else float("nan"),
        max_foot_slip_m=slip,
        ticks=n,
        controller_tick_us_median=float(np.median(tick_us)) if n else float("nan"),
        controller_tick_us_p90=float(np.percentile(tick_us, 90)) if n else float("nan"),
        controller_tick_us_max=float(np.max(tick_us)) if n else float("nan"),
        realtime_factor=simulated / wall_s if wall_s > 0 else float("nan"),
        distribution_fallbacks=int(np.isin(status, [int(s) for s in FALLBACK_STATUSES]).sum()),
        error=error,
        survival=survival,
        extra={
            "stepping_feet": [step.foot for step in steps],
            "step_lengths_m": [step.length for step in steps if step.touchdown_time is not None],
            "final_stance": {
                "left_foot_m": log["foot_left"][-1].tolist() if n else None,
                "right_foot_m": log["foot_right"][-1].tolist() if n else None,
            },
            "in_swing_at_end": bool(steps and steps[-1].touchdown_time is None),
        },
    )
