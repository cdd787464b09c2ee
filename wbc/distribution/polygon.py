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
        if p.shape == (2,):  # the control loop's case, in plain floats
            x, y = p.tolist()
            return _excess_at(self.normals.tolist(), self.offsets.tolist(), x, y)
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
        if isinstance(excess, float):
            return excess <= tol - margin
        return np.asarray(excess) <= tol - margin

    def inradius_at(self, p: np.ndarray) -> float:
        """Distance from an inside point p (2,) to the boundary [m]; negative outside."""
        return -float(self.edge_excess(p))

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
        ring = self._offset_ring(margin)
        if ring is not None:
            return Polygon(np.array(ring).reshape(-1, 2), self.normals, self.offsets - margin)
        # Some edge vanishes: Sutherland-Hodgman, clipping by each inward-shifted
        # half-plane in turn (m <= 16).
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

    def _offset_ring(self, margin: float) -> list[float] | None:
        """Vertices (flat x, y) of the shrunk polygon when it keeps every edge, else None.

        Vertex i moves to where the shifted lines of edges i - 1 and i meet,
        v_i - margin (n_(i-1) + n_i) / (1 + n_(i-1) . n_i); the result is the erosion if
        every edge keeps a positive length along its own direction.
        """
        vertices, normals = self.vertices.tolist(), self.normals.tolist()
        ring: list[float] = []
        px, py = normals[-1]
        for (ax, ay), (nx, ny) in zip(vertices, normals, strict=True):
            cosine = 1.0 + px * nx + py * ny
            if not cosine > _SPIKE_COSINE:
                return None  # a needle-sharp vertex: leave it to the clipping
            s = margin / cosine
            ring += (ax - s * (px + nx), ay - s * (py + ny))
            px, py = nx, ny
        m = len(vertices)
        for i, (nx, ny) in enumerate(normals):
            j = 2 * (i + 1) % (2 * m)
            ex, ey = ring[j] - ring[2 * i], ring[j + 1] - ring[2 * i + 1]
            if not ey * nx - ex * ny > HULL_TOLERANCE:  # along edge i, (-n_y, n_x)
                return None
        return ring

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
        if p.shape == (2,) and not self.is_degenerate:
            x, y = p.tolist()
            if _excess_at(self.normals.tolist(), self.offsets.tolist(), x, y) <= -margin:
                return p.copy()  # already inside the shrunk polygon: no need to build it
            ring = self._offset_ring(margin) if margin > 0.0 else self.vertices.ravel().tolist()
            if ring is not None:  # p is outside: its nearest point is on the boundary
                return np.array(_nearest_on_ring(ring, x, y))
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


#: 1 + cos of the turn at a vertex below which offsetting it is left to the clipping.
_SPIKE_COSINE = 1e-9


def _excess_at(normals: list[list[float]], offsets: list[float], x: float, y: float) -> float:
    """max_i (n_i . (x, y) - b_i) in plain floats [m]."""
    return max([nx * x + ny * y - b for (nx, ny), b in zip(normals, offsets, strict=True)])


def _nearest_on_ring(ring: list[float], x: float, y: float) -> tuple[float, float]:
    """The point of the closed polygon `ring` (flat x, y) nearest to (x, y) [m]."""
    best = (math.inf, x, y)
    m = len(ring) // 2
    for i in range(m):
        ax, ay = ring[2 * i], ring[2 * i + 1]
        j = 2 * (i + 1) % (2 * m)
        ex, ey = ring[j] - ax, ring[j + 1] - ay
        t = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        qx, qy = ax + t * ex, ay + t * ey
        gap = (x - qx) ** 2 + (y - qy) ** 2
        if gap < best[0]:
            best = (gap, qx, qy)
    return best[1], best[2]


def hull_indices(points_xy: np.ndarray) -> np.ndarray:
    """Indices of the hull vertices, counter-clockwise; see :func:`hull_of_subset`.

    Args:
        points_xy: (n, 2) [m], n >= 1.

    Returns:
        (m,) int indices into points_xy, m <= n, starting from the lowest (x, y) vertex.
    """
    xy = np.asarray(points_xy, dtype=float)[:, :2].tolist()
    return np.array(hull_of_subset(xy, range(len(xy))), dtype=np.intp)


