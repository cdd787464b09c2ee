"""The closed form, eqs. (13)-(15): the minimum-norm solution, checked against linear algebra.

References: A_z^T (A_z A_z^T)^-1 b by numpy (eq. 14 as written), the minimum-norm
least-squares solution (numpy's lstsq) for collinear points, and the wrench the forces
produce (eqs. 11-12). Layouts: one or two rotated 0.15 m x 0.10 m soles, 3 to 16 random
points, and degenerate sets (points on a line, coincident points). Tolerance 1e-9 N on
loads up to 2000 N: both sides are exact up to round-off of a well-conditioned 3x3 system.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbc.distribution.closed_form import ClosedFormDistribution, closed_form_forces
from wbc.distribution.types import DistributionRequest, DistributionStatus, cop_of

SOLE = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])


def request(rng: np.random.Generator, points_xy: np.ndarray) -> DistributionRequest:
    k = points_xy.shape[0]
    points = np.column_stack([points_xy, rng.normal(0.0, 0.01, k)])
    gaf = np.array([rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(200, 2000)])
    return DistributionRequest(points, np.zeros(k, int), gaf, rng.uniform(-0.3, 0.3, 2), 0.7)


def layouts(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = []
    for i in range(n):
        if i % 3 == 2:
            out.append(rng.uniform(-0.3, 0.3, (int(rng.integers(3, 17)), 2)))
            continue
        feet = []
        for centre in ([0.0, 0.0],) if i % 3 == 0 else ([0.05, 0.12], [-0.05, -0.12]):
            a = rng.uniform(-0.6, 0.6)
            rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
            feet.append(SOLE @ rot.T + centre + rng.uniform(-0.05, 0.05, 2))
        out.append(np.vstack(feet))
    return out


def eq14(req: DistributionRequest) -> np.ndarray:
    p = req.contact_points
    a_z = np.vstack([p[:, 0], p[:, 1], np.ones(p.shape[0])])
    b = req.gaf_des[2] * np.array([*req.cop_des, 1.0])
    return a_z.T @ np.linalg.solve(a_z @ a_z.T, b)


def test_closed_form_is_eq_15_and_realises_the_wrench() -> None:
    """Eq. (15) as written: the normal forces of eq. (14), and every component of the GAF
    shared by the same weights w = f_zS / f_zP."""
    rng = np.random.default_rng(1)
    for xy in layouts(rng, 300):
        req = request(rng, xy)
        forces = closed_form_forces(req)
        weights = eq14(req) / req.gaf_des[2]
        np.testing.assert_allclose(forces[:, 2], eq14(req), rtol=0, atol=1e-9)
        np.testing.assert_allclose(forces, np.outer(weights, req.gaf_des), rtol=0, atol=1e-9)
        np.testing.assert_allclose(forces.sum(axis=0), req.gaf_des, rtol=0, atol=1e-9)
        np.testing.assert_allclose(cop_of(req.contact_points, forces), req.cop_des, atol=1e-12)


def test_eq_15_shares_a_hand_computed_case() -> None:
    """Four sole corners (+-0.1, +-0.05) m, CoP 0.05 m ahead of their centre, GAF (10, -4,
    100) N: C = diag(0.04, 0.01) m^2, w_j = 1/4 + x_j 0.05 / 0.04 = 0.375 at the front
    corners, 0.125 at the back; each point's force is w_j f_P."""
    xy = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]])
    points = np.column_stack([xy, np.zeros(4)])
    gaf = np.array([10.0, -4.0, 100.0])
    req = DistributionRequest(points, np.zeros(4, int), gaf, np.array([0.05, 0.0]), 0.7)
    forces = closed_form_forces(req)
    front, back = [3.75, -1.5, 37.5], [1.25, -0.5, 12.5]
    np.testing.assert_allclose(forces, [front, front, back, back], rtol=0, atol=1e-12)


def test_eq_15_keeps_every_point_in_the_gafs_friction_cone() -> None:
    """With non-negative weights each point's force is parallel to the GAF: its tangential
    to normal ratio is the GAF's, so no point slips before the whole robot would."""
    rng = np.random.default_rng(4)
    for xy in layouts(rng, 100):
        req = request(rng, xy)
        forces = closed_form_forces(req)
        pushing = forces[:, 2] > 1e-6
        ratio = np.linalg.norm(forces[pushing, :2], axis=1) / forces[pushing, 2]
        gaf = req.gaf_des
        np.testing.assert_allclose(ratio, np.linalg.norm(gaf[:2]) / gaf[2], rtol=1e-9)


@pytest.mark.parametrize(
    "points_xy",
    [
        np.array([[0.1, 0.13], [0.2, 0.16], [0.3, 0.19], [0.4, 0.22]]),  # on a line
        np.array([[0.075, 0.05], [-0.075, 0.05], [0.075, 0.05], [-0.075, 0.05]]),  # horizontal
        np.array([[0.0, 0.1], [0.0, -0.1], [0.0, 0.05]]),  # vertical
        np.array([[0.1, 0.2]] * 4),  # one place
        np.array([[0.1, 0.2]]),  # one point
    ],
    ids=["line", "horizontal", "vertical", "coincident", "single"],
)
def test_collinear_points_get_the_least_squares_minimum_norm_forces(points_xy) -> None:
    rng = np.random.default_rng(2)
    req = request(rng, points_xy)
    k = points_xy.shape[0]
    a_z = np.vstack([points_xy.T, np.ones(k)])
    b = req.gaf_des[2] * np.array([*req.cop_des, 1.0])
    reference = np.linalg.lstsq(a_z, b, rcond=None)[0]
    forces = closed_form_forces(req)
    np.testing.assert_allclose(forces[:, 2], reference, rtol=0, atol=1e-9)
    shares = np.outer(reference / req.gaf_des[2], req.gaf_des[:2])
    np.testing.assert_allclose(forces[:, :2], shares, rtol=0, atol=1e-9)


def test_distribution_object_reports_the_closed_form() -> None:
    rng = np.random.default_rng(3)
    req = request(rng, layouts(rng, 2)[1])
    out = ClosedFormDistribution().solve(req)
    assert out.status is DistributionStatus.CLOSED_FORM
    assert out.solve_time_s > 0.0 and out.iterations == 0
    np.testing.assert_array_equal(out.forces, closed_form_forces(req))
