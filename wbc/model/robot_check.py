"""`wbc robot check`: what a robot.yaml and its MJCF describe, and whether the controller's
model (pinocchio) and the plant's (MuJoCo) describe the same robot.

The check loads both readings of the MJCF, compares their structure, solves the nominal
stance, and compares M, g, CoM and every site and body placement at the zero pose, the
stance and RANDOM_CONFIGURATIONS random configurations within the joint ranges
(wbc/model/agreement.py). `wbc run` does the same at set-up at the initial stance only.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from wbc.config.robot import RobotConfig, load_robot
from wbc.errors import ModelError
from wbc.model.agreement import (
    AGREEMENT_TOLERANCE,
    AgreementErrors,
    controller_frames,
    every_frame,
    require_agreement,
    require_same_structure,
)
from wbc.model.robot_model import RobotModel, load_pinocchio_model
from wbc.model.stance import solve_stance, to_mujoco_qpos

RANDOM_CONFIGURATIONS = 8
"""Random configurations compared besides the zero pose and the stance."""

RANDOM_SEED = 0
"""Seed of the random configurations: a check is repeatable."""

UNLIMITED_RANGE_RAD = np.pi
"""An unlimited hinge is drawn in [-pi, pi] [rad]; an unlimited slide in +-0.1 [m]."""
DAMPING_TICK = 1e-3
"""[s] the tick the damping check assumes: a scenario's default control period."""
DAMPING_STEP_LIMIT = 1.0
"""Largest d dt / I before the check warns: eq. (10)'s damping d, computed from the last
tick's velocity and held for one tick dt, removes d dt / I of a joint's speed per tick (I
its own inertia, the subtree it moves about its axis plus its motor's armature); above 1 it
overshoots, above 2 it grows."""


class StanceReport(NamedTuple):
    """The nominal stance as solved by the stance inverse kinematics.

    Attributes:
        base_position: (3,) world position of the base [m].
        com: (3,) world CoM [m].
        soles: per foot, its sole centre (3,) [m].
        joints: actuated joint angles [rad], in joint-group order.
    """

    base_position: np.ndarray
    com: np.ndarray
    soles: dict[str, np.ndarray]
    joints: dict[str, float]


class RobotCheck(NamedTuple):
    """What `check_robot` found (it raises when the two readings disagree).

    Attributes:
        config: the robot config.
        mass: total mass [kg] (the two readings agree on it).
        nq: configuration size (a free joint: 7 coordinates).
        nv: velocity size.
        actuated: actuated joints (the robot.yaml's joint groups).
        bodies: bodies of the MJCF, the world excluded.
        frames: sites and bodies compared.
        errors: the largest differences, over every configuration compared.
        stance: the solved nominal stance.
        check_s: how long the whole check took [s].
        setup_check_s: how long the one-configuration check of `wbc run` takes [s].
        damping_step: the driven joint with the largest d dt / I at the stance and that
            ratio (`DAMPING_STEP_LIMIT`).
    """

    config: RobotConfig
    mass: float
    nq: int
    nv: int
    actuated: int
    bodies: int
    frames: int
    errors: AgreementErrors
    stance: StanceReport
    check_s: float
    setup_check_s: float
    damping_step: tuple[str, float]


def load_mujoco_model(path: Path) -> mujoco.MjModel:
    """MuJoCo's reading of the MJCF at `path`.

    Raises:
        ModelError: MuJoCo cannot read or compile it.
    """
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except Exception as err:  # MuJoCo raises ValueError, pybind11 may raise others
        raise ModelError(f"model {path}: MuJoCo could not load it: {err}") from None


def random_configurations(model: mujoco.MjModel, count: int, seed: int) -> list[np.ndarray]:
    """`count` qposes (MuJoCo convention): the base anywhere within 1 m of (0, 0, 1) at any
    attitude, every hinge and slide uniform in its range (UNLIMITED_RANGE_RAD if none)."""
    rng = np.random.default_rng(seed)
    free = model.jnt_type == mujoco.mjtJoint.mjJNT_FREE
    poses = []
    for _ in range(count):
        qpos = model.qpos0.copy()
        for j in range(model.njnt):
            adr = model.jnt_qposadr[j]
            if free[j]:
                qpos[adr : adr + 3] = np.array([0.0, 0.0, 1.0]) + rng.uniform(-1.0, 1.0, 3)
                quat = rng.normal(size=4)
                qpos[adr + 3 : adr + 7] = quat / np.linalg.norm(quat)
            elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
                quat = rng.normal(size=4)
                qpos[adr : adr + 4] = quat / np.linalg.norm(quat)
            else:
                span = (
                    UNLIMITED_RANGE_RAD if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE else 0.1
                )
                low, high = model.jnt_range[j] if model.jnt_limited[j] else (-span, span)
                qpos[adr] = rng.uniform(low, high)
        poses.append(qpos)
    return poses


