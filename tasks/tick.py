"""The controller tick's numbers, compiled, one implementation for every phase (the phases
differ in the layout's data, tasks/support.py): `support`, `balance`, `posture`, `torques` on
one `TickContext` (docs/equations.md, "One tick"). `Tick`'s arrays hold the last tick until
the next one rewrites them."""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin
from numba.experimental import structref

from tasks import cop_region
from tasks.attitude import AttitudeGains, _attitude_torques, mean_angle, rotation_vector
from tasks.balance import (
    GRAVITY,
    MIN_COM_HEIGHT,
    MIN_NORMAL_FORCE,
    BalanceCommand,
    force_through_com,
    gaf_and_cop,
)
from tasks.centroidal import CentroidalGains
from tasks.cop_region import project_cop
from tasks.posture import CALLEE_FILES as POSTURE_CALLEE_FILES
from tasks.posture import (
    PostureGains,
    attitude_model,
    pelvis_couple_torques,
    posture_gains,
    posture_moments,
    stop_gains,
    stop_torque,
)
from tasks.settings import ControllerSettings
from tasks.stepping import SteppingSettings, SwingTarget
from tasks.support import SupportLayout
from tasks.swing_leg import (
    BRAKE_FRACTION,
    inertia_shaped,
    limit_bounds,
    range_budget,
    saturation_scale,
    within_ranges,
)
from tasks.torso_strategy import strategy_field
from wbc import kernel_cache
from wbc.config.scenario import CentroidalScope, CopLimit
from wbc.distribution.hull import hull_vertices
from wbc.distribution.types import DistributionRequest, TorqueMap
from wbc.kernel_context import ContextType, KernelContext
from wbc.model.foot_kinematics import gather_placements, joint_frames, place_feet_into
from wbc.model.frame_kinematics import frame_orientation
from wbc.model.mass_matrix import symmetric_block
from wbc.model.momentum import angular_momentum_into, model_bodies
from wbc.model.robot_model import RobotModel
from wbc.model.stance import solve_stance


@structref.register
class TickContextType(ContextType):
    """numba type of `TickContext`."""


class TickContext(KernelContext):
    """Everything the tick kernels read and write, bound once (wbc/kernel_context.py): the
    `FIELDS`, from the sources `Tick.__init__` names (K contact points, F feet, L layouts,
    n_a actuated joints):

    - `placements` (F + 2, 4, 4): the world placements of the feet's joints, the torso's and
      the base's parent joints (from data.oMi); `mass_matrix` (upper triangle) and
      `gravity`: the dynamics Data's, written in single support (`Tick.dynamics_pass`).
    - per layout (tasks/support.py), one row each padded to K points: `layout_points`
      (L, K), `layout_feet` (L, F) (-1 beyond the supporting feet); written per layout:
      `points_local` (L, K, 3), `points_xy` (L, K, 2), `region_xy` (L, K, 2) the points
      whose hull is the CoP region (`points_xy`, but for a foot landing), `hull` (L, K),
      `polygon` (L, K, 5), its vertex count `layout_m` (L,), and `force_to_torque`
      (L, n_a 3 K), layout s's (n_a, 3 k) map, row-major, in its first n_a 3 k entries.
    - `landing` (2,): the foot that landed last (-1: none) and the share a of the load it
      may carry (1: any), which shrinks the CoP region (`support`); `gate_excess` (1,) the
      capture point's distance from its CoP region, `support`'s return value.
    - `footprints` (F, 2): each supporting foot's floor (the height of its lowest point)
      and yaw when it became a support (NaN: not supporting); `lifted` (F + 1,): 1 where a
      supporting foot's highest point is more than `footing`'s lift above that floor, and
      last, 1 when the footprint hold acts this tick (`_footing`); `footing`: (the hold on,
      that lift [m], the swing's touchdown height [m], `footing_field`).
    - the tick's: `points` (K, 3), `contact_jacobian` (3 K, nv), `soles` (F, 3), `yaw`
      (F,), `foot_load` (F,) each foot's normal force in the last `torques` (the shares of
      the couple on the pelvis); `extra` (inside eq. 16's bias), `superimposed` (after it).
    """

    __slots__ = ()


