"""Support polygon: the convex hull of the supporting contact points, in half-plane form.

The paper requires the CoP r_P to lie in the "supporting convex hull composed of r_Sj"
(Section II, Fig. 2), and Section III-A clips the desired CoP to it. Everything here is
2-D, in the horizontal (x, y) plane of the support frame Sigma_W [m].
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

#: Collinearity and duplicate threshold of the hull, as a length [m].
HULL_TOLERANCE = 1e-12


class Polygon(NamedTuple):
    """A convex polygon {p : normals @ p <= offsets}, with its vertices.

    For a proper polygon (3 or more vertices), half-plane i holds edge i, from vertices[i]
    to vertices[(i + 1) % m], with its outward unit normal. A degenerate hull (a segment
    or a single point, e.g. a foot on a line contact) is described by four half-planes
    whose intersection is exactly that segment or point.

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
        """max_i (n_i . p - b_i): how far p lies beyond the worst half-plane [m].

        Negative inside, where its magnitude is the exact distance to the boundary;
        positive outside, where it is at most the Euclidean distance to the polygon
        (equal unless the nearest boundary point is a vertex).

        Args:
            p: (2,) or (n, 2) points [m].

        Returns:
            float for one point, (n,) otherwise.
        """
        p = np.asarray(p, dtype=float)
        excess = np.max(p @ self.normals.T - self.offsets, axis=-1)
        return float(excess) if p.ndim == 1 else excess

    def contains(self, p: np.ndarray, margin: float = 0.0, tol: float = 1e-12) -> bool | np.ndarray:
        """Whether p lies inside the polygon shrunk by `margin` [m], within `tol` [m].

        Args:
            p: (2,) or (n, 2) points [m].

        Returns:
            bool for one point, (n,) bool array otherwise.
        """
        excess = self.edge_excess(p)
        inside = np.asarray(excess) <= tol - margin
        return bool(inside) if np.ndim(excess) == 0 else inside

    def inradius_at(self, p: np.ndarray) -> float:
        """Distance from an inside point p (2,) to the boundary [m]; negative outside."""
        return -float(np.max(self.normals @ np.asarray(p, dtype=float) - self.offsets))

    def shrink(self, margin: float) -> Polygon:
        """The polygon eroded by a disc of radius `margin` [m] (every edge moved inward).

        Raises:
            ValueError: if margin < 0, or if the eroded polygon is empty.
        """
        if margin < 0.0:
            raise ValueError(f"margin must be >= 0 [m], got {margin}")
        if margin == 0.0:
            return self
        if self.is_degenerate:
            raise ValueError(
                f"a degenerate polygon ({self.vertices.shape[0]} vertices) is empty once "
                f"shrunk by margin {margin} m; only margin 0 is valid"
            )
        # Sutherland-Hodgman: clip by each inward-shifted half-plane in turn (m <= 16).
        poly = self.vertices
        for normal, offset in zip(self.normals, self.offsets - margin, strict=True):
            side = poly @ normal - offset
            nxt = np.roll(poly, -1, axis=0)
            side_nxt = np.roll(side, -1)
            out: list[np.ndarray] = []
            for a, b, sa, sb in zip(poly, nxt, side, side_nxt, strict=True):
                if sa <= 0.0:
                    out.append(a)
                if (sa <= 0.0) != (sb <= 0.0):
                    out.append(a + (b - a) * (sa / (sa - sb)))
            poly = np.array(out).reshape(-1, 2)
            if poly.shape[0] == 0:
                raise ValueError(
                    f"margin {margin} m empties the polygon (the largest inscribed disc "
                    "is smaller); use a smaller margin"
                )
        return support_polygon(poly)

    def project(self, p: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Nearest point to p inside the polygon shrunk by `margin` [m].

        Used to clip a desired CoP to the support region (Section III-A). Points already
        inside are returned unchanged.

        Args:
            p: (2,) or (n, 2) points [m].

        Returns:
            Same shape as p [m].

        Raises:
            ValueError: if the shrunk polygon is empty (see :meth:`shrink`).
        """
        p = np.asarray(p, dtype=float)
        if p.ndim == 1 and not self.is_degenerate and self.edge_excess(p) <= -margin:
            return p.copy()  # already inside the shrunk polygon: no need to build it
        target = self.shrink(margin)
        pts = np.atleast_2d(p)
        a = target.vertices
        edge = np.roll(a, -1, axis=0) - a  # zero for a single-point hull
        length2 = np.einsum("ij,ij->i", edge, edge)
        rel = pts[:, None, :] - a[None, :, :]  # (n, m, 2)
        t = np.einsum("nmj,mj->nm", rel, edge) / np.where(length2 > 0.0, length2, 1.0)
        nearest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * edge[None]  # (n, m, 2)
        gap = pts[:, None] - nearest
        dist2 = np.einsum("nmj,nmj->nm", gap, gap)
        best = nearest[np.arange(pts.shape[0]), np.argmin(dist2, axis=1)]
        inside = np.asarray(target.contains(pts, tol=0.0))
        out = np.where(inside[:, None], pts, best)
        return out[0] if p.ndim == 1 else out


def hull_indices(points_xy: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain: indices of the hull vertices, counter-clockwise.

    Collinear and duplicate points are dropped.

    Args:
        points_xy: (n, 2) [m], n >= 1.

    Returns:
        (m,) int indices into points_xy, m <= n, starting from the lowest (x, y) point.
    """
    xy = np.asarray(points_xy, dtype=float)[:, :2].tolist()
    return np.array(hull_of_subset(xy, range(len(xy))), dtype=np.intp)


def hull_of_subset(xy: list[list[float]], subset: Iterable[int]) -> list[int]:
    """:func:`hull_indices` of the points xy[i], i in subset, as indices into xy.

    Plain Python floats on purpose: for the <= 16 points of a biped's soles this is
    several times faster than numpy scalars.
    """
    order = sorted(subset, key=xy.__getitem__)
    uniq = [order[0]]
    px, py = xy[order[0]]
    for i in order[1:]:
        x, y = xy[i]
        if abs(x - px) > HULL_TOLERANCE or abs(y - py) > HULL_TOLERANCE:
            uniq.append(i)
            px, py = x, y
    if len(uniq) <= 2:
        return uniq
    ys = [xy[i][1] for i in uniq]
    # Cross products are areas: scale the tolerance by the extent to keep it a length.
    extent = max(xy[uniq[-1]][0] - xy[uniq[0]][0], max(ys) - min(ys), 1.0)
    eps = HULL_TOLERANCE * extent

    def chain(sequence: list[int]) -> list[int]:
        out: list[int] = []
        for i in sequence:
            bx, by = xy[i]
            while len(out) >= 2:
                ox, oy = xy[out[-2]]
                ax, ay = xy[out[-1]]
                if (ax - ox) * (by - oy) - (ay - oy) * (bx - ox) > eps:
                    break  # strict left turn: keep
                out.pop()
            out.append(i)
        return out

    hull = chain(uniq)[:-1] + chain(uniq[::-1])[:-1]
    if len(hull) < 3:  # all collinear: keep the two extreme points
        hull = [uniq[0], uniq[-1]]
    return hull


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Hull vertices (m, 2) [m], counter-clockwise; see :func:`hull_indices`."""
    pts = np.asarray(points_xy, dtype=float)
    return pts[hull_indices(pts), :2]


def support_polygon(points_xy: np.ndarray) -> Polygon:
    """Convex hull of contact points as a :class:`Polygon` (vertices, normals, offsets).

    Args:
        points_xy: (n, 2) contact point positions [m]; extra columns (z) are ignored.

    Raises:
        ValueError: on an empty or non-finite input.
    """
    pts = np.asarray(points_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] < 2:
        raise ValueError(f"points_xy must have shape (n >= 1, 2), got {pts.shape}")
    if not np.isfinite(pts[:, :2]).all():
        raise ValueError("points_xy must be finite")
    idx = hull_indices(pts)
    vertices = pts[idx, :2]
    m = vertices.shape[0]
    if m >= 3:
        # Python floats beat numpy's per-call overhead for m <= 16 edges.
        v = vertices.tolist()
        normals_l, offsets_l = [], []
        for (ax, ay), (bx, by) in zip(v, v[1:] + v[:1], strict=True):
            ex, ey = bx - ax, by - ay
            inv = 1.0 / math.hypot(ex, ey)
            nx, ny = ey * inv, -ex * inv
            normals_l.append((nx, ny))
            offsets_l.append(nx * ax + ny * ay)
        return Polygon(vertices, np.array(normals_l), np.array(offsets_l))
    if m == 2:
        direction = vertices[1] - vertices[0]
        direction /= np.linalg.norm(direction)
    else:
        direction = np.array([1.0, 0.0])
    perp = np.array([direction[1], -direction[0]])
    normals = np.array([perp, direction, -perp, -direction])
    # Support values of the vertex set along each normal: exactly the segment or point.
    offsets = np.max(vertices @ normals.T, axis=0)
    return Polygon(vertices, normals, offsets)
