"""Would a real robot survive the run: the hardware's figures and the `clean` verdict.

`recovered` says the robot ended balanced. A robot also has to live through the motion:
its joints stay in their ranges, it is never asked a torque its motors cannot give, no
foot is hit with several times the weight, a loaded foot does not slide, the base does
not tip far, and the posture comes back after the push. `assess` reads these from a
run's log (docs/outputs.md, "What a real robot would survive"); `clean` is `recovered`
with every one of them within the scenario's `clean` bounds (`CleanBounds`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from wbc.config.scenario import CleanBounds


@dataclass(frozen=True)
class Hardware:
    """What the robot allows: its limited joints' ranges, its effort limits, its weight."""

    joint_names: tuple[str, ...]
    joint_qpos: np.ndarray
    """(n_j,) index in MuJoCo's qpos of each limited joint."""
    joint_lower: np.ndarray
    """(n_j,) [rad]"""
    joint_upper: np.ndarray
    """(n_j,) [rad]"""
    effort_limit: np.ndarray
    """(n_a,) [N m], in the order of the logged torques."""
    weight_n: float
    base_body: int
    """MuJoCo body id of the floating base (the body of the free joint)."""
    torso_body: int
    """MuJoCo body id of the torso."""


def hardware_of(model: mujoco.MjModel, effort_limit: np.ndarray, torso_body: str) -> Hardware:
    """The limits of the plant's model: every limited hinge or slide joint's range, the
    total mass times gravity, and the effort limits of the robot config."""
    kinds = [int(kind) for kind in model.jnt_type]  # (MuJoCo's enums do not equal numpy ints)
    one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    hinges = [j for j in range(model.njnt) if model.jnt_limited[j] and kinds[j] in one_dof]
    free = [j for j in range(model.njnt) if kinds[j] == int(mujoco.mjtJoint.mjJNT_FREE)]
    return Hardware(
        joint_names=tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges),
        joint_qpos=np.array([model.jnt_qposadr[j] for j in hinges], dtype=np.intp),
        joint_lower=np.array([model.jnt_range[j, 0] for j in hinges]),
        joint_upper=np.array([model.jnt_range[j, 1] for j in hinges]),
        effort_limit=np.asarray(effort_limit, dtype=float),
        weight_n=float(mujoco.mj_getTotalmass(model) * np.linalg.norm(model.opt.gravity)),
        base_body=int(model.jnt_bodyid[free[0]]) if free else 0,
        torso_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, torso_body),
    )


def body_tilts_deg(model: mujoco.MjModel, qpos: np.ndarray, bodies: tuple[int, ...]) -> np.ndarray:
    """(n, len(bodies)) angle of each body's z axis from the world's vertical [deg], per
    row of qpos (MuJoCo's forward kinematics on a data of its own)."""
    data = mujoco.MjData(model)
    tilts = np.empty((len(qpos), len(bodies)))
    for i, row in enumerate(qpos):
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        for b, body in enumerate(bodies):
            tilts[i, b] = data.xmat[body, 8]  # R[2, 2]: the body z axis' world z
    return np.degrees(np.arccos(np.clip(tilts, -1.0, 1.0)))


BOUNDS = ("joint_range", "torque_limit", "foot_force", "foot_slide", "base_tilt", "posture")
"""The `clean` bounds, as `Survival.failures` names them, in its order."""

FEET = ("left", "right")
"""The feet of a `Motion`, in its columns' order (the log's foot_left, foot_right)."""


@dataclass(frozen=True)
class Motion:
    """A run's motion as the hardware sees it, per tick."""

    t: np.ndarray
    """(n,) [s]"""
    joint_margin_deg: np.ndarray
    """(n, n_j) distance of each limited joint inside its range [deg]; negative: past it."""
    torque_ratio: np.ndarray
    """(n,) largest |commanded torque| / effort limit over the joints."""
    foot_force_over_weight: np.ndarray
    """(n, n_feet) measured normal force of each foot / the weight."""
    soles: np.ndarray
    """(n, n_feet, 3) sole positions [m]."""
    base_tilt_deg: np.ndarray
    """(n,)"""
    torso_tilt_deg: np.ndarray
    """(n,)"""
    com_height_error_m: np.ndarray
    """(n,) CoM height minus its height at the start [m]."""