FIELDS = (  # noqa: SIM905 (one name per line would be 81 lines)
    "joint_rotations joint_translations placements joint_jacobian com_jacobian com_world "
    "mass_matrix gravity actuated_v chain offsets point_foot sole_offsets sole_axes sole_rotations "
    "torso_in_joint torso_chain torso_v torso_rows base_in_joint leg_v leg_rows damping "
    "effort_limit balance_kp balance_kd mass attitude centroidal closed_form_region cop_margin "
    "swing trunk pelvis layout_k layout_points layout_feet layout_centre_weights layout_zero_v "
    "layout_swing layout_stance layout_m points_local points_xy hull polygon force_to_torque v "
    "points contact_jacobian soles yaw com com_vel support_centre com_local f_u gaf_des com_des "
    "com_des_world cop_des cop_unlimited cop_des_world extra superimposed tau_bias tau_commanded "
    "tau foot_load posture_acts posture_stiffness posture_damping angular_momentum moment_des "
    "bodies twists q actuated_q swing_motion swing_rotation strategy region_xy landing "
    "joint_range swing_ranges gate_excess stop_gains footprints lifted footing"
).split()
structref.define_proxy(TickContext, TickContextType, FIELDS)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def bind_tick(*fields):
    """The `TickContext` of `fields`, in the order of `FIELDS` (a cached constructor)."""
    return TickContext(*fields)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def support(ctx, s: int, kinematics: bool) -> float:
    """With `kinematics` (again without it when the decisions change the layout): every
    contact point r_Sj and its rows of J_S = d(r_Sj - r_C)/dv (eq. 16), the soles, their
    yaws, the CoM velocity (and k, for the centroidal moment) from pinocchio's pass. Then
    layout s's support: its centre (the origin of Sigma_W, III-A), the points and the CoM
    relative to it, its polygon; returns the LIPM capture point's distance from its CoP
    region [m] (the step gate)."""
    if kinematics:
        gather_placements(ctx.joint_rotations, ctx.joint_translations, ctx.placements)
        place_feet_into(
            ctx.placements[: ctx.sole_offsets.shape[0]],
            ctx.joint_jacobian,
            ctx.com_jacobian,
            ctx.v,
            ctx.chain,
            ctx.offsets,
            ctx.point_foot,
            ctx.sole_offsets,
            ctx.sole_axes,
            ctx.points,
            ctx.contact_jacobian,
            ctx.soles,
            ctx.yaw,
            ctx.com_vel,
        )
        for i in range(3):
            ctx.com[i] = ctx.com_world[i]
        if ctx.centroidal[0]:
            _angular_momentum(ctx)
        else:
            ctx.angular_momentum[:] = np.nan  # unless the yaw moment needs it (`posture`)
    k, index, weights = ctx.layout_k[s], ctx.layout_points[s], ctx.layout_centre_weights[s]
    soles, points, centre, com_local = ctx.soles, ctx.points, ctx.support_centre, ctx.com_local
    local, xy = ctx.points_local[s][:k], ctx.points_xy[s][:k]
    centre[:] = 0.0
    for f in range(soles.shape[0]):
        for i in range(3):
            centre[i] += weights[f] * soles[f, i]
    mean_height = 0.0
    for n in range(k):
        for i in range(3):
            local[n, i] = points[index[n], i] - centre[i]
        xy[n, 0], xy[n, 1] = local[n, 0], local[n, 1]
        mean_height += local[n, 2] / k
    for i in range(3):
        com_local[i] = ctx.com[i] - centre[i]
    hull, polygon, region = ctx.hull[s][:k], ctx.polygon[s][:k], ctx.region_xy[s][:k]
    m = hull_vertices(xy, hull, polygon)
    # The step gate: the LIPM capture point x_C + v / omega, omega = sqrt(g / z), z the CoM
    # height above the points, against the region the balance law may put the CoP in.
    omega = math.sqrt(GRAVITY / max(com_local[2] - mean_height, MIN_COM_HEIGHT))
    c_x = com_local[0] + ctx.com_vel[0] / omega
    c_y = com_local[1] + ctx.com_vel[1] / omega
    x, y = project_cop(ctx.closed_form_region, xy, hull, polygon, m, ctx.cop_margin, c_x, c_y)
    for n in range(k):
        region[n, 0], region[n, 1] = xy[n, 0], xy[n, 1]
    # A foot just landed carries a share a < 1 of the load at most: the CoP region is the
    # other feet's and the landing foot's points pulled towards their centre by 1 - a
    # (the points of sum_j w_j r_j with the landing foot's weights summing to a or less).
    landing, share = int(ctx.landing[0]), ctx.landing[1]
    if landing >= 0 and share < 1.0 and _every_foot(ctx, s):
        o_x, o_y, n_other = 0.0, 0.0, 0
        for n in range(k):
            if ctx.point_foot[index[n]] != landing:
                o_x, o_y, n_other = o_x + xy[n, 0], o_y + xy[n, 1], n_other + 1
        o_x, o_y = o_x / n_other, o_y / n_other
        for n in range(k):
            if ctx.point_foot[index[n]] == landing:
                region[n, 0] = o_x + share * (xy[n, 0] - o_x)
                region[n, 1] = o_y + share * (xy[n, 1] - o_y)
        m = hull_vertices(region, hull, polygon)
    ctx.layout_m[s] = m
    ctx.gate_excess[0] = math.hypot(c_x - x, c_y - y)
    _footing(ctx, s)
    return ctx.gate_excess[0]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _heights(ctx, f: int) -> tuple[float, float]:
    """The heights of foot f's lowest and highest contact points (world z) [m]."""
    lowest, highest = np.inf, -np.inf
    for p in range(ctx.points.shape[0]):
        if ctx.point_foot[p] == f:
            lowest, highest = min(lowest, ctx.points[p, 2]), max(highest, ctx.points[p, 2])
    return lowest, highest


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _footing(ctx, s: int) -> None:
    """Layout s's supporting feet on their footprints (`footprints`, `lifted`): a foot that
    becomes a support leaves its footprint where it stands, the floor's height at its
    lowest point and its yaw; it is lifted while its highest point is more than the lift
    above that floor. The hold acts (the last entry of `lifted`) where every foot supports,
    one is lifted and no step is needed (the capture point inside its region)."""
    hold, lift = ctx.footing[0], ctx.footing[1]
    feet, n_feet, prints = ctx.layout_feet[s], ctx.soles.shape[0], ctx.footprints
    holds = hold and _every_foot(ctx, s) and ctx.gate_excess[0] == 0.0
    ctx.lifted[n_feet] = 0.0
    for f in range(n_feet):
        supports = False
        for n in range(feet.shape[0]):
            supports = supports or feet[n] == f
        ctx.lifted[f] = 0.0
        if not supports:
            prints[f, :] = np.nan
            continue
        lowest, highest = _heights(ctx, f)
        if math.isnan(prints[f, 0]):
            prints[f, 0], prints[f, 1] = lowest, ctx.yaw[f]
        if highest - prints[f, 0] > lift:
            ctx.lifted[f] = 1.0
            if holds:
                ctx.lifted[n_feet] = 1.0


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _angular_momentum(ctx) -> None:
    """k, the centroidal angular momentum about the CoM, from pinocchio's pass: every tick
    for the centroidal moment, only while a foot swings for the yaw moment alone."""
    angular_momentum_into(
        ctx.bodies, ctx.joint_jacobian, ctx.v, ctx.com, ctx.twists, ctx.angular_momentum
    )


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _every_foot(ctx, s: int) -> bool:
    """Whether every foot supports in layout s."""
    return ctx.layout_feet[s][ctx.layout_feet.shape[1] - 1] >= 0


_FREE, _STEPPING, _ALWAYS = 0, 1, 2
"""The context's codes of `CentroidalScope` (`centroidal_field`)."""
_SCOPE_CODES = {
    CentroidalScope.FREE: _FREE,
    CentroidalScope.STEPPING: _STEPPING,
    CentroidalScope.ALWAYS: _ALWAYS,
}


