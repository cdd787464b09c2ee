"""The controller tick of the common case, compiled: double support, no step needed.

`DisturbanceRejectionController.step` runs the tick in stages (tasks/controller.py:
`STAGES`), each a few Python calls around a compiled kernel; in double support with the
capture point inside the CoP region (no step needed, no foot released, nothing swings)
most of its time is that glue (docs/performance.md, "What is left"). `DoubleSupportTick`
runs the same tick with two compiled calls between the pinocchio pass and the
distribution:

1. `support_and_posture`, the stages that do not depend on the controller's state:
   kinematics (`place_feet_into`: contact points, J_S of eq. (16), soles, CoM velocity; the
   torso's rotation and angular Jacobian from the same pinocchio pass, `frame_orientation`),
   support (the support centre, the paper's origin of Sigma_W, the support polygon, the
   step gate's capture-point excess), posture (the torso attitude PD of Section III-A)
   and the torque map (eqs. (10), (16));
2. after the phase machine and the crouch have been advanced, `balance_law`: eqs.
   (17)-(19) with the CoP limited to its region (tasks/balance.py:`balance_command`).

Both write into one buffer the tick owns (`TickViews`, `tick_views`): no array is made
per tick for the kinematics, the support or the balance command, and the output's arrays,
the distribution request and the torque map are views of that buffer made once. So the
output holds until the next tick (`ControlOutput`: copy what you keep); the controller's
own state (the last CoP) is a copy.

The distribution stays the controller's own object (closed form or QP, with its
fallbacks), and eq. (16) is evaluated and clipped as in `step`. Every formula that has a
compiled kernel elsewhere is called from here (`gather_placements`, `place_feet_into`,
`frame_orientation`, `monotone_chain`, `project_one`, `project_along_ray`,
`_attitude_torques`, `force_to_torque_and_bias_into`, `capture_point`, `mean_angle`, and
the balance law's `gaf_and_cop` and `force_through_com`, which `balance_command` uses
too); what is written here is what was Python in the staged path: the support centre.

A step's touchdown is such a tick too when the double support it begins needs no further
step (the last touchdown of a recovery): the step ends in `SteppingController.land`,
what the staged support stage's phase machine does on that tick, and the tick goes on as
a double-support one (since session 13; before, the staged sense, kinematics and support
stages ran first, a third of the touchdown's tick, and only the rest was compiled).

When the common case does not hold, `DoubleSupportTick.step` returns None before it has
changed any state of the controller, and the staged path runs instead. A test replays
real push runs through both paths (tests/test_double_support_tick.py; the touchdowns in
tests/test_single_support_tick.py).

Use, from the controller (this module imports tasks.controller, so the controller imports
it inside `__init__`): `self._double_support_tick = DoubleSupportTick(self)`, and first
thing in `step`, when no stage clock is asked for,
`out = self._double_support_tick.step(self, reading, measured_normal_force)`, returned
unless it is None.
"""

from __future__ import annotations

import inspect
import math
import time
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin
from numba.experimental import structref

from tasks.attitude import _attitude_torques, mean_angle
from tasks.balance import (
    GRAVITY,
    MIN_NORMAL_FORCE,
    BalanceCommand,
    force_through_com,
    gaf_and_cop,
)
from tasks.controller import ControlOutput, DisturbanceRejectionController
from tasks.cop_region import project_along_ray, project_cop, region_handled
from tasks.stepping import Phase
from tasks.swing import capture_point
from wbc import kernel_cache
from wbc.config.scenario import CopLimit
from wbc.contact.contact_set import ContactSet
from wbc.distribution.hull import monotone_chain
from wbc.distribution.polygon import project_one
from wbc.distribution.types import DistributionRequest, TorqueMap
from wbc.kernel_context import ContextType, KernelContext
from wbc.model.foot_kinematics import gather_placements, place_feet_into
from wbc.model.frame_kinematics import frame_orientation
from wbc.model.robot_model import KinematicState, RobotModel
from wbc.sensors import SensorReading, write_configuration
from wbc.torque_map import force_to_torque_and_bias_into, write_limited_joint_torques

