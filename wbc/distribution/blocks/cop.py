"""The CoP in its polygon shrunk by a margin (eq. 12 times the load; docs/qp.md, the
`SupportCop` and `SoleCop` rows): the total force's in the support polygon, each foot's in
its sole, a row per hull edge, sum_j (n . p_j - b + m) f_zj <= 0, padded to k rows per family."""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar, NamedTuple

import numba
import numpy as np

from wbc import kernel_cache
from wbc.distribution.blocks.base import AuditLog, Block, BlockSize, tick_fill
from wbc.distribution.hull import hull_vertices
from wbc.distribution.polygon import support_polygon
from wbc.distribution.types import cop_of

if TYPE_CHECKING:
    from wbc.distribution.blocks.base import ForceQP, Placement, Shape

MARGIN_CAP_FRACTION = 0.5  # of the point centroid's depth: uniform forces meet every row
EDGE_REUSE_TOLERANCE = 1e-9  # edges are kept while every point is this near their inner side [m]
MIN_LOAD = 1.0  # the audit places a CoP only for a normal load above this [N]


class CopFill(NamedTuple):
    """Its `capacity` rows from `row`; edges (5, capacity): per edge its points
    (counter-clockwise) and foot slot (-1: all points), then the count in use and 1 if
    they must be found every tick (a hull of no area), then scratch; depth: per edge."""

    row: int
    capacity: int
    per_foot: bool
    margin: float
    edges: np.ndarray
    depth: np.ndarray