@numba.njit(cache=True, no_cfunc_wrapper=True)
def balance(ctx, s: int, com_des_height: float, com_des_rate: float) -> bool:
    """Eqs. (17)-(19) on layout s's support (`gaf_and_cop`), the CoP limited to its region
    and, where limited, the GAF of eq. (18) through the CoM; whether the limit moved the CoP.
    Then the horizontal GAF moves, the CoP kept, so that the ground's moment about the CoM is
    `moment_des`: the torso strategy's (every foot supporting, the CoP limited) or the
    centroidal moment's (by its `scope`; docs/equations.md, "Centroidal moment").

    Args:
        com_des_height: height of r_C-bar above the support centre [m].
        com_des_rate: its rate [m/s] (the crouch's; `gaf_and_cop`).
    """
    m, k = ctx.layout_m[s], ctx.layout_k[s]
    com, com_des = ctx.com_local, ctx.com_des
    com_des[0], com_des[1], com_des[2] = 0.0, 0.0, com_des_height
    f_u, f_z, cop = gaf_and_cop(
        com, ctx.com_vel, com_des, com_des_rate, ctx.balance_kp, ctx.balance_kd, ctx.mass,
        MIN_NORMAL_FORCE,
    )  # fmt: skip
    p_x, p_y = project_cop(
        ctx.closed_form_region, ctx.region_xy[s][:k], ctx.hull[s][:k], ctx.polygon[s][:k], m,
        ctx.cop_margin, cop[0], cop[1],
    )  # fmt: skip
    limited = p_x != cop[0] or p_y != cop[1]
    gaf = ctx.gaf_des
    if limited:
        gaf[0], gaf[1] = force_through_com(com, p_x, p_y, f_z)
    else:
        gaf[0], gaf[1] = f_u[0], f_u[1]
    gaf[2] = f_z
    moment = ctx.moment_des
    moment[:] = 0.0
    on, kp_x, kp_y, kd, scope = ctx.centroidal
    strategy, row, inertia, lower, upper, effort = ctx.strategy
    every_foot = _every_foot(ctx, s)
    z = max(com[2], MIN_COM_HEIGHT)
    asked = True
    if strategy and limited and every_foot:
        # eq. (17)'s horizontal GAF whole at the limited CoP: its moment along the torso
        # joint's horizontal world axis u, within the joint's budget
        col, q_row = ctx.actuated_v[row], ctx.actuated_q[row]
        axis = ctx.joint_jacobian[3:6, col]
        norm = max(math.hypot(axis[0], axis[1]), 1e-12)
        u_x, u_y = axis[0] / norm, axis[1] / norm
        low, high = range_budget(ctx.q[q_row], ctx.v[col], inertia, lower, upper, effort)
        along = z * (f_u[1] - gaf[1]) * u_x - z * (f_u[0] - gaf[0]) * u_y
        along = min(max(along, low), high)
        moment[0], moment[1] = along * u_x, along * u_y
    elif on and (
        (ctx.layout_swing[s] < 0 and not limited)
        or scope == _ALWAYS
        or (scope == _STEPPING and (ctx.layout_swing[s] >= 0 or ctx.gate_excess[0] > 0.0))
    ):
        # m = -K theta - D k about x and y, theta the pelvis' tilt from upright at its yaw
        base = _rotation(ctx.placements[ctx.sole_offsets.shape[0] + 1], ctx.base_in_joint)
        tilt = _rotation_error(base, _yaw_rotation(math.atan2(base[1, 0], base[0, 0])))
        k_am = ctx.angular_momentum
        moment[0] = -kp_x * tilt[0] - kd * k_am[0]
        moment[1] = -kp_y * tilt[1] - kd * k_am[1]
    else:
        asked = False
    if asked:
        gaf[0] -= moment[1] / z
        gaf[1] += moment[0] / z
    centre = ctx.support_centre
    for i in range(3):
        ctx.f_u[i] = f_u[i]
        ctx.com_des_world[i] = centre[i] + com_des[i]
    ctx.cop_unlimited[0], ctx.cop_unlimited[1] = cop[0], cop[1]
    ctx.cop_des[0], ctx.cop_des[1] = p_x, p_y
    ctx.cop_des_world[0], ctx.cop_des_world[1] = p_x + centre[0], p_y + centre[1]
    return limited


