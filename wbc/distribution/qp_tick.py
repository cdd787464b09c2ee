"""The QP distribution's usual tick in one compiled call: build, DAQP, post-check.

`QPDistribution.solve` makes four compiled calls a tick, each behind Python of its own:
the builder writes the request's terms into the last tick's arrays (`write_tick`), the
DAQP backend its limits (`daqp_limits`) and DAQP's update and solve through the C API
(`update_and_solve`), and the answer is checked against the QP's own constraints
(`check_solution`). Around 9 us of C work, that took 30 us in the closed loop of a push run
(session 6). While a tick keeps the last one's shape (points, feet, hull edges, slacks,
mu) and the last one was solved on the C API, `solve_tick` makes the same four calls,
with the same arguments, from one kernel: the same bits (tests/test_qp_tick.py compares
a push run's logs with and without it, tests/test_daqp_c.py through daqp.Model).

Any other tick takes the general path: a new shape (`write_tick` says which), a failed
solve (the backend solves it from scratch, as it would), a post-check that fails (the
fallbacks). `QPDistribution` arms a `CompiledTick` again after the next tick the general
path solves.
"""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
from numba.experimental import structref

from wbc import kernel_cache
from wbc.distribution.daqp_c import UPDATE_TICK, DaqpWorkspace, update_and_solve
from wbc.distribution.qp_kernels import (
    TICK_WRITTEN,
    check_solution,
    daqp_limits,
    largest_slack,
    write_tick,
)
from wbc.distribution.qp_problem import ACTIVE_TOL, ForceQP, request_terms
from wbc.distribution.types import DistributionRequest
from wbc.kernel_context import ContextType, KernelContext


@structref.register
class TickBoundType(ContextType):
    """numba type of `TickBound`."""


class TickBound(KernelContext):
    """`solve_tick`'s arrays that stay from tick to tick of one QP shape, bound once
    (`wbc.kernel_context`: 44 arrays and numbers as one argument).

    Fields:
        tick: `write_tick`'s arguments after the request's (the builder's).
        limits: `daqp_limits`' arguments (the backend's).
        solver: `update_and_solve`'s arguments after the mask (the workspace's).
        check: `check_solution`'s arguments that neither `tick` nor `limits` holds: the
            equality count, whether there are bounds, the active tolerance, the points.
        x: the workspace's solution.
        slack_span: the slack variables' indices [start, stop) in x.
    """

    __slots__ = ()


structref.define_proxy(
    TickBound, TickBoundType, ["tick", "limits", "solver", "check", "x", "slack_span"]
)


@numba.njit(cache=True)
def bind_tick(*fields):
    """The `TickBound` of `fields` (tick, limits, solver, check, x, slack_span), a cached
    constructor (see wbc.kernel_context)."""
    return TickBound(*fields)


@numba.njit(cache=True)
def solve_tick(
    terms: tuple, bound: TickBound
) -> tuple[int, int, int, int, float, int, np.ndarray, float]:
    """One tick of the QP in the arrays of the last.

    Args:
        terms: the request's arrays (`request_terms`).
        bound: the QP's arrays and numbers (`TickBound`).

    Returns:
        written: `write_tick`'s code; anything but TICK_WRITTEN: nothing was solved;
        exitflag, iterations: DAQP's (exitflag 1: solved; else nothing was checked);
        solve_ns: wall time of DAQP's two C calls [ns];
        residual, active, forces: `check_solution`'s (worst violation, active
            inequalities, the (k, 3) forces [N], a new array);
        slack: the largest slack in x, 0 when the QP has none.
    """
    tick, limits, x = bound.tick, bound.limits, bound.x
    no_forces = np.empty((0, 3))
    written = write_tick(*terms, *tick)
    if written != TICK_WRITTEN:
        return written, 0, 0, 0, np.inf, 0, no_forces, 0.0
    daqp_limits(*limits)
    exitflag, iterations, solve_ns = update_and_solve(UPDATE_TICK, *bound.solver)
    if exitflag != 1:
        return written, exitflag, iterations, solve_ns, np.inf, 0, no_forces, 0.0
    stacked, h = tick[-2], tick[-1]  # write_tick's last two arguments
    b, lb, ub = limits[1], limits[2], limits[3]  # daqp_limits' (h, b, lb, ub, ...)
    n_equalities, has_bounds, active_tol, n_points = bound.check
    residual, active, forces = check_solution(
        stacked, n_equalities, h, b, lb, ub, has_bounds, x, active_tol, n_points
    )
    start, stop = bound.slack_span
    slack = largest_slack(x, start, stop)  # `ForceQP.max_slack`
    return written, exitflag, iterations, solve_ns, residual, active, forces, slack