@tick_fill(CopFill)
def _fill_cop(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
    edges, depth, row, margin, k = data.edges, data.depth, data.row, data.margin, pts.shape[0]
    if data.capacity == 0:  # the soles of one foot: its sole is the support
        return
    # Edges kept from an earlier tick of these feet are checked as the rows are written,
    # and found again if a point has crossed one (or the feet changed, or had no area).
    check = edges[3, 1] == 0 and not new_feet
    if not check:
        _find_edges(pts, slot, edges, data.per_foot)
    count, i = edges[3, 0], 0
    while i < count:
        t, h, polygon = edges[0, i], edges[1, i], edges[2, i]
        ex, ey = pts[h, 0] - pts[t, 0], pts[h, 1] - pts[t, 1]
        length = math.sqrt(ex * ex + ey * ey)
        length = length if length > 1e-300 else 1e-300
        nx, ny = ey / length, -ex / length
        b = nx * pts[t, 0] + ny * pts[t, 1]
        total, members, crossed = 0.0, 0, check and length <= EDGE_REUSE_TOLERANCE
        for j in range(k):
            distance = 0.0
            if polygon < 0 or slot[j] == polygon:
                distance = nx * pts[j, 0] + ny * pts[j, 1] - b
                crossed |= check and distance > EDGE_REUSE_TOLERANCE
                total, members = total + distance, members + 1
            rows[row + i, 3 * j + 2] = distance
        if crossed:  # no longer the hulls: find them, and start again
            _find_edges(pts, slot, edges, data.per_foot)
            count, i, check = edges[3, 0], 0, False
            continue
        depth[i], i = -total / members, i + 1
    for i in range(count):
        polygon, least = edges[2, i], np.inf
        for e in range(count):
            if edges[2, e] == polygon:
                least = depth[e] if depth[e] < least else least
        capped = margin if margin < MARGIN_CAP_FRACTION * least else MARGIN_CAP_FRACTION * least
        for j in range(k):
            if polygon < 0 or slot[j] == polygon:
                rows[row + i, 3 * j + 2] += capped
        up[row + i] = 0.0
    for i in range(count, data.capacity):
        for j in range(k):
            rows[row + i, 3 * j + 2] = 0.0
        up[row + i] = 1.0


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _find_edges(points, slot, edges, per_foot):
    """The counter-clockwise hull edges (`hull_vertices`) of every foot's points (per_foot;
    slot -1: none) or of all points into edges (5, >= k), laid out as :class:`CopFill`'s."""
    k, count, stale, n_feet = points.shape[0], 0, False, 1
    for j in range(k):
        n_feet = slot[j] + 1 if slot[j] >= n_feet else n_feet
    hull, table, members = np.empty(k, np.intp), np.empty((k, 5)), np.empty(k, np.int64)
    for f in range(n_feet if per_foot else 1):
        polygon, n = f if per_foot else -1, 0
        for j in range(k):
            if polygon < 0 or slot[j] == polygon:
                members[n], n = j, n + 1
        xy = np.empty((n, 2))
        for a in range(n):
            xy[a, 0], xy[a, 1] = points[members[a], 0], points[members[a], 1]
        m = hull_vertices(xy, hull, table)
        stale |= m < 3
        first = count
        for i in range(m if m >= 3 else 0):
            tail, head = members[hull[i]], members[hull[(i + 1) % m]]
            # In order of their tails: the same hull gives the same rows whichever vertex
            # the wrapping started from (a tick in place builds what a fresh build does).
            at = count
            while at > first and edges[0, at - 1] > tail:
                edges[0, at], edges[1, at] = edges[0, at - 1], edges[1, at - 1]
                at -= 1
            edges[0, at], edges[1, at], edges[2, count], count = tail, head, polygon, count + 1
    edges[3, 0], edges[3, 1] = count, stale


@dataclass(frozen=True)
class _InPolygon(Block):
    """What the two CoP families share."""

    per_foot: ClassVar[bool]
    margin: float

    def __post_init__(self) -> None:
        for name in ("margin", "sole_margin"):
            value = getattr(self, name, 0.0)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite length >= 0 [m], got {value}")

    def size(self, shape: Shape) -> BlockSize:  # the soles of one foot: none
        return BlockSize(rows=shape.n_points if shape.n_feet > 1 or not self.per_foot else 0)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        qp.upper[at.rows] = 1.0  # 0 <= 1 until the first fill

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> CopFill:
        n, margin = at.rows.stop - at.rows.start, self.margin
        if shape.n_feet == 1:  # the support is the sole, shrunk by the larger margin
            margin = max(margin, getattr(self, "sole_margin", 0.0))
        edges = np.zeros((5, max(n, 2)), dtype=np.int64)
        edges[3, 1] = 1  # no edge yet: to be found
        return CopFill(at.rows.start, n, self.per_foot, margin, edges, np.zeros(n))

    def repair(self, forces: np.ndarray, qp: ForceQP, at: Placement) -> None:
        """Blend f_z towards its mean (uniform: it meets every row) by the least factor
        meeting the rows; sum f_z and f_z >= f_min stay."""
        k, fz = forces.shape[0], forces[:, 2]
        coefficients, limit = qp.rows[at.rows, 2 : 3 * k : 3], qp.upper[at.rows]
        broken = coefficients @ fz - limit
        safe = coefficients @ np.full(k, fz.mean()) - limit  # < 0 on every row in use
        over = broken > 0.0
        if over.any():
            alpha = np.max(broken[over] / (broken[over] - safe[over]))
            forces[:, 2] = (1.0 - alpha) * fz + alpha * fz.mean()


@dataclass(frozen=True)
class SupportCop(_InPolygon):
    """The total CoP in the support polygon shrunk by `margin` [m]; with one foot the
    support is its sole, shrunk by the larger of `margin` and `sole_margin`."""

    name = "support_cop"
    audit_keys = ("ticks_cop_outside_polygon", "worst_cop_outside_m")
    per_foot = False
    margin: float = 0.01
    sole_margin: float = 0.0

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """How far each tick's total CoP lies beyond the support polygon [m]."""
        return polygon_excess_ticks(log.points, log.forces, ~np.isnan(log.forces[:, :, 2]))


@dataclass(frozen=True)
class SoleCop(_InPolygon):
    """Each foot's CoP in its sole shrunk by `margin` [m] (no rows with one foot: its sole
    is the support)."""

    name = "sole_cop"
    audit_keys = ("ticks_foot_cop_outside_sole", "worst_foot_cop_outside_m")
    per_foot = True
    margin: float = 0.005

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """How far each tick's worst foot CoP lies beyond its sole [m] (0 below 3 points)."""
        supporting = ~np.isnan(log.forces[:, :, 2])
        worst = np.full(len(log.forces), -np.inf)
        for f in np.unique(log.foot_of_point):
            sole = supporting & (log.foot_of_point == f)
            excess = polygon_excess_ticks(log.points, log.forces, sole)
            np.maximum(worst, np.where(sole.sum(axis=1) >= 3, excess, -np.inf), out=worst)
        worst[(supporting.sum(axis=1) < 3) | np.isneginf(worst)] = 0.0
        return worst


def polygon_excess(points: np.ndarray, forces: np.ndarray) -> float:
    """How far the CoP of `forces` lies outside the hull of `points` (<= 0 inside) [m]."""
    if not forces[:, 2].sum() > MIN_LOAD:
        return 0.0  # unloaded: no CoP to place (the normal-force audit covers pulling)
    return float(support_polygon(points[:, :2]).edge_excess(cop_of(points, forces)))


def polygon_excess_ticks(points: np.ndarray, forces: np.ndarray, member: np.ndarray) -> np.ndarray:
    """:func:`polygon_excess` of every tick for the points of `member` (n, k), compiled: 0
    below 3 points or MIN_LOAD, a flat hull by :func:`polygon_excess`; forces NaN outside ok."""
    out, flat = np.zeros(member.shape[0]), np.zeros(member.shape[0], dtype=np.bool_)
    _excess_ticks(np.ascontiguousarray(points, dtype=float), forces, member, out, flat)
    for i in np.flatnonzero(flat):
        out[i] = polygon_excess(points[i, member[i]], forces[i, member[i]])
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _excess_ticks(points, forces, member, out, flat):
    n, k = member.shape
    slot, edges = np.empty(k, np.int64), np.empty((5, max(k, 2)), np.int64)
    per_foot = n >= 0  # the members' own hull; typed, not Literal[bool](True): one compile
    for i in range(n):
        count, load, cx, cy = 0, 0.0, 0.0, 0.0
        for j in range(k):
            slot[j] = 0 if member[i, j] else -1
            if member[i, j]:
                fz = forces[i, j, 2]
                count, load = count + 1, load + fz
                cx, cy = cx + fz * points[i, j, 0], cy + fz * points[i, j, 1]
        if count < 3 or not load > MIN_LOAD:
            continue
        _find_edges(points[i], slot, edges, per_foot)
        found = edges[3, 0]
        flat[i], worst = found == 0, -np.inf
        for e in range(found):
            t, h = edges[0, e], edges[1, e]
            ex, ey = points[i, h, 0] - points[i, t, 0], points[i, h, 1] - points[i, t, 1]
            length = math.sqrt(ex * ex + ey * ey)
            rx, ry = cx / load - points[i, t, 0], cy / load - points[i, t, 1]
            excess = (ey * rx - ex * ry) / length
            worst = excess if excess > worst else worst
        out[i] = worst if found else 0.0


KERNELS = (_find_edges, _excess_ticks)  # its fill is compiled into problem.fill
CALLEE_FILES = (Path(inspect.getfile(hull_vertices.py_func)).resolve(),)  # hull.py, called

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
