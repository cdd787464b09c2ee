"""Where the desired CoP may go: the support polygon, or the part of it the closed form can realise.

The paper limits the desired CoP to the convex hull of the supporting points (Section
III-A). The minimum-norm distribution of eq. (14) is affine in the contact positions,
f_zj = lambda . [x_j, y_j, 1], so near the hull's edges it commands negative (pulling)
normal forces. `ClosedFormRegion` is the set of CoPs for which eq. (14) gives f_zj >= 0
at every point; it lies inside the hull, since a CoP with non-negative weights is a convex
combination of the points.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from wbc import kernel_cache
from wbc.distribution.polygon import Polygon, offset_ring, project_one, support_polygon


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


@numba.njit(cache=True)
def _eq14_weights_along(points_xy: np.ndarray, cop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid, and the (k,) rate X S^-1 d of eq. (14)'s weights along d = cop - centroid."""
    k = points_xy.shape[0]
    centroid = np.zeros(2)
    for j in range(k):
        centroid[0] += points_xy[j, 0] / k
        centroid[1] += points_xy[j, 1] / k
    s_xx = s_xy = s_yy = 0.0  # S = X^T X
    for j in range(k):
        x, y = points_xy[j, 0] - centroid[0], points_xy[j, 1] - centroid[1]
        s_xx += x * x
        s_xy += x * y
        s_yy += y * y
    d_x, d_y = cop[0] - centroid[0], cop[1] - centroid[1]
    det = s_xx * s_yy - s_xy * s_xy
    if det <= 1e-12 * (s_xx + s_yy) ** 2:
        # Collinear points (a foot on its edge): S is singular; its pseudo-inverse keeps
        # the part of d along the line, z = S^+ d = u (u . d) / lambda, u the line.
        trace = s_xx + s_yy
        u_x, u_y = (s_xx / trace, s_xy / trace) if s_xx >= s_yy else (s_xy / trace, s_yy / trace)
        norm = math.hypot(u_x, u_y)
        u_x, u_y = u_x / norm, u_y / norm
        along = (u_x * d_x + u_y * d_y) / trace if trace > 0.0 else 0.0
        z_x, z_y = u_x * along, u_y * along
    else:
        z_x, z_y = (s_yy * d_x - s_xy * d_y) / det, (s_xx * d_y - s_xy * d_x) / det
    rate = np.empty(k)
    for j in range(k):
        rate[j] = (points_xy[j, 0] - centroid[0]) * z_x + (points_xy[j, 1] - centroid[1]) * z_y
    return centroid, rate


@numba.njit(cache=True)
def project_along_ray(points_xy: np.ndarray, cop: np.ndarray) -> tuple[np.ndarray, bool]:
    """The CoP moved towards the centroid until eq. (14) pulls nowhere; whether it moved.

    f_zj / F = 1/k + s rate_j along the segment (s = 1 at `cop`): non-negative for
    every j while s <= (1/k) / -min(rate).
    """
    centroid, rate = _eq14_weights_along(points_xy, cop)
    lowest = rate.min()
    scale = 1.0 if lowest >= 0.0 else min(1.0, (1.0 / points_xy.shape[0]) / -lowest)
    if scale >= 1.0:
        return cop, False
    return centroid + scale * (cop - centroid), True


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
        self._points = points_xy
        self._uniform = 1.0 / points_xy.shape[0]

    def project(self, cop: np.ndarray) -> np.ndarray:
        """The point of the region on the segment centroid -> `cop` closest to `cop` [m].

        Returns `cop` itself when it is inside.
        """
        projected, moved = project_along_ray(self._points, cop)
        return projected if moved else cop

    def contains(self, cop: np.ndarray, margin: float = 0.0) -> bool:
        _, rate = _eq14_weights_along(self._points, cop)
        return bool(np.all(self._uniform + rate >= -1e-12))

    @property
    def centroid(self) -> np.ndarray:
        return self._points.sum(axis=0) / self._points.shape[0]


@dataclass(frozen=True)
class CopLimitRule:
    """Where the balance law may put the desired CoP on a set of supporting points:
    eq. (14)'s non-negative region (`closed_form`), else their hull shrunk by `margin`.

    Called as ``rule(points_xy, polygon=None)`` (`polygon`: the points' hull, if built
    already); its two numbers also let the step choice run compiled
    (tasks/step_choice.py).

    Attributes:
        closed_form: the `ClosedFormRegion` (the closed form's CoP limit).
        margin: how far inside the hull the CoP stays otherwise [m].
    """

    closed_form: bool
    margin: float

    def __call__(
        self, points_xy: np.ndarray, polygon: Polygon | None = None
    ) -> ClosedFormRegion | ShrunkPolygon:
        if self.closed_form:
            return ClosedFormRegion(points_xy)
        if polygon is None:
            polygon = support_polygon(points_xy)
        return ShrunkPolygon(polygon, self.margin)


@numba.njit(cache=True)
def project_cop(
    closed_form_region: bool,
    points_xy: np.ndarray,
    polygon: np.ndarray,
    margin: float,
    cop_x: float,
    cop_y: float,
) -> tuple[float, float]:
    """The CoP (cop_x, cop_y) limited to the CoP region, support frame [m] (itself inside).

    The regions' `project` above: `ClosedFormRegion` (where eq. (14)
    pulls at no point; moved along the ray from the points' centroid,
    `project_along_ray`) or `ShrunkPolygon` (the nearest point of the support polygon
    shrunk by `margin`, `project_one`; the caller has checked that no edge vanishes).

    Args:
        closed_form_region: which of the two.
        points_xy: (k, 2) the supporting points [m].
        polygon: (m, 5) the support polygon's table of `monotone_chain`, m >= 3.
        margin: the shrink of the polygon [m].
    """
    cop = np.empty(2)
    cop[0], cop[1] = cop_x, cop_y
    if closed_form_region:
        projected, _ = project_along_ray(points_xy, cop)
        return projected[0], projected[1]
    _, x, y = project_one(polygon[:, 0:2], polygon[:, 2:4], polygon[:, 4], cop, margin)
    return x, y


@numba.njit(cache=True)
def region_handled(
    closed_form_region: bool, polygon: np.ndarray, m: int, cop_margin: float
) -> bool:
    """Whether `project_cop` can project onto the CoP region of a support polygon of m
    vertices (its `monotone_chain` table): any hull for the closed form's region; a
    proper polygon that keeps every edge once shrunk by `cop_margin` for the shrunk one.
    Else the staged path's Python fallbacks are needed."""
    if closed_form_region:
        return m > 0
    ok = m >= 3 and cop_margin >= 0.0
    if ok and cop_margin > 0.0:
        ok = offset_ring(polygon[:m, 0:2], polygon[:m, 2:4], cop_margin).shape[0] > 0
    return ok


KERNELS = (_eq14_weights_along, project_along_ray, project_cop, region_handled)
"""The compiled kernels of this module."""

CALLEE_FILES = (Path(inspect.getfile(project_one.py_func)).resolve(),)
"""Source files of the kernels elsewhere that `KERNELS` call (polygon.py's)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
