"""The contact-force distribution as a quadratic program, built apart from any solver.

Decision variables x = [f_S (3 k) | s_min (k, optional) | s_tau (n_a, optional)]: the
3-D force at each contact point (reaction convention, point-major like
``forces.ravel()``), then the slacks that relax the minimum normal force and the torque
limits where hard constraints conflict. The problem reads, as in qpsolvers,

    minimise 1/2 x^T P x + q^T x  s.t.  G x <= h,  A x = b,  lb <= x <= ub.

Cost (:attr:`TrackingMode.COST`), with F = f-bar_P and (x_P, y_P) = r-bar_P:

    ||sum_j f_Sj - F||^2_W                                   GAF tracking, eq. (11)
    + w_m sum_{c in x, y} (sum_j (c_Sj - c_P) f_zSj)^2      CoP tracking, eq. (12) times
                                                             f_zP: a moment [N m]
    + eps ||f_S||^2                                          eq. (14)'s minimum norm
    + sum rho s + w_s s^2                                    exact penalty on the slacks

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
    cop_rows_homogeneous,
    friction_faces,
)
from wbc.distribution.types import DistributionRequest

#: Solvers reached without qpsolvers: one proxsuite dense object reused across ticks...
PROXSUITE = "proxsuite"
#: ... and DAQP without qpsolvers: one daqp.Model reused, warm-started from its last
#: working set.
DAQP_DIRECT = "daqp_direct"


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
    f_min = constraints.f_min
    bias_ok = bool((np.abs(tm.tau_bias) <= tm.effort_limit).all())
    if f_min == 0.0:
        return SlackNeed(False, not bias_ok)
    tau = tm.tau_bias + f_min * tm.force_to_torque[:, 2::3].sum(axis=1)
    if (np.abs(tau) <= tm.effort_limit).all():
        return SlackNeed(False, False)
    return SlackNeed(True, not bias_ok)


class QPLayout(NamedTuple):
    """Where each block sits in x and in the rows of G; has_bounds: any finite lb/ub."""

    n_points: int
    forces: slice
    fmin_slack: slice
    torque_slack: slice
    friction_rows: slice
    cop_rows: slice
    fmin_rows: slice
    torque_rows: slice
    has_bounds: bool

    @property
    def n_variables(self) -> int:
        return self.torque_slack.stop


class ForceQP(NamedTuple):
    """One tick's QP, min 1/2 x^T P x + q^T x s.t. G x <= h, A x = b, lb <= x <= ub.

    A and b are None in :attr:`TrackingMode.COST`. Bounds hold +-inf where absent.

    Attributes:
        P: (n, n). q: (n,). G: (m, n). h: (m,). A: (5, n) or None. b: (5,) or None.
        lb, ub: (n,).
        layout: blocks of x and of the rows of G.
        cop: the CoP rows and the hull edges they came from.
    """

    P: np.ndarray
    q: np.ndarray
    G: np.ndarray
    h: np.ndarray
    A: np.ndarray | None
    b: np.ndarray | None
    lb: np.ndarray
    ub: np.ndarray
    layout: QPLayout
    cop: CopRows

    def forces(self, x: np.ndarray) -> np.ndarray:
        """(k, 3) contact forces [N] of a primal vector x (a copy)."""
        return x[self.layout.forces].reshape(-1, 3).copy()

    def max_slack(self, x: np.ndarray) -> float:
        """Largest slack in x [N or N m], 0 when the tick has none."""
        s = x[self.layout.n_points * 3 :]
        return float(s.max()) if s.size else 0.0

    def primal_residual(self, x: np.ndarray) -> float:
        """Worst violation of any constraint of this QP by x (like qpsolvers' Solution)."""
        return self.check(x)[0]

    def check(self, x: np.ndarray, active_tol: float = 1e-6) -> tuple[float, int]:
        """Worst constraint violation by x and number of active inequalities at x.

        Active: inequality rows and finite bounds within ``active_tol`` of their limit.
        """
        # One matvec for every row; the ufunc reductions skip ndarray-method wrappers,
        # which cost as much as the work on arrays this small (this runs every tick).
        row_slack = np.dot(self.G, x)
        np.subtract(self.h, row_slack, out=row_slack)
        worst = -min(float(np.minimum.reduce(row_slack, initial=0.0)), 0.0)
        active = np.count_nonzero(np.less_equal(row_slack, active_tol))
        if self.layout.has_bounds:
            below = x - self.lb
            above = self.ub - x
            worst = max(worst, -float(below.min()), -float(above.min()))
            active += np.count_nonzero(below <= active_tol) + np.count_nonzero(above <= active_tol)
        if self.A is not None:
            worst = max(worst, float(np.abs(self.A @ x - self.b).max()))
        return float(worst), int(active)

    def objective(self, x: np.ndarray) -> float:
        """1/2 x^T P x + q^T x."""
        return float(0.5 * x @ self.P @ x + self.q @ x)

    def active_constraints(self, x: np.ndarray, tol: float = 1e-6) -> int:
        """Inequality rows and finite bounds within tol of being active at x."""
        return self.check(x, tol)[1]

    def problem(self) -> Problem:
        """The same QP as a qpsolvers Problem (arrays copied)."""
        copy = [None if a is None else np.array(a) for a in self[:8]]
        return Problem(*copy)


class ForceQPBuilder:
    """Builds :class:`ForceQP` in preallocated arrays, reused from tick to tick.

    The arrays of the returned ForceQP belong to the builder and are overwritten by the
    next :meth:`build`; use :func:`build_force_qp` for independent copies. Constant
    blocks (the force-sum Hessian, the pyramid's sparsity, the slack columns) are written
    once per problem shape; a tick writes only what depends on its request.
    """

    def __init__(self, settings: QPSettings) -> None:
        self.settings = settings
        self._key: tuple | None = None
        self._edges: SupportEdges | None = None
        self._points_h = np.ones((0, 3))
        self._cost_mode = settings.mode is TrackingMode.COST
        self._two_wm = 2.0 * settings.weights.moment
        self._neg_two_wf = -2.0 * np.asarray(settings.weights.force, dtype=float)
        self._mu_coefficient = -math.cos(math.pi / settings.constraints.n_faces)
        self._mu: float | None = None  # mu written into the pyramid rows, None: not yet

    def build(self, request: DistributionRequest) -> ForceQP:
        """The QP of one tick; see the module docstring for its terms."""
        points = request.contact_points
        k = points.shape[0]
        if k == 0 or points.shape != (k, 3):
            raise ValueError(f"contact_points must have shape (k >= 1, 3), got {points.shape}")
        if not request.mu > 0.0:
            raise ValueError(f"mu must be > 0, got {request.mu}")
        constraints = self.settings.constraints
        if self._points_h.shape[0] != k:
            self._points_h = np.ones((k, 3))
        self._points_h[:, :2] = points[:, :2]
        cop = cop_rows_homogeneous(self._points_h, request.foot_of_point, constraints, self._edges)
        self._edges = cop.edges
        need = slack_needed(request, constraints)
        tm = request.torque_map
        na = 0 if tm is None else tm.tau_bias.shape[0]
        if tm is not None and tm.force_to_torque.shape != (na, 3 * k):
            raise ValueError(
                f"torque_map.force_to_torque must have shape ({na}, {3 * k}), "
                f"got {tm.force_to_torque.shape}"
            )
        key = (k, cop.coefficients.shape[0], na, need)
        if key != self._key:
            self._allocate(k, cop.coefficients.shape[0], na, need)
            self._key = key
            self._mu = None
        dxy = points[:, :2] - request.cop_des  # (k, 2) lever arms about the desired CoP
        if self._cost_mode:
            # Eq. (12) x f_zP as a moment: its Gram matrix fills the f_z-f_z block.
            gram = np.dot(dxy, dxy.T)
            gram *= self._two_wm
            np.add(self._Pzz0, gram, out=self._Pzz)
            np.multiply(self._neg_two_wf, request.gaf_des, out=self._q_forces)
        else:
            self._A_moment[:] = dxy.T
            self._b[:3] = request.gaf_des
        if request.mu != self._mu:  # the floor's friction: the same from tick to tick
            self._G_flat[self._mu_index] = self._mu_coefficient * request.mu
            self._mu = request.mu
        self._G_cop[:] = cop.coefficients
        if tm is not None:
            self._G_tau_up[:] = tm.force_to_torque
            np.negative(tm.force_to_torque, out=self._G_tau_lo)
            np.subtract(tm.effort_limit, tm.tau_bias, out=self._h_tau_up)
            np.add(tm.effort_limit, tm.tau_bias, out=self._h_tau_lo)
        P, q, G, h = self._P, self._q, self._G, self._h
        return ForceQP(
            P,
            q,
            G,
            h,
            self._A,
            self._b,
            self._lb,
            self._ub,
            self._layout,
            cop,
        )

    def _allocate(self, k: int, n_cop: int, na: int, need: SlackNeed) -> None:
        s = self.settings
        w = s.weights
        c = s.constraints
        nf3 = 3 * k
        n_smin = k if need.fmin else 0
        n_stau = na if need.torque else 0
        n = nf3 + n_smin + n_stau
        n_fric = c.n_faces * k
        n_fmin = n_smin
        m = n_fric + n_cop + n_fmin + 2 * na
        lay = QPLayout(
            n_points=k,
            forces=slice(0, nf3),
            fmin_slack=slice(nf3, nf3 + n_smin),
            torque_slack=slice(nf3 + n_smin, n),
            friction_rows=slice(0, n_fric),
            cop_rows=slice(n_fric, n_fric + n_cop),
            fmin_rows=slice(n_fric + n_cop, n_fric + n_cop + n_fmin),
            torque_rows=slice(n_fric + n_cop + n_fmin, m),
            has_bounds=n > nf3 or c.f_min > 0.0,
        )
        self._layout = lay
        self._wf = np.asarray(w.force, dtype=float)

        P = np.zeros((n, n))
        if s.mode is TrackingMode.COST:
            # Force sum, eq. (11): S^T W S with S = [I3 ... I3].
            P[:nf3, :nf3] = 2.0 * np.kron(np.ones((k, k)), np.diag(self._wf))
        # MIN_NORM: ||f||^2 is the whole force cost, so its weight is only a scale; unit
        # weight keeps the curvature, hence the solution error per unit dual residual of
        # iterative solvers, at 1 / 2 N per unit instead of 1 / (2 eps).
        reg = w.regularisation if s.mode is TrackingMode.COST else 1.0
        P[:nf3, :nf3] += 2.0 * reg * np.eye(nf3)
        P[nf3:, nf3:] = 2.0 * w.slack_quadratic * np.eye(n - nf3)
        self._P = P
        self._Pzz = P[2:nf3:3, 2:nf3:3]  # strided view on the f_z-f_z block
        self._Pzz0 = self._Pzz.copy()
        q = np.zeros(n)
        q[lay.fmin_slack] = w.fmin_slack
        q[lay.torque_slack] = w.torque_slack
        self._q = q
        self._q_forces = q[:nf3].reshape(k, 3)

        if s.mode is TrackingMode.MIN_NORM:
            A = np.zeros((5, n))
            A[:3, :nf3] = np.kron(np.ones((1, k)), np.eye(3))
            self._A, self._b = A, np.zeros(5)
            self._A_moment = A[3:5, 2:nf3:3]
        else:
            self._A = self._b = None

        G = np.zeros((m, n))
        faces = friction_faces(1.0, c.n_faces)
        pts = np.arange(k)
        # Block-diagonal pyramid: point j's faces act on its own (f_x, f_y, f_z).
        G_fric = G[:n_fric].reshape(k, c.n_faces, n)
        G_fric[pts, :, 3 * pts] = faces[:, 0]
        G_fric[pts, :, 3 * pts + 1] = faces[:, 1]
        rows = (pts[:, None] * c.n_faces + np.arange(c.n_faces)[None, :]).ravel()
        cols = np.repeat(3 * pts + 2, c.n_faces)
        self._mu_index = np.ravel_multi_index((rows, cols), G.shape)
        self._G_flat = G.reshape(-1)
        h = np.zeros(m)
        if n_smin:
            # -f_zj - s_min,j <= -f_min
            fr = lay.fmin_rows.start + pts
            G[fr, 3 * pts + 2] = -1.0
            G[fr, nf3 + pts] = -1.0
            h[lay.fmin_rows] = -c.f_min
        if n_stau:
            joints = np.arange(na)
            G[lay.torque_rows.start + joints, lay.torque_slack.start + joints] = -1.0
            G[lay.torque_rows.start + na + joints, lay.torque_slack.start + joints] = -1.0
        self._G, self._h = G, h
        self._G_cop = G[lay.cop_rows, 2:nf3:3]
        t0 = lay.torque_rows.start
        self._G_tau_up = G[t0 : t0 + na, :nf3]
        self._G_tau_lo = G[t0 + na : t0 + 2 * na, :nf3]
        self._h_tau_up = h[t0 : t0 + na]
        self._h_tau_lo = h[t0 + na : t0 + 2 * na]

        lb = np.full(n, -np.inf)
        ub = np.full(n, np.inf)
        # f_zj >= 0 is not a bound: the pyramid implies it (mu > 0), and stating it twice
        # makes every unloaded point degenerate (5 active rows on 3 variables), which
        # slowed proxsuite by orders of magnitude on some ticks.
        if c.f_min > 0.0 and not need.fmin:
            lb[2:nf3:3] = c.f_min
        lb[nf3:] = 0.0
        ub[lay.fmin_slack] = c.f_min
        self._lb, self._ub = lb, ub


def build_force_qp(request: DistributionRequest, settings: QPSettings | None = None) -> ForceQP:
    """The QP of one tick with freshly allocated arrays (pure; for tests and tools)."""
    return ForceQPBuilder(settings or QPSettings()).build(request)
