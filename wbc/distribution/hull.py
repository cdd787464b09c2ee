"""Convex hull of a few contact points, compiled: the one hull of the controller (tasks/),
the QP's CoP rows, polygon.py and the audit, 4 to 16 points in about a microsecond. Loops
only (numba's overloads of slice assignment and np.roll cost seconds to compile)."""

from __future__ import annotations

import math

import numba
import numpy as np

HULL_TOLERANCE = 1e-12  # collinearity and duplicate threshold of the hull, a length [m]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _before(xy: np.ndarray, i: int, j: int) -> bool:
    """Point i before point j in (x, y) order."""
    return xy[i, 0] < xy[j, 0] or (xy[i, 0] == xy[j, 0] and xy[i, 1] < xy[j, 1])


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _turn(xy: np.ndarray, o: int, a: int, b: int) -> float:
    """Twice the signed area of the triangle (o, a, b) [m^2], > 0 for a left turn at a."""
    ax, ay = xy[a, 0] - xy[o, 0], xy[a, 1] - xy[o, 1]
    return ax * (xy[b, 1] - xy[o, 1]) - ay * (xy[b, 0] - xy[o, 0])


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _flat(xy: np.ndarray, o: int, a: int, b: int, eps: float) -> float:
    """The turn at a (`_turn`) if the boundary goes on past a within eps of straight, else
    inf: where it turns back (an end of a sliver) a vertex is never flat."""
    ax, ay = xy[a, 0] - xy[o, 0], xy[a, 1] - xy[o, 1]
    bx, by = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
    turn = _turn(xy, o, a, b)
    return turn if turn <= eps and ax * bx + ay * by > 0.0 else math.inf


@numba.njit(cache=True, no_cfunc_wrapper=True)
def hull_vertices(xy: np.ndarray, hull: np.ndarray, table: np.ndarray) -> int:
    """Convex hull of the (n, 2) points xy: the number m of its vertices, 0 if not finite.

    Points within the tolerance of an earlier one in (x, y) order dropped, Andrew's
    monotone chain with exact turn tests, then the flat vertices dropped, flattest first
    (:func:`_flat`; a tolerance inside the chain can drop a true corner: sorting by x does
    not order points along a nearly vertical edge); from the lowest (x, y). Fewer than 3
    vertices: the segment between the two points farthest apart, lowest first, or a point.

    Args:
        xy: (n, 2) points [m], any layout.
        hull: (n,) out: the vertex indices, counter-clockwise, in hull[:m].
        table: (n, 5) out for m >= 3: row i = (x, y, n_x, n_y, b) of vertex i and of
            edge i, from vertex i to i + 1, with outward unit normal n and offset b.
    """
    n = xy.shape[0]
    for i in range(n):
        if not (math.isfinite(xy[i, 0]) and math.isfinite(xy[i, 1])):
            return 0
    order = np.empty(n, dtype=np.intp)
    for i in range(n):  # stable insertion sort: n is a few contact points
        j = i
        while j > 0 and _before(xy, i, order[j - 1]):
            order[j], j = order[j - 1], j - 1
        order[j] = i
    uniq, count = np.empty(n, dtype=np.intp), 1
    uniq[0] = order[0]
    for i in order[1:]:
        last = uniq[count - 1]
        dx, dy = abs(xy[i, 0] - xy[last, 0]), abs(xy[i, 1] - xy[last, 1])
        if dx > HULL_TOLERANCE or dy > HULL_TOLERANCE:
            uniq[count], count = i, count + 1
    uniq = uniq[:count]
    if count <= 2:
        for i in range(count):
            hull[i] = uniq[i]
        return count
    # Lower chain, then upper chain, each without its last point.
    chains = np.empty(2 * count, dtype=np.intp)
    m = np.intp(0)  # typed, not Literal[int](0): one compile of _drop_flat_vertices
    for chain in range(2):
        first = m
        for k in range(count):
            b = uniq[k] if chain == 0 else uniq[count - 1 - k]
            while m - first >= 2 and not _turn(xy, chains[m - 2], chains[m - 1], b) > 0.0:
                m -= 1
            chains[m], m = b, m + 1
        m -= 1
    m = _drop_flat_vertices(xy, chains, m, uniq)
    if m < 3:
        return _segment(xy, uniq, hull)
    for i in range(m):
        hull[i] = chains[i]
    for i in range(m):
        a, b = hull[i], hull[(i + 1) % m]
        ex, ey = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
        inv = 1.0 / math.hypot(ex, ey)
        nx, ny = ey * inv, -ex * inv
        table[i, 0], table[i, 1], table[i, 2], table[i, 3] = xy[a, 0], xy[a, 1], nx, ny
        table[i, 4] = nx * xy[a, 0] + ny * xy[a, 1]
    return m


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _drop_flat_vertices(xy: np.ndarray, hull: np.ndarray, m: int, uniq: np.ndarray) -> int:
    """Drop, flattest first, the vertices of hull[:m] that turn within the tolerance; the
    number left, hull[:m] starting again from the lowest (x, y) if some were dropped."""
    turns = np.empty(m)
    low_y, high_y = np.inf, -np.inf
    for i in range(m):
        low_y, high_y = min(low_y, xy[hull[i], 1]), max(high_y, xy[hull[i], 1])
    # Turns are areas: scale the tolerance by the extent to keep it a length.
    width = xy[uniq[-1], 0] - xy[uniq[0], 0]
    eps = HULL_TOLERANCE * max(width, high_y - low_y, 1.0)
    for i in range(m):
        turns[i] = _flat(xy, hull[(i + m - 1) % m], hull[i], hull[(i + 1) % m], eps)
    dropped = False
    while m >= 3:
        flattest = 0
        for i in range(1, m):
            if turns[i] < turns[flattest]:
                flattest = i
        if turns[flattest] > eps:
            break
        dropped = True
        for i in range(flattest, m - 1):
            hull[i], turns[i] = hull[i + 1], turns[i + 1]
        m -= 1
        if m >= 3:  # the neighbours of the dropped vertex turn anew
            for i in ((flattest + m - 1) % m, flattest % m):
                turns[i] = _flat(xy, hull[(i + m - 1) % m], hull[i], hull[(i + 1) % m], eps)
    if dropped and m >= 3:
        start = 0
        for i in range(1, m):
            if _before(xy, hull[i], hull[start]):
                start = i
        rolled = hull[:m].copy()
        for i in range(m):
            hull[i] = rolled[(start + i) % m]
    return m


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _farthest(xy: np.ndarray, points: np.ndarray, i: int) -> int:
    """The first of `points` farthest from point i."""
    best, far = -1.0, points[0]
    for j in points:
        d = (xy[j, 0] - xy[i, 0]) ** 2 + (xy[j, 1] - xy[i, 1]) ** 2
        if d > best:
            best, far = d, j
    return far


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _segment(xy: np.ndarray, uniq: np.ndarray, hull: np.ndarray) -> int:
    """Into hull: the two points of `uniq` farthest apart, lowest (x, y) first, or one."""
    end = _farthest(xy, uniq, uniq[0])
    start = _farthest(xy, uniq, end)
    dx, dy = abs(xy[start, 0] - xy[end, 0]), abs(xy[start, 1] - xy[end, 1])
    if dx <= HULL_TOLERANCE and dy <= HULL_TOLERANCE:
        hull[0] = uniq[0]
        return 1
    if _before(xy, end, start):
        start, end = end, start
    hull[0], hull[1] = start, end
    return 2
