"""Constrained-QP contact-force distribution: eq. (15) with the physics it ignores.

:class:`QPDistribution` builds the tick's QP (:mod:`wbc.distribution.qp_problem`),
solves it with one reused DAQP model (the default), one reused proxsuite dense object,
or any qpsolvers solver for cross-checks, checks the answer against the QP's own
constraints (one matvec), and never raises on a solver failure: it falls back to the last good
forces if they still meet this tick's constraints, else to the closed form repaired by
:func:`~wbc.distribution.constraints.project_onto_constraints`, and says so in
:attr:`ForceDistribution.status`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import daqp
import numpy as np
import qpsolvers
from proxsuite import proxqp

from wbc.distribution.closed_form import closed_form_forces
from wbc.distribution.constraints import constraint_violation, project_onto_constraints
from wbc.distribution.daqp_c import AVAILABLE as C_API_AVAILABLE
from wbc.distribution.daqp_c import (
    UPDATE_RINV,
    UPDATE_SENSE,
    UPDATE_TICK,
    DaqpWorkspace,
    ProblemArrays,
)
from wbc.distribution.qp_kernels import TICK_WRITTEN, daqp_limits
from wbc.distribution.qp_problem import (
    DAQP_DIRECT,
    MAX_SHAPES,
    PROXSUITE,
    ForceQP,
    ForceQPBuilder,
    QPSettings,
)
from wbc.distribution.qp_tick import CompiledTick
from wbc.distribution.types import DistributionRequest, DistributionStatus, ForceDistribution


class SolverOutput(NamedTuple):
    """What a solver backend returns for one ForceQP.

    Attributes:
        x: (n,) primal solution, or None if the solver gave none.
        converged: the solver's own status says solved.
        iterations: solver iterations (0 where the solver does not report them).
        status: the solver's status, for logs.
    """

    x: np.ndarray | None
    converged: bool
    iterations: int
    status: str


class SolverBackend(Protocol):
    """A way of solving a :class:`ForceQP`."""

    def solve(self, qp: ForceQP) -> SolverOutput: ...


def available_solvers() -> list[str]:
    """Valid values of :attr:`QPSettings.solver` on this machine."""
    return [PROXSUITE, DAQP_DIRECT, *qpsolvers.available_solvers]


#: proxsuite's proximal parameters at the start of every solve (defaults 1e-6, 1e-1).
#: Measured on the test sequences: mu_in 1e-1 took 9 iterations a tick, 1e-2 five, 1e-3
#: two to three with no max_iter failure; 1e-4 failed on a few ticks. rho 1e-5 gave rare
#: ticks of thousands of inner iterations.
PROXSUITE_RHO = 1e-6
PROXSUITE_MU_IN = 1e-3
PROXSUITE_MU_EQ = 1e-3


class ProxsuiteBackend:
    """One proxsuite dense QP object, reused from tick to tick with warm start.

    It is re-initialised (and its preconditioner recomputed) only when the problem's
    shape (variables, equalities, inequalities) changes, with the number of contact
    points, of hull edges or of slacks, or after a failed solve. Otherwise ``update()``
    refreshes the matrices without re-running the preconditioner and the previous
    result seeds the solve. The
    infeasibility tolerances are tightened: at proxsuite 0.8's defaults many of these
    always-feasible QPs were reported primal infeasible.
    """

    def __init__(self, settings: QPSettings) -> None:
        self._settings = settings
        self._qp: proxqp.dense.QP | None = None
        self._shape: tuple[int, int, int] | None = None
        self._lower = np.zeros(0)
        self._failed = False
        #: How many times a QP object was created and initialised (for logs and tests).
        self.init_count = 0

    def _new_qp(self, n: int, n_eq: int, n_in: int) -> proxqp.dense.QP:
        qp = proxqp.dense.QP(n, n_eq, n_in, True)
        st = qp.settings
        st.eps_abs = self._settings.eps_abs
        st.eps_rel = 0.0
        st.eps_primal_inf = 1e-12
        st.eps_dual_inf = 1e-12
        st.max_iter = self._settings.max_iter
        # max_iter bounds the outer loop only; without a bound on the inner one a single
        # tick once took 51761 iterations (1.3 s). A capped, unconverged solve falls back.
        st.max_iter_in = self._settings.max_iter_in
        st.default_rho = PROXSUITE_RHO
        st.default_mu_in = PROXSUITE_MU_IN
        st.default_mu_eq = PROXSUITE_MU_EQ
        st.verbose = False
        # Must be set before init(): changing it between init() and solve() segfaults.
        st.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        return qp

    def solve(self, qp: ForceQP) -> SolverOutput:
        n_in = qp.G.shape[0]
        A = qp.A
        b = None if A is None else qp.b
        shape = (qp.q.shape[0], 0 if A is None else A.shape[0], n_in)
        # A failed solve leaves a useless warm start: start the next tick afresh.
        if shape != self._shape or self._qp is None or self._failed:
            self._qp = self._new_qp(*shape)
            self._shape = shape
            self.init_count += 1
            self._lower = np.full(n_in, -np.inf)
            self._qp.init(qp.P, qp.q, A, b, qp.G, self._lower, qp.h, qp.lb, qp.ub)
        else:
            # Warm starting "with previous result" also inherits the previous proximal
            # parameters: after one hard tick mu_in stayed near 1 and every later tick hit
            # max_iter (150 of 400 ticks of one test sequence). Reset them each tick.
            self._qp.update(
                qp.P,
                qp.q,
                A,
                b,
                qp.G,
                self._lower,
                qp.h,
                qp.lb,
                qp.ub,
                rho=PROXSUITE_RHO,
                mu_eq=PROXSUITE_MU_EQ,
                mu_in=PROXSUITE_MU_IN,
            )
        self._qp.solve()
        res = self._qp.results
        converged = res.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
        self._failed = not converged
        return SolverOutput(res.x.copy(), converged, int(res.info.iter), res.info.status.name)


#: Bound once: a module attribute lookup less per tick.
_clock = time.perf_counter
_SOLVED = DistributionStatus.SOLVED

#: DAQP's infinity for absent bounds.
_DAQP_INF = 1e30


class _ModelWorkspace:
    """A DAQP workspace through DAQP's Python interface, ``daqp.Model`` (any daqp)."""

    def __init__(self, qp: ForceQP, rows: np.ndarray, limits: tuple, settings: dict) -> None:
        upper, lower, sense = limits
        self._model = daqp.Model()
        self.setup_flag, _ = self._model.setup(qp.P, qp.q, rows, upper, lower, sense)
        self._model.settings = settings
        self._fresh = True

    def solve(
        self, qp: ForceQP, rows: np.ndarray, limits: tuple, new_hessian: bool
    ) -> tuple[np.ndarray | None, int, int]:
        """Update with this tick's arrays (not right after setup) and solve: x, exitflag,
        iterations (x None and the update's flag if the update failed)."""
        model = self._model
        if not self._fresh:
            upper, lower, _ = limits
            if new_hessian:
                flag = model.update(H=qp.P, f=qp.q, A=rows, bupper=upper, blower=lower)
            else:
                flag = model.update(f=qp.q, A=rows, bupper=upper, blower=lower)
            if flag < 0:
                return None, flag, 0
        self._fresh = False
        x, _, exitflag, info = model.solve()
        return x, exitflag, int(info["iterations"])


