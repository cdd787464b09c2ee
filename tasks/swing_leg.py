"""The swing leg's torques (Section III-B), compiled: a task-space PD of the sole, tau =
J_leg^T [force; moment], plain or shaped by the leg's task-space inertia (`inertia_shaped`;
docs/equations.md, "Swing: timed reference and the swing-leg PD")."""

from __future__ import annotations

import math

import numba
import numpy as np

SATURATION_RESOLUTION = 1e-9
"""A joint's push counts in `saturation_scale` only above this fraction of its limit: far
below any torque a motor resolves, far above float64's round-off of the sum."""


@numba.njit(cache=True, no_cfunc_wrapper=True)
def saturation_scale(base: np.ndarray, extra: np.ndarray, limit: np.ndarray) -> float:
    """Largest a in [0, 1] with |base + a extra| <= limit in every joint.

    Scaling the swing PD as a whole, instead of clipping joint by joint, keeps the
    direction of the commanded foot force when a joint saturates: per-joint clipping
    of the hip alone turns a backward pull into a lift and a yaw of the foot.
    """
    scale = 1.0
    for i in range(base.shape[0]):
        b, e, lim = base[i], extra[i], limit[i]
        # A push below the limit's own rounding (a torso column of J_S that is zero but for
        # round-off, on a joint whose base sits exactly at its limit) cannot scale the rest.
        if abs(e) <= SATURATION_RESOLUTION * lim:
            continue
        bound = (lim - b) / e if e > 0.0 else (-lim - b) / e
        scale = min(scale, max(bound, 0.0))
    return scale


@numba.njit(cache=True, no_cfunc_wrapper=True)
def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a x = b, a (n, n), b (n, m): Gaussian elimination with partial pivoting on
    copies (for the few small systems here; LAPACK through numpy costs seconds of compile
    time and nothing at run time for n <= 6)."""
    n, m = b.shape
    u, x = a.copy(), b.copy()
    for col in range(n):
        pivot = col
        for r in range(col + 1, n):
            if abs(u[r, col]) > abs(u[pivot, col]):
                pivot = r
        if pivot != col:
            for c in range(n):
                u[col, c], u[pivot, c] = u[pivot, c], u[col, c]
            for c in range(m):
                x[col, c], x[pivot, c] = x[pivot, c], x[col, c]
        for r in range(col + 1, n):
            factor = u[r, col] / u[col, col]
            for c in range(col, n):
                u[r, c] -= factor * u[col, c]
            for c in range(m):
                x[r, c] -= factor * x[col, c]
    for col in range(n - 1, -1, -1):
        for c in range(m):
            total = x[col, c]
            for k in range(col + 1, n):
                total -= u[col, k] * x[k, c]
            x[col, c] = total / u[col, col]
    return x


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a b, a (r, k), b (k, c) (loops: numba's matmul needs BLAS)."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            for j in range(b.shape[1]):
                out[i, j] += a[i, k] * b[k, j]
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def inertia_shaped(
    jacobian_leg: np.ndarray, leg_mass_matrix: np.ndarray, acc: np.ndarray, max_mass: float
) -> np.ndarray:
    """J^T Lambda a, Lambda = (J M^-1 J^T + C)^-1 the sole's task-space inertia with its
    apparent mass capped at `max_mass` [kg] (C = diag(1 / max_mass, 1 / (0.01 max_mass))).

    Args:
        jacobian_leg: (6, n_leg) world-aligned sole Jacobian, the leg's columns.
        leg_mass_matrix: (n_leg, n_leg) the leg's block of M (fixed hip).
        acc: (6,) desired sole acceleration [m/s^2, rad/s^2].
    """
    jt = np.ascontiguousarray(jacobian_leg.T)
    shaped = _mul(jacobian_leg, solve(leg_mass_matrix, jt))  # J M^-1 J^T
    for i in range(3):
        shaped[i, i] += 1.0 / max_mass
        shaped[3 + i, 3 + i] += 1.0 / (max_mass * 0.01)
    # Lambda a without forming Lambda: one solve with a as its right side.
    return _mul(jt, solve(shaped, acc.copy().reshape(6, 1)))[:, 0].copy()


RANGE_MARGIN = math.radians(2.0)
"""How far inside its range a swing-leg (or torso, `range_budget`) joint is stopped [rad]:
the `clean` verdict allows 1 deg past the range; 2 deg inside leaves MuJoCo's soft limit
untouched."""
BRAKE_FRACTION = 0.5
"""The share of a joint's effort limit its braking may count on (the rest carries gravity
and the task; `range_budget`'s 1 - b the strategy's moment or the pelvis' hold)."""


