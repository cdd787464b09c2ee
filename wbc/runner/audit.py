"""Audit of the logged desired contact forces against the physical constraints.

Whatever distribution produced them, desired forces should be realisable by a unilateral,
frictional contact and by the actuators. Per tick this checks, on the supporting points:
negative normal force; tangential force outside the *true* friction cone ||f_t|| <= mu f_z;
CoP of the total force outside the support polygon and each foot's CoP outside its sole;
commanded torque (eq. 16, before saturation) beyond the effort limit.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from wbc.distribution.polygon import HULL_TOLERANCE, support_polygon
from wbc.distribution.types import cop_of

TOLERANCE = 1e-6
"""A constraint counts as broken beyond this [N], [m] or [N m]."""

MIN_LOAD = 1.0
"""A CoP is only placed for a normal load above this [N]; an unloaded foot has none."""


@dataclass(frozen=True)
class ConstraintAudit:
    """Ticks breaking each constraint and the worst excess (0 when never broken)."""

    ticks_negative_normal: int
    worst_negative_normal_n: float
    ticks_outside_friction_cone: int
    worst_friction_excess_n: float
    ticks_cop_outside_polygon: int
    worst_cop_outside_m: float
    ticks_foot_cop_outside_sole: int
    worst_foot_cop_outside_m: float
    ticks_torque_beyond_limit: int
    worst_torque_excess_nm: float

    def to_dict(self) -> dict:
        return asdict(self)


def polygon_excess(points: np.ndarray, forces: np.ndarray) -> float:
    """How far the CoP of `forces` lies outside the hull of `points` (<= 0 inside) [m]."""
    if not forces[:, 2].sum() > MIN_LOAD:
        return 0.0  # unloaded: no CoP to place (the normal-force check covers pulling)
    cop = cop_of(points, forces)
    return float(support_polygon(points[:, :2]).edge_excess(cop))


#: Ticks per block of :func:`polygon_excess_ticks`: bounds its (ticks, pairs, points) arrays.
_BLOCK_ENTRIES = 1 << 19


def polygon_excess_ticks(points: np.ndarray, forces: np.ndarray, member: np.ndarray) -> np.ndarray:
    """:func:`polygon_excess` of every tick at once, for the points of `member`.

    An edge line of a hull is a line through two of its points with every point on its
    inner side, and conversely, so the excess max_e (n_e . cop - b_e) is a maximum over
    the point pairs whose line, in one direction or the other, leaves every member point
    inside (within the hull's tolerance). Ticks with no such line that has a point
    strictly inside (a hull of zero area, points on a line or at one place, whose end
    caps no pair describes) are computed by :func:`polygon_excess`.

    Args:
        points: (n, k, 3) [m]; forces: (n, k, 3) [N]; NaN allowed outside `member`.
        member: (n, k) bool, the points of each tick's polygon; ticks with fewer than 3
            get 0, like ticks whose load is not above MIN_LOAD.

    Returns:
        (n,) excess [m].
    """
    out = np.zeros(member.shape[0])
    used = np.flatnonzero(member.any(axis=0))  # e.g. one foot's points only
    member = member[:, used]
    fz = np.where(member, forces[:, used, 2], 0.0)
    load = fz.sum(axis=1)
    ticks = np.flatnonzero((member.sum(axis=1) >= 3) & (load > MIN_LOAD))
    k = used.size
    tail, head = np.triu_indices(k, 1)
    block = max(1, _BLOCK_ENTRIES // (k * tail.size + 1))
    for start in range(0, ticks.size, block):
        t = ticks[start : start + block]
        members = member[t]
        xy = np.where(members[:, :, None], points[t][:, used, :2], 0.0)  # (b, k, 2)
        cop = np.einsum("bk,bkc->bc", fz[t], xy) / load[t, None]
        edge = xy[:, head] - xy[:, tail]  # (b, pairs, 2)
        length = np.hypot(edge[..., 0], edge[..., 1])
        pair = members[:, tail] & members[:, head] & (length > HULL_TOLERANCE)
        normal = np.stack([edge[..., 1], -edge[..., 0]], axis=-1)
        normal /= np.where(pair, length, 1.0)[..., None]  # right of tail -> head
        offset = np.einsum("bpc,bpc->bp", normal, xy[:, tail])
        side = np.einsum("bpc,blc->bpl", normal, xy) - offset[..., None]
        side = np.where(members[:, None, :], side, 0.0)  # (b, pairs, k)
        high, low = side.max(axis=2), side.min(axis=2)
        forward = pair & (high <= HULL_TOLERANCE)  # tail -> head: a counter-clockwise edge
        backward = pair & (low >= -HULL_TOLERANCE)  # head -> tail is
        has_area = (forward & (low < -HULL_TOLERANCE)) | (backward & (high > HULL_TOLERANCE))
        value = np.einsum("bpc,bc->bp", normal, cop) - offset
        excess = np.maximum(
            np.where(forward, value, -np.inf).max(axis=1),
            np.where(backward, -value, -np.inf).max(axis=1),
        )
        out[t] = excess
        for i in t[~has_area.any(axis=1)]:
            m = member[i]
            out[i] = polygon_excess(points[i, used[m]], forces[i, used[m]])
    return out


def audit_forces(
    forces: np.ndarray,
    points: np.ndarray,
    foot_of_point: np.ndarray,
    tau_commanded: np.ndarray,
    mu: float,
    effort_limit: np.ndarray,
) -> ConstraintAudit:
    """Audit a log.

    Args:
        forces: (n, k, 3) desired forces, NaN where a point is not supporting [N].
        points: (n, k, 3) world positions of the points [m].
        foot_of_point: (k,) foot index of each point.
        tau_commanded: (n, n_a) commanded torques [N m].
        mu: friction coefficient.
        effort_limit: (n_a,) [N m].
    """
    supporting = ~np.isnan(forces[:, :, 2])
    fz = np.where(supporting, forces[:, :, 2], 0.0)
    ft = np.where(supporting, np.linalg.norm(forces[:, :, :2], axis=2), 0.0)
    negative = np.max(-fz, axis=1)
    friction = np.max(ft - mu * np.maximum(fz, 0.0), axis=1)
    torque = np.max(np.abs(tau_commanded) - effort_limit, axis=1)
    enough = supporting.sum(axis=1) >= 3
    cop_out = polygon_excess_ticks(points, forces, supporting)
    foot_out = np.full(len(forces), -np.inf)
    for f in np.unique(foot_of_point):
        sole = supporting & (foot_of_point == f)
        excess = polygon_excess_ticks(points, forces, sole)
        np.maximum(foot_out, np.where(sole.sum(axis=1) >= 3, excess, -np.inf), out=foot_out)
    foot_out[~enough | np.isneginf(foot_out)] = 0.0

    def count(excess: np.ndarray) -> tuple[int, float]:
        broken = excess > TOLERANCE
        return int(broken.sum()), float(excess[broken].max()) if broken.any() else 0.0

    n_neg, w_neg = count(negative)
    n_fr, w_fr = count(friction)
    n_cop, w_cop = count(cop_out)
    n_foot, w_foot = count(foot_out)
    n_tau, w_tau = count(torque)
    return ConstraintAudit(
        ticks_negative_normal=n_neg,
        worst_negative_normal_n=w_neg,
        ticks_outside_friction_cone=n_fr,
        worst_friction_excess_n=w_fr,
        ticks_cop_outside_polygon=n_cop,
        worst_cop_outside_m=w_cop,
        ticks_foot_cop_outside_sole=n_foot,
        worst_foot_cop_outside_m=w_foot,
        ticks_torque_beyond_limit=n_tau,
        worst_torque_excess_nm=w_tau,
    )


@dataclass(frozen=True)
class TrackingStats:
    """How well the desired forces realise the desired GAF and CoP, and the plant them."""

    gaf_error_rms_n: float
    gaf_error_max_n: float
    cop_error_rms_m: float
    cop_error_max_m: float
    grf_minus_desired_rms_n: float
    grf_minus_desired_max_n: float
    peak_torque_nm: float

    def to_dict(self) -> dict:
        return asdict(self)


def tracking_stats(
    forces: np.ndarray,
    points: np.ndarray,
    foot_of_point: np.ndarray,
    gaf_des: np.ndarray,
    cop_des: np.ndarray,
    grf: np.ndarray,
    tau: np.ndarray,
) -> TrackingStats:
    """Errors of the distribution against its targets and of the plant against it.

    Args:
        forces, points: as in audit_forces.
        foot_of_point: (k,) foot index of each point.
        gaf_des: (n, 3) desired GAF [N]; cop_des: (n, 2) desired CoP, world [m].
        grf: (n, n_feet, 3) measured ground reaction force per foot [N].
        tau: (n, n_a) applied torques [N m].
    """
    supporting = ~np.isnan(forces[:, :, 2])
    clean = np.where(supporting[:, :, None], forces, 0.0)
    gaf_error = np.linalg.norm(clean.sum(axis=1) - gaf_des, axis=1)
    fz = clean[:, :, 2]
    total = fz.sum(axis=1)
    loaded = total > 0.0
    cop = np.full((len(forces), 2), np.nan)
    cop[loaded] = np.einsum("nk,nkc->nc", fz[loaded], points[loaded, :, :2]) / total[loaded, None]
    cop_error = np.linalg.norm(cop - cop_des, axis=1)[loaded]
    per_foot = np.stack(
        [clean[:, foot_of_point == f].sum(axis=1) for f in range(grf.shape[1])], axis=1
    )
    in_support = np.stack(
        [supporting[:, foot_of_point == f].any(axis=1) for f in range(grf.shape[1])], axis=1
    )
    grf_error = np.linalg.norm(grf - per_foot, axis=2)[in_support]

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x**2))) if x.size else float("nan")

    def peak(x: np.ndarray) -> float:
        return float(np.max(x)) if x.size else float("nan")

    return TrackingStats(
        gaf_error_rms_n=rms(gaf_error),
        gaf_error_max_n=peak(gaf_error),
        cop_error_rms_m=rms(cop_error),
        cop_error_max_m=peak(cop_error),
        grf_minus_desired_rms_n=rms(grf_error),
        grf_minus_desired_max_n=peak(grf_error),
        peak_torque_nm=peak(np.abs(tau)),
    )


def audit_log(
    signals: dict[str, np.ndarray], foot_of_point: np.ndarray, mu: float, effort_limit: np.ndarray
) -> dict:
    """The audit and tracking figures of a run's log, flat, for summary.json."""
    forces, points = signals["contact_forces_des"], signals["contact_points"]
    audit = audit_forces(forces, points, foot_of_point, signals["tau_commanded"], mu, effort_limit)
    grf = np.stack([signals["grf_left"], signals["grf_right"]], axis=1)
    tracking = tracking_stats(
        forces, points, foot_of_point, signals["gaf_des"], signals["cop_des"], grf, signals["tau"]
    )
    return {**audit.to_dict(), **tracking.to_dict()}
