"""The contact-force distribution as a quadratic program, built apart from any solver.

Decision variables x = [f_S (3 k) | t (COST mode) | s_min (k, optional) | s_tau (n_a,
optional)]: the 3-D force at each contact point (reaction convention, point-major like
``forces.ravel()``), the tracked wrench, then the slacks that relax the minimum normal
force and the torque limits where hard constraints conflict. The problem reads, as in
qpsolvers,

    minimise 1/2 x^T P x + q^T x  s.t.  G x <= h,  A x = b,  lb <= x <= ub.

Cost (:attr:`TrackingMode.COST`), with F = f-bar_P and (x_P, y_P) = r-bar_P:

    ||sum_j f_Sj - F||^2_W                                   GAF tracking, eq. (11)
    + w_m sum_{c in x, y} (sum_j (c_Sj - c_P) f_zSj)^2      CoP tracking, eq. (12) times
                                                             f_zP: a moment [N m]
    + eps ||f_S||^2                                          eq. (14)'s minimum norm
    + sum rho s + w_s s^2                                    exact penalty on the slacks

written on the tracked wrench t = (sum_j f_Sj, sum_j (c_Sj - c_P) f_zSj) (its weighted
components), which equality rows of A tie to the forces: ||t_F - F||^2_W + w_m ||t_M||^2.
The minimiser is the same, and P is diagonal and constant: the contact positions and the
desired CoP, which change every tick, sit in A and G only, so a solver reusing its
factorisation of P need not redo it.

In :attr:`TrackingMode.MIN_NORM` the two tracking terms become the equalities of
eqs. (11)-(13) and the force cost is ||f_S||^2 alone: the QP is then the paper's
minimum-norm distribution, eq. (15), plus inequality constraints, and returns exactly the
closed form whenever that already satisfies them.

Hard constraints (see :mod:`wbc.distribution.constraints`): f_zj >= f_min - s_min,j with
0 <= s_min,j <= f_min; the inner friction pyramid (which implies f_zj >= 0); the CoP of
the total force and of every foot inside its shrunk polygon; |tau_bias + T f| <= e + s_tau.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from qpsolvers import Problem

from wbc.distribution.constraints import (
    ContactConstraints,
    CopRows,
    SupportEdges,
    cop_rows,
    friction_faces,
)
from wbc.distribution.qp_kernels import (
    TICK_WRITTEN,
    check_solution,
    fill_tick,
    largest_slack,
    slack_flags,
    write_tick,
)
from wbc.distribution.types import DistributionRequest

#: Solvers reached without qpsolvers: one proxsuite dense object reused across ticks...
PROXSUITE = "proxsuite"
#: ... and DAQP without qpsolvers: one daqp.Model reused, warm-started from its last
#: working set.
DAQP_DIRECT = "daqp_direct"


ACTIVE_TOL = 1e-6
"""An inequality or bound within this of its limit counts as active [N, N m]."""


class TrackingMode(enum.Enum):
    """How the desired GAF and CoP enter the QP."""

    #: Weighted least squares in the cost: always feasible (the default, for control).
    COST = "cost"
    #: Equality constraints, cost ||f||^2 only: the paper's eq. (15) criterion. The
    #: equalities are infeasible when the wrench cannot be produced within the hard
    #: constraints; the distribution then reports a fallback.
    MIN_NORM = "min_norm"


@dataclass(frozen=True)
class QPWeights:
    """Cost weights; only their ratios matter for the minimiser.

    The default w_m = 1 [1/(N m)^2] with w_F = 1 [1/N^2] weighs a 1 N m moment error
    like a 1 N force error: about CoM height h ~ 1 m a horizontal force error dF turns
    the centroidal moment by h dF, a CoP error d under load f_zP by f_zP d, so
    w_m = w_F / h^2 weighs both by their effect on the angular momentum.

    Attributes:
        force: (3,) weights w_F of the GAF error components [1/N^2].
        moment: weight w_m of the moment about the desired CoP [1/(N m)^2].
        regularisation: eps on ||f_S||^2 [1/N^2] in COST mode: makes the cost strictly
            convex (unique solution) and picks the minimum-norm forces among equally good
            ones. Its bias on the tracking is about eps / (w_F k) relative: 1e-5 for 8
            points. In MIN_NORM mode ||f_S||^2 is the whole force cost, with weight 1.
        fmin_slack: linear penalty on relaxing f_min [1/N].
        torque_slack: linear penalty on exceeding an effort limit [1/(N m)]; above
            fmin_slack so that f_min gives way first. A linear penalty is exact: the
            slack stays 0 while the constraint's multiplier is below it, and in COST
            mode that multiplier is about 2 w_F times the tracking error it would buy
            back (per N of f_z; per lever arm for torques): the defaults hold the limits
            until the GAF error would exceed ~500 N, i.e. whenever they do not conflict.
        slack_quadratic: quadratic penalty on every slack [1/N^2, 1/(N m)^2], keeping
            the Hessian positive definite for active-set solvers.
    """

    force: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moment: float = 1.0
    regularisation: float = 1e-4
    fmin_slack: float = 1e3
    torque_slack: float = 1e4
    slack_quadratic: float = 1.0

    def __post_init__(self) -> None:
        if len(self.force) != 3 or not all(w >= 0.0 and math.isfinite(w) for w in self.force):
            raise ValueError(f"force weights must be 3 finite values >= 0, got {self.force}")
        for name in ("moment", "fmin_slack", "torque_slack"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"weight {name} must be finite and >= 0, got {value}")
        for name in ("regularisation", "slack_quadratic"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"weight {name} must be finite and > 0, got {value}")


@dataclass(frozen=True)
class QPSettings:
    """Everything that configures the QP distribution.

    Attributes:
        solver: "proxsuite" (dense, one object reused with warm start), "daqp_direct"
            (DAQP without the qpsolvers layer) or the name of any solver installed for
            qpsolvers ("daqp", "quadprog", "proxqp", ...), e.g. for cross-checks.
        mode: how the wrench is tracked.
        constraints: f_min, friction pyramid faces, CoP margins.
        weights: cost weights.
        eps_abs: absolute tolerance given to iterative solvers (primal and dual
            residuals, N and N m). 1e-8 measured best for proxsuite here: 1e-9 is close
            to round-off on gradients of ~1e3 and ended in max_iter on some sequences.
        max_iter: iteration limit of iterative solvers.
        max_iter_in: proxsuite's inner-loop limit per outer iteration.
        residual_tol: a solution whose QP constraints are broken by more than this
            (N, N m) is rejected by the post-check.
    """

    solver: str = DAQP_DIRECT
    mode: TrackingMode = TrackingMode.COST
    constraints: ContactConstraints = field(default_factory=ContactConstraints)
    weights: QPWeights = field(default_factory=QPWeights)
    eps_abs: float = 1e-8
    max_iter: int = 100
    max_iter_in: int = 50
    residual_tol: float = 1e-6

    def __post_init__(self) -> None:
        if not isinstance(self.mode, TrackingMode):
            valid = [m.value for m in TrackingMode]
            raise ValueError(f"mode must be one of {valid}, got {self.mode!r}")
        if not (self.eps_abs > 0.0 and self.residual_tol > 0.0):
            raise ValueError("eps_abs and residual_tol must be > 0")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ValueError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")


class SlackNeed(NamedTuple):
    """Which slacks the tick needs for the QP to be feasible by construction."""

    fmin: bool
    torque: bool


def slack_needed(request: DistributionRequest, constraints: ContactConstraints) -> SlackNeed:
    """Decide the slacks from a point known to meet every other hard constraint.

    The uniform distribution f_zj = f_min, f_t = 0 meets f_min, the pyramid and the CoP
    rows (margins are capped so that point centroids stay inside). If its torques are
    within the limits, no slack is needed; else, if f = 0 is within them, relaxing f_min
    suffices; else the torque limits get slacks too. The slacks carry an exact (linear)
    penalty, so they stay zero whenever the unrelaxed problem is feasible anyway.
    """
    tm = request.torque_map
    if tm is None:
        return SlackNeed(False, False)
    fmin, torque = slack_flags(tm.force_to_torque, tm.tau_bias, tm.effort_limit, constraints.f_min)
    return SlackNeed(fmin, torque)


class QPLayout(NamedTuple):
    """Where each block sits in x, in the rows of A and of G; has_bounds: any finite lb/ub.

    Attributes:
        n_points: k.
        forces: the 3 k forces, point-major.
        tracking: COST mode's tracked wrench: the force sum's weighted components, then
            the moment (x, y) about the desired CoP if weighted; empty in MIN_NORM.
        fmin_slack, torque_slack: the slacks, possibly empty.
        friction_rows, cop_rows, fmin_rows, torque_rows: rows of G (torque rows: T f
            for every joint, then -T f).
        n_equalities: rows of A (0: A is None).
        has_bounds: some bound in lb, ub is finite.
    """

    n_points: int
    forces: slice
    tracking: slice
    fmin_slack: slice
    torque_slack: slice
    friction_rows: slice
    cop_rows: slice
    fmin_rows: slice
    torque_rows: slice
    n_equalities: int
    has_bounds: bool

    @property
    def n_variables(self) -> int:
        return self.torque_slack.stop


class ForceQP(NamedTuple):
    """One tick's QP, min 1/2 x^T P x + q^T x s.t. G x <= h, A x = b, lb <= x <= ub.

    P is diagonal and the same every tick (of one shape): the tracking terms act on the
    variables of ``layout.tracking``, tied to the forces by equality rows of A.

    Attributes:
        P: (n, n). q: (n,). h: (m,). b: (n_eq,). lb, ub: (n,), +-inf where absent.
        stacked: (n_eq + m, n) [A; G] in one array; A and G are views of it.
        layout: blocks of x and of the rows of A and G.
        cop: the CoP rows and the hull edges they came from.
    """

    P: np.ndarray
    q: np.ndarray
    stacked: np.ndarray
    h: np.ndarray
    b: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    layout: QPLayout
    cop: CopRows

    @property
    def A(self) -> np.ndarray | None:  # noqa: N802 (the QP's usual name)
        """(n_eq, n) equality rows, or None without equalities."""
        n_eq = self.layout.n_equalities
        return self.stacked[:n_eq] if n_eq else None

    @property
    def G(self) -> np.ndarray:  # noqa: N802
        """(m, n) inequality rows."""
        return self.stacked[self.layout.n_equalities :]

    def forces(self, x: np.ndarray) -> np.ndarray:
        """(k, 3) contact forces [N] of a primal vector x (a copy)."""
        return x[self.layout.forces].reshape(-1, 3).copy()

    def max_slack(self, x: np.ndarray) -> float:
        """Largest slack in x [N or N m], 0 when the tick has none."""
        return largest_slack(x, self.layout.fmin_slack.start, self.layout.torque_slack.stop)

    def primal_residual(self, x: np.ndarray) -> float:
        """Worst violation of any constraint of this QP by x (like qpsolvers' Solution)."""
        return self.check(x)[0]

    def check(self, x: np.ndarray, active_tol: float = ACTIVE_TOL) -> tuple[float, int]:
        """Worst constraint violation by x and number of active inequalities at x.

        Active: inequality rows and finite bounds within ``active_tol`` of their limit.
        """
        worst, active, _ = self.post_check(x, active_tol)
        return worst, active

    def post_check(
        self, x: np.ndarray, active_tol: float = ACTIVE_TOL
    ) -> tuple[float, int, np.ndarray]:
        """:meth:`check` and :meth:`forces` of x in one compiled call.

        Returns:
            worst constraint violation, active inequalities, (k, 3) forces [N] (a copy).
        """
        lay = self.layout
        return check_solution(
            self.stacked,
            lay.n_equalities,
            self.h,
            self.b,
            self.lb,
            self.ub,
            lay.has_bounds,
            x,
            active_tol,
            lay.n_points,
        )

    def objective(self, x: np.ndarray) -> float:
        """1/2 x^T P x + q^T x."""
        return float(0.5 * x @ self.P @ x + self.q @ x)

    def active_constraints(self, x: np.ndarray, tol: float = ACTIVE_TOL) -> int:
        """Inequality rows and finite bounds within tol of being active at x."""
        return self.check(x, tol)[1]

    def problem(self) -> Problem:
        """The same QP as a qpsolvers Problem (arrays copied)."""
        A = self.A
        return Problem(
            self.P.copy(),
            self.q.copy(),
            self.G.copy(),
            self.h.copy(),
            None if A is None else A.copy(),
            None if A is None else self.b.copy(),
            self.lb.copy(),
            self.ub.copy(),
        )


def request_terms(request: DistributionRequest) -> tuple[np.ndarray, ...]:
    """The request's arrays as `write_tick` takes them first: points, their feet, the
    desired CoP and GAF, the torque map's -J_S^T, bias and effort limits (a torque map
    is required)."""
    tm = request.torque_map
    assert tm is not None
    return (
        request.contact_points,
        request.foot_of_point,
        request.cop_des,
        request.gaf_des,
        tm.force_to_torque,
        tm.tau_bias,
        tm.effort_limit,
    )


MAX_SHAPES = 16
"""Shapes whose arrays a builder keeps; a controller meets a few (both feet, each foot
alone, with or without slacks)."""


def cop_capacity(foot_of_point: np.ndarray) -> int:
    """The most CoP rows k points can give, the QP's CoP rows of any hull of them: k on
    one foot (its hull has at most k edges), 2 k on more (the support's hull at most k,
    the soles' hulls at most their points).

    The QP has this many, those beyond the tick's hulls reading 0 <= 1 (rows that cannot
    bind; DAQP leaves zero rows out of its working set), so that the hulls of two feet
    gaining or losing an edge (12 to 16 rows on two soles of 4 corners) keep the QP's
    shape, its arrays and DAQP's workspace.
    """
    k = foot_of_point.shape[0]
    return 2 * k if k and bool((foot_of_point != foot_of_point[0]).any()) else k


@dataclass
class ShapeArrays:
    """A builder's arrays of one QP shape, and the mu written into its pyramid rows.

    Everything in them but the request's terms (which every build writes: `fill_tick`)
    and mu is constant for the shape, so arrays taken up again after other shapes hold
    what new ones would after the same build, bit for bit.

    Attributes:
        qp: the arrays and layout, as the ForceQP of the build that made them (each
            build returns them with its own CoP rows).
        moment_row: the first CoP-moment row of `qp.stacked`, -1 without one.
        mu_index: the pyramid rows' f_z entries in the flattened `qp.stacked`.
        mu: the mu written there, None: not yet.
        n_cop: the CoP rows in use, those of the last build's hulls; the rest of
            `qp.layout.cop_rows` reads 0 <= 1.
    """

    qp: ForceQP
    moment_row: int
    mu_index: np.ndarray
    mu: float | None = None
    n_cop: int = 0


class ForceQPBuilder:
    """Builds :class:`ForceQP` in preallocated arrays, reused from tick to tick.

    The arrays of the returned ForceQP (its CoP rows too) belong to the builder and are
    overwritten by the next :meth:`build` of its shape; use :func:`build_force_qp` for
    independent copies. Everything but the request's terms is written once per problem
    shape (P, the pyramid, the equality rows' constant entries, the slack columns) or
    when mu changes, and the arrays of the MAX_SHAPES shapes used last are kept
    (:class:`ShapeArrays`): a support change back to a shape met before, the usual one
    (each step's release and touchdown, the hull of two feet gaining or losing an
    edge), allocates nothing.

    A tick that keeps the shape (points, feet, hull edges, slacks, mu and the torque
    map's size: the usual tick) is one compiled call,
    :func:`~wbc.distribution.qp_kernels.write_tick`, which checks that and writes the
    request's terms, and returns the same ForceQP object as the tick before. Any other
    tick takes the general path (:meth:`_build`: validation, CoP rows, slack decision,
    the shape's arrays, then the same compiled fill), which also rearms the compiled
    one.
    """

    def __init__(self, settings: QPSettings) -> None:
        self.settings = settings
        #: The arrays of each shape met, by (points, CoP rows, joints, slacks).
        self._shapes: dict[tuple, ShapeArrays] = {}
        self._edges: SupportEdges | None = None
        self._cost_mode = settings.mode is TrackingMode.COST
        w = settings.weights
        if self._cost_mode:
            # Only weighted terms are tracked: an unweighted one would be a free variable.
            self._gaf_component = np.flatnonzero(np.asarray(w.force) > 0.0)
            self._gaf_scale = -2.0 * np.asarray(w.force)[self._gaf_component]
            self._moment = w.moment > 0.0
        else:
            self._gaf_component = np.arange(3)
            self._gaf_scale = np.ones(3)
            self._moment = True
        # The pyramid rows' f_z coefficient over mu: the apothem of friction_faces, in the
        # cone of friction_share x mu.
        c = settings.constraints
        self._mu_coefficient = -math.cos(math.pi / c.n_faces) * c.friction_share
        self._mu: float | None = None  # mu in the last QP's pyramid rows, None: not yet
        self._no_torque = np.zeros((0, 0)), np.zeros(0)
        #: write_tick's arguments after the request's, while its arrays are the last
        #: QP's; None: take the general path.
        self._tick: tuple | None = None
        self._qp: ForceQP | None = None

    def build(self, request: DistributionRequest, anew: bool = False) -> ForceQP:
        """The QP of one tick; see the module docstring for its terms.

        Args:
            request: the tick's request.
            anew: take the general path at once: `write_tick` on these arguments has
                refused the request already (a compiled tick armed from them, `qp_tick`).
        """
        tick = None if anew else self._tick
        if tick is not None and request.torque_map is not None and request.mu == self._mu:
            written = write_tick(*request_terms(request), *tick)
            if written == TICK_WRITTEN:
                return self._qp  # type: ignore[return-value]  (set with _tick)
        return self._build(request)

    def tick_arguments(self, qp: ForceQP) -> tuple[tuple, float] | None:
        """`write_tick`'s arguments after the request's and the mu they hold, while the
        compiled path is armed for `qp` (the QP it rewrites); else None."""
        if self._tick is None or self._qp is not qp or self._mu is None:
            return None
        return self._tick, self._mu

    def _build(self, request: DistributionRequest) -> ForceQP:
        """The general path of :meth:`build`, for any request."""
        self._tick = None
        points = request.contact_points
        k = points.shape[0]
        if k == 0 or points.shape != (k, 3):
            raise ValueError(f"contact_points must have shape (k >= 1, 3), got {points.shape}")
        if not request.mu > 0.0:
            raise ValueError(f"mu must be > 0, got {request.mu}")
        constraints = self.settings.constraints
        cop = cop_rows(points, request.foot_of_point, constraints, self._edges)
        self._edges = cop.edges
        need = slack_needed(request, constraints)
        tm = request.torque_map
        na = 0 if tm is None else tm.tau_bias.shape[0]
        if tm is not None and tm.force_to_torque.shape != (na, 3 * k):
            raise ValueError(
                f"torque_map.force_to_torque must have shape ({na}, {3 * k}), "
                f"got {tm.force_to_torque.shape}"
            )
        arrays = self._arrays_of((k, cop_capacity(request.foot_of_point), na, need), cop)
        qp = arrays.qp._replace(cop=cop)
        if request.mu != arrays.mu:  # the floor's friction: the same from tick to tick
            qp.stacked.reshape(-1)[arrays.mu_index] = self._mu_coefficient * request.mu
            arrays.mu = request.mu
        self._mu = arrays.mu
        lay = qp.layout
        n_eq = lay.n_equalities
        n_cop = cop.coefficients.shape[0]
        if n_cop != arrays.n_cop:  # the CoP rows beyond this tick's hulls: 0 <= 1
            first, stop = lay.cop_rows.start, lay.cop_rows.stop
            qp.stacked[n_eq + first + n_cop : n_eq + stop, 2 : 3 * k : 3] = 0.0
            qp.h[first : first + n_cop] = 0.0
            qp.h[first + n_cop : stop] = 1.0
            arrays.n_cop = n_cop
        if tm is None:
            force_to_torque, tau_bias = self._no_torque
            effort_limit = tau_bias
        else:
            force_to_torque, tau_bias, effort_limit = (
                tm.force_to_torque,
                tm.tau_bias,
                tm.effort_limit,
            )
        # fill_tick's arguments after the request's and its CoP rows, also write_tick's.
        fill = (
            self._gaf_scale,
            self._gaf_component,
            qp.q if self._cost_mode else qp.b,
            lay.tracking.start if self._cost_mode else 0,
            arrays.moment_row,
            n_eq + lay.cop_rows.start,
            n_eq + lay.torque_rows.start,
            lay.torque_rows.start,
            qp.stacked,
            qp.h,
        )
        fill_tick(
            points,
            request.cop_des,
            request.gaf_des,
            force_to_torque,
            tau_bias,
            effort_limit,
            cop.coefficients,
            *fill,
        )
        edges = cop.edges
        if edges.cacheable:
            # The arguments that make write_tick redo this tick's work: cop_rows with
            # these edges as the previous ones, slack_needed's check, fill_tick.
            self._tick = (
                np.array(request.foot_of_point),
                *edges.row_arguments(),
                cop.coefficients,
                cop.distance,
                cop.margin,
                constraints.f_min,
                need.fmin,
                need.torque,
                *fill,
            )
            self._qp = qp
        return qp

    def take_shapes(self, other: ForceQPBuilder) -> None:
        """Take `other`'s shape arrays that this builder has none of (a builder of the
        same settings, e.g. a warm-up twin's); `other` keeps none."""
        if other.settings != self.settings:
            raise ValueError("take_shapes: the builders' settings differ")
        for key, arrays in other._shapes.items():
            if key not in self._shapes and len(self._shapes) < MAX_SHAPES:
                self._shapes[key] = arrays
        other._shapes, other._tick, other._qp = {}, None, None

    def _arrays_of(self, key: tuple, cop: CopRows) -> ShapeArrays:
        """The arrays of the shape `key` (points, CoP rows, joints, slacks): those of its
        last tick if it was among the MAX_SHAPES shapes used last, else new ones (for the
        tick of these CoP rows)."""
        shapes = self._shapes
        arrays = shapes.pop(key, None)  # re-inserted last: the most recent
        if arrays is None:
            if len(shapes) >= MAX_SHAPES:
                del shapes[next(iter(shapes))]  # the shape used longest ago
            k, n_cop, na, need = key
            arrays = self._allocate(k, n_cop, na, need, cop)
        shapes[key] = arrays
        return arrays

    def _allocate(self, k: int, n_cop: int, na: int, need: SlackNeed, cop: CopRows) -> ShapeArrays:
        """The arrays of a new shape, their constant entries written, mu not yet."""
        s = self.settings
        w = s.weights
        c = s.constraints
        nf3 = 3 * k
        n_gaf = self._gaf_component.shape[0]
        n_track = n_gaf + 2 * self._moment if self._cost_mode else 0
        n_eq = n_gaf + 2 * self._moment
        n_smin = k if need.fmin else 0
        n_stau = na if need.torque else 0
        n = nf3 + n_track + n_smin + n_stau
        n_fric = c.n_faces * k
        m = n_fric + n_cop + n_smin + 2 * na
        t0 = nf3 + n_track  # first slack
        lay = QPLayout(
            n_points=k,
            forces=slice(0, nf3),
            tracking=slice(nf3, t0),
            fmin_slack=slice(t0, t0 + n_smin),
            torque_slack=slice(t0 + n_smin, n),
            friction_rows=slice(0, n_fric),
            cop_rows=slice(n_fric, n_fric + n_cop),
            fmin_rows=slice(n_fric + n_cop, n_fric + n_cop + n_smin),
            torque_rows=slice(n_fric + n_cop + n_smin, m),
            n_equalities=n_eq,
            has_bounds=n > nf3 + n_track or c.f_min > 0.0,
        )

        # Cost, diagonal: the minimum norm on the forces, the tracking weights on the
        # tracked wrench, the slacks' quadratic penalty.
        diagonal = np.empty(n)
        # MIN_NORM: ||f||^2 is the whole force cost, so its weight is only a scale; unit
        # weight keeps the curvature, hence the solution error per unit dual residual of
        # iterative solvers, at 1 / 2 N per unit instead of 1 / (2 eps).
        diagonal[:nf3] = 2.0 * (w.regularisation if self._cost_mode else 1.0)
        tracked = np.append(np.asarray(w.force)[self._gaf_component], [w.moment] * 2)
        diagonal[nf3:t0] = 2.0 * tracked[:n_track]
        diagonal[t0:] = 2.0 * w.slack_quadratic
        q = np.zeros(n)
        q[lay.fmin_slack] = w.fmin_slack
        q[lay.torque_slack] = w.torque_slack

        # [A; G]. A: sum_j f_jc (- t_c) = F_c (0), then sum_j (x_Sj - x_P) f_zj (- t_M) = 0.
        stacked = np.zeros((n_eq + m, n))
        for row, comp in enumerate(self._gaf_component):
            stacked[row, comp:nf3:3] = 1.0
        if self._cost_mode:
            stacked[np.arange(n_track), nf3 + np.arange(n_track)] = -1.0
        G = stacked[n_eq:]
        faces = friction_faces(1.0, c.n_faces)
        pts = np.arange(k)
        # Block-diagonal pyramid: point j's faces act on its own (f_x, f_y, f_z).
        G_fric = G[:n_fric].reshape(k, c.n_faces, n)
        G_fric[pts, :, 3 * pts] = faces[:, 0]
        G_fric[pts, :, 3 * pts + 1] = faces[:, 1]
        rows = n_eq + (pts[:, None] * c.n_faces + np.arange(c.n_faces)[None, :]).ravel()
        cols = np.repeat(3 * pts + 2, c.n_faces)
        mu_index = np.ravel_multi_index((rows, cols), stacked.shape)
        h = np.zeros(m)
        if n_smin:
            # -f_zj - s_min,j <= -f_min
            fr = lay.fmin_rows.start + pts
            G[fr, 3 * pts + 2] = -1.0
            G[fr, lay.fmin_slack.start + pts] = -1.0
            h[lay.fmin_rows] = -c.f_min
        if n_stau:
            joints = np.arange(na)
            G[lay.torque_rows.start + joints, lay.torque_slack.start + joints] = -1.0
            G[lay.torque_rows.start + na + joints, lay.torque_slack.start + joints] = -1.0

        lb = np.full(n, -np.inf)
        ub = np.full(n, np.inf)
        # f_zj >= 0 is not a bound: the pyramid implies it (mu > 0), and stating it twice
        # makes every unloaded point degenerate (5 active rows on 3 variables), which
        # slowed proxsuite by orders of magnitude on some ticks.
        if c.f_min > 0.0 and not need.fmin:
            lb[2:nf3:3] = c.f_min
        lb[t0:] = 0.0
        ub[lay.fmin_slack] = c.f_min
        qp = ForceQP(np.diag(diagonal), q, stacked, h, np.zeros(n_eq), lb, ub, lay, cop)
        return ShapeArrays(qp, n_gaf if self._moment else -1, mu_index, n_cop=n_cop)


def build_force_qp(request: DistributionRequest, settings: QPSettings | None = None) -> ForceQP:
    """The QP of one tick with freshly allocated arrays (pure; for tests and tools)."""
    return ForceQPBuilder(settings or QPSettings()).build(request)