_DOUBLE_SUPPORT = Phase.DOUBLE_SUPPORT
"""Bound once: an enum member's lookup on its class costs 0.1 us, and a tick made four."""

MIN_COM_HEIGHT = 1e-3
"""Floor on the CoM height of the step gate's LIPM [m] (`SteppingController.foot_to_keep`)."""


class TickViews(NamedTuple):
    """The compiled tick's outputs: views of one buffer, written in place every tick.

    `DoubleSupportTick` allocates the buffer once and makes these views of it once
    (`tick_views`); its kernels take the buffer and write into the same views. No array
    is made per tick: each array a kernel returns would cost a Python object (about
    0.3 us), and the tick has twenty. The views are in the `ControlOutput` the tick
    returns, so that output holds until the next tick (see `ControlOutput`).

    Attributes:
        points: (K, 3) every contact point r_Sj, world [m].
        points_local: (K, 3) the same relative to the support centre (support frame) [m].
        contact_jacobian: (3 K, nv) J_S of eq. (16).
        soles: (F, 3) sole centres, world [m].
        yaw: (F,) sole headings [rad].
        com, com_vel: (3,) r_C (world) and its velocity [m], [m/s].
        support_centre: (3,) the support frame's origin, world [m].
        com_local: (3,) r_C in the support frame [m].
        force_to_torque: (n_a, 3 K) -J_S[:, actuated]^T of eq. (16).
        tau_bias: (n_a,) attitude PD - D q-dot, eqs. (10), (16) [N m].
        f_u, gaf_des: (3,) eq. (17)'s force and the desired GAF [N].
        com_des, com_des_world: (3,) r_C-bar in the support frame and in the world [m].
        cop_des, cop_unlimited, cop_des_world: (2,) the desired CoP (support frame), before
            the CoP limit, and in the world [m].
        tau_commanded, tau: (n_a,) eq. (16) and the same clipped to the effort limits
            [N m] (`write_limited_joint_torques`).
    """

    points: np.ndarray
    points_local: np.ndarray
    contact_jacobian: np.ndarray
    soles: np.ndarray
    yaw: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    support_centre: np.ndarray
    com_local: np.ndarray
    force_to_torque: np.ndarray
    tau_bias: np.ndarray
    f_u: np.ndarray
    gaf_des: np.ndarray
    com_des: np.ndarray
    com_des_world: np.ndarray
    cop_des: np.ndarray
    cop_unlimited: np.ndarray
    cop_des_world: np.ndarray
    tau_commanded: np.ndarray
    tau: np.ndarray


def tick_buffer_size(k: int, nv: int, n_a: int, n_feet: int) -> int:
    """Length of the buffer `tick_views` lays out, for k points, nv velocities, n_a
    actuated joints and n_feet feet."""
    return 6 * k + 3 * k * nv + 4 * n_feet + 4 * 3 + 3 * n_a * k + n_a + 4 * 3 + 3 * 2 + 2 * n_a


@numba.njit(cache=True)
def tick_views(work: np.ndarray, dims: np.ndarray) -> TickViews:
    """The `TickViews` of `work`, a buffer of `tick_buffer_size(*dims)` floats; dims is
    (k, nv, n_a, n_feet). Called once from Python (the views the output holds) and by
    each kernel (the same views, in compiled code)."""
    k, nv, n_a, n_feet = dims[0], dims[1], dims[2], dims[3]
    # Offsets in the order of the fields; scalar arithmetic, no array made.
    a = 3 * k
    b = a + 3 * k
    c = b + 3 * k * nv
    d = c + 3 * n_feet
    e = d + n_feet
    f = e + 12  # com, com_vel, support_centre, com_local
    g = f + n_a * 3 * k
    h = g + n_a
    return TickViews(
        work[0:a].reshape(k, 3),
        work[a:b].reshape(k, 3),
        work[b:c].reshape(3 * k, nv),
        work[c:d].reshape(n_feet, 3),
        work[d:e],
        work[e : e + 3],
        work[e + 3 : e + 6],
        work[e + 6 : e + 9],
        work[e + 9 : f],
        work[f:g].reshape(n_a, 3 * k),
        work[g:h],
        work[h : h + 3],
        work[h + 3 : h + 6],
        work[h + 6 : h + 9],
        work[h + 9 : h + 12],
        work[h + 12 : h + 14],
        work[h + 14 : h + 16],
        work[h + 16 : h + 18],
        work[h + 18 : h + 18 + n_a],
        work[h + 18 + n_a : h + 18 + 2 * n_a],
    )


