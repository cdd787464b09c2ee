"""Distribution requests for the QP tests, and a checker of forces independent of the QP.

Requests are sampled with seeded numpy generators (reproducible, fast): double and single
support on two 0.15 m x 0.10 m soles with 4 corner points each, feet shifted and rotated
with sole centres within about 0.4 m; desired GAF vertical 200..2000 N, horizontal up to
+-600 N; desired CoP inside and outside the support polygon; mu in 0.2..1.2; with and
without a random torque map, some with bias torques beyond the limits.

`violations` measures forces against the constraints from their definitions (the true
cone, the pyramid's faces, the hulls of `support_polygon`, the torques of eq. 16), not
through the QP's rows.
"""

from __future__ import annotations

import math

import numpy as np

from wbc.distribution.blocks.cop import MARGIN_CAP_FRACTION
from wbc.distribution.polygon import support_polygon
from wbc.distribution.settings import ContactConstraints
from wbc.distribution.types import DistributionRequest, TorqueMap, cop_of

SOLE = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
TOL = 1e-6


def rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def sample_layout(rng: np.random.Generator, double: bool) -> tuple[np.ndarray, np.ndarray]:
    """Corner points of one or two soles, relative to the support centre."""
    if double:
        # Sole centres 0.16..0.36 m apart sideways, up to 0.08 m apart fore-aft.
        mid = rng.uniform(-0.05, 0.05, 2)
        half = np.array([rng.uniform(-0.08, 0.08), rng.uniform(0.08, 0.18)])
        centres = [mid + half, mid - half]
    else:
        centres = [rng.uniform(-0.03, 0.03, 2)]
    points, feet = [], []
    for foot, centre in enumerate(centres):
        corners = SOLE @ rotation(rng.uniform(-0.5, 0.5)).T + centre
        points.append(np.column_stack([corners, np.zeros(4)]))
        feet += [foot] * 4
    pts = np.vstack(points)
    pts[:, :2] -= np.mean(centres, axis=0)  # the support centre is the paper's origin
    return pts, np.array(feet)


def sample_torque_map(rng: np.random.Generator, k: int, saturating: bool) -> TorqueMap:
    """A dense (15, 3k) map with lever arms ~0.1 m; limits sometimes active."""
    na = 15
    force_to_torque = rng.normal(0.0, 0.1, (na, 3 * k))
    limit = rng.uniform(60.0, 200.0, na)
    bias = rng.normal(0.0, 10.0, na)
    if saturating:
        # Some bias torques beyond their limits: only slacks keep the QP feasible.
        pick = rng.random(na) < 0.3
        bias[pick] = (
            np.sign(rng.normal(size=pick.sum())) * limit[pick] * rng.uniform(1.0, 1.3, pick.sum())
        )
    return TorqueMap(force_to_torque, bias, limit)


def sample_request(
    rng: np.random.Generator,
    double: bool | None = None,
    torque: bool | None = None,
    cop_inside: bool | None = None,
    saturating: bool = False,
) -> DistributionRequest:
    double = bool(rng.random() < 0.7) if double is None else double
    points, feet = sample_layout(rng, double)
    gaf = np.array([rng.uniform(-600, 600), rng.uniform(-600, 600), rng.uniform(200, 2000)])
    poly = support_polygon(points)
    cop_inside = bool(rng.random() < 0.5) if cop_inside is None else cop_inside
    if cop_inside:
        w = rng.dirichlet(np.ones(len(poly.vertices)))
        cop = w @ poly.vertices
    else:
        cop = rng.uniform(-0.4, 0.4, 2)
        while poly.contains(cop):
            cop = rng.uniform(-0.4, 0.4, 2)
    torque = bool(rng.random() < 0.5) if torque is None else torque
    tm = sample_torque_map(rng, points.shape[0], saturating) if torque else None
    return DistributionRequest(points, feet, gaf, cop, float(rng.uniform(0.2, 1.2)), tm)


def requests(seed: int, n: int, **kwargs) -> list[DistributionRequest]:
    rng = np.random.default_rng(seed)
    return [sample_request(rng, **kwargs) for _ in range(n)]


CONSTRAINT_SETS = {
    "default": ContactConstraints(),
    "fmin_hexagon": ContactConstraints(f_min=15.0, n_faces=6, cop_margin=0.02, sole_margin=0.01),
    "octagon_no_margin": ContactConstraints(n_faces=8, cop_margin=0.0, sole_margin=0.0),
    "half_friction": ContactConstraints(f_min=10.0, friction_share=0.5),
}


def polygons(request: DistributionRequest, c: ContactConstraints) -> list[tuple[np.ndarray, float]]:
    """(member mask, configured margin) of the support and of every sole of 3+ points;
    one foot: its sole is the support, with the larger margin."""
    feet = request.foot_of_point
    soles = [feet == f for f in np.unique(feet)]
    if len(soles) == 1:
        return [(soles[0], max(c.cop_margin, c.sole_margin))]
    return [(np.ones(len(feet), bool), c.cop_margin)] + [(s, c.sole_margin) for s in soles]


def violations(
    request: DistributionRequest, forces: np.ndarray, c: ContactConstraints
) -> dict[str, float]:
    """How far forces break each hard constraint (>= 0): normal [N] (f_min), friction
    [N] (the floor's true cone), pyramid [N] (the inner pyramid of the share), cop [m]
    (each loaded polygon's CoP beyond its edge moved in by the capped margin), torque
    [N m] (eq. 16 against the limits)."""
    fz = forces[:, 2]
    out = {"normal": max(0.0, float(np.max(c.f_min - fz)))}
    tangential = np.hypot(forces[:, 0], forces[:, 1])
    out["friction"] = max(0.0, float(np.max(tangential - request.mu * fz)))
    apothem = c.friction_share * request.mu * math.cos(math.pi / c.n_faces)
    angles = 2.0 * np.pi * np.arange(c.n_faces) / c.n_faces
    lateral = forces[:, :1] * np.cos(angles) + forces[:, 1:2] * np.sin(angles)
    out["pyramid"] = max(0.0, float(np.max(lateral - apothem * fz[:, None])))
    cop = 0.0
    for member, margin in polygons(request, c):
        points = request.contact_points[member]
        poly = support_polygon(points)
        if poly.is_degenerate or not fz[member].sum() >= 1.0:
            continue
        depth = -poly.edge_excess(points[:, :2].mean(axis=0))
        capped = min(margin, MARGIN_CAP_FRACTION * depth)
        cop = max(cop, poly.edge_excess(cop_of(points, forces[member])) + capped)
    out["cop"] = cop
    out["torque"] = 0.0
    tm = request.torque_map
    if tm is not None:
        tau = tm.tau_bias + tm.force_to_torque @ forces.ravel()
        out["torque"] = max(0.0, float(np.max(np.abs(tau) - tm.effort_limit)))
    return out


def assert_hard_constraints(
    request: DistributionRequest, forces: np.ndarray, c: ContactConstraints, slack: float = 0.0
) -> None:
    """Every hard constraint to TOL; f_min and torque limits to TOL + the reported slack."""
    v = violations(request, forces, c)
    for name in ("friction", "pyramid", "cop"):
        assert v[name] <= TOL, v
    assert forces[:, 2].min() >= -TOL
    assert v["normal"] <= slack + TOL, v
    assert v["torque"] <= slack + TOL, v
