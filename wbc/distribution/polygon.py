"""Support polygon: the convex hull of the supporting contact points in half-plane form, in
the horizontal (x, y) plane of the support frame Sigma_W [m]; the paper's "supporting convex
hull composed of r_Sj" (Section II, Fig. 2), to which Section III-A clips the desired CoP."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import types

from wbc.distribution.hull import HULL_TOLERANCE, hull_vertices


class Polygon(NamedTuple):
    """A convex polygon {p : normals @ p <= offsets}, with its vertices: half-plane i holds
    edge i, vertices[i] to vertices[(i + 1) % m]; a degenerate hull (a segment or a point, a
    foot on a line contact) is the intersection of four half-planes.

    Attributes:
        vertices: (m, 2) counter-clockwise, no three collinear [m].
        normals: (r, 2) outward unit normals.
        offsets: (r,) [m]; a point p is inside when normals @ p <= offsets.
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray

    @property
    def is_degenerate(self) -> bool:
        """True for a segment or a single point (zero area)."""
        return self.vertices.shape[0] < 3

    @property
    def area(self) -> float:
        """Area [m^2] (shoelace formula); 0 for a degenerate hull."""
        if self.is_degenerate:
            return 0.0
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    def edge_excess(self, p: np.ndarray) -> np.ndarray | float:
        """max_i (n_i . p - b_i) [m] of p, (2,) or (n, 2) [m] (a float, else (n,)): inside,
        minus the distance to the boundary; outside, at most the distance to the polygon
        (equal unless the nearest boundary point is a vertex)."""
        p = np.asarray(p, dtype=float)
        if p.shape == (2,):  # the control loop's case, compiled
            return _max_excess(self.normals, self.offsets, p[0], p[1])
        return np.max(p @ self.normals.T - self.offsets, axis=-1)

    def contains(self, p: np.ndarray, margin: float = 0.0, tol: float = 1e-12) -> bool | np.ndarray:
        """Whether p, (2,) or (n, 2), is inside the polygon shrunk by `margin`, within `tol` [m]."""
        return self.edge_excess(p) <= tol - margin


_SPIKE_COSINE = 1e-9  # 1 + cos of a vertex's turn below which its offset is left to the clipping


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _max_excess(normals: np.ndarray, offsets: np.ndarray, x: float, y: float) -> float:
    """max_i (n_i . (x, y) - b_i) [m]; NaN if any term is, like numpy's max."""
    excess = -np.inf
    for i in range(offsets.shape[0]):
        value = normals[i, 0] * x + normals[i, 1] * y - offsets[i]
        if value > excess or value != value:  # a NaN stays
            excess = value
    return excess


@numba.njit(cache=True, no_cfunc_wrapper=True)
def offset_ring(vertices: np.ndarray, normals: np.ndarray, margin: float) -> np.ndarray:
    """Vertices (m, 2) of the polygon shrunk by margin, vertex i where the shifted lines of
    edges i - 1 and i meet, v_i - margin (n_(i-1) + n_i) / (1 + n_(i-1) . n_i): the erosion
    if every edge keeps a positive length along (-n_y, n_x), else (0, 2)."""
    m = vertices.shape[0]
    ring = np.empty((m, 2))
    for i in range(m):
        px, py = normals[i - 1, 0], normals[i - 1, 1]  # i - 1 = -1: the last edge
        nx, ny = normals[i, 0], normals[i, 1]
        cosine = 1.0 + px * nx + py * ny
        if not cosine > _SPIKE_COSINE:
            return np.empty((0, 2))  # a needle-sharp vertex: leave it to the clipping
        s = margin / cosine
        ring[i, 0] = vertices[i, 0] - s * (px + nx)
        ring[i, 1] = vertices[i, 1] - s * (py + ny)
    for i in range(m):
        j = (i + 1) % m
        ex, ey = ring[j, 0] - ring[i, 0], ring[j, 1] - ring[i, 1]
        if not ey * normals[i, 0] - ex * normals[i, 1] > HULL_TOLERANCE:
            return np.empty((0, 2))
    return ring