@numba.njit(cache=True, no_cfunc_wrapper=True)
def limit_bounds(
    q: float, v: float, lower: float, upper: float, brake: float, horizon: float
) -> tuple[float, float]:
    """The joint acceleration bounds [rad/s^2] that keep a joint inside [lower, upper] (each
    RANGE_MARGIN in): towards an end it may move no faster than the speed it can still
    brake to rest at `brake` [rad/s^2] within what is left, sqrt(2 brake d), reached in
    `horizon` [s]; past an end it is brought back at d / horizon."""
    up, down = upper - RANGE_MARGIN - q, q - (lower + RANGE_MARGIN)
    v_up = math.sqrt(2.0 * brake * up) if up > 0.0 else up / horizon
    v_down = -math.sqrt(2.0 * brake * down) if down > 0.0 else -down / horizon
    return (v_down - v) / horizon, (v_up - v) / horizon


@numba.njit(cache=True, no_cfunc_wrapper=True)
def range_budget(
    theta: float, rate: float, inertia: float, lower: float, upper: float, effort: float
) -> tuple[float, float]:
    """The bounds (low, high) [N m] on a torque that drives one joint (angle `theta`, rate
    `rate`, inertia I, range [lower, upper], effort limit tau) so that it can still stop
    inside its range: `limit_bounds` braking at a = b tau / I, reached within h =
    sqrt(d / (2 a)) (the lag overshoots by about a h^2 = d / 2, d = RANGE_MARGIN), at most
    (1 - b) tau, b = BRAKE_FRACTION, but a brake it lags behind takes up to tau. The torso's:
    its strategy's moment, the pelvis' hold (docs/equations.md, "Torso strategy")."""
    brake = BRAKE_FRACTION * effort / inertia
    low, high = limit_bounds(theta, rate, lower, upper, brake, math.sqrt(RANGE_MARGIN / brake / 2))
    low, high, cap = inertia * low, inertia * high, (1.0 - BRAKE_FRACTION) * effort
    if high < -cap:  # it must brake: beyond the budget's share, up to the whole effort
        return max(high, -effort), max(high, -effort)
    if low > cap:
        return min(low, effort), min(low, effort)
    return max(low, -cap), min(high, cap)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _damped_pinv(a: np.ndarray, damping: float) -> np.ndarray:
    """a^T (a a^T + damping I)^-1, a (r, n)."""
    gram = _mul(a, np.ascontiguousarray(a.T))
    for i in range(a.shape[0]):
        gram[i, i] += damping
    return np.ascontiguousarray(solve(gram, a).T)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def within_ranges(
    jacobian_leg: np.ndarray,
    leg_mass_matrix: np.ndarray,
    acc: np.ndarray,
    pd: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    effort: np.ndarray,
    horizon: float,
) -> np.ndarray:
    """The swing PD's torques `pd`, or, where its joint accelerations M^-1 pd would drive a
    joint towards an end of its range faster than `limit_bounds` allows, the torques
    M qdd of the accelerations that hold such joints at their bound and give the others the
    sole's task `acc` by priority: its rotation first (the sole lands flat), its position
    in what is left (Siciliano and Slotine's two-level inverse kinematics, damped
    pseudo-inverses); the leg's M with the hip fixed, as the swing PD's."""
    n = pd.shape[0]
    qdd = solve(leg_mass_matrix, pd.copy().reshape(n, 1))[:, 0].copy()
    held = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        brake = BRAKE_FRACTION * effort[j] / leg_mass_matrix[j, j]
        low, high = limit_bounds(q[j], v[j], lower[j], upper[j], brake, horizon)
        if qdd[j] > high or qdd[j] < low:
            held[j] = True
            qdd[j] = high if qdd[j] > high else low
    if not held.any():
        return pd
    free = np.flatnonzero(~held)
    rest = acc.copy()  # the task left to the free joints
    for r in range(6):
        for j in range(n):
            if held[j]:
                rest[r] -= jacobian_leg[r, j] * qdd[j]
    n_free = free.shape[0]
    position, rotation = jacobian_leg[:3][:, free], jacobian_leg[3:][:, free]
    rotation_pinv = _damped_pinv(rotation, 1e-6)
    first = _mul(rotation_pinv, rest[3:].reshape(3, 1))
    null = np.eye(n_free) - _mul(rotation_pinv, rotation)
    left = rest[:3].reshape(3, 1) - _mul(position, first)
    second = _mul(null, _mul(_damped_pinv(_mul(position, null), 1e-4), left))
    qdd[free] = first[:, 0] + second[:, 0]
    return _mul(leg_mass_matrix, qdd.reshape(n, 1))[:, 0].copy()  # C, as pd: one signature
