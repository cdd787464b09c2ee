"""Support polygon helper: hull, half-planes, containment; the compiled erosion and the
projection the tick makes (`tasks.cop_region.project_cop`) on them.

References are brute force: a point is a hull vertex iff it lies in no (possibly
degenerate) triangle of the other points (Caratheodory in 2-D), and a point p* is the
projection of p onto a convex polygon iff (p - p*) . (v - p*) <= 0 for every vertex v.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tasks.cop_region import _clipped, project_cop
from wbc.distribution.hull import hull_vertices
from wbc.distribution.polygon import (
    Polygon,
    convex_hull,
    hull_indices,
    offset_ring,
    support_polygon,
)

# Micrometre grid: features far above the hull's 1e-12 m tolerance, collinearity exact
# enough for the brute-force reference.
coordinate = st.integers(-500_000, 500_000).map(lambda i: i * 1e-6)
point_sets = arrays(np.float64, st.tuples(st.integers(3, 12), st.just(2)), elements=coordinate)
# Grid points: many exact collinearities and duplicates.
grid_sets = arrays(
    np.float64,
    st.tuples(st.integers(3, 14), st.just(2)),
    elements=st.integers(-3, 3).map(lambda i: 0.05 * i),
)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of the 2-D cross product, for (2,) or (n, 2) arrays."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def in_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    """p in the closed triangle abc (also when abc is degenerate), by barycentrics."""
    tol = 1e-12
    if abs(cross(b - a, c - a)) < tol:
        # Degenerate: p on one of the three segments.
        return any(on_segment(p, u, v) for u, v in ((a, b), (b, c), (a, c)))
    d1, d2, d3 = cross(b - a, p - a), cross(c - b, p - b), cross(a - c, p - c)
    has_neg = min(d1, d2, d3) < -tol
    has_pos = max(d1, d2, d3) > tol
    return not (has_neg and has_pos)


def on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    ab = b - a
    length2 = ab @ ab
    if length2 < 1e-24:
        return bool(np.linalg.norm(p - a) < 1e-12)
    t = np.clip((p - a) @ ab / length2, 0.0, 1.0)
    return bool(np.linalg.norm(a + t * ab - p) < 1e-12)


def brute_extreme(points: np.ndarray) -> set[tuple[float, float]]:
    """Extreme points: in no triangle of the other (distinct) points."""
    distinct = np.unique(points, axis=0)
    out = set()
    for i, p in enumerate(distinct):
        others = np.delete(distinct, i, axis=0)
        if len(others) < 3:
            inside = (len(others) == 2 and on_segment(p, *others)) or (
                len(others) == 1 and np.allclose(p, others[0])
            )
        else:
            inside = any(in_triangle(p, *tri) for tri in itertools.combinations(others, 3))
        if not inside:
            out.add(tuple(p))
    return out


def brute_inside(polygon_points: np.ndarray, p: np.ndarray) -> bool:
    """p in the hull of the points: in some triangle of them."""
    return any(in_triangle(p, *tri) for tri in itertools.combinations(polygon_points, 3))


@settings(max_examples=150, deadline=None)
@given(point_sets)
def test_hull_vertices_are_the_extreme_points(points: np.ndarray) -> None:
    vertices = convex_hull(points)
    extreme = brute_extreme(points)
    if len(extreme) >= 3:
        assert {tuple(v) for v in vertices} == extreme
        # Counter-clockwise, strictly convex.
        edge = np.roll(vertices, -1, axis=0) - vertices
        turn = cross(edge, np.roll(edge, -1, axis=0))
        assert np.all(turn > 0.0)


@settings(max_examples=150, deadline=None)
@given(grid_sets)
def test_hull_drops_collinear_and_duplicate_points(points: np.ndarray) -> None:
    vertices = convex_hull(points)
    assert {tuple(v) for v in vertices} == brute_extreme(points)
    assert len(np.unique(vertices, axis=0)) == len(vertices)


@settings(max_examples=100, deadline=None)
@given(point_sets)
def test_halfplanes_contain_every_point_and_touch_the_vertices(points: np.ndarray) -> None:
    poly = support_polygon(points)
    assert np.allclose(np.linalg.norm(poly.normals, axis=1), 1.0)
    slack = points @ poly.normals.T - poly.offsets
    assert slack.max() <= 1e-12
    if not poly.is_degenerate:
        # Edge i passes through vertices i and i + 1, with the polygon on its inner side.
        v = poly.vertices
        on_edge = np.einsum("ij,ij->i", poly.normals, v) - poly.offsets
        on_next = np.einsum("ij,ij->i", poly.normals, np.roll(v, -1, axis=0)) - poly.offsets
        assert np.abs(on_edge).max() < 1e-12 and np.abs(on_next).max() < 1e-12
        centroid = v.mean(axis=0)
        assert np.all(poly.normals @ centroid - poly.offsets < 0.0)


@settings(max_examples=80, deadline=None)
@given(point_sets, arrays(np.float64, (6, 2), elements=st.floats(-0.7, 0.7, width=64)))
def test_contains_matches_brute_force(points: np.ndarray, queries: np.ndarray) -> None:
    poly = support_polygon(points)
    if poly.is_degenerate or poly.area < 1e-6:
        return
    inside = poly.contains(queries, tol=0.0)
    for q, flag in zip(queries, inside, strict=True):
        excess = poly.edge_excess(q)
        if abs(excess) < 1e-9:
            continue  # on the boundary: either answer is right to round-off
        assert flag == brute_inside(points, q)


def projected(points: np.ndarray, p: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """p limited to the hull of the points shrunk by `margin` [m], as the tick does it
    (`project_cop`, the QP's region): the hull itself if the margin empties it."""
    xy = np.ascontiguousarray(points[:, :2], dtype=float)
    hull, table = np.empty(len(xy), dtype=np.intp), np.empty((len(xy), 5))
    m = hull_vertices(xy, hull, table)
    return np.array(project_cop(False, xy, hull, table, m, margin, float(p[0]), float(p[1])))


def eroded(poly: Polygon, margin: float) -> Polygon | None:
    """The compiled erosion of a proper polygon by `margin` [m] (the offset ring, else the
    clipped polygon), None if the margin empties it."""
    table = np.column_stack([poly.vertices, poly.normals, poly.offsets])
    ring = offset_ring(poly.vertices, poly.normals, margin)
    if ring.shape[0] == 0:
        ring = _clipped(table, margin)
    return support_polygon(ring) if ring.shape[0] else None


@settings(max_examples=80, deadline=None)
@given(point_sets, st.floats(0.0, 0.05))
def test_erosion_is_the_inward_offset(points: np.ndarray, margin: float) -> None:
    poly = support_polygon(points)
    if poly.is_degenerate or poly.area < 1e-6:
        return
    inner = eroded(poly, margin)
    if inner is None:
        # Only allowed when no point is `margin` inside: a fine sample of the polygon.
        w = np.random.default_rng(0).dirichlet(np.ones(len(poly.vertices)), size=4000)
        assert not np.any(poly.contains(w @ poly.vertices, margin=margin, tol=0.0))
        return
    rng = np.random.default_rng(1)
    lo, hi = points.min(axis=0) - 0.01, points.max(axis=0) + 0.01
    samples = rng.uniform(lo, hi, size=(2000, 2))
    a = inner.contains(samples, tol=1e-12)
    b = poly.contains(samples, margin=margin, tol=1e-12)
    near = np.abs(poly.edge_excess(samples) + margin) < 1e-9
    assert np.array_equal(a[~near], b[~near])


def check_projection(target: Polygon, p: np.ndarray, proj: np.ndarray) -> None:
    assert target.contains(proj, tol=1e-9)
    if target.contains(p, tol=0.0):
        if target.is_degenerate:  # the nearest point of the segment, to its rounding
            np.testing.assert_allclose(proj, p, rtol=0.0, atol=1e-15)
        else:  # a proper polygon gives the point itself
            assert np.array_equal(proj, p)
    # Variational inequality of the projection onto the convex hull of the vertices.
    assert np.max((target.vertices - proj) @ (p - proj)) <= 1e-12


@settings(max_examples=120, deadline=None)
@given(point_sets, arrays(np.float64, (5, 2), elements=st.floats(-1.0, 1.0, width=64)))
def test_projection_is_the_nearest_point(points: np.ndarray, queries: np.ndarray) -> None:
    poly = support_polygon(points)
    for q in queries:
        check_projection(poly, q, projected(points, q))


@settings(max_examples=60, deadline=None)
@given(point_sets, st.floats(0.001, 0.03))
def test_projection_with_margin(points: np.ndarray, margin: float) -> None:
    poly = support_polygon(points)
    inner = None if poly.is_degenerate else eroded(poly, margin)
    rng = np.random.default_rng(2)
    for q in rng.uniform(-1.0, 1.0, size=(10, 2)):
        # A degenerate hull, or one the margin empties, is itself the region.
        target = poly if inner is None else inner
        check_projection(target, q, projected(points, q, margin))


def test_rectangle_sole() -> None:
    sole = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
    poly = support_polygon(sole)
    assert poly.area == pytest.approx(0.015)
    assert poly.contains(np.zeros(2), margin=0.049)
    assert not poly.contains(np.zeros(2), margin=0.051)
    assert -poly.edge_excess(np.zeros(2)) == pytest.approx(0.05)  # the distance inside
    assert np.allclose(projected(sole, np.array([0.2, 0.0])), [0.075, 0.0])
    assert np.allclose(projected(sole, np.array([0.2, 0.2])), [0.075, 0.05])
    assert np.allclose(projected(sole, np.array([0.2, 0.2]), 0.01), [0.065, 0.04])
    assert poly.edge_excess(np.array([0.1, 0.0])) == pytest.approx(0.025)
    assert eroded(poly, 0.06) is None  # the margin empties it: the sole itself
    assert np.allclose(projected(sole, np.array([0.2, 0.2]), 0.06), [0.075, 0.05])


def test_degenerate_hulls() -> None:
    point = support_polygon(np.array([[0.1, 0.2], [0.1, 0.2]]))
    assert point.is_degenerate and point.vertices.shape == (1, 2) and point.area == 0.0
    assert point.contains(np.array([0.1, 0.2]))
    assert not point.contains(np.array([0.1, 0.2 + 1e-6]))
    assert np.allclose(projected(point.vertices, np.array([1.0, 1.0])), [0.1, 0.2])

    segment = support_polygon(np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]))
    assert segment.vertices.shape == (2, 2)
    assert segment.contains(np.array([0.15, 0.0]))
    assert not segment.contains(np.array([0.15, 1e-6]))
    assert not segment.contains(np.array([0.2 + 1e-6, 0.0]))
    line = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])
    assert np.allclose(projected(line, np.array([0.05, 0.3])), [0.05, 0.0])
    assert np.allclose(projected(line, np.array([-1.0, 0.3])), [0.0, 0.0])