def hull_of_subset(xy: list[list[float]], subset: Iterable[int]) -> list[int]:
    """Hull vertices of the points xy[i], i in subset, as indices into xy.

    Andrew's monotone chain with exact turn tests, then the vertices whose turn is
    within the tolerance (collinear points, near-duplicates) are dropped, flattest
    first. Testing the turns with a tolerance inside the chain instead can drop a true
    corner: with x coordinates within the tolerance of each other, sorting by x no
    longer orders the points along a nearly vertical edge. A hull of fewer than 3
    vertices is the segment between the two points farthest apart, or a single point.

    Plain Python floats on purpose: for the <= 16 points of a biped's soles this is
    several times faster than numpy's per-call overhead.

    Returns:
        Counter-clockwise, no three collinear, starting from the lowest (x, y) vertex.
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
    hull = _chain(xy, uniq)[:-1] + _chain(xy, uniq[::-1])[:-1]
    return _without_flat_vertices(xy, hull, uniq)


def _chain(xy: list[list[float]], sequence: list[int]) -> list[int]:
    """One monotone chain: the points of `sequence` at strict left turns."""
    out: list[int] = []
    for i in sequence:
        bx, by = xy[i]
        while len(out) >= 2:
            ox, oy = xy[out[-2]]
            ax, ay = xy[out[-1]]
            if (ax - ox) * (by - oy) - (ay - oy) * (bx - ox) > 0.0:
                break
            out.pop()
        out.append(i)
    return out


def _without_flat_vertices(xy: list[list[float]], hull: list[int], uniq: list[int]) -> list[int]:
    """The hull without vertices turning by no more than the tolerance, flattest first."""
    m = len(hull)
    if m < 3:
        return _segment(xy, uniq)
    pts = [xy[i] for i in hull]
    # Twice the area of (previous, vertex, next): > 0 for a left turn [m^2].
    before, after = pts[-1:] + pts[:-1], pts[1:] + pts[:1]
    turns = [
        (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)
        for (ox, oy), (ax, ay), (bx, by) in zip(before, pts, after, strict=True)
    ]
    flattest = min(turns)
    ys = [y for _, y in pts]
    # Turns are areas: scale the tolerance by the extent to keep it a length.
    eps = HULL_TOLERANCE * max(xy[uniq[-1]][0] - xy[uniq[0]][0], max(ys) - min(ys), 1.0)
    if flattest > eps:
        return hull
    while flattest <= eps:
        i = turns.index(flattest)
        del hull[i], pts[i], turns[i]
        m -= 1
        if m < 3:
            return _segment(xy, uniq)
        for j in (i - 1, i % m):  # the neighbours of the dropped vertex turn anew
            (ox, oy), (ax, ay), (bx, by) = pts[j - 1], pts[j], pts[(j + 1) % m]
            turns[j] = (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)
        flattest = min(turns)
    start = min(range(m), key=lambda j: pts[j])
    return hull[start:] + hull[:start]


def _segment(xy: list[list[float]], uniq: list[int]) -> list[int]:
    """The two points of `uniq` farthest apart, lowest (x, y) first; one if they coincide."""

    def farthest(i: int) -> int:
        x, y = xy[i]
        return max(uniq, key=lambda j: (xy[j][0] - x) ** 2 + (xy[j][1] - y) ** 2)

    end = farthest(uniq[0])
    start = farthest(end)
    (ax, ay), (bx, by) = xy[start], xy[end]
    if abs(ax - bx) <= HULL_TOLERANCE and abs(ay - by) <= HULL_TOLERANCE:
        return [uniq[0]]
    return sorted([start, end], key=xy.__getitem__)


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Hull vertices (m, 2) [m], counter-clockwise; see :func:`hull_indices`."""
    pts = np.asarray(points_xy, dtype=float)
    return pts[hull_indices(pts), :2]


