"""Where the desired CoP may go (Section III-A), one compiled projection (`project_cop`):
the support polygon shrunk by the QP's CoP margin, or, for the closed form, the CoPs for
which eq. (14) pulls at no point (docs/equations.md, "CoP limit")."""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import numba
import numpy as np

from wbc import kernel_cache
from wbc.distribution.polygon import nearest_on_ring, project_one


@numba.njit(cache=True, no_cfunc_wrapper=True)
def project_along_ray(points_xy: np.ndarray, cop_x: float, cop_y: float) -> tuple[float, float]:
    """The CoP moved towards the points' centroid until eq. (14) pulls nowhere [m].

    Eq. (14) gives, per unit total normal force, the weights A^T (A A^T)^-1 [c; 1],
    A = [x; y; 1]. That minimum-norm solution does not depend on where the origin is, so
    take it at the points' centroid: there A A^T = blockdiag(S, k) with S = X^T X the
    (2, 2) second moment of the centred points X, and the weights are
    f_zj / F = 1/k + s rate_j along the segment from the centroid (s = 0) to the CoP
    (s = 1), rate = X S^-1 (c - centroid): non-negative for every j while
    s <= (1/k) / -min(rate). Collinear points (a foot on its edge) make S singular; its
    pseudo-inverse keeps the part of c - centroid along their line.
    """
    k = points_xy.shape[0]
    c_x = c_y = 0.0
    for j in range(k):
        c_x, c_y = c_x + points_xy[j, 0] / k, c_y + points_xy[j, 1] / k
    s_xx = s_xy = s_yy = 0.0  # S = X^T X
    for j in range(k):
        x, y = points_xy[j, 0] - c_x, points_xy[j, 1] - c_y
        s_xx, s_xy, s_yy = s_xx + x * x, s_xy + x * y, s_yy + y * y
    d_x, d_y = cop_x - c_x, cop_y - c_y
    det = s_xx * s_yy - s_xy * s_xy
    if det <= 1e-12 * (s_xx + s_yy) ** 2:
        # S^+ d = u (u . d) / lambda, u the points' line, lambda = trace(S).
        trace = s_xx + s_yy
        if not trace > 0.0:  # the points coincide: the region is their point
            return c_x, c_y
        u_x, u_y = (s_xx / trace, s_xy / trace) if s_xx >= s_yy else (s_xy / trace, s_yy / trace)
        norm = math.hypot(u_x, u_y)
        u_x, u_y = u_x / norm, u_y / norm
        along = (u_x * d_x + u_y * d_y) / trace
        z_x, z_y = u_x * along, u_y * along
    else:
        z_x, z_y = (s_yy * d_x - s_xy * d_y) / det, (s_xx * d_y - s_xy * d_x) / det
    lowest = np.inf
    for j in range(k):
        lowest = min(lowest, (points_xy[j, 0] - c_x) * z_x + (points_xy[j, 1] - c_y) * z_y)
    if lowest >= 0.0:
        return cop_x, cop_y
    scale = min(1.0, (1.0 / k) / -lowest)
    if scale >= 1.0:
        return cop_x, cop_y
    return c_x + scale * d_x, c_y + scale * d_y


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _clipped(polygon: np.ndarray, margin: float) -> np.ndarray:
    """The vertices (n, 2) of `polygon`'s table shrunk by `margin` (n = 0: emptied),
    clipped by each inward-shifted edge in turn (Sutherland-Hodgman): for the rare hull
    whose edge vanishes once shrunk, where `offset_ring` no longer gives the erosion."""
    m = polygon.shape[0]
    ring, n = polygon[:, :2].copy(), m
    for e in range(m):
        nx, ny, b = polygon[e, 2], polygon[e, 3], polygon[e, 4] - margin
        out = np.empty((2 * n + 1, 2))
        count = 0
        for i in range(n):
            j = (i + 1) % n
            sa = nx * ring[i, 0] + ny * ring[i, 1] - b
            sb = nx * ring[j, 0] + ny * ring[j, 1] - b
            if sa <= 0.0:
                out[count, 0], out[count, 1] = ring[i, 0], ring[i, 1]
                count += 1
            if (sa <= 0.0) != (sb <= 0.0):
                t = sa / (sa - sb)
                out[count, 0] = ring[i, 0] + t * (ring[j, 0] - ring[i, 0])
                out[count, 1] = ring[i, 1] + t * (ring[j, 1] - ring[i, 1])
                count += 1
        ring, n = out[:count], count
        if n == 0:
            break
    return ring


@numba.njit(cache=True, no_cfunc_wrapper=True)
def project_cop(
    closed_form: bool,
    points_xy: np.ndarray,
    hull: np.ndarray,
    polygon: np.ndarray,
    m: int,
    margin: float,
    cop_x: float,
    cop_y: float,
) -> tuple[float, float]:
    """The CoP (cop_x, cop_y) limited to the CoP region, support frame [m] (itself inside).

    - `closed_form`: moved along the ray from the points' centroid to where eq. (14)
      pulls at no point (`project_along_ray`).
    - else the nearest point of the support polygon shrunk by `margin`: `project_one` on
      the offset ring; the clipped polygon where an edge vanishes once shrunk; the hull
      itself where the margin empties it (a sole tipped onto its edge projects to a
      sliver), and the segment or point a degenerate hull (m < 3) is.

    Args:
        points_xy: (k, 2) the supporting points [m].
        hull: (k,) `hull_vertices`'s vertex indices (hull[:m]).
        polygon: (k, 5) its table (rows [:m] valid for m >= 3).
        m: the hull's vertex count; 0 (non-finite points) leaves the CoP as it is.
        margin: the shrink of the polygon [m], >= 0.
    """
    if m == 0:
        return cop_x, cop_y
    if closed_form:
        return project_along_ray(points_xy, cop_x, cop_y)
    if m < 3:
        return nearest_on_ring(points_xy[hull[:m]], m, cop_x, cop_y)
    table = polygon[:m]
    cop = np.array([cop_x, cop_y])
    done, x, y = project_one(table[:, 0:2], table[:, 2:4], table[:, 4], cop, margin)
    if done:
        return x, y
    ring = _clipped(table, margin)
    if ring.shape[0] == 0:  # the margin empties it: the hull itself
        _, x, y = project_one(table[:, 0:2], table[:, 2:4], table[:, 4], cop, 0.0)
        return x, y
    for e in range(m):  # inside the clipped polygon: the CoP itself
        if table[e, 2] * cop_x + table[e, 3] * cop_y > table[e, 4] - margin:
            return nearest_on_ring(ring, ring.shape[0], cop_x, cop_y)
    return cop_x, cop_y


KERNELS = (project_along_ray, _clipped, project_cop)
CALLEE_FILES = (Path(inspect.getfile(project_one.py_func)).resolve(),)
"""Source files of the kernels elsewhere that `KERNELS` call (polygon.py's)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