def test_hull_indices_point_into_the_input() -> None:
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.2, 0.2, size=(16, 2))
    idx = hull_indices(points)
    assert idx.dtype.kind == "i"
    assert np.array_equal(points[idx], convex_hull(points))


@pytest.mark.parametrize(
    "bad", [np.zeros((0, 2)), np.zeros(3), np.array([[0.0, np.nan], [1.0, 0.0], [0.0, 1.0]])]
)
def test_bad_input_is_rejected(bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="points_xy"):
        support_polygon(bad)


def reference_hull(points: np.ndarray, tol: float = 1e-12) -> list[int]:
    """The documented hull in plain Python, step by step: the reference for the kernel.

    Stable sort by (x, y); drop points within tol of the previous kept one; monotone
    chain with exact turns; drop the flattest vertex while its turn (an area) is within
    tol times the extent (at least 1 m) and the boundary goes on past it (not where it
    turns back, at the end of a sliver), restarting from the lowest (x, y) if any was
    dropped; under 3 vertices, the two points farthest apart (or one).
    """
    xy = [tuple(p) for p in np.asarray(points, dtype=float)[:, :2]]
    order = sorted(range(len(xy)), key=xy.__getitem__)
    uniq = [order[0]]
    for i in order[1:]:
        (x, y), (px, py) = xy[i], xy[uniq[-1]]
        if abs(x - px) > tol or abs(y - py) > tol:
            uniq.append(i)
    if len(uniq) <= 2:
        return uniq

    def turn(o: int, a: int, b: int) -> float:
        return cross(np.subtract(xy[a], xy[o]), np.subtract(xy[b], xy[o]))

    def chain(sequence: list[int]) -> list[int]:
        out: list[int] = []
        for i in sequence:
            while len(out) >= 2 and not turn(out[-2], out[-1], i) > 0.0:
                out.pop()
            out.append(i)
        return out[:-1]

    hull = chain(uniq) + chain(uniq[::-1])
    ys = [xy[i][1] for i in hull]
    eps = tol * max(xy[uniq[-1]][0] - xy[uniq[0]][0], max(ys) - min(ys), 1.0)

    def flat(o: int, a: int, b: int) -> float:
        onward = float(np.dot(np.subtract(xy[a], xy[o]), np.subtract(xy[b], xy[a])))
        t = turn(o, a, b)
        return t if t <= eps and onward > 0.0 else math.inf

    dropped = False
    while len(hull) >= 3:
        m = len(hull)
        turns = [flat(hull[i - 1], hull[i], hull[(i + 1) % m]) for i in range(m)]
        if min(turns) > eps:
            break
        del hull[turns.index(min(turns))]
        dropped = True
    if len(hull) < 3:

        def farthest(i: int) -> int:
            return max(uniq, key=lambda j: float(np.hypot(*np.subtract(xy[j], xy[i]))))

        end = farthest(uniq[0])
        start = farthest(end)
        if np.all(np.abs(np.subtract(xy[start], xy[end])) <= tol):
            return [uniq[0]]
        return sorted([start, end], key=xy.__getitem__)
    if dropped:
        first = min(range(len(hull)), key=lambda i: xy[hull[i]])
        hull = hull[first:] + hull[:first]
    return hull


