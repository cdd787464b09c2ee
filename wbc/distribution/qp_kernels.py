"""Compiled per-tick work of the force QP: what changes in its arrays, and its post-check.

Each kernel replaces a handful of numpy calls of about a microsecond each on arrays this
small (a 24-force QP has about 60 rows) by one compiled pass (numba, cached next to this
file). The arrays are the builder's own, written in place; the layout is that of
:class:`wbc.distribution.qp_problem.ForceQP`.

A tick whose QP keeps its shape (the usual one: same points, feet, hull edges, slacks
and friction) is one call of :func:`write_tick` before the solver and one of
:func:`check_solution` after it: with a microsecond or less of interpreter overhead per
Python-level call, the number of calls is the cost. The kernels call one another only
within this file: numba checks a cached kernel against its own file, not its callees'.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Cached hull edges are kept while every point stays within this of their inner side [m].
EDGE_REUSE_TOLERANCE = 1e-9

#: Outcomes of :func:`write_tick`: the tick's QP written in place, or why it was not (then
#: the builder takes its general path, which raises on invalid requests, recomputes the
#: hulls or reallocates).
TICK_WRITTEN = 0
#: The points, feet or torque map are not of the shape the arrays were allocated for.
TICK_NEW_SHAPE = 1
#: The feet changed, or the cached hull edges are no longer the hulls.
TICK_NEW_HULL = 2
#: The tick needs other slacks than the arrays have (see ``slack_flags``).
TICK_NEW_SLACKS = 3


@numba.njit(cache=True)
def fill_tick(
    points: np.ndarray,
    cop_des: np.ndarray,
    gaf_des: np.ndarray,
    force_to_torque: np.ndarray,
    tau_bias: np.ndarray,
    effort_limit: np.ndarray,
    cop_coefficients: np.ndarray,
    gaf_scale: np.ndarray,
    gaf_component: np.ndarray,
    gaf_target: np.ndarray,
    gaf_offset: int,
    moment_row: int,
    cop_row: int,
    torque_row: int,
    torque_h: int,
    stacked: np.ndarray,
    h: np.ndarray,
) -> None:
    """Write one tick's request into the QP's arrays.

    - gaf_target[gaf_offset + i] = gaf_scale[i] gaf_des[gaf_component[i]]: the linear
      cost of the tracked GAF (COST mode, -2 w_c F_c) or the right-hand side of the
      force-sum equalities (MIN_NORM, F_c);
    - rows moment_row, moment_row + 1 of `stacked` (if moment_row >= 0): the lever arms
      x_Sj - x_P, y_Sj - y_P on the normal forces, eq. (12) times f_zP;
    - the CoP rows from row cop_row: cop_coefficients on the normal forces;
    - the torque rows from row torque_row: T, then -T, with limits e - tau_bias and
      e + tau_bias in h from torque_h, eq. (16).

    Args:
        points .. effort_limit: the request (DistributionRequest, TorqueMap fields).
        cop_coefficients: (r, k) the tick's CopRows.coefficients [m].
        gaf_scale .. h: the builder's part, the same from tick to tick of one shape;
            stacked: (rows, n) [A; G]; h: (m,).
    """
    for i in range(gaf_component.shape[0]):
        gaf_target[gaf_offset + i] = gaf_scale[i] * gaf_des[gaf_component[i]]
    k = points.shape[0]
    if moment_row >= 0:
        for j in range(k):
            stacked[moment_row, 3 * j + 2] = points[j, 0] - cop_des[0]
            stacked[moment_row + 1, 3 * j + 2] = points[j, 1] - cop_des[1]
    for i in range(cop_coefficients.shape[0]):
        for j in range(k):
            stacked[cop_row + i, 3 * j + 2] = cop_coefficients[i, j]
    na = force_to_torque.shape[0]
    for a in range(na):
        for c in range(3 * k):
            value = force_to_torque[a, c]
            stacked[torque_row + a, c] = value
            stacked[torque_row + na + a, c] = -value
        h[torque_h + a] = effort_limit[a] - tau_bias[a]
        h[torque_h + na + a] = effort_limit[a] + tau_bias[a]


@numba.njit(cache=True)
def write_cop_rows(
    points: np.ndarray,
    tail: np.ndarray,
    head: np.ndarray,
    member: np.ndarray,
    margin: np.ndarray,
    group_of_row: np.ndarray,
    neg_cap_weight: np.ndarray,
    check: bool,
    coefficients: np.ndarray,
    distance: np.ndarray,
    effective: np.ndarray,
) -> bool:
    """Write the CoP rows of the given edges (CopRows' fields) into preallocated arrays.

    The rows of :func:`wbc.distribution.constraints.cop_rows`; here because
    :func:`write_tick` calls it and numba checks a cached kernel against its own file
    only: a callee in another file could change without the cache noticing.

    Row i of `coefficients` is n_i . p_j - b_i + m_i on the points j of its polygon (0
    elsewhere), `distance` the same without the margin, `effective` the margin m_i after
    its cap (MARGIN_CAP_FRACTION of the depth of the polygon's point centroid).

    With `check`, False is returned (and the rows are left half written) as soon as the
    edges are no longer the hulls: two hull vertices (nearly) merged, or a point beyond
    its polygon's edge by more than EDGE_REUSE_TOLERANCE; the hulls are then recomputed.

    Args:
        points: (k, 2 or more) contact points [m], any layout.
        tail .. neg_cap_weight: the SupportEdges fields (``SupportEdges.row_arguments``).
        coefficients, distance: (r, k) outputs [m]; effective: (r,) output [m].
    """
    r, k = member.shape
    cap = np.full(r, np.inf)  # per polygon (there are fewer than rows)
    for i in range(r):
        t, h = tail[i], head[i]
        dx, dy = points[h, 0] - points[t, 0], points[h, 1] - points[t, 1]
        length = math.hypot(dx, dy)
        if check and length <= EDGE_REUSE_TOLERANCE:
            return False
        nx, ny = dy / length, -dx / length  # outward for a counter-clockwise hull
        b = nx * points[t, 0] + ny * points[t, 1]
        total = 0.0
        for j in range(k):
            d = 0.0
            if member[i, j] != 0.0:
                d = nx * points[j, 0] + ny * points[j, 1] - b
                if check and d > EDGE_REUSE_TOLERANCE:
                    return False
                total += d
            distance[i, j] = d
        # Cap each polygon's margin by the depth of its point centroid (an affine
        # function of the points, so the mean of the member distances).
        g = group_of_row[i]
        cap[g] = min(cap[g], total * neg_cap_weight[i])
    for i in range(r):
        m = min(cap[group_of_row[i]], margin[i])
        effective[i] = m
        for j in range(k):
            coefficients[i, j] = distance[i, j] + m if member[i, j] != 0.0 else 0.0
    return True


@numba.njit(cache=True)
def write_tick(
    points: np.ndarray,
    foot_of_point: np.ndarray,
    cop_des: np.ndarray,
    gaf_des: np.ndarray,
    force_to_torque: np.ndarray,
    tau_bias: np.ndarray,
    effort_limit: np.ndarray,
    edge_feet: np.ndarray,
    tail: np.ndarray,
    head: np.ndarray,
    member: np.ndarray,
    margin: np.ndarray,
    group_of_row: np.ndarray,
    neg_cap_weight: np.ndarray,
    cop_coefficients: np.ndarray,
    cop_distance: np.ndarray,
    cop_margin: np.ndarray,
    f_min: float,
    fmin_slack: bool,
    torque_slack: bool,
    gaf_scale: np.ndarray,
    gaf_component: np.ndarray,
    gaf_target: np.ndarray,
    gaf_offset: int,
    moment_row: int,
    cop_row: int,
    torque_row: int,
    torque_h: int,
    stacked: np.ndarray,
    h: np.ndarray,
) -> int:
    """One tick's QP in the arrays of the previous one, if it keeps their shape.

    In this order, stopping at the first that fails:

    1. the request's shapes: k = len(edge_feet) points (k, 3) and feet (k,), a torque
       map (n_a, 3 k) with n_a the torque rows of h (2 n_a from torque_h), else
       TICK_NEW_SHAPE;
    2. the feet are `edge_feet` (the ones the hull edges were computed for) and the edges
       are still the hulls: the CoP rows written into cop_coefficients, cop_distance and
       cop_margin (:func:`write_cop_rows`, as ``cop_rows``
       with the previous edges), else TICK_NEW_HULL;
    3. the slacks the tick needs (:func:`slack_flags`) are the ones allocated
       (fmin_slack, torque_slack), else TICK_NEW_SLACKS;
    4. the request's terms written by :func:`fill_tick`, which reads the remaining
       arguments; TICK_WRITTEN.

    The arrays then hold exactly what ``ForceQPBuilder``'s general path writes.

    Args:
        points .. effort_limit: the request (DistributionRequest, TorqueMap fields).
        edge_feet .. neg_cap_weight: the cached SupportEdges' foot assignment and fields.
        cop_coefficients, cop_distance, cop_margin: the builder's CopRows arrays (out).
        f_min: ContactConstraints.f_min [N].
        gaf_scale .. h: the builder's part of :func:`fill_tick`'s arguments.
    """
    k = edge_feet.shape[0]
    na = (h.shape[0] - torque_h) // 2
    if (
        points.shape[0] != k
        or points.shape[1] != 3
        or foot_of_point.shape[0] != k
        or force_to_torque.shape[0] != na
        or force_to_torque.shape[1] != 3 * k
        or tau_bias.shape[0] != na
    ):
        return TICK_NEW_SHAPE
    if foot_of_point.itemsize != edge_feet.itemsize:  # ``cop_rows`` compares their bytes
        return TICK_NEW_HULL
    for j in range(k):
        if foot_of_point[j] != edge_feet[j]:
            return TICK_NEW_HULL
    if not write_cop_rows(
        points,
        tail,
        head,
        member,
        margin,
        group_of_row,
        neg_cap_weight,
        True,
        cop_coefficients,
        cop_distance,
        cop_margin,
    ):
        return TICK_NEW_HULL
    need_fmin, need_torque = slack_flags(force_to_torque, tau_bias, effort_limit, f_min)
    if need_fmin != fmin_slack or need_torque != torque_slack:
        return TICK_NEW_SLACKS
    fill_tick(
        points,
        cop_des,
        gaf_des,
        force_to_torque,
        tau_bias,
        effort_limit,
        cop_coefficients,
        gaf_scale,
        gaf_component,
        gaf_target,
        gaf_offset,
        moment_row,
        cop_row,
        torque_row,
        torque_h,
        stacked,
        h,
    )
    return TICK_WRITTEN


@numba.njit(cache=True)
def check_solution(
    stacked: np.ndarray,
    n_equalities: int,
    h: np.ndarray,
    b: np.ndarray,
    lb: np.ndarray,
    ub: np.ndarray,
    has_bounds: bool,
    x: np.ndarray,
    active_tol: float,
    n_points: int,
) -> tuple[float, int, np.ndarray]:
    """Worst violation of A x = b, G x <= h, lb <= x <= ub, the active inequalities, and
    the contact forces of x.

    Active: rows of G and finite bounds within active_tol of their limit. The violation
    is infinite when x @ x is not finite: a NaN or infinite entry, or one beyond 1e154
    (N), garbage too.

    Returns:
        worst violation, number of active inequalities, (n_points, 3) forces x[:3 k] in
        a new array [N].
    """
    n = x.shape[0]
    forces = np.empty((n_points, 3))
    for j in range(n_points):
        for c in range(3):
            forces[j, c] = x[3 * j + c]
    squares = 0.0
    for c in range(n):
        squares += x[c] * x[c]
    if not np.isfinite(squares):
        return np.inf, 0, forces
    worst = 0.0
    active = 0
    for i in range(stacked.shape[0]):
        row = 0.0
        for c in range(n):
            row += stacked[i, c] * x[c]
        if i < n_equalities:
            worst = max(worst, abs(row - b[i]))
        else:
            slack = h[i - n_equalities] - row
            worst = max(worst, -slack)
            if slack <= active_tol:
                active += 1
    if has_bounds:
        for c in range(n):
            below, above = x[c] - lb[c], ub[c] - x[c]
            worst = max(worst, -below, -above)
            active += (below <= active_tol) + (above <= active_tol)
    return worst, active, forces


@numba.njit(cache=True)
def largest_slack(x: np.ndarray, start: int, stop: int) -> float:
    """The largest of the slack variables x[start:stop] (NaN if one is), 0 without any."""
    return x[start:stop].max() if stop > start else 0.0


@numba.njit(cache=True)
def slack_flags(
    force_to_torque: np.ndarray, tau_bias: np.ndarray, effort_limit: np.ndarray, f_min: float
) -> tuple[bool, bool]:
    """(f_min slack, torque slack) needed: see :func:`~wbc.distribution.qp_problem.slack_needed`."""
    bias_ok = True
    uniform_ok = True  # torques of f_zj = f_min, f_t = 0 within the limits
    for a in range(tau_bias.shape[0]):
        bias_ok &= abs(tau_bias[a]) <= effort_limit[a]
        normal_sum = 0.0
        for c in range(2, force_to_torque.shape[1], 3):
            normal_sum += force_to_torque[a, c]
        uniform_ok &= abs(tau_bias[a] + f_min * normal_sum) <= effort_limit[a]
    if f_min == 0.0:
        return False, not bias_ok
    if uniform_ok:
        return False, False
    return True, not bias_ok


@numba.njit(cache=True)
def daqp_limits(
    h: np.ndarray,
    b: np.ndarray,
    lb: np.ndarray,
    ub: np.ndarray,
    n_bounds: int,
    paired: int,
    infinity: float,
    upper: np.ndarray,
    lower: np.ndarray,
) -> None:
    """DAQP's limits: [ub; b; h without the last `paired` rows], lower alike.

    The last `paired` rows of G are the upper torque rows negated (no torque slack), so
    -T f <= e + tau_bias becomes the lower limit T f >= -(e + tau_bias) of the upper
    row; infinite bounds are clipped to DAQP's infinity.
    """
    for c in range(n_bounds):
        upper[c] = min(ub[c], infinity)
        lower[c] = max(lb[c], -infinity)
    n_eq = b.shape[0]
    for i in range(n_eq):
        upper[n_bounds + i] = b[i]
        lower[n_bounds + i] = b[i]
    main = h.shape[0] - paired
    start = n_bounds + n_eq
    for i in range(main):
        upper[start + i] = h[i]
        lower[start + i] = -infinity
    for i in range(paired):
        lower[start + main - paired + i] = -h[main + i]