@structref.register
class DoubleSupportBoundType(ContextType):
    """numba type of `DoubleSupportBound`."""


class DoubleSupportBound(KernelContext):
    """The arrays and settings of `support_and_posture` and `balance_law` that stay from
    tick to tick, bound once (`wbc.kernel_context`: some forty arrays and numbers as one
    argument), by `bind_double_support` in `DoubleSupportTick`.

    Fields:
        joint_frames: the `JointFrames` (rotations, translations) of the feet's joints,
            then the torso's parent joint (live views of pinocchio's data.oMi).
        placements: (F + 1, 4, 4) scratch: their homogeneous placements
            (`gather_placements`; the last rows [0, 0, 0, 1] set by the caller).
        joint_jacobian: (6, nv) pinocchio's data.J after the pass.
        com_world: (3,) r_C, world (pinocchio's data.com[0]) [m].
        v: (nv,) generalized velocity (the tick's, written before the pinocchio pass).
        feet: (chain, offsets, point_foot, sole_offsets, sole_axes), as
            `RobotModel.update` passes them to `place_feet`.
        torso: (the torso frame in its parent joint's frame (3, 3), the coordinates that
            move the torso (nv,), the torso joints' velocity indices, their actuated rows).
        posture_and_map: (actuated_v: the actuated joints' velocity indices, damping: the
            diagonal of D in eq. (10) [N m s/rad], the attitude PD's kp [N m/rad] and kd
            [N m s/rad], closed_form_region, cop_margin: the CoP region (`project_cop`)).
        hull: (K,) scratch for the hull's vertex indices.
        polygon: (K, 5) the support polygon's table (`monotone_chain`).
        balance: (K_PC (3,) [N/m], K_DC (3,) [N s/m], the total mass M [kg],
            closed_form_region).
        cop_margin: the CoP region's margin [m] (`project_cop`).
        work, dims: the tick's buffer (`tick_views`).
        last_cop_world: (2,) the desired CoP (world) again, the controller's state
            (`_last_cop_world`, read by the next tick's phase machine), apart from the
            buffer.
    """

    __slots__ = ()


KINEMATICS_FIELDS = [
    "joint_frames",
    "placements",
    "joint_jacobian",
    "com_world",
    "v",
    "feet",
    "torso",
]
"""The first fields of a tick's context, what `feet_pass` and `torso_attitude_into` read
(`kinematics_fields` builds them)."""

BALANCE_FIELDS = ["hull", "polygon", "balance", "cop_margin", "work", "dims", "last_cop_world"]
"""The fields of a tick's context that `balance_law` reads (with the polygon's hull
scratch), the last ones of `DoubleSupportBound`'s."""

_DOUBLE_SUPPORT_FIELDS = [*KINEMATICS_FIELDS, "posture_and_map", *BALANCE_FIELDS]
structref.define_proxy(DoubleSupportBound, DoubleSupportBoundType, _DOUBLE_SUPPORT_FIELDS)


@numba.njit(cache=True)
def bind_double_support(*fields):
    """The `DoubleSupportBound` of `fields`, in the order of `_DOUBLE_SUPPORT_FIELDS` (a
    cached constructor: see wbc.kernel_context)."""
    return DoubleSupportBound(*fields)