class _CWorkspace:
    """The same workspace driven through DAQP's C API (:mod:`wbc.distribution.daqp_c`):
    the same C calls on the same arrays, without ``daqp.Model``'s Python around them."""

    def __init__(self, qp: ForceQP, rows: np.ndarray, limits: tuple, settings: dict) -> None:
        upper, lower, sense = limits
        self._arrays = (qp.P, qp.q, rows)
        self._work = DaqpWorkspace(
            ProblemArrays(qp.P, qp.q, rows, upper, lower),
            sense,
            settings["primal_tol"],
            settings["iter_limit"],
        )
        self.setup_flag = self._work.setup_flag
        self._fresh = True
        self._restart = 0  # UPDATE_SENSE for the first solve after `restart`

    def solve(
        self, qp: ForceQP, rows: np.ndarray, limits: tuple, new_hessian: bool
    ) -> tuple[np.ndarray | None, int, int]:
        """As :meth:`_ModelWorkspace.solve`."""
        work, mask = self._work, 0
        if not self._fresh:
            if not self._points_at(qp, rows):
                upper, lower, _ = limits
                work.point_to(ProblemArrays(qp.P, qp.q, rows, upper, lower))
                self._arrays = (qp.P, qp.q, rows)
            mask = UPDATE_TICK | self._restart | (UPDATE_RINV if new_hessian else 0)
        self._fresh, self._restart = False, 0
        exitflag, iterations, _ = work.solve(mask)
        return (work.x.copy() if exitflag >= 0 else None), exitflag, iterations

    def restart(self) -> None:
        """Start the next solve cold, as a new workspace's first (its working set
        forgotten), with the arrays updated: taken up again after other shapes."""
        self._work.restart()
        self._fresh, self._restart = False, UPDATE_SENSE

    def tick_workspace(self, qp: ForceQP, rows: np.ndarray) -> DaqpWorkspace | None:
        """The C workspace, if the next update may be the usual one (solved before, on
        these arrays); else None."""
        return None if self._fresh or not self._points_at(qp, rows) else self._work

    def _points_at(self, qp: ForceQP, rows: np.ndarray) -> bool:
        """Whether the workspace's problem is set on qp's P, q and these rows."""
        P, q, known_rows = self._arrays
        return qp.P is P and qp.q is q and rows is known_rows


