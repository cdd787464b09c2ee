"""Constrained-QP contact-force distribution, eq. (15) with the physics it ignores: build,
solve, post-check, fall back (docs/qp.md, "Never crash on the solver")."""

from __future__ import annotations

import time

import numpy as np

from wbc.distribution.closed_form import closed_form_forces
from wbc.distribution.problem import ForceQP, ForceQPBuilder, post_check
from wbc.distribution.settings import QPSettings
from wbc.distribution.solvers import SolverBackend, SolverOutput, available_solvers, make_backend
from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution

__all__ = ["QPDistribution", "available_solvers"]  # the solvers `QPSettings.solver` may name

_clock = time.perf_counter
_SOLVED = DistributionStatus.SOLVED


class QPDistribution:
    """Contact-force distribution by a constrained QP, one :meth:`solve` per tick.

    Args:
        settings: the default is DAQP in tracking (COST) mode.
        backend: a custom solver backend; default: the one named by ``settings.solver``.

    Attributes:
        last_qp: the QP of the last tick (rewritten by the next tick of its shape);
        last_output: what the solver returned for it.
    """

    name = "qp"

    def __init__(
        self, settings: QPSettings | None = None, backend: SolverBackend | None = None
    ) -> None:
        self.settings = settings or QPSettings()
        self._builder = ForceQPBuilder(self.settings)
        self._backend = backend if backend is not None else make_backend(self.settings)
        self._residual_tol = self.settings.residual_tol
        self._last_good: np.ndarray | None = None
        self.last_qp: ForceQP | None = None
        self.last_output: SolverOutput | None = None

    def solve(self, request: DistributionRequest) -> ForceDistribution:
        """Contact forces f_S (k, 3) [N] realising the request's GAF and CoP, eq. (15):
        SOLVED, or FALLBACK_LAST_GOOD / FALLBACK_PROJECTED if the solver failed, gave
        non-finite numbers or broke a QP row by more than ``settings.residual_tol``;
        ValueError for a malformed request (shapes, mu <= 0)."""
        builder = self._builder
        qp = self.last_qp = builder.build(request)
        if builder.prepared:  # shapes made ahead, for the solver to set up too
            for ahead in builder.prepared if hasattr(self._backend, "prepare") else ():
                self._backend.prepare(ahead)  # type: ignore[attr-defined]
            builder.prepared.clear()
        start = _clock()
        try:
            out = self._backend.solve(qp)
        except Exception as err:  # a solver that raises is a failed tick, not a crash
            out = SolverOutput(None, False, 0, f"{type(err).__name__}: {err}")
        solve_time = _clock() - start
        self.last_output = out
        x = out.x
        if out.converged and x is not None:
            current = builder.current
            forces = np.empty(current.forces_shape)  # type: ignore[union-attr]
            residual, active, slack = post_check(x, *current.check, forces)  # type: ignore[union-attr]
            if residual <= self._residual_tol:
                self._last_good = forces
                return ForceDistribution(forces, _SOLVED, solve_time, out.iterations, active, slack)
        return self._fallback(request, qp, solve_time, out.iterations)

    def _fallback(
        self, request: DistributionRequest, qp: ForceQP, solve_time: float, iterations: int
    ) -> ForceDistribution:
        last = self._last_good
        if (
            last is not None
            and last.shape == request.contact_points.shape
            and self._builder.violation(last) <= self._residual_tol
        ):
            status, forces = DistributionStatus.FALLBACK_LAST_GOOD, last.copy()
        else:
            status, forces = DistributionStatus.FALLBACK_PROJECTED, closed_form_forces(request)
            for block, at in zip(qp.blocks, qp.placements, strict=True):
                block.repair(forces, qp, at)
        return ForceDistribution(forces, status, solve_time, iterations)
