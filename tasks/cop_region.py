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

from wbc.distribution.polygon import Polygon, support_polygon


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

    Args:
        points_xy: (k, 2) supporting contact points [m].
    """

    def __init__(self, points_xy: np.ndarray) -> None:
        k = points_xy.shape[0]
        a_z = np.vstack([points_xy.T, np.ones(k)])
        self._pinv_xy = np.linalg.pinv(a_z)[:, :2]  # d f_z / (F d c), (k, 2)
        self.centroid = points_xy.mean(axis=0)  # eq. (14) is uniform there
        self._uniform = 1.0 / k
        self.polygon: Polygon = support_polygon(points_xy)

    def project(self, cop: np.ndarray) -> np.ndarray:
        """The point of the region on the segment centroid -> `cop` closest to `cop` [m]."""
        direction = cop - self.centroid
        rate = self._pinv_xy @ direction  # change of f_zj / F per unit of the segment
        falling = rate < 0.0
        if not np.any(falling):
            return cop
        scale = min(1.0, float(np.min(self._uniform / -rate[falling])))
        return cop if scale >= 1.0 else self.centroid + scale * direction

    def contains(self, cop: np.ndarray, margin: float = 0.0) -> bool:
        weights = self._uniform + self._pinv_xy @ (cop - self.centroid)
        return bool(np.all(weights >= -1e-12))
