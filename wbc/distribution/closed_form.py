"""The paper's closed-form, minimum-norm contact-force distribution, eqs. (13)-(15)."""

from __future__ import annotations

import time

import numba
import numpy as np

from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution

#: Below this value of det(C) / (C_xx C_yy) (one minus the squared correlation of the
#: points' x and y) the points count as collinear: eq. (14) has no exact solution.
COLLINEAR_TOLERANCE = 1e-12


def closed_form_forces(request: DistributionRequest) -> np.ndarray:
    """Minimum-norm contact forces realising the desired GAF and CoP, eq. (15).

    Eq. (15) as written: f_S = A^# f_P [x_P, y_P, 1]^T, A the permutation of A_x, A_y,
    A_z, each the distribution matrix of eq. (13), rows [x_Sj], [y_Sj], [1]. Every
    component c of every point's force is then f_cSj = w_j f_cP with the same weights
    w = A_z^# [x_P, y_P, 1]^T, A_z^# = A_z^T (A_z A_z^T)^-1: the normal forces of eq.
    (14), and the horizontal GAF shared in proportion to them, so that each point's force
    is parallel to the GAF and inside the friction cone whenever the GAF is (for
    w_j >= 0). Collinear points (A_z A_z^T singular) fall back to the least-squares
    pseudo-inverse.

    Computed about the points' centroid c, where A_z A_z^T is block diagonal: with
    d_j = (x_Sj, y_Sj) - c and C = sum_j d_j d_j^T, w_j = 1 / k + d_j . C^-1 (r_P - c)
    (the same solution, better conditioned), in one compiled pass (:func:`_eq14`). The
    forces (k, 3) [N], reaction convention, may pull: the closed form knows nothing of
    unilaterality or friction.
    """
    forces = _eq14(request.contact_points, request.gaf_des, request.cop_des)
    return forces if forces.shape[0] else _least_squares_forces(request)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _eq14(points: np.ndarray, gaf_des: np.ndarray, cop_des: np.ndarray) -> np.ndarray:
    """Eq. (14) about the centroid, as in :func:`closed_form_forces`; (0, 3) if collinear."""
    k = points.shape[0]
    cx = cy = 0.0
    for j in range(k):
        cx += points[j, 0]
        cy += points[j, 1]
    cx, cy = cx / k, cy / k
    cxx = cxy = cyy = 0.0
    for j in range(k):
        dx, dy = points[j, 0] - cx, points[j, 1] - cy
        cxx += dx * dx
        cxy += dx * dy
        cyy += dy * dy
    det = cxx * cyy - cxy * cxy
    if not det > COLLINEAR_TOLERANCE * cxx * cyy:
        return np.empty((0, 3))
    rx, ry = (cop_des[0] - cx) / det, (cop_des[1] - cy) / det
    lx, ly = cyy * rx - cxy * ry, cxx * ry - cxy * rx  # C^-1 (r_P - c)
    forces = np.empty((k, 3))
    for j in range(k):
        weight = 1.0 / k + lx * (points[j, 0] - cx) + ly * (points[j, 1] - cy)
        for c in range(3):
            forces[j, c] = weight * gaf_des[c]
    return forces


def _least_squares_forces(request: DistributionRequest) -> np.ndarray:
    """Eq. (15) with the pseudo-inverse of A_z, for collinear (or coincident) points."""
    points = request.contact_points
    k = points.shape[0]
    a_z = np.vstack([points[:, 0], points[:, 1], np.ones(k)])
    weights = np.linalg.pinv(a_z) @ np.array([request.cop_des[0], request.cop_des[1], 1.0])
    return np.outer(weights, request.gaf_des)


class ClosedFormDistribution:
    """Eq. (15) as a distribution object, interchangeable with the QP."""

    name = "closed-form"

    def solve(self, request: DistributionRequest) -> ForceDistribution:
        start = time.perf_counter()
        forces = closed_form_forces(request)
        return ForceDistribution(
            forces, DistributionStatus.CLOSED_FORM, time.perf_counter() - start
        )
