"""Where the desired CoP may go: the support polygon, or the part of it the closed form can realise.

The paper limits the desired CoP to the convex hull of the supporting points (Section
III-A). The minimum-norm distribution of eq. (14) is affine in the contact positions,
f_zj = lambda . [x_j, y_j, 1], so near the hull's edges it commands negative (pulling)
normal forces. `ClosedFormRegion` is the set of CoPs for which eq. (14) gives f_zj >= 0
at every point; it lies inside the hull, since a CoP with non-negative weights is a convex
combination of the points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wbc.distribution.polygon import Polygon


@dataclass(frozen=True)
class ShrunkPolygon:
    """The support polygon shrunk by a margin, built only when a CoP must be moved.

    A sole tipped onto its edge (a landing gone wrong) projects to a sliver thinner than
    twice the margin; the CoP is then limited to the sliver itself rather than failing.
    """

    polygon: Polygon
    margin: float

    def project(self, cop: np.ndarray) -> np.ndarray:
        try:
            return self.polygon.project(cop, self.margin)
        except ValueError:
            return self.polygon.project(cop)


class ClosedFormRegion:
    """CoPs whose eq. (14) forces are all non-negative; projection along rays from the centroid.

    Eq. (14) gives, per unit total normal force F, the weights f_zj / F = A^T (A A^T)^-1
    [c; 1], A = [x; y; 1] (3, k), for a CoP c. That minimum-norm solution does not depend
    on where the origin is, so take it at the points' centroid: there the rows of A are
    orthogonal to its row of ones, A A^T = blockdiag(S, k) with S = X^T X the (2, 2)
    second moment of the centred points X, and the weights are 1/k + X S^-1 (c -
    centroid): uniform at the centroid, changing linearly along any ray from it.

    Args:
        points_xy: (k, 2) supporting contact points [m].
    """

    def __init__(self, points_xy: np.ndarray) -> None:
        k = points_xy.shape[0]
        self.centroid = points_xy.sum(axis=0) / k
        self._centred = points_xy - self.centroid  # X
        (s_xx, s_xy), (_, s_yy) = (self._centred.T @ self._centred).tolist()
        self._moment = (s_xx, s_xy, s_yy)
        self._uniform = 1.0 / k

    def _rate(self, direction: np.ndarray) -> np.ndarray:
        """(k,) change of f_zj / F per unit of `direction`: X S^-1 d."""
        s_xx, s_xy, s_yy = self._moment
        d_x, d_y = direction.tolist()
        det = s_xx * s_yy - s_xy * s_xy
        if det <= 1e-12 * (s_xx + s_yy) ** 2:  # collinear points (a foot on its edge)
            z = np.linalg.pinv(np.array([[s_xx, s_xy], [s_xy, s_yy]])) @ direction
        else:
            z = np.array([s_yy * d_x - s_xy * d_y, s_xx * d_y - s_xy * d_x]) / det
        return self._centred @ z

    def project(self, cop: np.ndarray) -> np.ndarray:
        """The point of the region on the segment centroid -> `cop` closest to `cop` [m]."""
        direction = cop - self.centroid
        lowest = float(self._rate(direction).min())  # per unit of the segment
        if lowest >= 0.0:
            return cop
        # f_zj / F = 1/k + s rate_j >= 0 for every j while s <= (1/k) / -min(rate).
        scale = self._uniform / -lowest
        return cop if scale >= 1.0 else self.centroid + scale * direction

    def contains(self, cop: np.ndarray, margin: float = 0.0) -> bool:
        weights = self._uniform + self._rate(cop - self.centroid)
        return bool(np.all(weights >= -1e-12))
