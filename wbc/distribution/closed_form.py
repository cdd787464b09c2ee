"""The paper's closed-form, minimum-norm contact-force distribution, eqs. (13)-(15)."""

from __future__ import annotations

import time

import numpy as np

from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution

#: Below this value of det(C) / (C_xx C_yy) (one minus the squared correlation of the
#: points' x and y) the points count as collinear: eq. (14) has no exact solution.
COLLINEAR_TOLERANCE = 1e-12


def closed_form_forces(request: DistributionRequest) -> np.ndarray:
    """Minimum-norm contact forces realising the desired GAF and CoP.

    Normal forces, eq. (14): f_zS = A_z^# f_zP [x_P, y_P, 1]^T with A_z the
    distribution matrix of eq. (13), rows [x_Sj], [y_Sj], [1], and
    A_z^# = A_z^T (A_z A_z^T)^-1. Horizontal forces (the paper's A_x, A_y, "omitted"):
    the minimum-norm split whose sum is f_xP (f_yP), i.e. an equal share per point.
    Collinear points (A_z A_z^T singular) fall back to the least-squares pseudo-inverse.

    Computed about the points' centroid c, where A_z A_z^T is block diagonal: with
    d_j = (x_Sj, y_Sj) - c and C = sum_j d_j d_j^T, eq. (14) reads
    f_zj = f_zP / k + d_j . C^-1 (r_P - c) f_zP (the same solution, better conditioned).
    Plain Python floats: for the <= 16 points of a biped's soles this is several times
    faster than numpy's per-call overhead.

    Returns:
        (k, 3) forces [N], reaction convention; normal forces may be negative: the
        closed form knows nothing of unilaterality or friction.
    """
    rows = request.contact_points.tolist()
    k = len(rows)
    sum_x = sum_y = 0.0
    for x, y, _ in rows:
        sum_x += x
        sum_y += y
    cx, cy = sum_x / k, sum_y / k
    cxx = cxy = cyy = 0.0
    for x, y, _ in rows:
        dx, dy = x - cx, y - cy
        cxx += dx * dx
        cxy += dx * dy
        cyy += dy * dy
    det = cxx * cyy - cxy * cxy
    if not det > COLLINEAR_TOLERANCE * cxx * cyy:
        return _least_squares_forces(request)
    fx, fy, fz = request.gaf_des.tolist()
    px, py = request.cop_des.tolist()
    rx, ry = fz * (px - cx) / det, fz * (py - cy) / det
    lx, ly = cyy * rx - cxy * ry, cxx * ry - cxy * rx  # C^-1 (r_P - c) f_zP
    share_x, share_y, share_z = fx / k, fy / k, fz / k
    flat: list[float] = []
    for x, y, _ in rows:
        flat += (share_x, share_y, share_z + lx * (x - cx) + ly * (y - cy))
    return np.array(flat).reshape(k, 3)


def _least_squares_forces(request: DistributionRequest) -> np.ndarray:
    """Eq. (14) with the pseudo-inverse of A_z, for collinear (or coincident) points."""
    points = request.contact_points
    k = points.shape[0]
    a_z = np.vstack([points[:, 0], points[:, 1], np.ones(k)])
    b = request.gaf_des[2] * np.array([request.cop_des[0], request.cop_des[1], 1.0])
    forces = np.empty((k, 3))
    forces[:, 0] = request.gaf_des[0] / k
    forces[:, 1] = request.gaf_des[1] / k
    forces[:, 2] = np.linalg.pinv(a_z) @ b
    return forces


class ClosedFormDistribution:
    """Eq. (15) as a distribution object, interchangeable with the QP."""

    name = "closed-form"

    def solve(self, request: DistributionRequest) -> ForceDistribution:
        start = time.perf_counter()
        forces = closed_form_forces(request)
        return ForceDistribution(
            forces=forces,
            status=DistributionStatus.CLOSED_FORM,
            solve_time_s=time.perf_counter() - start,
        )