@numba.njit(cache=True, no_cfunc_wrapper=True)
def sole_jacobian(ctx, f: int) -> np.ndarray:
    """(6, nv) world-aligned Jacobian of foot f's sole centre, linear rows first (as
    pinocchio's getFrameJacobian(LOCAL_WORLD_ALIGNED)): under coordinate c in the foot's
    chain the sole moves at v_c + w_c x r and turns at w_c (data.J's twist of c)."""
    J, chain, r = ctx.joint_jacobian, ctx.chain, ctx.soles[f]
    out = np.zeros((6, J.shape[1]))
    for col in range(J.shape[1]):
        if chain[f, col]:
            w0, w1, w2 = J[3, col], J[4, col], J[5, col]
            out[0, col] = J[0, col] + w1 * r[2] - w2 * r[1]
            out[1, col] = J[1, col] + w2 * r[0] - w0 * r[2]
            out[2, col] = J[2, col] + w0 * r[1] - w1 * r[0]
            out[3, col], out[4, col], out[5, col] = w0, w1, w2
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _rotation(placement: np.ndarray, in_joint: np.ndarray) -> np.ndarray:
    """(3, 3) world rotation of a frame: its joint's (placement's) times its own in it."""
    out = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for n in range(3):
                out[i, j] += placement[i, n] * in_joint[n, j]
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _rotation_error(rotation: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """log(R R_des^T) of two (3, 3) rotations, as a rotation vector (`rotation_vector`)."""
    return rotation_vector(_rotation(rotation, np.ascontiguousarray(desired.T)))


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _yaw_rotation(yaw: float) -> np.ndarray:
    """(3, 3) rotation by yaw about world z."""
    out = np.zeros((3, 3))
    out[0, 0], out[1, 1], out[2, 2] = math.cos(yaw), math.cos(yaw), 1.0
    out[1, 0], out[0, 1] = math.sin(yaw), -math.sin(yaw)
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _sole_pd(ctx, f, position, velocity, acceleration, rotation, floor):
    """The swing's task-space PD (tasks/swing_leg.py, `swing`'s gains) of foot f's sole
    towards a pose: position, velocity, acceleration (3,) and rotation (3, 3), world.
    Within `footing`'s touchdown height above `floor` [m] (NaN: never), going down, it
    holds the sole at rest across the floor instead (no position error, no feed-forward).
    Returns the task (6,): a desired acceleration (inertia-shaped) or [force; moment];
    the leg's torques; the sole Jacobian's leg columns and the leg's mass block (or an
    empty one, plain PD)."""
    leg_v, v = ctx.leg_v[f], ctx.v
    jacobian = sole_jacobian(ctx, f)
    twist = np.zeros(6)
    for r in range(6):
        for c in range(v.shape[0]):
            twist[r] += jacobian[r, c] * v[c]
    rot_error = _rotation_error(_rotation(ctx.placements[f], ctx.sole_rotations[f]), rotation)
    inertia, frequency, ratio, max_mass, kp_pos, kd_pos, kp_rot, kd_rot = ctx.swing
    touchdown = ctx.footing[2]
    alighting = touchdown > 0.0 and twist[2] < 0.0 and _heights(ctx, f)[0] - floor < touchdown
    leg_jacobian = jacobian[:, leg_v]
    task = np.empty(6)
    ww, zw = frequency * frequency, 2.0 * ratio * frequency
    for i in range(3):
        e_pos, e_vel, ahead = position[i] - ctx.soles[f, i], velocity[i] - twist[i], acceleration[i]
        if alighting and i < 2:
            e_pos, e_vel, ahead = 0.0, -twist[i], 0.0
        if inertia:
            task[i] = ahead + ww * e_pos + zw * e_vel
            task[3 + i] = -ww * rot_error[i] - zw * twist[3 + i]
        else:
            task[i] = kp_pos * e_pos + kd_pos * e_vel
            task[3 + i] = -kp_rot * rot_error[i] - kd_rot * twist[3 + i]
    if inertia:
        mass = symmetric_block(ctx.mass_matrix, leg_v)
        return task, inertia_shaped(leg_jacobian, mass, task, max_mass), leg_jacobian, mass
    pd = np.zeros(leg_v.shape[0])
    for c in range(leg_v.shape[0]):
        for r in range(6):
            pd[c] += leg_jacobian[r, c] * task[r]
    return task, pd, leg_jacobian, np.zeros((0, 0))


FOOTPRINT_LIFT = 0.003
"""A supporting foot is off its footprint once a point of it is this far above the floor
under it [m]: far above what the points of a flat, loaded foot differ by (CB and G1 at
rest: 0, 0.6 mm into MuJoCo's floor; CB's `side_push_hip_20Ns`: 0.5 mm), far below the
7-47 mm the lifted feet reached in the paper-stance stepping sweep."""


YAW_AXIS_COSINE = math.cos(math.radians(30.0))
"""A torso joint whose axis is within 30 deg of the vertical is a yaw joint (the yaw
momentum's, `SteppingSettings.yaw_momentum_time`)."""


@numba.njit(cache=True, no_cfunc_wrapper=True)
def posture(ctx, s: int, recovering: bool):
    """The torques superimposed on eq. (16) for layout s (III-A, III-B), and its map
    (docs/equations.md, eq. 16's row); `recovering`: a step recovery is under way.

    Into `extra`: the torso attitude PD (or the posture objective's or the torso strategy's
    moment), a swinging foot's PD and gravity, the couple on the pelvis through the
    supporting legs, the hold off the stops (`stop_torque`); into `superimposed`, added after
    the distribution so the QP does not bend the forces for it: the trunk hold. The map:
    force_to_torque = -J_S[:, actuated]^T, tau_bias = extra - D q' (eq. 10), saturated.
    """
    extra, superimposed, placements = ctx.extra, ctx.superimposed, ctx.placements
    n_feet = ctx.sole_offsets.shape[0]
    feet, n_feet_s = ctx.layout_feet[s], 0
    while n_feet_s < feet.shape[0] and feet[n_feet_s] >= 0:
        n_feet_s += 1
    heading = mean_angle(ctx.yaw, feet[:n_feet_s])  # of the supporting soles
    torso_rotation, torso_jacobian = frame_orientation(
        placements[n_feet], ctx.torso_in_joint, ctx.joint_jacobian, ctx.torso_chain
    )
    base_rotation = _rotation(placements[n_feet + 1], ctx.base_in_joint)
    # The balance task first (docs/equations.md, "Posture"): with the CoP at the region's
    # edge the objective yields to the PD (or the torso strategy) but for its yaw moment on
    # the torso and, while recovering, the pelvis' damping; its couple on the pelvis moves
    # the CoP by (-m_y, m_x) / f_zP, only within the region.
    free = ctx.cop_des[0] == ctx.cop_unlimited[0] and ctx.cop_des[1] == ctx.cop_unlimited[1]
    flywheel = not free and (ctx.moment_des[0] != 0.0 or ctx.moment_des[1] != 0.0)
    acts = ctx.posture_acts[s] and (free or flywheel)
    torso_yaw = ctx.posture_acts[s] and not acts  # limited: the torso's yaw alone
    damped = torso_yaw and recovering  # and the pelvis' damping
    pelvis_moment, torso_moment = np.zeros(3), np.zeros(3)
    if acts or torso_yaw:
        base_omega, torso_omega = np.zeros(3), np.zeros(3)
        for i in range(3):
            for j in range(3):
                base_omega[i] += base_rotation[i, j] * ctx.v[3 + j]
            for col in range(ctx.v.shape[0]):
                torso_omega[i] += torso_jacobian[i, col] * ctx.v[col]
        pelvis_moment, torso_moment = posture_moments(
            base_rotation, base_omega, torso_rotation, torso_omega, heading,
            ctx.posture_stiffness, ctx.posture_damping,
        )  # fmt: skip
    held = np.zeros(3)
    if torso_yaw:  # the pelvis held upright against the torso: -Q_pelvis on the torso
        held[0] = torso_moment[0] - pelvis_moment[0]
        held[1] = torso_moment[1] - pelvis_moment[1]
        pelvis_moment[:] = 0.0
        torso_moment[0], torso_moment[1] = 0.0, 0.0
    if damped:  # -C theta' on the pelvis alone: Q_pelvis + Q_torso less Q_torso, K = 0
        on_pelvis, on_torso = posture_moments(
            base_rotation, base_omega, torso_rotation, torso_omega, heading,
            np.zeros((6, 6)), ctx.posture_damping,
        )  # fmt: skip
        pelvis_moment[0], pelvis_moment[1] = on_pelvis[0] - on_torso[0], on_pelvis[1] - on_torso[1]
    if acts or damped:
        f_z, k = ctx.gaf_des[2], ctx.layout_k[s]
        x = ctx.cop_des[0] - pelvis_moment[1] / f_z
        y = ctx.cop_des[1] + pelvis_moment[0] / f_z
        x, y = project_cop(
            ctx.closed_form_region, ctx.region_xy[s][:k], ctx.hull[s][:k], ctx.polygon[s][:k],
            ctx.layout_m[s], ctx.cop_margin, x, y,
        )  # fmt: skip
        pelvis_moment[0] = f_z * (y - ctx.cop_des[1])
        pelvis_moment[1] = -f_z * (x - ctx.cop_des[0])
    if flywheel:
        for i in range(3):
            torso_moment[i] = ctx.moment_des[i]
    kp, kd = (0.0, 0.0) if acts or flywheel else ctx.attitude
    attitude = _attitude_torques(
        torso_rotation, torso_jacobian, ctx.v, ctx.torso_v, heading, kp, kd, torso_moment
    )
    if torso_yaw:  # each torso joint's share J^T held within its budget, I from its stop
        for n in range(ctx.torso_rows.shape[0]):
            a, hold = ctx.torso_rows[n], 0.0
            for i in range(3):
                hold += torso_jacobian[i, ctx.torso_v[n]] * held[i]
            stiffness, damping = ctx.stop_gains[a, 0], ctx.stop_gains[a, 1]  # I/T^2, 2 I/T
            if stiffness > 0.0:
                low, high = range_budget(
                    ctx.q[ctx.actuated_q[a]], ctx.v[ctx.torso_v[n]],
                    damping**2 / (4.0 * stiffness), ctx.joint_range[a, 0],
                    ctx.joint_range[a, 1], ctx.effort_limit[a],
                )  # fmt: skip
                attitude[n] += min(max(hold, low), high)
    extra[:] = 0.0
    superimposed[:] = 0.0
    for n in range(ctx.torso_rows.shape[0]):
        extra[ctx.torso_rows[n]] = attitude[n]
    swing = ctx.layout_swing[s]
    if swing >= 0:
        # The swing leg's PD (tasks/swing_leg.py), scaled as a whole to the effort limits;
        # across the floor at rest from the touchdown height down (`footing`).
        leg_v, rows, v = ctx.leg_v[swing], ctx.leg_rows[swing], ctx.v
        motion, floor = ctx.swing_motion, ctx.footprints[ctx.layout_stance[s], 0]
        task, pd, leg_jacobian, mass = _sole_pd(
            ctx, swing, motion[0], motion[1], motion[2], ctx.swing_rotation, floor
        )
        if ctx.swing[0] and ctx.swing_ranges:
            n_leg, frequency = leg_v.shape[0], ctx.swing[1]
            q_leg, v_leg = np.empty(n_leg), np.empty(n_leg)
            for j in range(n_leg):
                q_leg[j], v_leg[j] = ctx.q[ctx.actuated_q[rows[j]]], v[leg_v[j]]
            pd = within_ranges(
                leg_jacobian, mass, task, pd, q_leg, v_leg, ctx.joint_range[rows, 0],
                ctx.joint_range[rows, 1], ctx.effort_limit[rows], 1.0 / frequency,
            )  # fmt: skip
        n_leg = leg_v.shape[0]
        base, limit = np.empty(n_leg), ctx.effort_limit[rows]
        for j in range(n_leg):
            a = rows[j]
            base[j] = extra[a] + ctx.gravity[leg_v[j]] - ctx.damping[a] * v[ctx.actuated_v[a]]
        scale = saturation_scale(base, pd, limit)
        for j in range(n_leg):
            a = rows[j]
            extra[a] = ctx.gravity[leg_v[j]] + extra[a] + pd[j] * scale
        trunk_on, trunk_kp, trunk_kd, yaw_time = ctx.trunk
        # The yaw moment on the upper body that takes the robot's yaw momentum (the swing
        # leg's) off the stance foot: m_z = -k_z / T about the vertical.
        yaw_moment = 0.0
        if yaw_time > 0.0:
            if not ctx.centroidal[0]:
                _angular_momentum(ctx)
            yaw_moment = -ctx.angular_momentum[2] / yaw_time
        for a in ctx.torso_rows:
            col = ctx.actuated_v[a]
            q_a, v_a = ctx.q[ctx.actuated_q[a]], v[col]
            hold = -trunk_kp * q_a - trunk_kd * v_a if trunk_on else 0.0
            axis_z = torso_jacobian[2, col]  # the joint's axis in the world, its z
            if yaw_time > 0.0 and abs(axis_z) > YAW_AXIS_COSINE:
                # In the trunk hold's stead, within what the joint can brake before its
                # ends (as the swing's joints, `within_ranges`) over T.
                inertia = ctx.mass_matrix[col, col]
                brake = BRAKE_FRACTION * ctx.effort_limit[a] / inertia
                low, high = limit_bounds(
                    q_a, v_a, ctx.joint_range[a, 0], ctx.joint_range[a, 1], brake, yaw_time
                )
                hold = min(max(axis_z * yaw_moment, inertia * low), inertia * high)
            superimposed[a] = hold
    # The couple on the pelvis through the supporting legs (tasks/posture.py): the
    # objective's where every foot supports, the yaw hold's while a foot swings (about the
    # vertical only: a tilting couple would tip the stance foot).
    kp_yaw, kd_yaw = ctx.pelvis[s]
    if acts or damped or kp_yaw != 0.0:
        if not acts:
            yaw_error = _rotation_error(base_rotation, _yaw_rotation(heading))[2]
            yaw_rate = 0.0
            for j in range(3):
                yaw_rate += base_rotation[2, j] * ctx.v[3 + j]
            pelvis_moment[2] = -kp_yaw * yaw_error - kd_yaw * yaw_rate
        # Each foot's share in proportion to the normal force the distribution gave it on
        # the last tick: every foot's CoP then moves by the same couple / f_zP, and a foot
        # the distribution barely loads is not tipped over by it.
        load = 0.0
        for n in range(n_feet_s):
            load += max(ctx.foot_load[feet[n]], 0.0)
        for f in feet[:n_feet_s]:
            weight = (
                max(ctx.foot_load[f], 0.0) / load if load > 0.0 else ctx.layout_centre_weights[s][f]
            )
            share = weight * pelvis_moment
            hold = pelvis_couple_torques(sole_jacobian(ctx, f), ctx.leg_v[f], base_rotation, share)
            for j in range(hold.shape[0]):
                extra[ctx.leg_rows[f][j]] += hold[j]
    if ctx.lifted[n_feet] != 0.0:  # the footprint hold: a lifted supporting foot set down
        at_rest = np.zeros(3)
        for f in feet[:n_feet_s]:
            if ctx.lifted[f] != 0.0:
                down = np.array([ctx.soles[f, 0], ctx.soles[f, 1], ctx.footprints[f, 0]])
                flat = _yaw_rotation(ctx.footprints[f, 1])
                _, hold, _, _ = _sole_pd(ctx, f, down, at_rest, at_rest, flat, np.nan)
                for j in range(hold.shape[0]):
                    extra[ctx.leg_rows[f][j]] += hold[j]
    for n in range(n_feet_s):  # the posture objective holds the supporting legs off stops
        rows, leg_v = ctx.leg_rows[feet[n]], ctx.leg_v[feet[n]]
        for j in range(rows.shape[0]):
            a = rows[j]
            extra[a] += stop_torque(
                ctx.q[ctx.actuated_q[a]], ctx.v[leg_v[j]], ctx.joint_range[a, 0],
                ctx.joint_range[a, 1], ctx.stop_gains[a, 0], ctx.stop_gains[a, 1],
            )  # fmt: skip
    k, index, zero_v = ctx.layout_k[s], ctx.layout_points[s], ctx.layout_zero_v[s]
    force_to_torque, jacobian = ctx.force_to_torque[s], ctx.contact_jacobian  # row-major
    for a in range(ctx.actuated_v.shape[0]):
        col = ctx.actuated_v[a]
        for n in range(k):
            for i in range(3):
                force_to_torque[3 * k * a + 3 * n + i] = (
                    0.0 if zero_v[col] else -jacobian[3 * index[n] + i, col]
                )
        limit = ctx.effort_limit[a]
        bias = extra[a] - ctx.damping[a] * ctx.v[col]
        ctx.tau_bias[a] = min(max(bias, -limit), limit)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def torques(ctx, s: int, forces: np.ndarray) -> None:
    """Eq. (16) for the (k, 3) forces of layout s, within the effort limits by construction
    (docs/equations.md, eq. 16's row): tau_bias, then force_to_torque f with `forces` scaled
    in place by the largest sigma <= 1 that fits (`saturation_scale`; the forces logged are
    those sent), then the trunk hold in what is left."""
    force_to_torque, n_rows = ctx.force_to_torque[s], 3 * ctx.layout_k[s]  # row-major
    n_a = ctx.tau.shape[0]
    total = np.zeros(n_a)
    for a in range(n_a):
        for r in range(n_rows):
            total[a] += force_to_torque[n_rows * a + r] * forces[r // 3, r % 3]
    sigma = saturation_scale(ctx.tau_bias, total, ctx.effort_limit)
    if sigma < 1.0:
        for n in range(ctx.layout_k[s]):
            for i in range(3):
                forces[n, i] *= sigma
    ctx.foot_load[:] = 0.0
    for n in range(ctx.layout_k[s]):
        ctx.foot_load[ctx.point_foot[ctx.layout_points[s][n]]] += forces[n, 2]
    for a in range(n_a):
        limit = ctx.effort_limit[a]
        below = ctx.tau_bias[a] + sigma * total[a]
        hold = min(max(ctx.superimposed[a], -limit - below), limit - below)
        sent = min(max(below + hold, -limit), limit)  # the last rounding only
        ctx.tau_commanded[a] = sent
        ctx.tau[a] = sent


KERNELS = (bind_tick, support, balance, sole_jacobian, _rotation, _rotation_error, _yaw_rotation)
KERNELS += (_every_foot, posture, torques)
"""The compiled kernels of this module."""

_CALLEES = (_attitude_torques, gaf_and_cop, project_cop, inertia_shaped, pelvis_couple_torques)
_CALLEES += (posture_moments, hull_vertices, place_feet_into, frame_orientation, symmetric_block)
_CALLEES += (stop_torque, angular_momentum_into, within_ranges, limit_bounds, range_budget)
_FILES = {Path(inspect.getfile(kernel.py_func)).resolve() for kernel in _CALLEES}
CALLEE_FILES = tuple(sorted(_FILES | {*cop_region.CALLEE_FILES, *POSTURE_CALLEE_FILES}))
"""Source files of the kernels elsewhere that `KERNELS` call, directly or through
cop_region.py's and posture.py's (a test keeps it complete)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)


def centroidal_field(gains: CentroidalGains | None) -> tuple[bool, float, float, float, int]:
    """The context's `centroidal`: (on, K_x, K_y [N m/rad], D [1/s], the scope's code) of
    the centroidal moment (tasks/centroidal.py); off: zeros."""
    if gains is None:
        return (False, 0.0, 0.0, 0.0, _FREE)
    kp, kd = gains.kp, float(gains.kd)
    return (True, float(kp[0]), float(kp[1]), kd, _SCOPE_CODES[gains.scope])


def swing_fields(stepping: SteppingSettings | None) -> dict[str, tuple]:
    """The context's `swing` and `trunk` fields: (inertia-shaped, frequency [rad/s],
    damping ratio, max mass [kg], kp, kd, kp_rot, kd_rot) of the swing PD (`SwingGains`),
    and (on, kp, kd, T) of the trunk hold and the torso's yaw moment -k_z / T (T 0: none;
    off: zeros)."""
    off = (False, 0.0, 0.0, 0.0)
    if stepping is None:
        return {"swing": (False, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0), "trunk": off}
    g, t = stepping.gains, stepping.trunk
    shaped = g.frequency is not None
    swing = (shaped, g.frequency if shaped else 0.0, g.damping_ratio, g.max_mass, g.kp, g.kd)
    yaw_time = float(stepping.yaw_momentum_time)
    trunk = (False, 0.0, 0.0, yaw_time) if t is None else (True, t.kp, t.kd, yaw_time)
    return {"swing": (*swing, g.kp_rot, g.kd_rot), "trunk": trunk}


def footing_field(stepping: SteppingSettings | None) -> tuple[bool, float, float]:
    """The context's `footing`: (the footprint hold on, the lift [m] beyond which a
    supporting foot is off its footprint, the swing's touchdown height [m], 0: off)."""
    if stepping is None:
        return (False, FOOTPRINT_LIFT, 0.0)
    return (stepping.footprint_hold, FOOTPRINT_LIFT, stepping.touchdown_height)


