"""The paper's closed-form, minimum-norm contact-force distribution, eqs. (13)-(15)."""

from __future__ import annotations

import time

import numpy as np

from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution


def closed_form_forces(request: DistributionRequest) -> np.ndarray:
    """Minimum-norm contact forces realising the desired GAF and CoP.

    Normal forces, eq. (14): f_zS = A_z^# f_zP [x_P, y_P, 1]^T with A_z the
    distribution matrix of eq. (13), rows [x_Sj], [y_Sj], [1], and
    A_z^# = A_z^T (A_z A_z^T)^-1. Horizontal forces (the paper's A_x, A_y, "omitted"):
    the minimum-norm split whose sum is f_xP (f_yP), i.e. an equal share per point.
    Collinear points (A_z A_z^T singular) fall back to the least-squares pseudo-inverse.

    Returns:
        (k, 3) forces [N], reaction convention; normal forces may be negative: the
        closed form knows nothing of unilaterality or friction.
    """
    points = request.contact_points
    k = points.shape[0]
    a_z = np.vstack([points[:, 0], points[:, 1], np.ones(k)])
    f_zp = request.gaf_des[2]
    b = f_zp * np.array([request.cop_des[0], request.cop_des[1], 1.0])
    gram = a_z @ a_z.T
    try:
        f_z = a_z.T @ np.linalg.solve(gram, b)
    except np.linalg.LinAlgError:
        f_z = np.linalg.pinv(a_z) @ b
    forces = np.empty((k, 3))
    forces[:, 0] = request.gaf_des[0] / k
    forces[:, 1] = request.gaf_des[1] / k
    forces[:, 2] = f_z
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
