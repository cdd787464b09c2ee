"""The swing leg's torques (Section III-B), compiled.

While a foot swings its leg leaves the supporting chain of eq. (16): its joints get their
own gravity compensation and a task-space PD of the sole towards the swing target,
tau = J_leg^T [force; moment], in one of two forms (`SwingGains`):

- plain: [force; moment] = [kp e + kd e'; -kp_rot log(R R_ref^T) - kd_rot omega];
- inertia-shaped: [force; moment] = Lambda a, a = a_ref + w^2 e + 2 z w e' (and the
  rotational part alike), Lambda = (J M_leg^-1 J^T)^-1 the sole's task-space inertia of
  the leg, so every direction tracks with the same natural frequency and the hip-knee
  coupling no longer lifts the foot when it is pulled back.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def saturation_scale(base: np.ndarray, extra: np.ndarray, limit: np.ndarray) -> float:
    """Largest a in [0, 1] with |base + a extra| <= limit in every joint.

    Scaling the swing PD as a whole, instead of clipping joint by joint, keeps the
    direction of the commanded foot force when a joint saturates: per-joint clipping
    of the hip alone turns a backward pull into a lift and a yaw of the foot.
    """
    scale = 1.0
    for i in range(base.shape[0]):
        b, e, lim = base[i], extra[i], limit[i]
        if e == 0.0:
            continue
        bound = (lim - b) / e if e > 0.0 else (-lim - b) / e
        scale = min(scale, max(bound, 0.0))
    return scale


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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
    n = jacobian_leg.shape[1]
    jt = np.empty((n, 6))
    for r in range(6):
        for c in range(n):
            jt[c, r] = jacobian_leg[r, c]
    inverse_mass_jt = solve(leg_mass_matrix, jt)  # M^-1 J^T
    shaped = np.zeros((6, 6))
    for r in range(6):
        for c in range(6):
            for k in range(n):
                shaped[r, c] += jacobian_leg[r, k] * inverse_mass_jt[k, c]
    for i in range(3):
        shaped[i, i] += 1.0 / max_mass
        shaped[3 + i, 3 + i] += 1.0 / (max_mass * 0.01)
    rhs = np.empty((6, 1))
    for r in range(6):
        rhs[r, 0] = acc[r]
    # Lambda a without forming Lambda: one solve with a as its right side.
    shaped_acc = solve(shaped, rhs)
    out = np.zeros(n)
    for c in range(n):
        for r in range(6):
            out[c] += jacobian_leg[r, c] * shaped_acc[r, 0]
    return out
