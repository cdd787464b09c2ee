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
eqs. (11)-(13) and the cost is eps ||f_S||^2 alone: the QP is then the paper's
minimum-norm distribution, eq. (15), plus inequality constraints, and returns exactly the
closed form whenever that already satisfies them.

Hard constraints (see :mod:`wbc.distribution.constraints`): f_zj >= f_min - s_min,j with
0 <= s_min,j <= f_min (so f_zj >= 0 always); the inner friction pyramid; the CoP of the
total force and of every foot inside its shrunk polygon; |tau_bias + T f| <= e + s_tau.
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
from wbc.distribution.types import DistributionRequest

#: Solvers reached without qpsolvers: one proxsuite dense object reused across ticks.
PROXSUITE = "proxsuite"


class TrackingMode(enum.Enum):
    """How the desired GAF and CoP enter the QP."""

    #: Weighted least squares in the cost: always feasible (the default, for control).
    COST = "cost"
    #: Equality constraints, cost eps ||f||^2 only: the paper's eq. (15) criterion. The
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
        regularisation: eps on ||f_S||^2 [1/N^2]: makes the cost strictly convex (unique
            solution) and picks the minimum-norm forces among equally good ones. Its bias
            on the tracking is about eps / (w_F k) relative: 1e-5 for 8 points.
        fmin_slack: linear penalty on relaxing f_min [1/N].
        torque_slack: linear penalty on exceeding an effort limit [1/(N m)]; above
            fmin_slack so that f_min gives way first.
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
        solver: "proxsuite" (dense, one object reused with warm start) or the name of
            any solver installed for qpsolvers ("daqp", "quadprog", "proxqp", ...).
        mode: how the wrench is tracked.
        constraints: f_min, friction pyramid faces, CoP margins.
        weights: cost weights.
        eps_abs: absolute tolerance given to iterative solvers.
        max_iter: iteration limit of iterative solvers.
        residual_tol: a solution whose QP constraints are broken by more than this
            (N, N m) is rejected by the post-check.
    """

    solver: str = PROXSUITE
    mode: TrackingMode = TrackingMode.COST
    constraints: ContactConstraints = field(default_factory=ContactConstraints)
    weights: QPWeights = field(default_factory=QPWeights)
    eps_abs: float = 1e-9
    max_iter: int = 200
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
    tau = tm.tau_bias + f_min * tm.force_to_torque[:, 2::3].sum(axis=1)
    if np.all(np.abs(tau) <= tm.effort_limit):
        return SlackNeed(False, False)
    if f_min > 0.0 and np.all(np.abs(tm.tau_bias) <= tm.effort_limit):
        return SlackNeed(True, False)
    return SlackNeed(f_min > 0.0, True)


class QPLayout(NamedTuple):
    """Where each block sits in x and in the rows of G."""

    n_points: int
    forces: slice
    fmin_slack: slice
    torque_slack: slice
    friction_rows: slice
    cop_rows: slice
    fmin_rows: slice
    torque_rows: slice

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
        worst = max(0.0, float(np.max(self.G @ x - self.h)))
        if self.A is not None:
            worst = max(worst, float(np.max(np.abs(self.A @ x - self.b))))
        worst = max(worst, float(np.max(self.lb - x)), float(np.max(x - self.ub)))
        return worst

    def objective(self, x: np.ndarray) -> float:
        """1/2 x^T P x + q^T x."""
        return float(0.5 * x @ self.P @ x + self.q @ x)

    def active_constraints(self, x: np.ndarray, tol: float = 1e-6) -> int:
        """Inequality rows and finite bounds within tol of being active at x."""
        rows = int(np.count_nonzero(self.h - self.G @ x <= tol))
        lower = int(np.count_nonzero(x - self.lb <= tol))
        upper = int(np.count_nonzero(self.ub - x <= tol))
        return rows + lower + upper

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

    def build(self, request: DistributionRequest) -> ForceQP:
        """The QP of one tick; see the module docstring for its terms."""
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
        key = (k, cop.coefficients.shape[0], na, need)
        if key != self._key:
            self._allocate(k, cop.coefficients.shape[0], na, need)
            self._key = key
        s = self.settings
        w = s.weights
        lay = self._layout
        nf3 = 3 * k
        dxy = points[:, :2] - request.cop_des  # (k, 2) lever arms about the desired CoP
        gaf = np.asarray(request.gaf_des, dtype=float)

        P, q = self._P, self._q
        if s.mode is TrackingMode.COST:
            # Eq. (12) x f_zP as a moment: its Gram matrix fills the f_z-f_z block.
            np.add(self._Pzz0, (2.0 * w.moment) * (dxy @ dxy.T), out=self._Pzz)
            q[:nf3].reshape(k, 3)[:] = -2.0 * self._wf * gaf
        else:
            A, b = self._A, self._b
            A[3:5, 2:nf3:3] = dxy.T
            b[:3] = gaf

        G, h = self._G, self._h
        self._G_flat[self._mu_index] = -request.mu * math.cos(math.pi / constraints.n_faces)
        G[lay.cop_rows, 2:nf3:3] = cop.coefficients
        if tm is not None:
            rows = lay.torque_rows
            G[rows.start : rows.start + na, :nf3] = tm.force_to_torque
            np.negative(tm.force_to_torque, out=G[rows.start + na : rows.stop, :nf3])
            h[rows.start : rows.start + na] = tm.effort_limit - tm.tau_bias
            h[rows.start + na : rows.stop] = tm.effort_limit + tm.tau_bias
        return ForceQP(
            P,
            q,
            G,
            h,
            self._A if s.mode is TrackingMode.MIN_NORM else None,
            self._b if s.mode is TrackingMode.MIN_NORM else None,
            self._lb,
            self._ub,
            lay,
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
        )
        self._layout = lay
        self._wf = np.asarray(w.force, dtype=float)

        P = np.zeros((n, n))
        if s.mode is TrackingMode.COST:
            # Force sum, eq. (11): S^T W S with S = [I3 ... I3].
            P[:nf3, :nf3] = 2.0 * np.kron(np.ones((k, k)), np.diag(self._wf))
        P[:nf3, :nf3] += 2.0 * w.regularisation * np.eye(nf3)
        P[nf3:, nf3:] = 2.0 * w.slack_quadratic * np.eye(n - nf3)
        self._P = P
        self._Pzz = P[2:nf3:3, 2:nf3:3]  # strided view on the f_z-f_z block
        self._Pzz0 = self._Pzz.copy()
        q = np.zeros(n)
        q[lay.fmin_slack] = w.fmin_slack
        q[lay.torque_slack] = w.torque_slack
        self._q = q

        if s.mode is TrackingMode.MIN_NORM:
            A = np.zeros((5, n))
            A[:3, :nf3] = np.kron(np.ones((1, k)), np.eye(3))
            self._A, self._b = A, np.zeros(5)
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

        lb = np.full(n, -np.inf)
        ub = np.full(n, np.inf)
        lb[2:nf3:3] = 0.0 if need.fmin else c.f_min
        lb[nf3:] = 0.0
        ub[lay.fmin_slack] = c.f_min
        self._lb, self._ub = lb, ub


def build_force_qp(request: DistributionRequest, settings: QPSettings | None = None) -> ForceQP:
    """The QP of one tick with freshly allocated arrays (pure; for tests and tools)."""
    return ForceQPBuilder(settings or QPSettings()).build(request)