@structref.register
class RequestTickType(ContextType):
    """numba type of `RequestTick`."""


class RequestTick(KernelContext):
    """A `TickBound` with the terms of one request, bound once: `solve_request_tick`'s
    one argument, for a controller that asks with the same request object every tick
    (the compiled double-support tick's). Its seven arrays then cost nothing per tick
    (about 0.7 us as a tuple argument).

    Fields:
        terms: the request's arrays (`request_terms`).
        bound: the QP's `TickBound`.
    """

    __slots__ = ()


structref.define_proxy(RequestTick, RequestTickType, ["terms", "bound"])


@numba.njit(cache=True)
def bind_request_tick(terms: tuple, bound: TickBound) -> RequestTick:
    """The `RequestTick` of `terms` and `bound` (a cached constructor)."""
    return RequestTick(terms, bound)


@numba.njit(cache=True)
def solve_request_tick(
    request_tick: RequestTick,
) -> tuple[int, int, int, int, float, int, np.ndarray, float]:
    """`solve_tick` of the bound request's terms: the same call, the same results."""
    return solve_tick(request_tick.terms, request_tick.bound)


class CompiledTick:
    """`solve_tick`'s arguments that stay from tick to tick of one QP shape.

    Args:
        qp: the builder's ForceQP (its arrays are rewritten each tick).
        tick: the builder's `write_tick` arguments for it, and the mu they hold.
        limits: the backend's `daqp_limits` arguments.
        workspace: the backend's C workspace, kept alive here: the kernel gets its
            addresses.
    """

    def __init__(
        self,
        qp: ForceQP,
        tick: tuple,
        mu: float,
        limits: tuple,
        workspace: DaqpWorkspace,
    ) -> None:
        lay = qp.layout
        # solve_tick checks x against the arrays that write_tick and daqp_limits write:
        # they must be qp's own.
        held = (tick[-2], tick[-1], *limits[1:4])
        if any(
            a is not b for a, b in zip(held, (qp.stacked, qp.h, qp.b, qp.lb, qp.ub), strict=True)
        ):
            raise ValueError("CompiledTick: the builder's or the backend's arrays are not qp's")
        self.qp, self.mu, self.x = qp, mu, workspace.x
        self.n_points = lay.n_points
        """The contact points of the shape: a request of another count is a new shape."""
        self._workspace = workspace
        solver, x = workspace.solver_arguments, workspace.x
        self.bound = bind_tick(
            tick,
            limits,
            solver,
            (lay.n_equalities, lay.has_bounds, ACTIVE_TOL, lay.n_points),
            x,
            (lay.fmin_slack.start, lay.torque_slack.stop),
        )
        """`solve_tick`'s argument after the request's terms."""
        self._request: DistributionRequest | None = None
        self._terms: tuple = ()
        self._request_tick: RequestTick | None = None

    def terms(self, request: DistributionRequest) -> tuple:
        """`request_terms(request)`, kept for the last request object (a NamedTuple's
        fields never change)."""
        if request is not self._request:
            self._request, self._terms = request, request_terms(request)
            self._request_tick = None
        return self._terms

    def solve(self, request: DistributionRequest) -> tuple:
        """`solve_tick(request_terms(request), bound)`'s results.

        A controller that asks with the same request object tick after tick (the
        compiled double-support tick's, on arrays it rewrites) has its terms bound with
        the QP's arrays from the second such tick on (`RequestTick`); a new request
        object each tick (the staged path's) passes them as a tuple, nothing bound.
        """
        if request is self._request:
            request_tick = self._request_tick
            if request_tick is None:
                request_tick = self._request_tick = bind_request_tick(self._terms, self.bound)
            return solve_request_tick(request_tick)
        return solve_tick(self.terms(request), self.bound)


KERNELS = (bind_tick, solve_tick, bind_request_tick, solve_request_tick)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    Path(kernel.py_func.__code__.co_filename).resolve() for kernel in (write_tick, update_and_solve)
)
"""Source files of the kernels elsewhere that `KERNELS` call (qp_kernels.py, daqp_c.py)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