def posture_fields(
    layouts: tuple[SupportLayout, ...],
    paper: AttitudeGains,
    objective: PostureGains | None,
    stepping: SteppingSettings | None,
) -> dict[str, np.ndarray]:
    """The context's `attitude` (kp, kd) [N m/rad], [N m s/rad] of the torso attitude PD (the
    paper's); per layout `pelvis` (L, 2), the yaw hold's (kp, kd) where a foot swings (zeros
    elsewhere or without the hold), and `posture_acts` (L,), whether the posture objective
    may act: while every foot supports (with one, the balance law has put the CoP at that
    sole's edge and a tilting couple would tip it); its K, C `posture_stiffness`,
    `posture_damping` (6, 6) (zeros when `objective` is None). With the torso's yaw moment
    (`yaw_momentum_time`) the yaw hold gives way (docs/equations.md, "Yaw momentum in the
    swing")."""
    yaw_moment = stepping is not None and stepping.yaw_momentum_time > 0.0
    hold = None if stepping is None or yaw_moment else stepping.pelvis
    pelvis = np.zeros((len(layouts), 2))
    acts = np.zeros(len(layouts), dtype=np.bool_)
    for s, layout in enumerate(layouts):
        if objective is not None and len(layout.feet) == len(layout.centre_weights):
            acts[s] = True
        elif layout.swing >= 0 and hold is not None:
            pelvis[s] = (hold.kp, hold.kd)
    off = np.zeros((6, 6))
    return {
        "attitude": (float(paper.kp), float(paper.kd)),
        "pelvis": pelvis,
        "posture_acts": acts,
        "posture_stiffness": off if objective is None else objective.stiffness,
        "posture_damping": off if objective is None else objective.damping,
    }