@dataclass
class _ShapeWorkspace:
    """A DaqpBackend's arrays and workspace of one QP shape (None: not set up yet)."""

    upper: np.ndarray
    lower: np.ndarray
    sense: np.ndarray
    model: _CWorkspace | _ModelWorkspace | None = None
    hessian: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


class DaqpBackend:
    """DAQP on one reused workspace, warm-started from the last working set.

    DAQP is a dual active-set solver: its answers are exact to round-off, and on these
    small dense problems it was several times faster than proxsuite here (see
    benchmarks/distribution.py). ``daqp.solve`` allocates, sets up and frees a workspace
    on every call; the workspace here is kept with its working set from tick to tick,
    so a tick is one update and one solve. The Hessian is diagonal and constant
    (see :class:`~wbc.distribution.qp_problem.ForceQP`), so it is given at setup only
    (again only if a QP brings a different one): DAQP then skips the factorisation and
    scales the constraint rows by its diagonal, O(rows x n), instead of forming
    G R^-1. Without torque slacks, where the lower torque rows of G are the upper ones
    negated (-e - tau_bias <= T f <= e - tau_bias), DAQP gets each pair as one
    two-sided row; its rows are then a prefix of the QP's own [A; G] array (no copy).
    Each shape (points, feet, slacks; the CoP rows are padded to the most the points can
    give, `qp_problem.cop_capacity`) has a workspace of its own, set up when the shape is
    first met and kept while it is among the MAX_SHAPES used last: a support change back
    to a known shape restarts that workspace cold (:meth:`DaqpWorkspace.restart`, the
    same answers as a new one's) instead of setting one up, 70-150 us of Python and C at
    each step's release and touchdown (session 11); so does a change of the CoP rows in
    use (the hull of two feet gaining or losing an edge).
    Bounds are passed only when the QP has finite ones. What follows from the QP's
    layout (DAQP's rows, the arguments of its limits) is derived again only for a
    ForceQP object other than the last one: the builder returns the same object, its
    arrays rewritten, while the shape stays.

    The workspace is driven through DAQP's C API where :data:`daqp_c.AVAILABLE` (the
    mirrored daqp release), else through ``daqp.Model``: the same C calls either way,
    the same answers bit for bit, the first without about 10 us of Python a tick (the
    closed loop of a push run, session 6: update 12 and solve 6.5 us through daqp.Model,
    about 8 of C in both).

    A tick the workspace does not solve is solved again by ``daqp.solve`` from scratch:
    on a degenerate QP (all points loaded alike, many multipliers equal) the model ended
    in exitflag 4 after 85 iterations, warm or cold, where ``daqp.solve`` took 49.

    Args:
        settings: the QP settings (max_iter).
        c_api: drive DAQP through its C API; default: where available.
    """

    def __init__(self, settings: QPSettings, c_api: bool | None = None) -> None:
        self._settings = {"primal_tol": 1e-10, "iter_limit": max(1000, settings.max_iter)}
        if c_api and not C_API_AVAILABLE:
            raise ValueError("DaqpBackend: DAQP's C API is not usable with this daqp")
        self.c_api = C_API_AVAILABLE if c_api is None else c_api
        self._workspace_type = _CWorkspace if self.c_api else _ModelWorkspace
        self._model: _CWorkspace | _ModelWorkspace | None = None
        self._shape: tuple[int, int, int, int, int] | None = None
        #: Each shape's limits and workspace, kept while among the MAX_SHAPES used last.
        self._shapes: dict[tuple[int, int, int, int, int], _ShapeWorkspace] = {}
        self._hessian = np.zeros((0, 0))
        self._upper = np.zeros(0)
        self._lower = np.zeros(0)
        self._sense = np.zeros(0, dtype=np.intc)
        self._qp: ForceQP | None = None  # the QP that _rows and _limits were derived for
        self._n_cop = 0  # its CoP rows in use
        self._rows = np.zeros((0, 0))
        self._limits: tuple = ()

    def _switch(self, shape: tuple[int, int, int, int, int]) -> None:
        """Make `shape` the current one: its limits and workspace as its last tick left
        them (the workspace restarted), or new ones."""
        if self._shape is not None:
            kept = self._shapes.get(self._shape)
            if kept is not None:
                kept.model, kept.hessian = self._model, self._hessian
        state = self._shapes.pop(shape, None)  # re-inserted last: the most recent
        if state is None:
            if len(self._shapes) >= MAX_SHAPES:
                del self._shapes[next(iter(self._shapes))]
            _, n_eq, m_rows, nb, _ = shape
            total = nb + n_eq + m_rows
            sense = np.zeros(total, dtype=np.intc)
            sense[nb : nb + n_eq] = 5  # equality rows
            state = _ShapeWorkspace(np.empty(total), np.empty(total), sense)
        self._shapes[shape] = state
        self._upper, self._lower, self._sense = state.upper, state.lower, state.sense
        self._model, self._hessian = state.model, state.hessian
        self._shape = shape
        self._restart()

    def take_shapes(self, other: DaqpBackend) -> None:
        """Take `other`'s shape workspaces that this backend has none of (a backend of
        the same settings and interface, e.g. a warm-up twin's); `other` keeps none.
        Each is restarted when first used here, so its answers are a new one's."""
        if (other._settings, other.c_api) != (self._settings, self.c_api):
            raise ValueError("take_shapes: the backends' settings differ")
        if other._shape is not None and other._shape in other._shapes:
            state = other._shapes[other._shape]  # what only other's attributes hold
            state.model, state.hessian = other._model, other._hessian
        for shape, state in other._shapes.items():
            if shape not in self._shapes and len(self._shapes) < MAX_SHAPES:
                self._shapes[shape] = state
        other._shapes, other._shape, other._model, other._qp = {}, None, None, None

    def _restart(self) -> None:
        """Start the next solve cold, as a new workspace's first: the C workspace
        restarted, a ``daqp.Model`` (whose working set cannot be reset) set up anew."""
        if isinstance(self._model, _CWorkspace):
            self._model.restart()
        else:
            self._model = None

    def _derive(self, qp: ForceQP) -> None:
        """DAQP's rows of qp and the arguments of daqp_limits; the shape's workspace,
        restarted if the shape or the CoP rows in use changed (the same QP as before
        the padding of the CoP rows, which set a workspace up anew on both)."""
        lay = qp.layout
        n = qp.q.shape[0]
        n_eq = lay.n_equalities
        nb = n if lay.has_bounds else 0
        paired = 0
        if lay.torque_slack.start == lay.torque_slack.stop:
            paired = (lay.torque_rows.stop - lay.torque_rows.start) // 2
        rows = qp.stacked[: qp.stacked.shape[0] - paired]
        shape = (n, n_eq, rows.shape[0] - n_eq, nb, paired)
        n_cop = qp.cop.coefficients.shape[0]
        if shape != self._shape:
            self._switch(shape)
        elif n_cop != self._n_cop:
            self._restart()
        self._n_cop = n_cop
        self._qp, self._rows = qp, rows
        self._limits = (qp.h, qp.b, qp.lb, qp.ub, nb, paired, _DAQP_INF, self._upper, self._lower)

    def solve(self, qp: ForceQP) -> SolverOutput:
        if qp is not self._qp:
            self._derive(qp)
        rows, limits = self._rows, (self._upper, self._lower, self._sense)
        daqp_limits(*self._limits)
        model = self._model
        new_hessian = False
        if model is None:
            model = self._workspace_type(qp, rows, limits, self._settings)
            flag = model.setup_flag
            self._hessian = qp.P
        else:
            flag = 0
            if not (qp.P is self._hessian or np.array_equal(qp.P, self._hessian)):
                new_hessian = True
                self._hessian = qp.P
        iterations = 0
        if flag >= 0:
            x, exitflag, iterations = model.solve(qp, rows, limits, new_hessian)
            if exitflag == 1:
                self._model = model
                return SolverOutput(x, True, iterations, "exitflag 1")
        return self.solve_from_scratch(qp, iterations)

    def solve_from_scratch(self, qp: ForceQP, iterations: int) -> SolverOutput:
        """A tick the workspace did not solve (or P not positive definite), its limits
        written: once more by ``daqp.solve``, and a fresh workspace next tick."""
        self._model = None
        x, _, exitflag, info = daqp.solve(
            qp.P, qp.q, self._rows, self._upper, self._lower, self._sense, **self._settings
        )
        converged = exitflag == 1
        iterations += int(info["iterations"])
        return SolverOutput(x if converged else None, converged, iterations, f"exitflag {exitflag}")

    def tick_arguments(self, qp: ForceQP) -> tuple[tuple, DaqpWorkspace] | None:
        """What `wbc.distribution.qp_tick.solve_tick` needs of this backend to solve the
        next tick of `qp` as :meth:`solve` would (daqp_limits' arguments, the C
        workspace), if `qp` was the last one solved, on the C API, with this Hessian;
        else None."""
        model = self._model
        if not isinstance(model, _CWorkspace) or qp is not self._qp or qp.P is not self._hessian:
            return None
        workspace = model.tick_workspace(qp, self._rows)
        return None if workspace is None else (self._limits, workspace)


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
            self._options["eps_abs"] = settings.eps_abs
            self._options["max_iter"] = settings.max_iter
        self._last_x: np.ndarray | None = None

    def solve(self, qp: ForceQP) -> SolverOutput:
        initvals = self._last_x
        if initvals is not None and initvals.shape != qp.q.shape:
            initvals = None
        try:
            sol = qpsolvers.solve_problem(
                qp.problem(), solver=self._name, initvals=initvals, **self._options
            )
        except Exception as err:  # a solver's own error is a failed tick, not a crash
            return SolverOutput(None, False, 0, f"{type(err).__name__}: {err}")
        x = sol.x if sol.found else None
        if x is not None:
            self._last_x = np.array(x)
        iterations = _iterations(sol.extras or {})
        return SolverOutput(x, bool(sol.found), iterations, "found" if sol.found else "not found")