def motion_of(signals: dict[str, np.ndarray], hardware: Hardware, tilts_deg: np.ndarray) -> Motion:
    """The `Motion` of a log's signals (`t`, `qpos`, `tau_commanded`, `grf_left`,
    `grf_right`, `foot_left`, `foot_right`, `com`) with the base and torso tilts
    (n, 2) [deg] (`body_tilts_deg` of the base and the torso)."""
    q = signals["qpos"][:, hardware.joint_qpos]
    margin = np.minimum(q - hardware.joint_lower, hardware.joint_upper - q)
    ratio = np.abs(signals["tau_commanded"]) / hardware.effort_limit
    grf = np.stack([signals[f"grf_{foot}"][:, 2] for foot in FEET], axis=1)
    soles = np.stack([signals[f"foot_{foot}"][:, :3] for foot in FEET], axis=1)
    com_z = signals["com"][:, 2]
    n = len(com_z)
    return Motion(
        t=signals["t"],
        joint_margin_deg=np.degrees(margin),
        torque_ratio=ratio.max(axis=1) if ratio.shape[1] else np.zeros(n),
        foot_force_over_weight=grf / hardware.weight_n,
        soles=soles,
        base_tilt_deg=tilts_deg[:, 0],
        torso_tilt_deg=tilts_deg[:, 1],
        com_height_error_m=com_z - com_z[0] if n else com_z,
    )


@dataclass(frozen=True)
class Survival:
    """The summary's figures of what the hardware went through, and which `clean` bounds
    they broke (`failures`, empty when within every one)."""

    max_joint_excess_deg: float
    """Largest excursion of a joint past its range [deg], 0 if none."""
    max_joint_excess_joint: str | None
    max_torque_ratio: float
    """Largest |commanded torque| / effort limit of any joint at any tick."""
    ticks_torque_at_limit: int
    """Ticks on which some commanded torque is at its effort limit (within 1e-9 of it):
    where the controller gave way to the hardware (tasks/tick.py:torques)."""
    peak_foot_force_over_weight: float
    max_loaded_foot_slide_m: float
    """Largest horizontal slide of a sole while its foot carries more than the bounds'
    `loaded_share` of the weight, from where it was loaded [m]."""
    max_loaded_foot_slide_foot: str | None
    """Which foot slid so (None: none slid)."""
    max_loaded_foot_slide_loaded_s: float | None
    """When that foot became loaded [s]: a landing skid begins at its touchdown."""
    max_loaded_foot_slide_at_s: float | None
    """When the slide was largest [s]: soon after the loading for a skid, long after it for
    a foot creeping under its load."""
    max_landing_speed_m_s: float
    """Largest horizontal speed of a sole as its foot lands (`landings`) [m/s], 0 if no
    foot landed: what the foot carries into a skid."""
    max_landing_sink_m_s: float
    """Largest downward speed of a sole as its foot lands [m/s]: the impact's."""
    max_landing_speed_foot: str | None
    """The foot of the fastest landing (horizontally), None if no foot landed."""
    max_landing_speed_at_s: float | None
    """When it landed [s]."""
    max_base_tilt_deg: float
    max_torso_tilt_deg: float
    posture_reference_s: float
    """The last disturbance's end or touchdown [s] (0 without either)."""
    posture_back_after_s: float | None
    """From posture_reference_s until base and torso stay within `upright_deg` of the
    vertical and the CoM within `com_height_tolerance_m` of its start height [s]; None if
    that is not so at the end of the run."""
    final_base_tilt_deg: float
    final_torso_tilt_deg: float
    final_com_height_error_m: float
    """The posture's three figures at the last tick (the CoM's height minus its start's):
    which of them keeps a posture from coming back."""
    failures: tuple[str, ...]
    """The `clean` bounds broken: joint_range, torque_limit, foot_force, foot_slide,
    base_tilt, posture."""

    def to_dict(self) -> dict:
        data = asdict(self)
        data["clean_failures"] = list(data.pop("failures"))
        return data


