"""The CoP regions (tasks/cop_region.py): the compiled projection against the references."""

from __future__ import annotations

import numpy as np
import pytest
import references as ref

from tasks.cop_region import project_cop
from wbc.distribution.hull import hull_vertices


def random_layout(rng: np.random.Generator) -> np.ndarray:
    """Two rotated, shifted 0.15 x 0.10 m soles (8 corners), or one of them."""
    corners = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
    soles = []
    for _ in range(rng.integers(1, 3)):
        a = rng.uniform(-np.pi, np.pi)
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        soles.append(corners @ rot.T + rng.uniform(-0.2, 0.2, size=2))
    return np.vstack(soles)


def projected(points: np.ndarray, cop: np.ndarray, closed_form: bool, margin: float):
    """`project_cop` as the tick calls it: the hull first, then the projection."""
    n = len(points)
    hull, table = np.empty(n, dtype=np.intp), np.empty((n, 5))
    m = hull_vertices(points, hull, table)
    return np.array(project_cop(closed_form, points, hull, table, m, margin, *cop))


def test_closed_form_region_is_where_eq14_pulls_nowhere():
    rng = np.random.default_rng(7)
    for _ in range(300):
        points = random_layout(rng)
        cop = points.mean(axis=0) + rng.uniform(-0.3, 0.3, size=2)
        f_z = ref.eq14_weights(points, cop)
        got = projected(points, cop, True, 0.0)
        np.testing.assert_allclose(got, ref.project_closed_form(points, cop), atol=1e-12)
        f_proj = ref.eq14_weights(points, got)
        assert f_proj.min() >= -1e-9
        if f_z.min() < 0.0:
            # Moved to the region's boundary along the ray from the centroid: one point
            # carries exactly nothing there.
            assert abs(f_proj.min()) < 1e-9
            (a_x, a_y), (b_x, b_y) = got - points.mean(axis=0), cop - points.mean(axis=0)
            assert abs(a_x * b_y - a_y * b_x) < 1e-12
        else:
            np.testing.assert_array_equal(got, cop)


@pytest.mark.parametrize("margin", [0.0, 0.01, 0.03])
def test_shrunk_polygon_projection_is_the_reference(margin):
    rng = np.random.default_rng(5)
    moved = 0
    for _ in range(300):
        points = random_layout(rng)
        cop = points.mean(axis=0) + rng.uniform(-0.3, 0.3, size=2)
        got = projected(points, cop, False, margin)
        np.testing.assert_allclose(got, ref.project_polygon(points, cop, margin), atol=1e-12)
        moved += bool(np.any(got != cop))
    assert 50 < moved < 300  # inside and outside both met


def test_degenerate_hulls_and_vanishing_edges():
    """A sole on its edge (collinear points: a segment), a single point, and a sliver
    thinner than twice the margin (the margin empties it: the hull itself)."""
    line = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])
    got = projected(line, np.array([0.5, 0.3]), False, 0.01)
    np.testing.assert_allclose(got, [0.2, 0.0], atol=1e-12)  # the segment's end
    # Eq. (14)'s pseudo-inverse weighs the points along the line only.
    got = projected(line, np.array([0.5, 0.3]), True, 0.0)
    assert 0.0 <= got[0] <= 0.2 + 1e-12
    assert ref.eq14_weights(line, got).min() >= -1e-9
    point = np.array([[0.1, 0.2], [0.1, 0.2], [0.1, 0.2]])
    np.testing.assert_allclose(projected(point, np.array([0.5, 0.3]), False, 0.01), [0.1, 0.2])
    sliver = np.array([[0.0, 0.0], [0.15, 0.0], [0.15, 0.01], [0.0, 0.01]])
    cop = np.array([0.3, 0.5])
    got = projected(sliver, cop, False, 0.02)
    np.testing.assert_allclose(got, ref.project_polygon(sliver, cop, 0.02), atol=1e-12)
    np.testing.assert_allclose(got, [0.15, 0.01], atol=1e-12)
    # A needle-shaped triangle whose short edge vanishes once shrunk: clipped, not failed.
    needle = np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 0.004], [0.0, 0.05]])
    for p in (np.array([0.4, 0.1]), np.array([0.05, 0.02]), np.array([-0.1, -0.1])):
        np.testing.assert_allclose(
            projected(needle, p, False, 0.01), ref.project_polygon(needle, p, 0.01), atol=1e-12
        )


@pytest.mark.parametrize("closed_form", [True, False])
def test_coincident_points_give_their_point(closed_form):
    """A support whose points coincide (a foot's corners on one spot): its region is that
    point, for either projection, with no division by zero."""
    points = np.full((4, 2), 0.03)
    np.testing.assert_array_equal(projected(points, np.array([0.2, -0.1]), closed_form, 0.0), 0.03)
