"""The closed form's CoP region: exactly the CoPs where eq. (14) pulls nowhere."""

from __future__ import annotations

import numpy as np

from tasks.cop_region import ClosedFormRegion
from wbc.distribution.closed_form import closed_form_forces
from wbc.distribution.types import DistributionRequest


def normal_forces(points_xy: np.ndarray, cop: np.ndarray) -> np.ndarray:
    """Eq. (14)-(15) normal forces for a unit vertical GAF at `cop`."""
    points = np.column_stack([points_xy, np.zeros(len(points_xy))])
    request = DistributionRequest(
        contact_points=points,
        foot_of_point=np.zeros(len(points), dtype=int),
        gaf_des=np.array([0.0, 0.0, 1.0]),
        cop_des=cop,
        mu=1.0,
    )
    return closed_form_forces(request)[:, 2]


def random_layout(rng: np.random.Generator) -> np.ndarray:
    """Two rotated, shifted 0.15 x 0.10 m soles (8 corners), or one of them."""
    corners = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
    soles = []
    for _ in range(rng.integers(1, 3)):
        a = rng.uniform(-np.pi, np.pi)
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        soles.append(corners @ rot.T + rng.uniform(-0.2, 0.2, size=2))
    return np.vstack(soles)


def test_region_is_where_eq14_pulls_nowhere():
    rng = np.random.default_rng(7)
    for _ in range(300):
        points = random_layout(rng)
        region = ClosedFormRegion(points)
        cop = points.mean(axis=0) + rng.uniform(-0.3, 0.3, size=2)
        f_z = normal_forces(points, cop)
        assert region.contains(cop) == bool(np.all(f_z >= -1e-12))
        projected = region.project(cop)
        f_proj = normal_forces(points, projected)
        assert f_proj.min() >= -1e-9
        if f_z.min() < 0.0:
            # Moved to the region's boundary along the ray from the centroid: one point
            # carries exactly nothing there.
            assert abs(f_proj.min()) < 1e-9
            (a_x, a_y), (b_x, b_y) = projected - region.centroid, cop - region.centroid
            assert abs(a_x * b_y - a_y * b_x) < 1e-12
        else:
            np.testing.assert_array_equal(projected, cop)


def test_collinear_points_do_not_fail():
    points = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])  # a sole on its edge
    region = ClosedFormRegion(points)
    projected = region.project(np.array([0.5, 0.0]))
    assert 0.0 <= projected[0] <= 0.2 + 1e-12
