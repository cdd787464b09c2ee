"""Solver backends of the force QP behind one protocol, each through the solver's own
interface: DAQP's ``daqp.Model`` (the default), proxsuite's dense QP, any qpsolvers one."""

from __future__ import annotations

from typing import NamedTuple, Protocol

import daqp
import numpy as np
import qpsolvers
from proxsuite import proxqp

from wbc.distribution.blocks.base import INF, Shape
from wbc.distribution.problem import ForceQP
from wbc.distribution.settings import DAQP_DIRECT, PROXSUITE, QPSettings


class SolverOutput(NamedTuple):
    """A backend's answer: x (n,) or None, whether the solver's own status says solved,
    its iterations (0 where not reported) and its status, for logs."""

    x: np.ndarray | None
    converged: bool
    iterations: int
    status: str


class SolverBackend(Protocol):
    """Solves a :class:`ForceQP` (optional `prepare(qp)`: ready a shape made ahead)."""

    def solve(self, qp: ForceQP) -> SolverOutput: ...


def available_solvers() -> list[str]:
    """Valid values of :attr:`QPSettings.solver` on this machine."""
    return [DAQP_DIRECT, PROXSUITE, *qpsolvers.available_solvers]


class DaqpBackend:
    """DAQP (dual active set: exact, bounded work) through ``daqp.Model``, one per shape,
    set up on the shape's arrays and reading them in place (docs/qp.md, "Solvers")."""

    def __init__(self, settings: QPSettings) -> None:
        self.settings = {"primal_tol": 1e-10, "iter_limit": max(1000, settings.max_iter)}
        self._models: dict[Shape, tuple[ForceQP, daqp.Model]] = {}
        self._last: ForceQP | None = None
        self._model: daqp.Model | None = None

    def solve(self, qp: ForceQP) -> SolverOutput:
        model, iterations = self._model, 0
        if qp is self._last and model is not None:
            flag = model.update(A=qp.rows)  # P and q constant, the limits read in place
        else:  # cold, from `sense` (a new model's working set), as after a failure
            kept = self._models.get(qp.shape)
            if kept is not None and kept[0] is qp:
                model, flag = kept[1], kept[1].update(A=qp.rows, sense=qp.sense)
            else:
                model, flag = self._set_up(qp)
            self._last, self._model = qp, model
        if flag >= 0:
            x, _, exitflag, info = model.solve()
            iterations = info["iterations"]
            if exitflag == 1:
                return SolverOutput(x, True, iterations, "exitflag 1")
        self._model = None  # the next tick of this shape restarts cold
        arrays = (qp.P, qp.q, qp.rows, qp.limits_upper, qp.limits_lower, qp.sense.copy())
        x, _, exitflag, info = daqp.solve(*arrays, **self.settings)
        solved = exitflag == 1
        iterations += info["iterations"]
        return SolverOutput(x if solved else None, solved, iterations, f"exitflag {exitflag}")

    def prepare(self, qp: ForceQP) -> None:
        """Set the shape's model up ahead of its first tick (which restarts it cold)."""
        if qp.shape not in self._models:
            self._set_up(qp)

    def _set_up(self, qp: ForceQP) -> tuple[daqp.Model, int]:
        model = daqp.Model()
        model.settings = self.settings
        flag, _ = model.setup(qp.P, qp.q, qp.rows, qp.limits_upper, qp.limits_lower, qp.sense)
        if flag >= 0:
            self._models[qp.shape] = (qp, model)
        return model, flag


# proxsuite's proximal parameters at the start of every solve (docs/qp.md, "Solvers").
PROXSUITE_RHO = 1e-6
PROXSUITE_MU_IN = 1e-3
PROXSUITE_MU_EQ = 1e-3


def _infinite(limits: np.ndarray) -> np.ndarray:
    """Limits with the absent ones (beyond +-INF) as +-inf."""
    return np.where(limits >= INF, np.inf, np.where(limits <= -INF, -np.inf, limits))


