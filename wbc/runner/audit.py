"""Audit of the logged desired contact forces against the physical constraints.

Whatever distribution produced them, desired forces should be realisable by a unilateral,
frictional contact and by the actuators. Per tick this checks, on the supporting points:
negative normal force; tangential force outside the *true* friction cone ||f_t|| <= mu f_z;
CoP of the total force outside the support polygon and each foot's CoP outside its sole;
commanded torque (eq. 16, before saturation) beyond the effort limit. Each is the audit of
a constraint family of the QP (`AUDITED`, `wbc.distribution.blocks.base.Block.audit`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from wbc.distribution.blocks.base import AuditLog
from wbc.distribution.blocks.cop import SoleCop, SupportCop
from wbc.distribution.blocks.limits import EffortLimits, FrictionPyramid, Unilateral

TOLERANCE = 1e-6
"""A constraint counts as broken beyond this [N], [m] or [N m]."""

AUDITED = (Unilateral, FrictionPyramid, SupportCop, SoleCop, EffortLimits)
"""The constraint families audited, in the order of the summary keys."""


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
    log = AuditLog(forces, points, foot_of_point, tau_commanded, mu, effort_limit)
    values = {}
    for block in AUDITED:
        excess = block.audit(log)
        broken = excess > TOLERANCE
        ticks, worst = block.audit_keys or ()
        values[ticks] = int(broken.sum())
        values[worst] = float(excess[broken].max()) if broken.any() else 0.0
    return ConstraintAudit(**values)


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