def check_robot(robot: str, relative_to: Path | None = None) -> RobotCheck:
    """Check a robot: a built-in name or the path of a robot.yaml (module docstring).

    Raises:
        ConfigError: the robot.yaml is malformed or its stance unreachable.
        ModelError: a library cannot read the model, a name is missing, or the two
            readings differ (one line saying how).
    """
    start = time.perf_counter()
    config = load_robot(robot, relative_to)
    mj_model = load_mujoco_model(config.model)
    pin_model = load_pinocchio_model(config.model)
    require_same_structure(config.model, mj_model, pin_model)
    model = RobotModel(config, pin_model)
    q = solve_stance(model, config.nominal_stance)
    stance_qpos = to_mujoco_qpos(q)
    setup_start = time.perf_counter()
    require_agreement(config.model, mj_model, pin_model, [stance_qpos], controller_frames(config))
    setup_s = time.perf_counter() - setup_start
    zero = mj_model.qpos0.copy()
    poses = [
        zero,
        stance_qpos,
        *random_configurations(mj_model, RANDOM_CONFIGURATIONS, RANDOM_SEED),
    ]
    frames = every_frame(mj_model)
    errors = require_agreement(config.model, mj_model, pin_model, poses, frames)
    return RobotCheck(
        config=config,
        mass=model.total_mass,
        nq=pin_model.nq,
        nv=pin_model.nv,
        actuated=len(model.actuated_joints),
        bodies=mj_model.nbody - 1,
        frames=len(frames.sites) + len(frames.bodies),
        errors=errors,
        stance=_stance_report(model, q),
        check_s=time.perf_counter() - start,
        setup_check_s=setup_s,
        damping_step=damping_step(model, q),
    )


def damping_step(
    model: RobotModel, q: np.ndarray, tick: float = DAMPING_TICK, damping: np.ndarray | None = None
) -> tuple[str, float]:
    """The driven joint whose damping d (default: the robot.yaml's groups') removes the
    largest share d dt / I of its speed in one tick dt [s] at configuration q, and that
    share (I: the joint's diagonal entry of the joint-space inertia, armature included)."""
    inertia = np.diag(pin.crba(model.model, model.model.createData(), q))[model.actuated_v]
    steps = (model.damping if damping is None else damping) * tick / inertia
    worst = int(np.argmax(steps))
    return model.actuated_joints[worst], float(steps[worst])


def _stance_report(model: RobotModel, q: np.ndarray) -> StanceReport:
    data = model.data
    com = pin.centerOfMass(model.model, data, q)
    pin.framesForwardKinematics(model.model, data, q)
    soles = {
        name: data.oMf[frame].translation.copy()
        for name, frame in zip(model.foot_names, model.sole_frames, strict=True)
    }
    joints = dict(zip(model.actuated_joints, q[model.actuated_q].tolist(), strict=True))
    return StanceReport(
        base_position=data.oMf[model.base_frame].translation.copy(),
        com=com.copy(),
        soles=soles,
        joints=joints,
    )


def report_lines(check: RobotCheck) -> list[str]:
    """The check as `wbc robot check` prints it."""
    config, errors, stance = check.config, check.errors, check.stance
    bent = {j: a for j, a in stance.joints.items() if abs(a) >= 5e-4}
    soles = ", ".join(
        f"{name} ({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f})" for name, p in stance.soles.items()
    )
    return [
        f"robot {config.name}: model {config.model}",
        f"mass {check.mass:.3f} kg; nq {check.nq}, nv {check.nv}, actuated {check.actuated}; "
        f"{check.bodies} bodies",
        f"pinocchio vs MuJoCo at {errors.configurations} configurations (zero pose, stance, "
        f"{errors.configurations - 2} random), {check.frames} sites and bodies: "
        f"max |dM| {errors.mass_matrix:.1e}, |dg| {errors.gravity:.1e}, "
        f"|dCoM| {errors.com:.1e} m, frames {errors.frames:.1e} (tolerance "
        f"{AGREEMENT_TOLERANCE:g})",
        f"stance: CoM ({stance.com[0]:+.3f}, {stance.com[1]:+.3f}, {stance.com[2]:.3f}) m, "
        f"base at {stance.base_position[2]:.3f} m; soles {soles}",
        "stance joints [rad]: " + (", ".join(f"{j} {a:+.3f}" for j, a in bent.items()) or "all 0"),
        f"check {1e3 * check.check_s:.0f} ms; the set-up check of `wbc run` "
        f"{1e3 * check.setup_check_s:.1f} ms",
        *damping_lines(check.damping_step),
    ]


def damping_lines(step: tuple[str, float]) -> list[str]:
    """The damping check's line, and a warning above `DAMPING_STEP_LIMIT`."""
    joint, share = step
    lines = [
        f"joint damping at a {1e3 * DAMPING_TICK:g} ms tick: largest d dt / I {share:.2f} "
        f"({joint}; above 1 it overshoots, above 2 it grows)"
    ]
    if share > DAMPING_STEP_LIMIT:
        lines.append(
            f"warning: {joint}'s damping outruns its inertia: give its motor's armature "
            "(`wbc robot import --armature`) or lower its group's damping"
        )
    return lines