@numba.njit(cache=True)
def feet_pass(
    bound,
    com_jacobian: np.ndarray,
    points: np.ndarray,
    contact_jacobian: np.ndarray,
    soles: np.ndarray,
    yaw: np.ndarray,
    com_vel: np.ndarray,
) -> None:
    """Stage kinematics from the pinocchio pass: every contact point, its J_S rows, the
    soles and their yaws, the CoM velocity (`place_feet_into`, on the joint placements
    `gather_placements` reads), into the given arrays.

    Args:
        bound: a tick's context with the fields `joint_frames`, `placements`,
            `joint_jacobian`, `v` and `feet` (`DoubleSupportBound`'s, or the
            single-support tick's).
        com_jacobian: (3, nv) J_C.
    """
    joint_rotations, joint_translations = bound.joint_frames
    placements = bound.placements
    chain, offsets, point_foot, sole_offsets, sole_axes = bound.feet
    gather_placements(joint_rotations, joint_translations, placements)
    place_feet_into(
        placements[: sole_offsets.shape[0]],
        bound.joint_jacobian,
        com_jacobian,
        bound.v,
        chain,
        offsets,
        point_foot,
        sole_offsets,
        sole_axes,
        points,
        contact_jacobian,
        soles,
        yaw,
        com_vel,
    )


@numba.njit(cache=True)
def torso_attitude_into(bound, heading: float, kp: float, kd: float, extra: np.ndarray) -> None:
    """The torso attitude PD of Section III-A (`_attitude_torques`) towards `heading`
    [rad], with the torso's rotation and angular Jacobian from the pass
    (`frame_orientation`), into the torso rows of `extra` (zero elsewhere).

    Args:
        bound: a tick's context with `placements` (gathered by `feet_pass`, the torso's
            parent joint last), `joint_jacobian`, `v` and `torso`.
    """
    torso_rotation_in_joint, torso_chain, torso_v, torso_rows = bound.torso
    placements = bound.placements
    rotation, angular_jacobian = frame_orientation(
        placements[placements.shape[0] - 1],
        torso_rotation_in_joint,
        bound.joint_jacobian,
        torso_chain,
    )
    attitude = _attitude_torques(rotation, angular_jacobian, bound.v, torso_v, heading, kp, kd)
    extra[:] = 0.0
    for n in range(torso_rows.shape[0]):
        extra[torso_rows[n]] = attitude[n]


@numba.njit(cache=True)
def support_and_posture(
    bound: DoubleSupportBound, com_jacobian: np.ndarray, joint_velocity: np.ndarray
) -> tuple[int, bool, float]:
    """Stages kinematics, support, posture and torque map of a double-support tick.

    Every foot supports (the staged path's `support_of` with all feet). In order:

    - kinematics: `place_feet_into` (contact points r_Sj, J_S = d(r_Sj - r_C)/dv of eq. (16),
      soles, sole yaws, CoM velocity), and the torso's rotation and angular Jacobian;
    - support: the support centre (mean of the soles, origin of Sigma_W, III-A), the
      points and the CoM relative to it, the support polygon (`monotone_chain` into
      `polygon`), and the step gate's excess: how far the LIPM capture point
      x_C + v / omega, omega = sqrt(g / z), z the CoM height above the points, lies
      from the CoP region (`SteppingController.foot_to_keep`, III-C);
    - posture: the torso attitude PD (`_attitude_torques`) towards the support's heading,
      the circular mean of the sole yaws;
    - torque map: -J_S[:, actuated]^T and the bias attitude - D q-dot (eqs. (10), (16)).

    Args:
        bound: the tick's arrays and settings (`DoubleSupportBound`); this writes its
            `placements`, `hull`, `polygon` and the fields of its buffer up to `tau_bias`.
        com_jacobian: (3, nv) J_C.
        joint_velocity: (n_a,) q-dot of the actuated joints [rad/s].

    Returns:
        m: the support polygon's vertex count (its table's valid rows);
        region_ok: whether `project_cop` can project onto the CoP region (a finite,
            proper polygon that keeps every edge once shrunk); else the staged path's
            Python fallbacks are needed;
        excess: how far the capture point lies from the CoP region (the step gate) [m].
    """
    com_world = bound.com_world
    sole_offsets = bound.feet[3]
    actuated_v, damping, attitude_kp, attitude_kd, closed_form_region, cop_margin = (
        bound.posture_and_map
    )
    hull, polygon = bound.hull, bound.polygon
    out = tick_views(bound.work, bound.dims)
    n_feet = sole_offsets.shape[0]
    points, contact_jacobian, soles, yaw, com_vel = (
        out.points,
        out.contact_jacobian,
        out.soles,
        out.yaw,
        out.com_vel,
    )
    feet_pass(bound, com_jacobian, points, contact_jacobian, soles, yaw, com_vel)
    k = points.shape[0]
    points_local, com, com_local, support_centre = (
        out.points_local,
        out.com,
        out.com_local,
        out.support_centre,
    )
    support_centre[:] = 0.0
    weight = 1.0 / n_feet  # `SupportRows.centre_weights` of every foot
    for f in range(n_feet):
        for i in range(3):
            support_centre[i] += weight * soles[f, i]
    mean_height = 0.0
    for j in range(k):
        for i in range(3):
            points_local[j, i] = points[j, i] - support_centre[i]
        mean_height += points_local[j, 2]
    mean_height /= k
    for i in range(3):
        com[i] = com_world[i]
        com_local[i] = com[i] - support_centre[i]
    points_xy = points_local[:, 0:2]

    m = monotone_chain(points_xy, hull, polygon)
    region_ok = region_handled(closed_form_region, polygon, m, cop_margin)
    excess = np.inf
    if region_ok:
        omega = math.sqrt(GRAVITY / max(com_local[2] - mean_height, MIN_COM_HEIGHT))
        capture = capture_point(com_local[:2], com_vel[:2], omega)
        x, y = project_cop(
            closed_form_region, points_xy, polygon[:m], cop_margin, capture[0], capture[1]
        )
        excess = math.hypot(capture[0] - x, capture[1] - y)

    extra = np.empty(actuated_v.shape[0])
    torso_attitude_into(bound, mean_angle(yaw), attitude_kp, attitude_kd, extra)
    force_to_torque_and_bias_into(
        contact_jacobian,
        actuated_v,
        joint_velocity,
        damping,
        extra,
        out.force_to_torque,
        out.tau_bias,
    )
    return m, region_ok, excess