def sole_layouts(rng: np.random.Generator) -> np.ndarray:
    """Corners of one or two soles: rotated, aligned (collinear corners), or nearly."""
    kind = rng.integers(4)
    angles = rng.uniform(-0.5, 0.5, 2)
    if kind == 1:
        angles[:] = 0.0  # side by side, aligned: 4 points exactly on the hull's edges
    elif kind == 2:
        angles = rng.normal(0.0, 1e-15, 2)  # aligned to round-off: the tolerance decides
    feet = []
    for angle, centre in zip(angles, ([0.0, 0.09], [0.0, -0.09]), strict=True):
        c, s = np.cos(angle), np.sin(angle)
        sole = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
        feet.append(sole @ np.array([[c, -s], [s, c]]).T + centre)
    points = np.vstack(feet)
    if kind == 3:
        points = points[:4]  # single support
    return points


def test_hull_is_the_reference_hull_on_sole_layouts() -> None:
    """Soles drifting from round-off to millimetres: the compiled hull, index for index."""
    rng = np.random.default_rng(11)
    dropped = 0
    for _ in range(600):
        base = sole_layouts(rng)
        points = base + rng.normal(0.0, 10.0 ** rng.uniform(-17, -3), base.shape)
        idx = hull_indices(points)
        assert idx.tolist() == reference_hull(points)
        dropped += len(idx) < len(points)
        poly = support_polygon(points)
        np.testing.assert_array_equal(poly.vertices, points[idx])
        # Points the hull drops as collinear lie within its tolerance of an edge: the
        # turn they make, 1e-12 m^2, over the edge's length (>= 0.01 m here).
        assert np.max(points @ poly.normals.T - poly.offsets) <= 1e-10
    assert dropped > 100  # collinear edge points were met and dropped