class ProxsuiteBackend:
    """One proxsuite dense QP, reused with warm start: re-initialised only for a new shape
    or after a failure, else ``update()`` (docs/qp.md, "Solvers")."""

    def __init__(self, settings: QPSettings) -> None:
        self._settings = settings
        self._qp: proxqp.dense.QP | None = None
        self._shape: tuple[int, int, int] | None = None
        self._failed = False
        self.init_count = 0  # QP objects created and initialised (for logs and tests)

    def _new_qp(self, n: int, n_eq: int, n_in: int) -> proxqp.dense.QP:
        qp, s = proxqp.dense.QP(n, n_eq, n_in, True), self._settings
        st = qp.settings
        st.eps_abs, st.eps_rel, st.eps_primal_inf, st.eps_dual_inf = s.eps_abs, 0.0, 1e-12, 1e-12
        # max_iter bounds the outer loop only (docs/qp.md); an unconverged solve falls back.
        st.max_iter, st.max_iter_in, st.verbose = s.max_iter, s.max_iter_in, False
        st.default_rho, st.default_mu_in = PROXSUITE_RHO, PROXSUITE_MU_IN
        st.default_mu_eq = PROXSUITE_MU_EQ
        # Must be set before init(): changing it between init() and solve() segfaults.
        st.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        return qp

    def solve(self, qp: ForceQP) -> SolverOutput:
        n_eq = qp.n_eq
        A, b = (qp.rows[:n_eq], qp.upper[:n_eq]) if n_eq else (None, None)
        C, low, up = qp.rows[n_eq:], _infinite(qp.lower[n_eq:]), _infinite(qp.upper[n_eq:])
        arrays = (qp.P, qp.q, A, b, C, low, up, _infinite(qp.lb), _infinite(qp.ub))
        shape = (qp.q.shape[0], n_eq, C.shape[0])
        # A failed solve leaves a useless warm start: start the next tick afresh.
        if shape != self._shape or self._qp is None or self._failed:
            self._qp, self._shape = self._new_qp(*shape), shape
            self.init_count += 1
            self._qp.init(*arrays)
        else:
            # The warm start inherits the proximal parameters too: reset them each tick.
            self._qp.update(
                *arrays, rho=PROXSUITE_RHO, mu_eq=PROXSUITE_MU_EQ, mu_in=PROXSUITE_MU_IN
            )
        self._qp.solve()
        res = self._qp.results
        converged = res.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
        self._failed = not converged
        return SolverOutput(res.x.copy(), converged, int(res.info.iter), res.info.status.name)


#: Tolerances given to qpsolvers backends so that their answers pass the post-check.
_QPSOLVERS_OPTIONS: dict[str, dict[str, float | bool]] = {
    # proxsuite's functional solve() takes no infeasibility tolerances.
    "proxqp": {"eps_rel": 0.0},
    "daqp": {"primal_tol": 1e-10},
    "osqp": {"eps_rel": 0.0, "polish": True},
    "clarabel": {"tol_gap_rel": 1e-12, "tol_feas": 1e-12},
    "piqp": {"eps_rel": 0.0},
}


class QpsolversBackend:
    """Any solver installed for qpsolvers, through ``qpsolvers.solve_problem``."""

    def __init__(self, settings: QPSettings) -> None:
        self._name = settings.solver
        self._options: dict[str, float | bool] = dict(_QPSOLVERS_OPTIONS.get(self._name, {}))
        if self._name in ("proxqp", "osqp", "piqp"):
            self._options.update(eps_abs=settings.eps_abs, max_iter=settings.max_iter)
        self._last_x: np.ndarray | None = None

    def solve(self, qp: ForceQP) -> SolverOutput:
        last = self._last_x
        initvals = last if last is not None and last.shape == qp.q.shape else None
        try:
            sol = qpsolvers.solve_problem(
                qp.problem(), solver=self._name, initvals=initvals, **self._options
            )
        except Exception as err:  # a solver's own error is a failed tick, not a crash
            return SolverOutput(None, False, 0, f"{type(err).__name__}: {err}")
        x = sol.x if sol.found else None
        if x is not None:
            self._last_x = np.array(x)
        extras = sol.extras or {}
        count = getattr(extras.get("info"), "iter", None)
        count = np.asarray(extras.get("iterations", 0) if count is None else count).ravel()
        iterations = int(count[0]) if count.size else 0
        return SolverOutput(x, bool(sol.found), iterations, "found" if sol.found else "not found")


def make_backend(settings: QPSettings) -> SolverBackend:
    """The backend named by ``settings.solver`` (ValueError if it is not installed)."""
    if settings.solver == PROXSUITE:
        return ProxsuiteBackend(settings)
    if settings.solver == DAQP_DIRECT:
        return DaqpBackend(settings)
    if settings.solver in qpsolvers.available_solvers:
        return QpsolversBackend(settings)
    raise ValueError(f"solver must be one of {available_solvers()}, got {settings.solver!r}")