class Slide(NamedTuple):
    """The largest slide of a loaded foot (`loaded_slide`): its distance [m], the foot's
    column (-1: none slid) and the ticks at which the foot was loaded and the slide was
    largest (-1: none)."""

    distance: float
    foot: int
    loaded: int
    at: int


def loaded_slide(soles_xy: np.ndarray, loaded: np.ndarray) -> Slide:
    """Largest horizontal distance of a sole from where its foot was loaded, over every
    interval in which it stays loaded; soles_xy (n, n_feet, 2), loaded (n, n_feet)."""
    worst = Slide(0.0, -1, -1, -1)
    for foot in range(soles_xy.shape[1]):
        start = None
        for i in range(len(soles_xy)):
            if not loaded[i, foot]:
                start = None
                continue
            if start is None:
                start = i
            gap = soles_xy[i, foot] - soles_xy[start, foot]
            distance = math.hypot(gap[0], gap[1])
            if distance > worst.distance:
                worst = Slide(distance, foot, start, i)
    return worst


AIRBORNE_S = 0.02
"""A foot lands where its measured normal force turns positive after at least this long
at zero [s] (MuJoCo reports exactly zero without contact): contacts chattering within a
support are not landings."""
LANDING_WINDOW_S = 0.005
"""The sole's velocity at a landing: its mean over this window before the first contact
tick [s], the approach without the contact's own first reaction."""


class Landing(NamedTuple):
    """The largest horizontal (`speed`) and downward (`sink`) sole speeds of the landings
    [m/s], and the foot column and tick of the fastest horizontally (-1, -1: none)."""

    speed: float
    sink: float
    foot: int
    at: int


def landings(t: np.ndarray, loaded: np.ndarray) -> list[tuple[int, int]]:
    """(foot, tick) of every landing: a positive normal force after `AIRBORNE_S` or more
    of none within the log (the first contacts of a robot settling onto the floor at the
    start are none); loaded (n, n_feet) whether each foot carries any force."""
    out = []
    for foot in range(loaded.shape[1]):
        last = None  # the last tick with contact
        for i in range(len(t)):
            if not loaded[i, foot]:
                continue
            if i > 0 and not loaded[i - 1, foot]:
                since = t[last] if last is not None else t[0]  # in the air since the start
                if t[i - 1] - since >= AIRBORNE_S - 1e-9:
                    out.append((foot, i))
            last = i
    return out


def hardest_landing(motion: Motion) -> Landing:
    """The `Landing` figures of `motion`'s landings (`landings`)."""
    t, soles = motion.t, motion.soles
    speed, sink, worst = 0.0, 0.0, (-1, -1)
    for foot, i in landings(t, motion.foot_force_over_weight > 0.0):
        # i >= 2 (a landing follows a tick in the air): at least one tick's difference
        j = min(int(np.searchsorted(t, t[i - 1] - LANDING_WINDOW_S + 1e-9)), i - 2)
        velocity = (soles[i - 1, foot] - soles[j, foot]) / (t[i - 1] - t[j])
        horizontal = math.hypot(velocity[0], velocity[1])
        sink = max(sink, -velocity[2])
        if horizontal > speed:
            speed, worst = horizontal, (foot, i)
    return Landing(speed, sink, *worst)