@settings(max_examples=200, deadline=None)
@given(grid_sets, st.integers(-18, -10), st.integers(0, 2**32 - 1))
def test_hull_of_points_perturbed_at_the_tolerance_contains_them(
    points: np.ndarray, exponent: int, seed: int
) -> None:
    """Near-collinear, near-duplicate points: the reference hull, holding every point."""
    rng = np.random.default_rng(seed)
    points = points + rng.normal(0.0, 10.0**exponent, points.shape)
    assert hull_indices(points).tolist() == reference_hull(points)
    poly = support_polygon(points)
    assert np.max(points @ poly.normals.T - poly.offsets) <= 1e-9
    if not poly.is_degenerate:
        edge = np.roll(poly.vertices, -1, axis=0) - poly.vertices
        assert np.all(cross(edge, np.roll(edge, -1, axis=0)) > 0.0)


def test_corner_of_a_nearly_vertical_edge_is_kept() -> None:
    """x within the tolerance but y apart: sorting by x no longer orders the edge."""
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [-1e-18, 0.5]])
    poly = support_polygon(square)
    assert poly.area == pytest.approx(1.0)
    assert {tuple(v) for v in poly.vertices} == {(0, 0), (1, 0), (1, 1), (0, 1)}
    segment = support_polygon(np.array([[0.0, 0.0], [1e-15, 1.0], [-1e-15, 0.5]]))
    assert segment.vertices.shape == (2, 2)
    assert segment.contains(np.array([0.0, 0.25]), tol=1e-9)
    # Two aligned soles as the closed loop had them: corners x apart by 4e-17 m.
    x, y = 0.07499999999570911, 0.14000000000000107
    soles = np.array(
        [
            [x, y],
            [x - 3e-17, 0.04],
            [-x + 4e-15, 0.04],
            [-x + 4e-15, y],
            [x - 4e-15, -y],
            [x - 4e-15, -0.04],
            [-x, -0.04],
            [-x - 3e-17, -y],
        ]
    )
    assert support_polygon(soles).area == pytest.approx(2 * x * 2 * y, rel=1e-9)