@numba.njit(cache=True)
def balance_law(bound: DoubleSupportBound, com_des_height: float, m: int) -> bool:
    """Stage balance: eqs. (17)-(19), the CoP limited to its region (`balance_command`).

    The same kernels as `balance_command` (`gaf_and_cop`, `force_through_com`), with the
    region's projection of `project_cop` between them and no feed-forward. It reads r_C
    (support frame), its velocity, the points and the support centre from the tick's
    buffer, where `support_and_posture` wrote them, and writes the balance fields of
    `TickViews` there.

    Args:
        bound: the tick's arrays and settings (`DoubleSupportBound`): the gains, the CoP
            region, the buffer; this writes its `last_cop_world`.
        com_des_height: height of the target r_C-bar above the support centre [m].
        m: the valid rows of the support polygon's table (`support_and_posture`'s).

    Returns:
        Whether the region moved the CoP (cop_limited).
    """
    kp, kd, mass, closed_form_region = bound.balance
    polygon, cop_margin, last_cop_world = bound.polygon, bound.cop_margin, bound.last_cop_world
    out = tick_views(bound.work, bound.dims)
    com, com_vel, support_centre = out.com_local, out.com_vel, out.support_centre
    gaf_des, com_des, com_des_world = out.gaf_des, out.com_des, out.com_des_world
    cop_des, cop_unlimited, cop_des_world = out.cop_des, out.cop_unlimited, out.cop_des_world
    com_des[0], com_des[1], com_des[2] = 0.0, 0.0, com_des_height
    f_u, f_z, cop = gaf_and_cop(com, com_vel, com_des, kp, kd, mass, np.zeros(0), MIN_NORMAL_FORCE)
    out.f_u[:] = f_u
    cop_unlimited[:] = cop
    p_x, p_y = project_cop(
        closed_form_region,
        out.points_local[:, 0:2],
        polygon[:m],
        cop_margin,
        cop_unlimited[0],
        cop_unlimited[1],
    )
    limited = p_x != cop_unlimited[0] or p_y != cop_unlimited[1]
    if limited:
        gaf_des[0], gaf_des[1] = force_through_com(com, p_x, p_y, f_z)
    else:
        gaf_des[0], gaf_des[1] = f_u[0], f_u[1]
    gaf_des[2] = f_z
    cop_des[0], cop_des[1] = p_x, p_y
    for i in range(3):
        com_des_world[i] = support_centre[i] + com_des[i]
    for i in range(2):
        cop_des_world[i] = cop_des[i] + support_centre[i]
        last_cop_world[i] = cop_des_world[i]
    return limited


