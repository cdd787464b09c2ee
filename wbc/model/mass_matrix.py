"""A block of the joint-space mass matrix from pinocchio's CRBA, compiled.

`pin.crba` fills only the upper triangle of M (the lower one is left as it was). The
swing leg's inertia-shaped PD (tasks/tick.py:posture, tasks/swing_leg.py:inertia_shaped)
needs the symmetric block M[leg, leg], read here from the upper triangle.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, no_cfunc_wrapper=True)
def symmetric_block(upper: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """M[indices, indices] of the symmetric M whose upper triangle `upper` holds.

    Args:
        upper: (nv, nv) with M's upper triangle (pinocchio's crba); below it is not read.
        indices: (n,) velocity indices, in any order.

    Returns:
        (n, n) symmetric block.
    """
    n = indices.shape[0]
    block = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            a, b = indices[i], indices[j]
            block[i, j] = upper[a, b] if a <= b else upper[b, a]
    return block