class LayoutViews(NamedTuple):
    """One layout's outputs, views of the context's buffers made once: the layout, what the
    distribution is asked (support frame, rewritten every tick), and the balance command."""

    layout: SupportLayout
    request: DistributionRequest
    balance: BalanceCommand


class Tick:
    """The context of a controller's ticks and the views its outputs are made of, for
    `robot` (its Data the one the tick's pass writes), every support layout the ticks use
    (`support_layouts`), the balance law's `settings` and the `stepping` ones, if stepping."""

    def __init__(
        self,
        robot: RobotModel,
        layouts: tuple[SupportLayout, ...],
        settings: ControllerSettings,
        stepping: SteppingSettings | None,
    ) -> None:
        model, data = robot.model, robot.data
        n_feet, k = len(robot.foot_names), len(robot.point_foot)
        nv, n_a, n_layouts = robot.nv, len(robot.actuated_v), len(layouts)
        self.robot = robot
        self.posture_gains: PostureGains | None = None
        """The posture objective's K and C, from the attitudes of pelvis and torso at the
        robot's nominal stance (tasks/posture.py), or None when it is off."""
        stops = np.zeros((n_a, 2))  # (K, D) of `stop_torque`: zeros with the objective off
        if settings.posture is not None:
            stance = solve_stance(robot, robot.config.nominal_stance)
            attitudes = attitude_model(robot, stance, settings.damping)
            self.posture_gains = posture_gains(attitudes, settings.posture.time_constant)
            stops = stop_gains(robot, stance, settings.posture.time_constant)
        self.dynamics = model.createData()  # crba and g(q), apart from the pass's Data
        self.q, self.v = np.zeros(robot.nq), np.zeros(nv)
        base_joint = model.frames[robot.base_frame].parentJoint
        torso_joint = model.frames[robot.torso_frame].parentJoint
        frames = joint_frames(data, (*robot.foot_joints, torso_joint, base_joint))
        placements = np.zeros((n_feet + 2, 4, 4))
        placements[:, 3, 3] = 1.0
        geometry = robot.foot_geometry
        shapes = {"points": (k, 3), "contact_jacobian": (3 * k, nv), "soles": (n_feet, 3)}
        shapes |= dict.fromkeys(("yaw", "foot_load"), (n_feet,))
        shapes |= dict.fromkeys(("cop_des", "cop_unlimited", "cop_des_world", "landing"), (2,))
        shapes["gate_excess"] = (1,)
        joint = ("extra", "superimposed", "tau_bias", "tau_commanded", "tau")
        shapes |= dict.fromkeys(joint, (n_a,))
        vectors = ("com", "com_vel", "support_centre", "com_local", "f_u", "gaf_des", "com_des")
        shapes |= dict.fromkeys((*vectors, "com_des_world", "angular_momentum", "moment_des"), (3,))
        buffers = {name: np.zeros(shape) for name, shape in shapes.items()}
        buffers["landing"][:] = (-1.0, 1.0)  # (foot, share): no foot landing
        buffers["footprints"] = np.full((n_feet, 2), np.nan)
        buffers["lifted"] = np.zeros(n_feet + 1)
        per_layout = {
            "points_local": np.zeros((n_layouts, k, 3)),
            "points_xy": np.zeros((n_layouts, k, 2)),
            "region_xy": np.zeros((n_layouts, k, 2)),
            "hull": np.zeros((n_layouts, k), dtype=np.intp),
            "polygon": np.zeros((n_layouts, k, 5)),
            "force_to_torque": np.zeros((n_layouts, n_a * 3 * k)),
        }
        layout_points = np.zeros((n_layouts, k), dtype=np.int64)
        layout_feet = np.full((n_layouts, n_feet), -1, dtype=np.int64)
        for s, layout in enumerate(layouts):
            layout_points[s, : len(layout.points)] = layout.points
            layout_feet[s, : len(layout.feet)] = layout.feet
        values = {
            "joint_rotations": frames.rotations,
            "joint_translations": frames.translations,
            "placements": placements,
            "joint_jacobian": data.J,
            "com_jacobian": data.Jcom,
            "com_world": data.com[0],
            "mass_matrix": self.dynamics.M,
            "gravity": self.dynamics.g,
            "actuated_v": robot.actuated_v.astype(np.int64),
            "chain": geometry.chain,
            "offsets": geometry.offsets,
            "point_foot": geometry.point_foot.astype(np.int64),
            "sole_offsets": geometry.sole_offsets,
            "sole_axes": geometry.sole_axes,
            "sole_rotations": np.array(
                [model.frames[f].placement.rotation for f in robot.sole_frames]
            ),
            "torso_in_joint": robot.torso_in_joint,
            "torso_chain": robot.torso_chain,
            "torso_v": robot.actuated_v[robot.torso_joint_rows].astype(np.int64),
            "torso_rows": robot.torso_joint_rows.astype(np.int64),
            "base_in_joint": model.frames[robot.base_frame].placement.rotation.copy(),
            "leg_v": tuple(robot.actuated_v[rows].astype(np.int64) for rows in robot.leg_rows),
            "leg_rows": tuple(rows.astype(np.int64) for rows in robot.leg_rows),
            "damping": np.asarray(settings.damping, dtype=float),
            "effort_limit": robot.effort_limit,
            "joint_range": np.stack([robot.lower_limit, robot.upper_limit], axis=1),
            "stop_gains": stops,
            "swing_ranges": stepping is not None and stepping.swing_ranges,
            "footing": footing_field(stepping),
            "balance_kp": np.asarray(settings.gains.kp, dtype=float),
            "balance_kd": np.asarray(settings.gains.kd, dtype=float),
            "mass": robot.total_mass,
            "centroidal": centroidal_field(settings.centroidal),
            "strategy": strategy_field(settings.torso_strategy),
            "closed_form_region": settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE,
            "cop_margin": float(settings.cop_margin),
            **swing_fields(stepping),
            **posture_fields(layouts, settings.attitude, self.posture_gains, stepping),
            "layout_k": np.array([len(layout.points) for layout in layouts], dtype=np.int64),
            "layout_points": layout_points,
            "layout_feet": layout_feet,
            "layout_centre_weights": np.array([layout.centre_weights for layout in layouts]),
            "layout_zero_v": np.array([layout.zero_v for layout in layouts]),
            "layout_swing": np.array([layout.swing for layout in layouts], dtype=np.int64),
            "layout_stance": np.array([layout.stance for layout in layouts], dtype=np.int64),
            "layout_m": np.zeros(len(layouts), dtype=np.int64),
            "v": self.v,
            "q": self.q,
            "actuated_q": robot.actuated_q.astype(np.int64),
            "swing_motion": np.zeros((3, 3)),
            "swing_rotation": np.eye(3),
            "bodies": model_bodies(model, data),
            "twists": np.zeros((model.njoints, 6)),
            **per_layout,
            **buffers,
        }
        self.ctx = bind_tick(*(values[name] for name in FIELDS))
        self.values = values
        self.buffers = b = buffers
        command = BalanceCommand(*(b[name] for name in BalanceCommand._fields))  # the buffers
        views = []
        for s, layout in enumerate(layouts):
            n_rows = 3 * len(layout.points)
            to_torque = per_layout["force_to_torque"][s, : n_a * n_rows].reshape(n_a, n_rows)
            request = DistributionRequest(
                per_layout["points_local"][s, : len(layout.points)],
                layout.foot_of_point,
                b["gaf_des"],
                b["cop_des"],
                settings.mu,
                TorqueMap(to_torque, b["tau_bias"], robot.effort_limit),
            )
            views.append(LayoutViews(layout, request, command))
        self.views = tuple(views)
        self.holding = buffers["lifted"][n_feet:]
        """(1,): whether the footprint hold acts this tick (`_footing`), set by `support`."""

    def set_swing_target(self, target: SwingTarget) -> None:
        """The swing foot's target of this tick, for `posture`."""
        motion = self.values["swing_motion"]
        motion[0], motion[1], motion[2] = target.position, target.velocity, target.acceleration
        self.values["swing_rotation"][:] = target.rotation

    def dynamics_pass(self, mass_matrix: bool) -> None:
        """g(q) (and, with `mass_matrix`, M's upper triangle by CRBA) of the tick's q into
        the dynamics Data the context reads: the swing leg's gravity and inertia."""
        model = self.robot.model
        if mass_matrix:
            pin.crba(model, self.dynamics, self.q)
        pin.computeGeneralizedGravity(model, self.dynamics, self.q)