@numba.njit(cache=True, no_cfunc_wrapper=True)
def project_one(
    vertices: np.ndarray, normals: np.ndarray, offsets: np.ndarray, p: np.ndarray, margin: float
) -> tuple[bool, float, float]:
    """(done, x, y): the nearest point to p (2,) [m] of a proper polygon (m >= 3 vertices)
    shrunk by `margin` [m] (Section III-A's clip of the desired CoP), p itself inside; done
    False where an edge vanishes once shrunk (tasks/cop_region.py then clips)."""
    x, y = p[0], p[1]
    if _max_excess(normals, offsets, x, y) <= -margin:
        return True, x, y  # already inside the shrunk polygon: no need to build it
    ring = offset_ring(vertices, normals, margin) if margin > 0.0 else vertices
    m = ring.shape[0]
    if m == 0:
        return False, x, y
    bx, by = nearest_on_ring(ring, m, x, y)  # p is outside: the nearest point of the boundary
    return True, bx, by


# One signature, a ring of any layout: `project_one` passes views of a polygon's table,
# tasks/cop_region.py contiguous rings; a lazily typed kernel compiled once for each.
_RING_SIGNATURE = types.UniTuple(types.float64, 2)(
    types.float64[:, :], types.int64, types.float64, types.float64
)


@numba.njit([_RING_SIGNATURE], cache=True, no_cfunc_wrapper=True)
def nearest_on_ring(ring: np.ndarray, m: int, x: float, y: float) -> tuple[float, float]:
    """The point of the closed polyline ring[:m] (m = 2: a segment, 1: a point) nearest (x, y)."""
    if m == 1:
        return ring[0, 0], ring[0, 1]
    best, bx, by = np.inf, x, y
    for i in range(m if m > 2 else 1):
        j = (i + 1) % m
        ax, ay = ring[i, 0], ring[i, 1]
        ex, ey = ring[j, 0] - ax, ring[j, 1] - ay
        length2 = ex * ex + ey * ey
        t = 0.0 if length2 == 0.0 else ((x - ax) * ex + (y - ay) * ey) / length2
        t = min(max(t, 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        gap = (x - qx) ** 2 + (y - qy) ** 2
        if gap < best:
            best, bx, by = gap, qx, qy
    return bx, by


def hull_indices(points_xy: np.ndarray) -> np.ndarray:
    """Indices (m,) into points_xy (n >= 1, 2) [m] (extra columns ignored) of the hull vertices,
    counter-clockwise from the lowest (x, y) (:func:`hull_vertices`); ValueError if not finite."""
    return _hull(np.asarray(points_xy, dtype=float))[1]


def _hull(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`hull_vertices` of pts[:, :2]: those points, the vertex indices and their table."""
    xy, n = np.ascontiguousarray(pts[:, :2]), pts.shape[0]
    hull, table = np.empty(n, dtype=np.intp), np.empty((n, 5))
    m = hull_vertices(xy, hull, table)
    if m == 0:
        raise ValueError("points_xy must be finite")
    return xy, hull[:m], table[:m]


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Hull vertices (m, 2) [m], counter-clockwise; see :func:`hull_indices`."""
    pts = np.asarray(points_xy, dtype=float)
    return pts[hull_indices(pts), :2]


def support_polygon(points_xy: np.ndarray) -> Polygon:
    """Convex hull of contact points (n, 2) [m] (extra columns, z, ignored) as a
    :class:`Polygon`; ValueError on an empty or non-finite input."""
    pts = np.asarray(points_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] < 2:
        raise ValueError(f"points_xy must have shape (n >= 1, 2), got {pts.shape}")
    xy, hull, rows = _hull(pts)
    if hull.shape[0] < 3:
        return _degenerate_polygon(xy[hull])
    return Polygon(rows[:, :2], rows[:, 2:4], rows[:, 4])  # one array, three views


def _degenerate_polygon(vertices: np.ndarray) -> Polygon:
    """A segment (2 vertices) or a point (1) as the four half-planes that bound it."""
    if vertices.shape[0] == 2:
        direction = vertices[1] - vertices[0]
        direction /= np.linalg.norm(direction)
    else:
        direction = np.array([1.0, 0.0])
    perp = np.array([direction[1], -direction[0]])
    normals = np.array([perp, direction, -perp, -direction])
    # Support values of the vertex set along each normal: exactly the segment or point.
    offsets = np.max(vertices @ normals.T, axis=0)
    return Polygon(vertices, normals, offsets)