@settings(max_examples=80, deadline=None)
@given(point_sets, st.integers(0, 2**32 - 1))
def test_one_point_paths_agree_with_the_array_paths(points: np.ndarray, seed: int) -> None:
    """edge_excess and contains of one point (plain floats) against (1, 2) arrays."""
    poly = support_polygon(points)
    rng = np.random.default_rng(seed)
    for q in rng.uniform(-0.8, 0.8, (8, 2)):
        assert poly.edge_excess(q) == pytest.approx(poly.edge_excess(q[None])[0], abs=1e-15)
        assert poly.contains(q, tol=0.0) == poly.contains(q[None], tol=0.0)[0] or (
            abs(poly.edge_excess(q)) < 1e-15
        )


def test_shrink_keeps_every_edge_or_clips() -> None:
    """The offset vertices are the clipped polygon's while every edge survives."""
    poly = support_polygon(np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 0.2], [0.0, 0.2]]))
    inner = offset_ring(poly.vertices, poly.normals, 0.05)
    assert {tuple(np.round(v, 12)) for v in inner} == {
        (0.05, 0.05),
        (0.25, 0.05),
        (0.25, 0.15),
        (0.05, 0.15),
    }
    # A margin that removes the short edge of a sliver: clipped, one vertex fewer.
    sliver = support_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.02], [0.0, 0.3]]))
    assert offset_ring(sliver.vertices, sliver.normals, 0.1).shape[0] == 0
    clipped = eroded(sliver, 0.1)
    assert clipped is not None and clipped.vertices.shape[0] == 3
    samples = np.random.default_rng(4).uniform(-0.1, 1.1, (4000, 2))
    near = np.abs(sliver.edge_excess(samples) + 0.1) < 1e-9
    assert np.array_equal(
        clipped.contains(samples, tol=1e-12)[~near],
        sliver.contains(samples, margin=0.1, tol=1e-12)[~near],
    )