def _iterations(extras: dict) -> int:
    """Iteration count from a qpsolvers Solution's extras, 0 if the solver has none."""
    info = extras.get("info")
    count = getattr(info, "iter", None)
    if count is None:
        count = extras.get("iterations", 0)
    count = np.asarray(count).ravel()
    return int(count[0]) if count.size else 0


def make_backend(settings: QPSettings) -> SolverBackend:
    """The backend named by ``settings.solver``.

    Raises:
        ValueError: naming the valid choices, if the solver is not installed.
    """
    if settings.solver == PROXSUITE:
        return ProxsuiteBackend(settings)
    if settings.solver == DAQP_DIRECT:
        return DaqpBackend(settings)
    if settings.solver in qpsolvers.available_solvers:
        return QpsolversBackend(settings)
    raise ValueError(f"solver must be one of {available_solvers()}, got {settings.solver!r}")


class QPDistribution:
    """Contact-force distribution by a constrained QP, one :meth:`solve` per tick.

    Args:
        settings: QP configuration; the default is DAQP in tracking (COST) mode.
        backend: a custom solver backend (tests use one that fails on purpose);
            default: the one named by ``settings.solver``.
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
        self._last_output: SolverOutput | None = None
        # After a compiled tick: its solution array and iterations, the output built
        # only when asked for (`last_solver_output`).
        self._compiled_output: tuple[np.ndarray, int] | None = None
        self._compiled_tick: CompiledTick | None = None

    @property
    def last_solver_output(self) -> SolverOutput | None:
        """What the solver returned for the last QP (`last_qp`), x a copy; None before the
        first. After a compiled tick it is built here, from the workspace's solution,
        which no other tick has overwritten yet (each sets this anew)."""
        compiled = self._compiled_output
        if compiled is not None:
            x, iterations = compiled
            self._last_output = SolverOutput(x.copy(), True, iterations, "exitflag 1")
            self._compiled_output = None
        return self._last_output

    def reset(self) -> None:
        """Forget the last good solution (e.g. after a change of support)."""
        self._last_good = None

    def solve(self, request: DistributionRequest) -> ForceDistribution:
        """Contact forces f_S (k, 3) [N] realising the request's GAF and CoP, eq. (15).

        The usual tick (the last one's shape, solved by DAQP's C API) is one compiled
        call (:mod:`wbc.distribution.qp_tick`); any other takes the general path, the
        same arithmetic in steps: build, solve, post-check.

        Returns:
            SOLVED with the QP's forces, or FALLBACK_LAST_GOOD / FALLBACK_PROJECTED if
            the solver failed, gave non-finite numbers, or broke a QP constraint by more
            than ``settings.residual_tol``.
        """
        tick = self._compiled_tick
        refused = False
        if tick is not None and request.torque_map is not None and request.mu == tick.mu:
            if request.contact_points.shape[0] == tick.n_points:
                done = self._solve_compiled(tick, request)
                if done is not None:
                    return done
            else:  # a foot released or landed: write_tick's first check, without its call
                self._compiled_tick = None
            # write_tick refused the request on the builder's own arguments (a new
            # shape): the builder's would refuse it again.
            refused = True
        qp = self._builder.build(request, anew=refused)
        start = _clock()
        try:
            out = self._backend.solve(qp)
        except Exception as err:  # a solver that raises is a failed tick, not a crash
            out = SolverOutput(None, False, 0, f"{type(err).__name__}: {err}")
        solve_time = _clock() - start
        done = self._conclude(request, qp, out, solve_time)
        self._compiled_tick = self._arm(qp) if done.status is _SOLVED else None
        return done

    def take_shapes(self, other: QPDistribution) -> bool:
        """Take the QP shapes `other` has met and this one has not: the builder's arrays
        and DAQP's workspaces, so that this one's first tick of such a shape (a support
        change) neither allocates nor sets up (`tasks/warm_up.py` hands a twin's over).
        Its answers are the same bits: the arrays hold only the shape's constants between
        builds, and a workspace taken up restarts cold. `other` keeps none of them and
        needs the same settings; False (nothing taken) for a backend other than DAQP's.
        """
        if other.settings != self.settings:
            raise ValueError("take_shapes: the distributions' settings differ")
        mine, theirs = self._backend, other._backend
        if not (isinstance(mine, DaqpBackend) and isinstance(theirs, DaqpBackend)):
            return False
        self._builder.take_shapes(other._builder)
        mine.take_shapes(theirs)
        other._compiled_tick = None
        return True

    def _solve_compiled(
        self, tick: CompiledTick, request: DistributionRequest
    ) -> ForceDistribution | None:
        """The tick through `solve_tick`; None (disarmed) if it must be built anew."""
        written, exitflag, iterations, solve_ns, residual, active, forces, slack = tick.solve(
            request
        )
        if written != TICK_WRITTEN:  # a new shape: the general path builds it
            self._compiled_tick = None
            return None
        qp, solve_time = tick.qp, solve_ns * 1e-9
        if exitflag != 1:
            self._compiled_tick = None
            start = _clock()
            out = self._backend.solve_from_scratch(qp, iterations)  # type: ignore[attr-defined]
            return self._conclude(request, qp, out, solve_time + _clock() - start)
        self.last_qp = qp
        self._compiled_output = (tick.x, iterations)
        if residual <= self._residual_tol:
            self._last_good = forces
            return ForceDistribution(forces, _SOLVED, solve_time, iterations, active, slack)
        self._compiled_tick = None
        return self._fallback(request, solve_time, iterations)

    def _conclude(
        self, request: DistributionRequest, qp: ForceQP, out: SolverOutput, solve_time: float
    ) -> ForceDistribution:
        """The post-check of the solver's answer, or the fallbacks."""
        self.last_qp = qp
        self._last_output, self._compiled_output = out, None
        x = out.x
        if out.converged and x is not None and x.shape == qp.q.shape:
            residual, active, forces = qp.post_check(x)  # residual infinite for a non-finite x
            if residual <= self._residual_tol:
                self._last_good = forces
                return ForceDistribution(
                    forces, _SOLVED, solve_time, out.iterations, active, qp.max_slack(x)
                )
        return self._fallback(request, solve_time, out.iterations)

    def _arm(self, qp: ForceQP) -> CompiledTick | None:
        """The compiled tick for the next request of qp's shape, if builder and backend
        can take it (a DaqpBackend on the C API that just solved qp)."""
        backend = self._backend
        if not isinstance(backend, DaqpBackend):
            return None
        built, solved = self._builder.tick_arguments(qp), backend.tick_arguments(qp)
        if built is None or solved is None:
            return None
        return CompiledTick(qp, *built, *solved)

    def _fallback(
        self, request: DistributionRequest, solve_time: float, iterations: int
    ) -> ForceDistribution:
        constraints = self.settings.constraints
        tol = self.settings.residual_tol
        last = self._last_good
        if (
            last is not None
            and last.shape == request.contact_points.shape
            and constraint_violation(request, last, constraints).is_satisfied(tol)
        ):
            return ForceDistribution(
                forces=last.copy(),
                status=DistributionStatus.FALLBACK_LAST_GOOD,
                solve_time_s=solve_time,
                iterations=iterations,
            )
        forces = project_onto_constraints(request, closed_form_forces(request), constraints)
        return ForceDistribution(
            forces=forces,
            status=DistributionStatus.FALLBACK_PROJECTED,
            solve_time_s=solve_time,
            iterations=iterations,
        )