KERNELS = (
    tick_views,
    bind_double_support,
    feet_pass,
    torso_attitude_into,
    support_and_posture,
    balance_law,
)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    Path(inspect.getfile(kernel.py_func)).resolve()
    for kernel in (
        _attitude_torques,
        gaf_and_cop,
        project_along_ray,
        monotone_chain,
        project_one,
        place_feet_into,
        frame_orientation,
        force_to_torque_and_bias_into,
        capture_point,
    )
)
"""Source files of the kernels elsewhere that `KERNELS` call (a test keeps it complete)."""


def drop_stale_cache() -> bool:
    """Drop this module's cached kernels if a kernel they call has changed; whether it did
    (`wbc.kernel_cache.drop_stale_cache`)."""
    return kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)


drop_stale_cache()


def kinematics_fields(robot: RobotModel, v: np.ndarray) -> tuple:
    """The values of `KINEMATICS_FIELDS` for a robot: live views of its pinocchio data
    (the feet's joints, then the torso's parent joint; data.J, data.com), which follow
    each pass; a scratch for their placements; the tick's generalized velocity `v`
    (written before the pass); the feet as `RobotModel.update` passes them to
    `place_feet`; the torso (its frame in its joint, the coordinates that move it, its
    joints' velocity indices and actuated rows)."""
    placements = np.zeros((len(robot.joint_frames.rotations), 4, 4))
    placements[:, 3, 3] = 1.0
    return (
        robot.joint_frames,
        placements,
        robot.joint_jacobian,
        robot.data.com[0],
        v,
        tuple(robot.foot_geometry),
        (
            robot.torso_in_joint,
            robot.torso_chain,
            robot.actuated_v[robot.torso_joint_rows],
            robot.torso_joint_rows,
        ),
    )


