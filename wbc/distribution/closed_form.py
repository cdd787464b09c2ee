"""The paper's closed-form, minimum-norm contact-force distribution, eqs. (13)-(15)."""

from __future__ import annotations

import time

import numba
import numpy as np

from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution

# Collinear points (no exact eq. 14) below this det(C) / (C_xx C_yy) = 1 - corr(x, y)^2.
COLLINEAR_TOLERANCE = 1e-12


def closed_form_forces(request: DistributionRequest) -> np.ndarray:
    """Minimum-norm contact forces (k, 3) [N] realising the desired GAF and CoP, eq. (15)
    as written (docs/equations.md): f_cSj = w_j f_cP for every component c, with the
    weights w = A_z^# [x_P, y_P, 1]^T of eqs. (13)-(14). Computed about the points'
    centroid c (:func:`_eq14`): w_j = 1 / k + d_j . C^-1 (r_P - c), d_j = (x_Sj, y_Sj) - c,
    C = sum_j d_j d_j^T; collinear points by the pseudo-inverse. The forces may pull."""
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
    a_z = np.vstack([points[:, 0], points[:, 1], np.ones(points.shape[0])])
    weights = np.linalg.pinv(a_z) @ np.array([request.cop_des[0], request.cop_des[1], 1.0])
    return np.outer(weights, request.gaf_des)


class ClosedFormDistribution:
    """Eq. (15) as a distribution object, interchangeable with the QP."""

    name = "closed-form"

    def solve(self, request: DistributionRequest) -> ForceDistribution:
        start = time.perf_counter()
        forces = closed_form_forces(request)
        elapsed = time.perf_counter() - start
        return ForceDistribution(forces, DistributionStatus.CLOSED_FORM, elapsed)