def posture_back_after(motion: Motion, reference_s: float, bounds: CleanBounds) -> float | None:
    """From reference_s until the posture stays restored to the end [s]; None if it is not
    restored at the end (`Survival.posture_back_after_s`)."""
    upright = (
        (motion.base_tilt_deg <= bounds.upright_deg)
        & (motion.torso_tilt_deg <= bounds.upright_deg)
        & (np.abs(motion.com_height_error_m) <= bounds.com_height_tolerance_m)
    )
    after = motion.t >= reference_s - 1e-9
    bad = np.flatnonzero(after & ~upright)
    if not after.any():
        return None
    if not bad.size:
        return 0.0
    last = bad[-1]
    if last == len(motion.t) - 1:
        return None
    return float(motion.t[last + 1] - reference_s)


def assess(
    motion: Motion,
    hardware: Hardware,
    torque_ticks: int,
    reference_s: float,
    bounds: CleanBounds,
) -> Survival:
    """The figures of `motion` and the `clean` bounds they break.

    Args:
        motion: the run's motion (`motion_of`).
        hardware: its limits (for the joint names).
        torque_ticks: the ticks asking a torque beyond a limit (the audit's
            `ticks_torque_beyond_limit`: one definition of "beyond").
        reference_s: the last disturbance's end or touchdown [s].
        bounds: the scenario's `clean` bounds.
    """
    n = len(motion.t)
    excess = -motion.joint_margin_deg
    joint_excess, joint = 0.0, None
    if n and excess.size and excess.max() > 0.0:
        worst = np.unravel_index(np.argmax(excess), excess.shape)
        joint_excess, joint = float(excess[worst]), hardware.joint_names[worst[1]]
    force = float(motion.foot_force_over_weight.max()) if n else 0.0
    slide = loaded_slide(motion.soles[..., :2], motion.foot_force_over_weight > bounds.loaded_share)
    landing = hardest_landing(motion)
    slid, landed = slide.foot >= 0, landing.foot >= 0
    base_tilt = float(motion.base_tilt_deg.max()) if n else 0.0
    back = posture_back_after(motion, reference_s, bounds) if n else None
    hits = (
        joint_excess > bounds.max_joint_excess_deg,
        torque_ticks > bounds.max_torque_ticks,
        force > bounds.max_foot_force_over_weight,
        slide.distance > bounds.max_loaded_slide_m,
        base_tilt > bounds.max_base_tilt_deg,
        back is None or back > bounds.posture_within_s,
    )
    return Survival(
        max_joint_excess_deg=joint_excess,
        max_joint_excess_joint=joint,
        max_torque_ratio=float(motion.torque_ratio.max()) if n else 0.0,
        ticks_torque_at_limit=int(np.count_nonzero(motion.torque_ratio >= 1.0 - 1e-9)),
        peak_foot_force_over_weight=force,
        max_loaded_foot_slide_m=slide.distance,
        max_loaded_foot_slide_foot=FEET[slide.foot] if slid else None,
        max_loaded_foot_slide_loaded_s=float(motion.t[slide.loaded]) if slid else None,
        max_loaded_foot_slide_at_s=float(motion.t[slide.at]) if slid else None,
        max_landing_speed_m_s=landing.speed,
        max_landing_sink_m_s=landing.sink,
        max_landing_speed_foot=FEET[landing.foot] if landed else None,
        max_landing_speed_at_s=float(motion.t[landing.at]) if landed else None,
        max_base_tilt_deg=base_tilt,
        max_torso_tilt_deg=float(motion.torso_tilt_deg.max()) if n else 0.0,
        posture_reference_s=reference_s,
        posture_back_after_s=back,
        final_base_tilt_deg=float(motion.base_tilt_deg[-1]) if n else 0.0,
        final_torso_tilt_deg=float(motion.torso_tilt_deg[-1]) if n else 0.0,
        final_com_height_error_m=float(motion.com_height_error_m[-1]) if n else 0.0,
        failures=tuple(name for name, hit in zip(BOUNDS, hits, strict=True) if hit),
    )
