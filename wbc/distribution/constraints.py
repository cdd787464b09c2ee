"""Physical constraints on contact forces, and a checker independent of any solver.

The paper's closed form, eqs. (13)-(15), ignores them: normal forces may come out
negative, tangential forces may leave the friction cone and the torques of eq. (16) may
exceed the actuators. This module states them once, in the linear form the QP uses, and
measures how far any (k, 3) force array breaks them, so that the QP's post-check and the
count of constraint-breaking closed-form ticks use the same definitions.

Forces are ground-on-robot (reaction convention, normal component positive when
supporting); positions are relative to the support centre (Sigma_W) [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wbc.distribution.hull import support_hull_edges
from wbc.distribution.qp_kernels import write_cop_rows
from wbc.distribution.types import DistributionRequest

#: A configured margin is capped at this fraction of the distance from the polygon's
#: point centroid to its boundary, so that the shrunk polygon is never empty and the
#: uniform distribution (centroid CoP) always satisfies the CoP constraints.
MARGIN_CAP_FRACTION = 0.5


@dataclass(frozen=True)
class ContactConstraints:
    """The hard constraints on the contact forces.

    Attributes:
        f_min: lower bound on every normal force [N], >= 0 (0: unilateral contact only).
        n_faces: faces of the friction pyramid, >= 4; inscribed in the Coulomb cone.
        friction_share: the share of the floor's mu the pyramid is inscribed in, in (0, 1]:
            the forces are planned inside the cone of friction_share x mu, so that a
            realised force off the planned one by its tracking error stays inside mu's.
        cop_margin: the total CoP must stay this far inside the support polygon [m].
        sole_margin: each foot's own CoP must stay this far inside its sole [m].
    """

    f_min: float = 0.0
    n_faces: int = 4
    friction_share: float = 1.0
    cop_margin: float = 0.01
    sole_margin: float = 0.005

    def __post_init__(self) -> None:
        if not (math.isfinite(self.f_min) and self.f_min >= 0.0):
            raise ValueError(f"f_min must be a finite force >= 0 [N], got {self.f_min}")
        if not (isinstance(self.n_faces, int) and self.n_faces >= 4):
            raise ValueError(f"n_faces must be an integer >= 4, got {self.n_faces!r}")
        if not (math.isfinite(self.friction_share) and 0.0 < self.friction_share <= 1.0):
            raise ValueError(f"friction_share must be in (0, 1], got {self.friction_share}")
        for name in ("cop_margin", "sole_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite length >= 0 [m], got {value}")


def friction_faces(mu: float, n_faces: int) -> np.ndarray:
    """Inner friction pyramid: rows a_i with a_i . f <= 0 for f inside, (n_faces, 3).

    Face i has the horizontal unit normal (cos t_i, sin t_i), t_i = 2 pi i / n_faces, and
    the apothem mu cos(pi / n_faces) of the regular polygon inscribed in the circle of
    radius mu: every force inside the pyramid is inside the cone ||f_t|| <= mu f_z
    (for 4 faces: |f_x|, |f_y| <= mu / sqrt(2) f_z).
    """
    angles = 2.0 * np.pi * np.arange(n_faces) / n_faces
    return np.column_stack(
        [np.cos(angles), np.sin(angles), np.full(n_faces, -mu * math.cos(math.pi / n_faces))]
    )


class SupportEdges(NamedTuple):
    """Hull edges of the support polygon and of every sole, as point indices.

    Polygon 0 is the whole support (all points); polygon 1 + f is foot f's sole. Edges
    of a polygon are contiguous rows. Degenerate hulls (a foot on a line or a point)
    have no edge: the CoP of non-negative normal forces lies on them anyway.

    Attributes:
        tail: (r,) index of the point an edge starts from.
        head: (r,) index of the point it ends at (counter-clockwise).
        polygon: (r,) polygon of each edge.
        member: (r, k) 1.0 where point j belongs to the edge's polygon, else 0.0.
        margin: (r,) configured margin of the edge's polygon [m].
        group_of_row: (r,) index of the row's polygon among those with edges.
        neg_cap_weight: (r,) -MARGIN_CAP_FRACTION / number of points of the row's
            polygon: the cap on its margin is the mean member distance times this.
        foot_key: bytes of the (k,) foot assignment the hulls were computed for.
        cacheable: False when a degenerate hull makes reuse unsafe.
    """

    tail: np.ndarray
    head: np.ndarray
    polygon: np.ndarray
    member: np.ndarray
    margin: np.ndarray
    group_of_row: np.ndarray
    neg_cap_weight: np.ndarray
    foot_key: bytes
    cacheable: bool

    def row_arguments(self) -> tuple[np.ndarray, ...]:
        """The fields :func:`~wbc.distribution.qp_kernels.write_cop_rows` reads, in order."""
        return (
            self.tail,
            self.head,
            self.member,
            self.margin,
            self.group_of_row,
            self.neg_cap_weight,
        )


class CopRows(NamedTuple):
    """CoP-in-polygon constraints, linear in the normal forces: coefficients @ f_z <= 0.

    Row i reads sum_j (n_i . p_j - b_i + m_i) f_zj <= 0 over the points j of its polygon:
    eq. (12)'s CoP times the polygon's load lies on the inner side of edge i moved
    inward by the margin m_i.

    Attributes:
        coefficients: (r, k) [m].
        distance: (r, k) signed distance n_i . p_j - b_i of point j to edge i's line [m].
        polygon: (r,) polygon of each row (0: whole support, 1 + f: foot f).
        margin: (r,) effective margin, after the cap [m].
        edges: the hull edges used, to pass back in at the next tick.
    """

    coefficients: np.ndarray
    distance: np.ndarray
    polygon: np.ndarray
    margin: np.ndarray
    edges: SupportEdges


def support_edges(
    points: np.ndarray, foot_of_point: np.ndarray, constraints: ContactConstraints
) -> SupportEdges:
    """Hulls of the whole support and of each sole (monotone chain), as edges: one
    compiled call (`wbc.distribution.hull.support_hull_edges`; 107 us in Python before
    session 11, 28 now, the same arrays byte for byte).

    Args:
        points: (k, 2 or 3) contact points [m].
        foot_of_point: (k,) foot index of each point.
    """
    xy = np.ascontiguousarray(np.asarray(points, dtype=float)[:, :2])
    feet = np.ascontiguousarray(foot_of_point, dtype=np.int64)
    r, cacheable, finite, *rows = support_hull_edges(
        xy, feet, constraints.cop_margin, constraints.sole_margin, MARGIN_CAP_FRACTION
    )
    if not finite:
        raise ValueError("points_xy must be finite")
    # The kernel's arrays in SupportEdges' order (tail .. neg_cap_weight), cut to r rows.
    key = np.ascontiguousarray(foot_of_point).tobytes()
    return SupportEdges(*(a[:r] for a in rows), foot_key=key, cacheable=bool(cacheable))


def _rows(points: np.ndarray, edges: SupportEdges, check: bool) -> CopRows | None:
    """``write_cop_rows`` into new CopRows; None if `check` finds the edges outdated."""
    r, k = edges.member.shape
    coefficients, distance, margin = np.empty((r, k)), np.empty((r, k)), np.empty(r)
    if not write_cop_rows(points, *edges.row_arguments(), check, coefficients, distance, margin):
        return None
    return CopRows(coefficients, distance, edges.polygon, margin, edges)


def cop_rows(
    points: np.ndarray,
    foot_of_point: np.ndarray,
    constraints: ContactConstraints,
    previous: SupportEdges | None = None,
) -> CopRows:
    """CoP constraints of the support polygon and of every sole, linear in f_z.

    Passing the previous tick's edges skips the hull computation while they are still
    the hulls (the usual case while the feet stay put), which is checked on the way.

    Args:
        points: (k, 2 or 3) contact points [m].
        foot_of_point: (k,) foot index of each point.
        previous: edges returned by the previous call, for the same feet.
    """
    if (
        previous is not None
        and previous.cacheable
        and previous.foot_key == np.ascontiguousarray(foot_of_point).tobytes()
    ):
        rows = _rows(points, previous, check=True)
        if rows is not None:
            return rows
    edges = support_edges(points, foot_of_point, constraints)
    rows = _rows(points, edges, check=False)
    if rows is None:  # unreachable: rows are only refused when checking cached edges
        raise RuntimeError("fresh support edges were refused")
    return rows


def cop_rows_homogeneous(
    points_h: np.ndarray,
    foot_of_point: np.ndarray,
    constraints: ContactConstraints,
    previous: SupportEdges | None = None,
) -> CopRows:
    """:func:`cop_rows` for (k, 3) homogeneous points [x, y, 1] (their x, y are used)."""
    return cop_rows(points_h, foot_of_point, constraints, previous)


class ConstraintViolation(NamedTuple):
    """How far forces break each hard constraint; every field is >= 0, 0 when met.

    Attributes:
        normal: worst f_min - f_zj [N] (with f_min = 0: the worst pulling force).
        friction: worst ||f_tj|| - mu f_zj, the true Coulomb cone [N].
        pyramid: worst excess over the inner friction pyramid the QP enforces (of
            friction_share x mu) [N].
        cop: worst distance of a CoP beyond its polygon's shrunk edge [m], over the total
            CoP and every sole carrying at least `min_load` (the CoP of a nearly unloaded
            foot is meaningless).
        cop_moment: the same constraints in their linear form
            sum_j (n . p_j - b + m) f_zj [N m], defined at any load.
        torque: worst |tau_i| - effort_limit_i [N m], eq. (16); 0 without a torque map.
    """

    normal: float
    friction: float
    pyramid: float
    cop: float
    cop_moment: float
    torque: float

    def worst(self) -> float:
        """Largest residual of the constraints the QP enforces (N, N m), cop excluded."""
        return max(self.normal, self.pyramid, self.cop_moment, self.torque)

    def is_satisfied(self, tol: float = 1e-6) -> bool:
        """All enforced constraints met to `tol` (N, N m; m for the CoP)."""
        return self.worst() <= tol and self.cop <= tol


def constraint_violation(
    request: DistributionRequest,
    forces: np.ndarray,
    constraints: ContactConstraints | None = None,
    min_load: float = 1.0,
) -> ConstraintViolation:
    """Residuals of the hard constraints for any (k, 3) forces, e.g. the closed form's.

    Args:
        request: the tick's contact points, friction and torque map.
        forces: (k, 3) contact forces [N], reaction convention.
        constraints: bounds, pyramid and margins (defaults if None).
        min_load: a sole's CoP is checked when it carries at least this [N].
    """
    constraints = constraints or ContactConstraints()
    forces = np.asarray(forces, dtype=float)
    fz = forces[:, 2]
    normal = max(0.0, float(np.max(constraints.f_min - fz)))
    tangential = np.hypot(forces[:, 0], forces[:, 1])
    friction = max(0.0, float(np.max(tangential - request.mu * fz)))
    faces = friction_faces(request.mu * constraints.friction_share, constraints.n_faces)
    pyramid = max(0.0, float(np.max(forces @ faces.T)))
    rows = cop_rows(request.contact_points, request.foot_of_point, constraints)
    cop_moment = cop = 0.0
    if rows.coefficients.shape[0]:
        moment = rows.coefficients @ fz
        cop_moment = max(0.0, float(moment.max()))
        load = rows.edges.member @ fz
        loaded = load >= min_load
        if loaded.any():
            cop = max(0.0, float(np.max(moment[loaded] / load[loaded])))
    torque = 0.0
    if request.torque_map is not None:
        tm = request.torque_map
        tau = tm.tau_bias + tm.force_to_torque @ forces.ravel()
        torque = max(0.0, float(np.max(np.abs(tau) - tm.effort_limit)))
    return ConstraintViolation(normal, friction, pyramid, cop, cop_moment, torque)


def project_onto_constraints(
    request: DistributionRequest,
    forces: np.ndarray,
    constraints: ContactConstraints | None = None,
) -> np.ndarray:
    """Cheap repair of forces (e.g. the closed form) into the force constraints.

    1. Normal forces are clipped to f_z >= f_min.
    2. Where a CoP row is broken, the normal forces are blended towards the uniform
       distribution u_j = max(sum f_z / k, f_min), whose CoPs are the point centroids and
       satisfy every row (the margins are capped for this, see MARGIN_CAP_FRACTION), by
       the smallest factor that satisfies all rows: this keeps sum f_z and f_z >= f_min.
    3. Each point's tangential force is scaled into its inner friction pyramid.

    Torque limits are not repaired: no cheap projection exists for them.

    Returns:
        (k, 3) forces [N] meeting f_min, the friction pyramid and the CoP constraints.
    """
    constraints = constraints or ContactConstraints()
    out = np.array(forces, dtype=float)
    k = out.shape[0]
    fz = np.maximum(out[:, 2], constraints.f_min)
    rows = cop_rows(request.contact_points, request.foot_of_point, constraints)
    if rows.coefficients.shape[0]:
        uniform = np.full(k, max(fz.sum() / k, constraints.f_min))
        broken = rows.coefficients @ fz
        safe = rows.coefficients @ uniform  # < 0 wherever the polygon has load
        over = broken > 0.0
        if over.any():
            alpha = np.max(broken[over] / (broken[over] - safe[over]))
            fz = (1.0 - alpha) * fz + alpha * uniform
    out[:, 2] = fz
    faces = friction_faces(request.mu * constraints.friction_share, constraints.n_faces)
    # Largest face load of the tangential part, per point, against the pyramid's apothem.
    lateral = out[:, :2] @ faces[:, :2].T  # (k, n_faces)
    worst = lateral.max(axis=1)
    capacity = -faces[0, 2] * fz
    scale = np.where(worst > capacity, capacity / np.where(worst > 0, worst, 1.0), 1.0)
    out[:, :2] *= scale[:, None]
    return out