class DoubleSupportTick:
    """`DisturbanceRejectionController.step` for double support with no step needed.

    Built once from a controller: its robot and settings (frozen) are read here; its
    state (stepping phase, trigger, crouch, last CoP, the distribution's) is read and
    advanced by each `step`, which returns the `ControlOutput` the staged path would,
    or None when this is not the common case.

    Args:
        controller: the controller whose ticks this runs.
    """

    def __init__(self, controller: DisturbanceRejectionController) -> None:
        robot, settings = controller.robot, controller.settings
        self._robot = robot
        k = len(robot.point_foot)
        # The polygon's table (support_and_posture writes it, balance_law reads it).
        self._polygon = np.empty((k, 5))
        # The tick's outputs, written in place (`TickViews`), and what is built on them.
        dims = np.array((k, robot.nv, len(robot.actuated_v), len(robot.foot_names)), np.int64)
        self._work = np.zeros(tick_buffer_size(*dims.tolist()))
        out = self._views = tick_views(self._work, dims)
        self._com_vel_xy = out.com_vel[:2]
        self._q, self._v = np.zeros(robot.nq), np.zeros(robot.nv)
        self._foot_row = {name: i for i, name in enumerate(robot.foot_names)}  # of soles
        self._last_cop_world = np.zeros(2)  # the controller's state, written by balance_law
        foot_of_point = robot.support_rows(robot.foot_names).foot_of_point
        self._torque_map = TorqueMap(out.force_to_torque, out.tau_bias, robot.effort_limit)
        self._request = DistributionRequest(
            out.points_local, foot_of_point, out.gaf_des, out.cop_des, settings.mu, self._torque_map
        )
        self._contacts = ContactSet(
            robot.foot_names, out.points, foot_of_point, out.support_centre, out.contact_jacobian
        )
        # The balance command on the same views, unlimited and limited (cop_limited).
        self._balance_commands = tuple(
            BalanceCommand(out.f_u, out.gaf_des, out.cop_des, out.cop_unlimited, lim, out.com_des)
            for lim in (False, True)
        )
        # The kernels' constant arrays and settings, held by the context alone.
        closed_form_region = settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE
        self._bound = bind_double_support(
            *kinematics_fields(robot, self._v),
            (
                robot.actuated_v,
                settings.damping,
                settings.attitude.kp,
                settings.attitude.kd,
                closed_form_region,
                settings.cop_margin,
            ),
            np.empty(k, dtype=np.intp),  # the hull's vertex indices
            self._polygon,
            (settings.gains.kp, settings.gains.kd, robot.total_mass, closed_form_region),
            settings.cop_margin,
            self._work,
            dims,
            self._last_cop_world,
        )

    def step(
        self,
        controller: DisturbanceRejectionController,
        reading: SensorReading,
        measured_normal_force: dict[str, float] | None,
        phase_updated: bool = False,
    ) -> ControlOutput | None:
        """One tick of `controller`, or None (state untouched) if it is not the common case.

        The common case: the stepping phase is double support (or there is no stepping),
        no foot is kept for a step already, and the capture point is within
        `capture_tolerance` of the CoP region (the step gate needs no step), on a support
        polygon the compiled projections handle. Or a step's last tick: the swing foot
        touches down now (`SteppingController.touches_down`) and the new double support
        is that case; the step then ends here (`SteppingController.land`), as the staged
        support stage would end it, before the tick goes on as a double-support one.

        Args:
            controller: the controller this was built from.
            reading: the robot's sensors.
            measured_normal_force: measured vertical GRF per foot [N] (the trigger, the
                touchdown).
            phase_updated: the phase machine has run in this tick already (the staged
                support stage of a touchdown): it is not run again.
        """
        robot, settings, stepping = self._robot, controller.settings, controller.stepping
        if controller.robot is not robot:
            raise ValueError("DoubleSupportTick: built from another controller")
        landing = False
        if stepping is not None:
            if measured_normal_force is None or stepping._kept is not None:
                return None
            if stepping.phase is not _DOUBLE_SUPPORT:
                if phase_updated or not stepping.touches_down(reading.time, measured_normal_force):
                    return None  # a foot swings: the single-support tick's
                landing = True
        # Stages sense and kinematics: pinocchio's pass, as in `RobotModel.update`.
        q, v = self._q, self._v
        write_configuration(reading, robot.actuated_q, robot.actuated_v, q, v)
        model, data = robot.model, robot.data
        com_jacobian = pin.jacobianCenterOfMass(model, data, q, False)
        bound, out = self._bound, self._views
        m, region_ok, excess = support_and_posture(bound, com_jacobian, reading.joint_velocity)
        if not region_ok:
            return None
        com_des_height = settings.com_height
        if stepping is not None:
            if excess > stepping.settings.capture_tolerance:
                return None  # the step gate: a step is needed
            # From here on the controller's state changes, as in its stages support and
            # balance: the phase machine (`update_phase` with no step needed and no foot
            # released: it stays in double support, or, landing, the step ends) and the
            # crouch.
            if landing:
                swing = self._foot_row[stepping.steps[-1].foot]
                stepping.land(reading.time, out.soles[swing])
            elif not phase_updated:
                stepping.hold_double_support(reading.time, measured_normal_force, self._com_vel_xy)
            com_des_height -= stepping.crouch_depth(reading.time)
        limited = balance_law(bound, com_des_height, m)
        # Stages distribution and torques, as in `step`.
        request = self._request
        call_start = time.perf_counter()
        distribution = controller.distribution.solve(request)
        distribution_call_s = time.perf_counter() - call_start
        tau_commanded, tau = out.tau_commanded, out.tau
        write_limited_joint_torques(self._torque_map, distribution.forces, tau_commanded, tau)
        controller._last_cop_world = self._last_cop_world  # state: not the buffer
        # ControlOutput's fields in their order, by position (keywords cost 0.6 us more).
        return ControlOutput(
            tau,
            tau_commanded,
            out.com,  # com_world
            out.com_vel,
            out.com_des_world,
            self._contacts,
            self._balance_commands[limited],  # balance
            distribution,
            self._torque_map,
            _DOUBLE_SUPPORT,  # phase
            None,  # swing_target
            KinematicState(
                out.com,
                out.com_vel,
                com_jacobian,
                out.points,
                out.contact_jacobian,
                out.soles,
                tuple(out.yaw.tolist()),
            ),
            request,
            distribution_call_s,
        )