def support_polygon(points_xy: np.ndarray) -> Polygon:
    """Convex hull of contact points as a :class:`Polygon` (vertices, normals, offsets).

    The hull of the same contact points rarely changes from one control tick to the
    next, so recent hulls are tried first (:func:`_verified_hull`); the result is always
    exactly that of :func:`hull_of_subset`.

    Args:
        points_xy: (n, 2) contact point positions [m]; extra columns (z) are ignored.

    Raises:
        ValueError: on an empty or non-finite input.
    """
    pts = np.asarray(points_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[0] == 0 or pts.shape[1] < 2:
        raise ValueError(f"points_xy must have shape (n >= 1, 2), got {pts.shape}")
    xy = (pts if pts.shape[1] == 2 else pts[:, :2]).tolist()
    # A sum is finite only if every term is (an overflow is checked again below).
    if not math.isfinite(sum(map(sum, xy))) and not np.isfinite(pts[:, :2]).all():
        raise ValueError("points_xy must be finite")
    n = len(xy)
    recent = _RECENT_HULLS.setdefault(n, [])
    for rank, (candidate, others) in enumerate(recent):
        found = _verified_hull(xy, candidate, others)
        if found is not None:
            if rank:
                recent.insert(0, recent.pop(rank))
            return _polygon(*found)
    hull = hull_of_subset(xy, range(n))
    if len(hull) < 3:
        return _degenerate_polygon(pts[hull, :2])
    vertex = set(hull)
    recent.insert(0, (tuple(hull), tuple(j for j in range(n) if j not in vertex)))
    del recent[_RECENT_PER_SIZE:]
    return _polygon(hull, _edge_rows([xy[i] for i in hull]))


#: Recent hulls per number of points, most recent first: (vertex indices, the others).
_RECENT_HULLS: dict[int, list[tuple[tuple[int, ...], tuple[int, ...]]]] = {}
_RECENT_PER_SIZE = 4
#: Margins of :func:`_verified_hull`, far beyond the hull's tolerance and round-off.
_TWIN_DISTANCE = 1e-6  # [m] a point this near two edge lines may be a vertex's twin
_FLAT_EXCESS = 1e-14  # [m] a point at most this far beyond an edge is flat on it
_TURN_FACTOR = 100.0  # vertices turn by this many times the tolerance at least
_EDGE_FACTOR = 1e-4  # edges are at least this times the extent long [m / m]


def _edge_rows(v: list[list[float]]) -> list[float]:
    """(x, y, n_x, n_y, b) of vertex i and edge i (vertex i to i + 1), flat [m]."""
    rows: list[float] = []
    for (ax, ay), (bx, by) in zip(v, v[1:] + v[:1], strict=True):
        ex, ey = bx - ax, by - ay
        inv = 1.0 / math.hypot(ex, ey)
        nx, ny = ey * inv, -ex * inv
        rows += (ax, ay, nx, ny, nx * ax + ny * ay)
    return rows


def _verified_hull(
    xy: list[list[float]], candidate: tuple[int, ...], others: tuple[int, ...]
) -> tuple[list[int], list[float]] | None:
    """The candidate vertex indices as :func:`hull_of_subset` returns them, or None.

    Accepted only far from every decision the hull takes with its tolerance, where the
    answer is certain: the candidate is a convex polygon (every turn left and well above
    the tolerance, the edge directions winding once, no short edge), and every other
    point is inside it, or at most _FLAT_EXCESS beyond a single edge (a collinear point,
    which the hull drops), and near no second edge line (no twin of a vertex). The hull
    then has exactly these vertices, started, like the hull, from the lowest (x, y).

    Args:
        candidate: vertex indices, counter-clockwise; others: every other index.

    Returns:
        The hull indices and their :func:`_edge_rows`.
    """
    v = [xy[i] for i in candidate]
    rows: list[float] = []
    lines = []
    least_turn = math.inf
    shortest = math.inf
    perimeter_x = perimeter_y = 0.0  # twice the extent at least
    crossings = 0
    (ax, ay), (bx, by) = v[-1], v[0]
    px, py = bx - ax, by - ay  # the edge into vertex 0
    for (ax, ay), (bx, by) in zip(v, v[1:] + v[:1], strict=True):
        ex, ey = bx - ax, by - ay
        turn = px * ey - py * ex
        length = math.hypot(ex, ey)
        if turn < least_turn:
            least_turn = turn
        if length < shortest:
            shortest = length
        perimeter_x += abs(ex)
        perimeter_y += abs(ey)
        # Left turns of less than half a turn each: the edge directions wind once
        # around iff they pass the direction -x once (from y > 0 to y <= 0).
        crossings += py > 0.0 >= ey
        px, py = ex, ey
        if length > 0.0:  # the same arithmetic as _edge_rows: bit for bit its rows
            inv = 1.0 / length
            nx, ny = ey * inv, -ex * inv
            b = nx * ax + ny * ay
            lines.append((nx, ny, b))
            rows += (ax, ay, nx, ny, b)
    extent = max(perimeter_x, perimeter_y, 2.0)  # an upper bound: stricter margins
    if not (
        crossings == 1
        and least_turn > _TURN_FACTOR * HULL_TOLERANCE * extent
        and shortest > _EDGE_FACTOR * extent
    ):
        return None
    for j in others:
        x, y = xy[j]
        near = False
        for nx, ny, b in lines:
            excess = nx * x + ny * y - b
            if excess > -_TWIN_DISTANCE:
                if excess > _FLAT_EXCESS or near:
                    return None
                near = True
    start = v.index(min(v))
    if start == 0:
        return list(candidate), rows
    return list(candidate[start:] + candidate[:start]), rows[5 * start :] + rows[: 5 * start]


def _polygon(hull: list[int], rows: list[float]) -> Polygon:
    """The Polygon of a proper hull from its :func:`_edge_rows` (one array, three views)."""
    table = np.array(rows).reshape(len(hull), 5)
    return Polygon(table[:, :2], table[:, 2:4], table[:, 4])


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
