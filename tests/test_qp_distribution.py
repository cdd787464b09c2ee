"""Constrained-QP contact-force distribution: constraints, agreement, exactness, fallbacks.

Requests are sampled with seeded numpy generators (reproducible, fast): double and
single support on two 0.15 m x 0.10 m soles with 4 corner points each, feet shifted and
rotated with sole centres within about 0.4 m; desired GAF vertical 200..2000 N,
horizontal up to +-600 N; desired CoP inside and outside the support polygon; mu in
0.2..1.2; with and without a random torque map, some with bias torques beyond the limits.

Tolerances:
- Hard constraints: 1e-6 N, N m (1e-6 m for a CoP): the post-check's own tolerance.
- Agreement of proxsuite with the active-set solvers: 1e-3 N per component. The cost is
  strongly convex with curvature at least 2 eps = 2e-4 per N^2 (QPWeights.regularisation)
  and proxsuite stops at a dual residual of eps_abs = 1e-8 (inf-norm), so its distance to
  the unique optimum is about sqrt(n) 1e-8 / 2e-4 ~ 2.5e-4 N for n = 24..47 variables,
  times a safety factor of 4 for the primal residual and complementarity: 1e-3 N, i.e.
  5e-7 of a 2000 N load. Measured: <= 1e-4 N.
- Active-set solvers (DAQP direct, DAQP and quadprog through qpsolvers) against each other:
  1e-6 N; they solve the KKT system exactly up to round-off (cond ~ 1e5 times 1e-16 of
  2000 N).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wbc.distribution.constraints import (
    MARGIN_CAP_FRACTION,
    ContactConstraints,
    constraint_violation,
    cop_rows,
    friction_faces,
    project_onto_constraints,
    support_edges,
)
from wbc.distribution.polygon import hull_indices, support_polygon
from wbc.distribution.qp import (
    DaqpBackend,
    ProxsuiteBackend,
    QPDistribution,
    SolverOutput,
    available_solvers,
)
from wbc.distribution.qp_kernels import write_cop_rows
from wbc.distribution.qp_problem import (
    ForceQP,
    ForceQPBuilder,
    QPSettings,
    QPWeights,
    SlackNeed,
    TrackingMode,
    build_force_qp,
    cop_capacity,
    slack_needed,
)
from wbc.distribution.types import (
    DistributionRequest,
    DistributionStatus,
    TorqueMap,
    cop_of,
)

try:
    from wbc.distribution.closed_form import closed_form_forces
except ImportError:  # pragma: no cover - the closed form is written elsewhere

    def closed_form_forces(request: DistributionRequest) -> np.ndarray:
        """Eqs. (13)-(15): minimum-norm normal forces, equal horizontal shares."""
        p = request.contact_points
        k = p.shape[0]
        a_z = np.vstack([p[:, 0], p[:, 1], np.ones(k)])
        b = request.gaf_des[2] * np.array([*request.cop_des, 1.0])
        forces = np.empty((k, 3))
        forces[:, :2] = request.gaf_des[:2] / k
        forces[:, 2] = a_z.T @ np.linalg.solve(a_z @ a_z.T, b)
        return forces


SOLE = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
TOL = 1e-6
AGREE_PROXSUITE = 1e-3
AGREE_ACTIVE_SET = 1e-6


def rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def sample_layout(rng: np.random.Generator, double: bool) -> tuple[np.ndarray, np.ndarray]:
    """Corner points of one or two soles, relative to the support centre."""
    if double:
        # Sole centres 0.16..0.36 m apart sideways, up to 0.08 m apart fore-aft.
        mid = rng.uniform(-0.05, 0.05, 2)
        half = np.array([rng.uniform(-0.08, 0.08), rng.uniform(0.08, 0.18)])
        centres = [mid + half, mid - half]
    else:
        centres = [rng.uniform(-0.03, 0.03, 2)]
    points, feet = [], []
    for foot, centre in enumerate(centres):
        corners = SOLE @ rotation(rng.uniform(-0.5, 0.5)).T + centre
        points.append(np.column_stack([corners, np.zeros(4)]))
        feet += [foot] * 4
    pts = np.vstack(points)
    pts[:, :2] -= np.mean(centres, axis=0)  # the support centre is the paper's origin
    return pts, np.array(feet)


def sample_torque_map(rng: np.random.Generator, k: int, saturating: bool) -> TorqueMap:
    """A dense (15, 3k) map with lever arms ~0.1 m; limits sometimes active."""
    na = 15
    force_to_torque = rng.normal(0.0, 0.1, (na, 3 * k))
    limit = rng.uniform(60.0, 200.0, na)
    bias = rng.normal(0.0, 10.0, na)
    if saturating:
        # Some bias torques beyond their limits: only slacks keep the QP feasible.
        pick = rng.random(na) < 0.3
        bias[pick] = (
            np.sign(rng.normal(size=pick.sum())) * limit[pick] * rng.uniform(1.0, 1.3, pick.sum())
        )
    return TorqueMap(force_to_torque, bias, limit)


def sample_request(
    rng: np.random.Generator,
    double: bool | None = None,
    torque: bool | None = None,
    cop_inside: bool | None = None,
    saturating: bool = False,
) -> DistributionRequest:
    double = bool(rng.random() < 0.7) if double is None else double
    points, feet = sample_layout(rng, double)
    gaf = np.array([rng.uniform(-600, 600), rng.uniform(-600, 600), rng.uniform(200, 2000)])
    poly = support_polygon(points)
    cop_inside = bool(rng.random() < 0.5) if cop_inside is None else cop_inside
    if cop_inside:
        w = rng.dirichlet(np.ones(len(poly.vertices)))
        cop = w @ poly.vertices
    else:
        cop = rng.uniform(-0.4, 0.4, 2)
        while poly.contains(cop):
            cop = rng.uniform(-0.4, 0.4, 2)
    torque = bool(rng.random() < 0.5) if torque is None else torque
    tm = sample_torque_map(rng, points.shape[0], saturating) if torque else None
    return DistributionRequest(points, feet, gaf, cop, float(rng.uniform(0.2, 1.2)), tm)


def requests(seed: int, n: int, **kwargs) -> list[DistributionRequest]:
    rng = np.random.default_rng(seed)
    return [sample_request(rng, **kwargs) for _ in range(n)]


def assert_hard_constraints(
    request: DistributionRequest, forces: np.ndarray, c: ContactConstraints, slack: float
) -> None:
    """Every hard constraint to TOL; f_min and torque limits to TOL + the reported slack."""
    v = constraint_violation(request, forces, c)
    assert v.pyramid <= TOL, v
    assert v.friction <= TOL, v
    assert v.cop_moment <= TOL, v
    assert v.cop <= TOL, v
    assert forces[:, 2].min() >= -TOL
    assert v.normal <= slack + TOL, v
    assert v.torque <= slack + TOL, v


CONSTRAINT_SETS = {
    "default": ContactConstraints(),
    "fmin_hexagon": ContactConstraints(f_min=15.0, n_faces=6, cop_margin=0.02, sole_margin=0.01),
    "octagon_no_margin": ContactConstraints(n_faces=8, cop_margin=0.0, sole_margin=0.0),
    "half_friction": ContactConstraints(f_min=10.0, friction_share=0.5),
}


@pytest.mark.parametrize("solver", ["proxsuite", "daqp_direct"])
@pytest.mark.parametrize("name", sorted(CONSTRAINT_SETS))
def test_every_solution_meets_the_hard_constraints(solver: str, name: str) -> None:
    c = CONSTRAINT_SETS[name]
    dist = QPDistribution(QPSettings(solver=solver, constraints=c))
    seed = 11 + sorted(CONSTRAINT_SETS).index(name)
    statuses = []
    for req in requests(seed, 100, saturating=True) + requests(seed + 100, 60):
        out = dist.solve(req)
        statuses.append(out.status)
        assert out.forces.shape == (req.n_points, 3)
        assert np.isfinite(out.forces).all()
        if out.status is DistributionStatus.SOLVED:
            assert_hard_constraints(req, out.forces, c, out.slack)
    solved = statuses.count(DistributionStatus.SOLVED)
    assert solved >= (0.97 if solver == "proxsuite" else 1.0) * len(statuses)


def test_slacks_only_when_hard_constraints_conflict() -> None:
    c = ContactConstraints(f_min=20.0)
    dist = QPDistribution(QPSettings(solver="daqp_direct", constraints=c))
    used = 0
    for req in requests(5, 80, torque=True, saturating=True):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert_hard_constraints(req, out.forces, c, out.slack)
        tm = req.torque_map
        assert tm is not None
        if np.any(np.abs(tm.tau_bias) > tm.effort_limit + 1e-9) and out.slack > 0.0:
            used += 1
        need = slack_needed(req, c)
        # With no slack variable in the QP, the unrelaxed constraints hold exactly.
        if need == SlackNeed(False, False):
            assert out.slack == 0.0
            v = constraint_violation(req, out.forces, c)
            assert v.normal <= TOL and v.torque <= TOL
    assert used > 0  # the sample does exercise conflicting constraints


def test_slack_is_zero_when_the_unrelaxed_problem_is_feasible() -> None:
    """The exact (linear) penalty: slacks in the QP but a feasible point without them."""
    rng = np.random.default_rng(8)
    c = ContactConstraints(f_min=10.0)
    checked = 0
    for _ in range(200):
        req = sample_request(rng, torque=True, cop_inside=True)
        tm = req.torque_map
        assert tm is not None
        # Force the slack variables in: the bias alone breaks a limit. Whether contact
        # forces can bring the torque back within it depends on the map: a solve with a
        # much heavier penalty tells (zero slack there = the unrelaxed QP is feasible).
        bias = tm.tau_bias.copy()
        bias[0] = 1.05 * tm.effort_limit[0]
        req = req._replace(torque_map=TorqueMap(tm.force_to_torque, bias, tm.effort_limit))
        if not slack_needed(req, c).torque:
            continue
        strict = QPDistribution(
            QPSettings(solver="daqp_direct", constraints=c, weights=QPWeights(torque_slack=1e7))
        )
        out = strict.solve(req)
        relaxed = QPDistribution(QPSettings(solver="daqp_direct", constraints=c)).solve(req)
        assert out.status is relaxed.status is DistributionStatus.SOLVED
        v = constraint_violation(req, out.forces, c)
        if v.torque <= TOL and out.slack <= TOL:
            # Same optimum with the default and a much heavier penalty: exactness.
            assert relaxed.slack <= TOL
            np.testing.assert_allclose(relaxed.forces, out.forces, atol=1e-6)
            checked += 1
    assert checked >= 20


def test_proxsuite_agrees_with_active_set_solvers() -> None:
    solvers = [s for s in ("daqp", "quadprog") if s in available_solvers()]
    assert solvers, "no active-set solver installed for the cross-check"
    c = ContactConstraints(f_min=5.0)
    reqs = requests(21, 80, saturating=True) + requests(22, 60)
    dists = {
        s: QPDistribution(QPSettings(solver=s, constraints=c))
        for s in ["proxsuite", "daqp_direct", *solvers]
    }
    compared = 0
    for req in reqs:
        outs = {s: d.solve(req) for s, d in dists.items()}
        ref = outs["daqp_direct"]
        assert ref.status is DistributionStatus.SOLVED
        for s in solvers:
            assert outs[s].status is DistributionStatus.SOLVED
            np.testing.assert_allclose(outs[s].forces, ref.forces, rtol=0, atol=AGREE_ACTIVE_SET)
        if outs["proxsuite"].status is DistributionStatus.SOLVED:
            np.testing.assert_allclose(
                outs["proxsuite"].forces, ref.forces, rtol=0, atol=AGREE_PROXSUITE
            )
            compared += 1
    assert compared >= 0.97 * len(reqs)


def closed_form_feasible_requests(seed: int, n: int) -> list[DistributionRequest]:
    """Requests whose closed form (eq. 15) already meets every hard constraint."""
    rng = np.random.default_rng(seed)
    out: list[DistributionRequest] = []
    c = ContactConstraints()
    while len(out) < n:
        req = sample_request(rng, cop_inside=True)
        # Near the centre and with moderate shear, the closed form is mostly feasible.
        req = req._replace(
            cop_des=0.3 * req.cop_des,
            gaf_des=req.gaf_des * np.array([0.2, 0.2, 1.0]),
            mu=1.0,
        )
        if constraint_violation(req, closed_form_forces(req), c).is_satisfied(0.0):
            out.append(req)
    return out


@pytest.mark.parametrize("solver", ["proxsuite", "daqp_direct", "quadprog"])
def test_min_norm_qp_returns_the_closed_form_when_it_is_feasible(solver: str) -> None:
    dist = QPDistribution(QPSettings(solver=solver, mode=TrackingMode.MIN_NORM))
    for req in closed_form_feasible_requests(31, 60):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        np.testing.assert_allclose(out.forces, closed_form_forces(req), rtol=0, atol=1e-6)
        assert out.slack <= 1e-9


def test_cost_mode_tracks_a_feasible_wrench_closely() -> None:
    """The default (COST) mode: its only bias on a feasible wrench is the regularisation."""
    dist = QPDistribution(QPSettings(solver="daqp_direct"))
    for req in closed_form_feasible_requests(32, 40):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        total = out.forces.sum(axis=0)
        # Relative bias ~ eps / (w_F k) = 1e-4 / 4 at most, on up to 2000 N.
        np.testing.assert_allclose(total, req.gaf_des, rtol=0, atol=0.06)
        np.testing.assert_allclose(cop_of(req.contact_points, out.forces), req.cop_des, atol=1e-4)


def test_min_norm_without_a_feasible_wrench_falls_back() -> None:
    """Equalities the constraints cannot meet: a failed solve, reported, not raised."""
    rng = np.random.default_rng(41)
    req = sample_request(rng, torque=False, cop_inside=False)
    req = req._replace(gaf_des=np.array([800.0, 0.0, 500.0]), mu=0.3)  # shear beyond mu
    for solver in ("proxsuite", "daqp_direct"):
        out = QPDistribution(QPSettings(solver=solver, mode=TrackingMode.MIN_NORM)).solve(req)
        assert out.status is DistributionStatus.FALLBACK_PROJECTED
        assert_hard_constraints(req, out.forces, ContactConstraints(), 0.0)


class FailingBackend:
    """Returns the given garbage; counts calls."""

    def __init__(self, x: np.ndarray | None, converged: bool = True) -> None:
        self.x = x
        self.converged = converged
        self.calls = 0

    def solve(self, qp: ForceQP) -> SolverOutput:
        self.calls += 1
        x = None if self.x is None else np.resize(self.x, qp.q.shape)
        return SolverOutput(x, self.converged, 3, "mock")


class SwitchableBackend:
    """A real backend that can be told to fail (NaN) on the next ticks."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.fail = False

    def solve(self, qp: ForceQP) -> SolverOutput:
        if self.fail:
            return SolverOutput(np.full(qp.q.shape, np.nan), True, 1, "mock nan")
        return self.inner.solve(qp)


@pytest.mark.parametrize(
    "backend",
    [
        FailingBackend(np.array([np.nan])),
        FailingBackend(None, converged=False),
        FailingBackend(np.array([1.0, -2.0, -50.0]), converged=True),  # breaks f_z >= 0
    ],
    ids=["nan", "no-solution", "infeasible-answer"],
)
def test_failure_without_history_projects_the_closed_form(backend: FailingBackend) -> None:
    c = ContactConstraints(f_min=5.0)
    dist = QPDistribution(QPSettings(constraints=c), backend=backend)
    for req in requests(51, 40):
        out = dist.solve(req)
        assert out.status is DistributionStatus.FALLBACK_PROJECTED
        v = constraint_violation(req, out.forces, c)
        assert v.normal <= TOL and v.pyramid <= TOL and v.friction <= TOL
        assert v.cop <= TOL and v.cop_moment <= TOL
        # The projection keeps the total normal force of the clipped closed form.
        clipped = np.maximum(closed_form_forces(req)[:, 2], c.f_min).sum()
        assert out.forces[:, 2].sum() == pytest.approx(clipped, rel=1e-12)
    assert backend.calls == 40


def test_failure_reuses_the_last_good_solution_when_it_still_fits() -> None:
    c = ContactConstraints()
    backend = SwitchableBackend(DaqpBackend(QPSettings()))
    dist = QPDistribution(QPSettings(constraints=c), backend=backend)
    req = requests(61, 1, torque=False, cop_inside=True)[0]
    good = dist.solve(req)
    assert good.status is DistributionStatus.SOLVED
    backend.fail = True
    # Same stance, slightly different command: the last forces still meet the constraints.
    nudged = req._replace(gaf_des=req.gaf_des + np.array([1.0, 0.0, 5.0]))
    out = dist.solve(nudged)
    assert out.status is DistributionStatus.FALLBACK_LAST_GOOD
    np.testing.assert_array_equal(out.forces, good.forces)
    # A slipperier floor puts them outside the friction pyramid: project instead.
    tangential = np.hypot(good.forces[:, 0], good.forces[:, 1]) / good.forces[:, 2]
    icy = nudged._replace(mu=0.5 * float(np.max(tangential)))
    out = dist.solve(icy)
    assert out.status is DistributionStatus.FALLBACK_PROJECTED
    assert constraint_violation(icy, out.forces, c).pyramid <= TOL
    # A different number of points cannot reuse it either.
    single = requests(62, 1, double=False, torque=False)[0]
    assert dist.solve(single).status is DistributionStatus.FALLBACK_PROJECTED
    backend.fail = False
    assert dist.solve(req).status is DistributionStatus.SOLVED


def test_iteration_limit_is_a_reported_failure() -> None:
    c = ContactConstraints()
    dist = QPDistribution(QPSettings(solver="proxsuite", max_iter=1, constraints=c))
    statuses = []
    for req in requests(71, 30, cop_inside=False):
        out = dist.solve(req)
        statuses.append(out.status)
        if out.status is not DistributionStatus.SOLVED:
            assert dist.last_solver_output is not None
            assert dist.last_solver_output.status == "PROXQP_MAX_ITER_REACHED"
        v = constraint_violation(req, out.forces, c)
        assert v.pyramid <= TOL and v.cop <= TOL and v.normal <= TOL
    assert statuses.count(DistributionStatus.SOLVED) < len(statuses) // 2


def test_a_raising_backend_does_not_crash_the_tick() -> None:
    class Raising:
        def solve(self, qp: ForceQP) -> SolverOutput:
            raise RuntimeError("solver exploded")

    dist = QPDistribution(backend=Raising())
    req = requests(72, 1)[0]
    out = dist.solve(req)
    assert out.status is DistributionStatus.FALLBACK_PROJECTED
    assert dist.last_solver_output is not None
    assert "solver exploded" in dist.last_solver_output.status


def test_proxsuite_object_is_reused_and_reinitialised_only_on_shape_changes() -> None:
    backend = ProxsuiteBackend(QPSettings())
    dist = QPDistribution(backend=backend)
    rng = np.random.default_rng(81)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    warm, cold = [], []
    for i in range(30):
        req = base._replace(
            gaf_des=base.gaf_des + np.array([5.0 * math.sin(i / 5), 0.0, 10.0 * math.cos(i / 7)]),
        )
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert out.solve_time_s > 0.0
        warm.append(out.iterations)
        cold.append(QPDistribution(QPSettings(solver="proxsuite")).solve(req).iterations)
    assert backend.init_count == 1
    # Warm start from the previous tick: clearly fewer iterations than a cold start.
    assert np.median(warm[1:]) < 0.6 * np.median(cold[1:])
    single = sample_request(rng, double=False, torque=True)
    assert dist.solve(single).status is DistributionStatus.SOLVED
    assert backend.init_count == 2


def test_log_values_describe_the_solution() -> None:
    c = ContactConstraints()
    dist = QPDistribution(QPSettings(solver="daqp_direct", constraints=c))
    for req in requests(91, 40, cop_inside=False):
        out = dist.solve(req)
        qp, solved = dist.last_qp, dist.last_solver_output
        assert qp is not None and solved is not None and solved.x is not None
        assert out.status is DistributionStatus.SOLVED
        x = solved.x
        np.testing.assert_array_equal(out.forces.ravel(), x[qp.layout.forces])
        manual = int(np.count_nonzero(qp.h - qp.G @ x <= 1e-6))
        manual += int(np.count_nonzero(x - qp.lb <= 1e-6) + np.count_nonzero(qp.ub - x <= 1e-6))
        assert out.active_constraints == manual >= 1
        assert out.slack == qp.max_slack(x)


def test_qp_matrices_encode_the_documented_cost() -> None:
    """1/2 x'Px + q'x equals the cost of the module docstring, up to a constant."""
    rng = np.random.default_rng(101)
    s = QPSettings(weights=QPWeights(force=(1.0, 2.0, 0.5), moment=3.0, regularisation=1e-3))
    for _ in range(20):
        req = sample_request(rng, torque=True, saturating=True)
        qp = build_force_qp(req, replace(s, constraints=ContactConstraints(f_min=8.0)))
        assert np.allclose(qp.P, qp.P.T)
        assert np.linalg.eigvalsh(qp.P).min() > 0.0
        w = np.array(s.weights.force)
        const = float(w @ req.gaf_des**2)
        # Diagonal, and the same for every request of this shape.
        np.testing.assert_array_equal(qp.P, np.diag(np.diag(qp.P)))
        again = build_force_qp(
            req._replace(gaf_des=2.0 * req.gaf_des, cop_des=-req.cop_des),
            replace(s, constraints=ContactConstraints(f_min=8.0)),
        )
        np.testing.assert_array_equal(again.P, qp.P)
        assert qp.A is not None
        for _ in range(5):
            x = rng.normal(0.0, 100.0, qp.q.shape[0])
            # The tracked wrench as the equalities tie it to the forces (coefficient -1).
            x[qp.layout.tracking] = 0.0
            x[qp.layout.tracking] = qp.A @ x - qp.b
            np.testing.assert_allclose(qp.A @ x, qp.b, atol=1e-9)
            f = x[qp.layout.forces].reshape(-1, 3)
            moment = (req.contact_points[:, :2] - req.cop_des).T @ f[:, 2]
            slack_min = x[qp.layout.fmin_slack]
            slack_tau = x[qp.layout.torque_slack]
            cost = (
                w @ (f.sum(axis=0) - req.gaf_des) ** 2
                + s.weights.moment * moment @ moment
                + s.weights.regularisation * np.sum(f**2)
                + s.weights.fmin_slack * slack_min.sum()
                + s.weights.torque_slack * slack_tau.sum()
                + s.weights.slack_quadratic * (slack_min @ slack_min + slack_tau @ slack_tau)
            )
            assert qp.objective(x) + const == pytest.approx(cost, rel=1e-10)


def test_qp_constraint_rows_are_the_physical_constraints() -> None:
    rng = np.random.default_rng(102)
    c = ContactConstraints(n_faces=6, friction_share=0.8)
    for _ in range(20):
        req = sample_request(rng, torque=True)
        qp = build_force_qp(req, QPSettings(constraints=c))
        lay = qp.layout
        f = rng.normal(0.0, 50.0, (req.n_points, 3))
        f[:, 2] = rng.uniform(0.0, 400.0, req.n_points)
        x = np.zeros(qp.q.shape[0])
        x[lay.forces] = f.ravel()
        rows = qp.G @ x - qp.h
        faces = friction_faces(req.mu * c.friction_share, c.n_faces)
        np.testing.assert_allclose(rows[lay.friction_rows], (f @ faces.T).ravel(), atol=1e-9)
        cop = cop_rows(req.contact_points, req.foot_of_point, c)
        r = cop.coefficients.shape[0]
        np.testing.assert_allclose(rows[lay.cop_rows][:r], cop.coefficients @ f[:, 2], atol=1e-9)
        # The rest pad the CoP rows to the most these points can give: 0 <= 1.
        assert lay.cop_rows.stop - lay.cop_rows.start == cop_capacity(req.foot_of_point)
        assert np.all(rows[lay.cop_rows][r:] == -1.0)
        assert not qp.G[lay.cop_rows][r:].any()
        tm = req.torque_map
        assert tm is not None
        tau = tm.tau_bias + tm.force_to_torque @ f.ravel()
        na = tau.shape[0]
        torque = rows[lay.torque_rows]
        np.testing.assert_allclose(torque[:na], tau - tm.effort_limit, atol=1e-9)
        np.testing.assert_allclose(torque[na:], -tau - tm.effort_limit, atol=1e-9)
        # The CoP rows in metres: the total CoP's distance beyond each shrunk edge.
        poly = support_polygon(req.contact_points)
        total = cop.polygon == 0
        if total.any():
            excess = cop.coefficients[total] @ f[:, 2] / f[:, 2].sum()
            cp = cop_of(req.contact_points, f)
            worst_edge = poly.edge_excess(cp) + cop.margin[total][0]
            assert excess.max() == pytest.approx(worst_edge, abs=1e-12)


def test_inner_pyramid_lies_inside_the_cone() -> None:
    rng = np.random.default_rng(103)
    for n_faces in (4, 5, 6, 8, 12):
        faces = friction_faces(0.7, n_faces)
        f = rng.normal(size=(20000, 3))
        f[:, 2] = 1.0
        inside = (f @ faces.T).max(axis=1) <= 0.0
        assert inside.any()
        assert np.all(np.hypot(f[inside, 0], f[inside, 1]) <= 0.7 + 1e-12)
        # Inscribed: the pyramid's edges touch the cone (vertex directions at radius mu).
        t = 2 * np.pi * (np.arange(n_faces) + 0.5) / n_faces
        vertex = np.column_stack([0.7 * np.cos(t), 0.7 * np.sin(t), np.ones(n_faces)])
        assert np.abs(vertex @ faces.T).min(axis=1).max() < 1e-12
    assert friction_faces(1.0, 4)[0, 2] == pytest.approx(-1.0 / math.sqrt(2.0))


@pytest.mark.parametrize("solver", ["proxsuite", "daqp_direct"])
def test_the_qp_plans_inside_its_share_of_the_friction_cone(solver: str) -> None:
    """With friction_share s every point's planned force is inside the cone of s mu, and the
    share binds: on the same requests the full mu plans some points beyond s mu."""
    share = 0.5
    reqs = requests(121, 40, double=True, cop_inside=True)

    def friction_used(constraints: ContactConstraints) -> np.ndarray:
        dist = QPDistribution(QPSettings(solver=solver, constraints=constraints))
        used = []
        for req in reqs:
            f = dist.solve(req).forces
            loaded = f[:, 2] > 1.0
            used.append(np.hypot(f[loaded, 0], f[loaded, 1]) / (req.mu * f[loaded, 2]))
        return np.concatenate(used)

    shared = friction_used(ContactConstraints(f_min=10.0, friction_share=share))
    full = friction_used(ContactConstraints(f_min=10.0))
    assert shared.max() <= share + 1e-6
    assert full.max() > share + 0.1


def test_friction_share_outside_zero_to_one_is_refused() -> None:
    for share in (0.0, -0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match="friction_share"):
            ContactConstraints(friction_share=share)


def test_margin_larger_than_the_sole_is_capped_and_still_feasible() -> None:
    c = ContactConstraints(f_min=10.0, cop_margin=0.5, sole_margin=0.3)
    dist = QPDistribution(QPSettings(solver="daqp_direct", constraints=c))
    for req in requests(111, 30):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert_hard_constraints(req, out.forces, c, out.slack)
        rows = cop_rows(req.contact_points, req.foot_of_point, c)
        # Every polygon kept a non-empty interior: the uniform distribution fits.
        assert np.all(rows.coefficients @ np.ones(req.n_points) < 0.0)


def test_support_edges_are_the_hulls_of_the_support_and_of_every_sole() -> None:
    """Each polygon's rows are its hull's edges, counter-clockwise, with its members,
    margin and margin cap: the support's hull (of the soles' vertices) first, then each
    sole's; a sole on a line has none, and the edges are then not cacheable."""
    rng = np.random.default_rng(123)
    c = ContactConstraints(cop_margin=0.02, sole_margin=0.01)
    for trial in range(200):
        req = sample_request(rng)
        points, feet = req.contact_points.copy(), req.foot_of_point
        if trial % 4 == 0:  # the first foot's points on a line
            points[:4, 1] = points[0, 1]
        edges = support_edges(points, feet, c)
        ids = sorted(set(feet.tolist()))
        soles = [np.flatnonzero(feet == f) for f in ids]
        sole_hulls = [idx[hull_indices(points[idx])] for idx in soles]
        if len(ids) == 1:
            polygons = [(sole_hulls[0], soles[0], max(c.cop_margin, c.sole_margin))]
        else:
            corners = np.concatenate(sole_hulls)
            everyone = np.arange(len(feet))
            polygons = [(corners[hull_indices(points[corners])], everyone, c.cop_margin)]
            polygons += [(h, idx, c.sole_margin) for h, idx in zip(sole_hulls, soles, strict=True)]
        row, group = 0, 0
        for pid, (hull, members, margin) in enumerate(polygons):
            if len(hull) < 3:
                continue
            rows = slice(row, row + len(hull))
            assert np.array_equal(edges.tail[rows], hull)
            assert np.array_equal(edges.head[rows], np.roll(hull, -1))
            assert np.all(edges.polygon[rows] == pid) and np.all(edges.group_of_row[rows] == group)
            mask = np.zeros(len(feet))
            mask[members] = 1.0
            assert np.all(edges.member[rows] == mask)
            assert np.all(edges.margin[rows] == margin)
            assert np.all(edges.neg_cap_weight[rows] == -MARGIN_CAP_FRACTION / len(members))
            row, group = row + len(hull), group + 1
        assert edges.tail.shape == (row,)
        assert edges.cacheable == all(len(h) >= 3 for h, _, _ in polygons)
    with pytest.raises(ValueError, match="finite"):
        bad = req.contact_points.copy()
        bad[0, 0] = np.nan
        support_edges(bad, req.foot_of_point, c)


def test_support_edges_are_reused_while_the_feet_stay() -> None:
    rng = np.random.default_rng(121)
    req = sample_request(rng, double=True)
    c = ContactConstraints()
    first = cop_rows(req.contact_points, req.foot_of_point, c)
    moved = req.contact_points + np.array([1e-4, -2e-4, 0.0])
    again = cop_rows(moved, req.foot_of_point, c, first.edges)
    assert again.edges is first.edges
    fresh = cop_rows(moved, req.foot_of_point, c)
    np.testing.assert_allclose(again.coefficients, fresh.coefficients, atol=1e-15)
    # A foot turning far enough changes the support hull: the edges are rebuilt.
    other = sample_request(rng, double=True)
    rebuilt = cop_rows(other.contact_points, other.foot_of_point, c, first.edges)
    reference = cop_rows(other.contact_points, other.foot_of_point, c)
    np.testing.assert_allclose(rebuilt.coefficients, reference.coefficients, atol=1e-15)


def test_cop_rows_written_in_place_are_the_allocated_ones() -> None:
    """write_cop_rows over stale buffers gives cop_rows' bytes, and refuses as it does."""
    rng = np.random.default_rng(122)
    c = ContactConstraints(cop_margin=0.02)
    for _ in range(20):
        req = sample_request(rng)
        first = cop_rows(req.contact_points, req.foot_of_point, c)
        e = first.edges
        moved = req.contact_points + rng.uniform(-1e-4, 1e-4, req.contact_points.shape)
        again = cop_rows(moved, req.foot_of_point, c, e)
        coefficients, distance = np.full_like(first.coefficients, np.nan), first.distance * 7
        margin = np.full_like(first.margin, -1.0)
        ok = write_cop_rows(moved, *e.row_arguments(), True, coefficients, distance, margin)
        assert ok is (again.edges is e)
        if ok:
            assert coefficients.tobytes() == again.coefficients.tobytes()
            assert distance.tobytes() == again.distance.tobytes()
            assert margin.tobytes() == again.margin.tobytes()
        # Another stance: the old edges are no longer its hulls.
        other = sample_request(rng, double=req.n_points == 8)
        refused = cop_rows(other.contact_points, other.foot_of_point, c, e).edges is not e
        assert refused is not write_cop_rows(
            other.contact_points, *e.row_arguments(), True, coefficients, distance, margin
        )


def test_constraint_violation_measures_known_breaches() -> None:
    points = np.array(
        [[0.075, 0.05, 0], [-0.075, 0.05, 0], [-0.075, -0.05, 0], [0.075, -0.05, 0]], float
    )
    tm = TorqueMap(np.zeros((2, 12)), np.array([30.0, -5.0]), np.array([20.0, 20.0]))
    req = DistributionRequest(points, np.zeros(4, int), np.zeros(3), np.zeros(2), 0.5, tm)
    forces = np.array([[0, 0, 100.0], [0, 0, 100.0], [0, 0, 100.0], [60.0, 0, 100.0]])
    c = ContactConstraints(f_min=0.0, n_faces=4, cop_margin=0.0, sole_margin=0.0)
    v = constraint_violation(req, forces, c)
    assert v.friction == pytest.approx(10.0)  # 60 - 0.5 * 100
    assert v.pyramid == pytest.approx(60.0 - 50.0 / math.sqrt(2.0))
    assert v.torque == pytest.approx(10.0)
    assert v.normal == 0.0 and v.cop == 0.0
    forces[0, 2] = -5.0
    v = constraint_violation(req, forces, replace(c, f_min=2.0))
    assert v.normal == pytest.approx(7.0)
    # All the load on one corner: the CoP is on the corner, 0.01 m beyond the shrunk edge.
    corner = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 100.0]])
    v = constraint_violation(req, corner, replace(c, cop_margin=0.01, sole_margin=0.01))
    assert v.cop == pytest.approx(0.01)
    assert v.cop_moment == pytest.approx(1.0)  # 0.01 m x 100 N


def test_closed_form_breaks_constraints_the_qp_keeps() -> None:
    """The checker finds the closed form's breaches, which the QP then avoids."""
    c = ContactConstraints()
    dist = QPDistribution(QPSettings(solver="daqp_direct", constraints=c))
    broken = 0
    for req in requests(131, 60, cop_inside=False, torque=False):
        if not constraint_violation(req, closed_form_forces(req), c).is_satisfied():
            broken += 1
        out = dist.solve(req)
        assert constraint_violation(req, out.forces, c).is_satisfied()
    assert broken >= 50


def test_projection_of_the_closed_form_meets_the_force_constraints() -> None:
    c = ContactConstraints(f_min=10.0, n_faces=5)
    for req in requests(141, 150):
        forces = project_onto_constraints(req, closed_form_forces(req), c)
        v = constraint_violation(req, forces, c)
        assert v.normal <= TOL and v.pyramid <= TOL and v.cop <= TOL and v.cop_moment <= TOL


def test_settings_are_validated() -> None:
    with pytest.raises(ValueError, match="solver must be one of"):
        QPDistribution(QPSettings(solver="no-such-solver"))
    with pytest.raises(ValueError, match="n_faces"):
        ContactConstraints(n_faces=3)
    with pytest.raises(ValueError, match="f_min"):
        ContactConstraints(f_min=-1.0)
    with pytest.raises(ValueError, match="regularisation"):
        QPWeights(regularisation=0.0)
    with pytest.raises(ValueError, match="mode"):
        QPSettings(mode="cost")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="mu"):
        build_force_qp(requests(1, 1)[0]._replace(mu=0.0))


def test_reused_daqp_model_agrees_with_a_fresh_solve_every_tick() -> None:
    """Warm-started daqp.Model ticks (sequences and jumps) against daqp.solve from scratch."""
    import daqp

    c = ContactConstraints(f_min=5.0)
    backend = DaqpBackend(QPSettings(constraints=c))
    rng = np.random.default_rng(151)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    sequence = [
        base._replace(gaf_des=base.gaf_des + np.array([3.0 * i, -2.0 * i, 5.0 * math.sin(i)]))
        for i in range(20)
    ]
    jumps = requests(152, 40, saturating=True)
    for req in sequence + jumps + requests(153, 10, torque=False):
        qp = build_force_qp(req, QPSettings(constraints=c))
        out = backend.solve(qp)
        assert out.converged and out.x is not None
        residual, _ = qp.check(out.x)
        assert residual <= TOL
        # The same QP handed to daqp.solve with a fresh workspace.
        n, n_eq = qp.q.shape[0], qp.b.shape[0]
        assert qp.A is not None and n_eq == 5
        upper = np.concatenate([np.minimum(qp.ub, 1e30), qp.b, qp.h])
        lower = np.concatenate([np.maximum(qp.lb, -1e30), qp.b, np.full(qp.h.shape, -1e30)])
        sense = np.zeros(n + n_eq + qp.h.shape[0], dtype=np.intc)
        sense[n : n + n_eq] = 5  # equalities
        x, _, exitflag, _ = daqp.solve(
            qp.P, qp.q, np.vstack([qp.A, qp.G]), upper, lower, sense, primal_tol=1e-10
        )
        assert exitflag == 1
        np.testing.assert_allclose(out.x, x, rtol=0, atol=AGREE_ACTIVE_SET)


def test_daqp_backend_solves_what_its_reused_model_does_not() -> None:
    """The degenerate tick where daqp.Model stops unsolved (exitflag 4): solved anyway."""
    c = CONSTRAINT_SETS["default"]
    reqs = requests(11, 100, saturating=True) + requests(111, 60)
    qp = build_force_qp(reqs[146], QPSettings(constraints=c))
    out = DaqpBackend(QPSettings(constraints=c)).solve(qp)
    assert out.converged and out.x is not None
    assert qp.check(out.x)[0] <= TOL


def test_post_check_measures_every_constraint() -> None:
    """The compiled post-check against numpy: equalities, rows, bounds, active set."""
    rng = np.random.default_rng(161)
    c = ContactConstraints(f_min=8.0)
    for req in requests(162, 30, saturating=True):
        qp = build_force_qp(req, QPSettings(constraints=c))
        assert qp.A is not None
        for scale in (1e-3, 1.0, 100.0):
            x = rng.normal(0.0, scale, qp.q.shape[0])
            x[qp.layout.forces][2::3] += 50.0
            for tol in (1e-6, 0.5):
                rows = qp.h - qp.G @ x
                worst = max(
                    0.0,
                    -rows.min(),
                    float(np.abs(qp.A @ x - qp.b).max()),
                    float(np.max(qp.lb - x)),
                    float(np.max(x - qp.ub)),
                )
                active = np.count_nonzero(rows <= tol)
                if qp.layout.has_bounds:
                    active += np.count_nonzero(x - qp.lb <= tol)
                    active += np.count_nonzero(qp.ub - x <= tol)
                got_worst, got_active = qp.check(x, tol)
                assert got_worst == pytest.approx(worst, rel=1e-12, abs=1e-12)
                assert got_active == active
                # The solve's merged post-check: the same numbers and a copy of the forces.
                merged_worst, merged_active, forces = qp.post_check(x, tol)
                assert (merged_worst, merged_active) == (got_worst, got_active)
                assert forces.tobytes() == qp.forces(x).tobytes()
                assert not np.shares_memory(forces, x)


class GeneralPathBuilder(ForceQPBuilder):
    """The builder without its compiled tick: the general path (the code it replaced)."""

    def build(self, request: DistributionRequest, anew: bool = False) -> ForceQP:
        return self._build(request)


class RederivingDaqpBackend(DaqpBackend):
    """DaqpBackend deriving its rows and limits from the QP at every tick."""

    def solve(self, qp: ForceQP) -> SolverOutput:
        self._qp = None
        return super().solve(qp)


def held_stances(seed: int, n_stances: int = 8, ticks: int = 16) -> list[DistributionRequest]:
    """What a controller asks: stances held for some ticks, the command drifting.

    The points jitter by 10 um (kinematics noise), the GAF and CoP drift; within a stance
    mu changes once, the bias torques saturate for two ticks (torque slacks needed) and
    one tick has no torque map; every third stance is single support.
    """
    rng = np.random.default_rng(seed)
    out = []
    for s in range(n_stances):
        base = sample_request(rng, double=s % 3 != 2, torque=True, cop_inside=s % 2 == 0)
        tm = base.torque_map
        assert tm is not None
        saturated = tm._replace(
            tau_bias=tm.tau_bias + 1.2 * tm.effort_limit * (rng.random(15) < 0.3)
        )
        for i in range(ticks):
            req = base._replace(
                contact_points=base.contact_points + 1e-5 * math.sin(i),
                gaf_des=base.gaf_des + np.array([3.0 * i, -2.0 * i, 5.0 * math.sin(i)]),
                cop_des=base.cop_des + 1e-3 * np.array([math.cos(i), math.sin(i)]),
                mu=base.mu if i < ticks // 2 else 0.8 * base.mu,
            )
            if i in (4, 5):
                req = req._replace(torque_map=saturated)
            elif i == 11:
                req = req._replace(torque_map=None)
            out.append(req)
    return out


QP_VARIANTS = {
    "default": QPSettings(),
    "fmin": QPSettings(constraints=ContactConstraints(f_min=15.0, n_faces=6)),
    "min_norm": QPSettings(mode=TrackingMode.MIN_NORM),
}


@pytest.mark.parametrize("name", sorted(QP_VARIANTS))
def test_compiled_tick_builds_what_the_general_path_builds(name: str) -> None:
    """write_tick's QP against the general path's, array for array, byte for byte."""
    settings = QP_VARIANTS[name]
    builder, general = ForceQPBuilder(settings), GeneralPathBuilder(settings)
    previous, compiled_ticks = None, 0
    arrays = ("P", "q", "stacked", "h", "b", "lb", "ub")
    for req in held_stances(171):
        qp, expected = builder.build(req), general.build(req)
        compiled_ticks += qp is previous  # the compiled tick returns the same object
        previous = qp
        assert qp.layout == expected.layout
        for field in arrays:
            assert getattr(qp, field).tobytes() == getattr(expected, field).tobytes(), field
        for field in ("coefficients", "distance", "polygon", "margin"):
            assert getattr(qp.cop, field).tobytes() == getattr(expected.cop, field).tobytes()
    # Per stance of 16 ticks, 6 take the general path: the first, the first saturated one
    # and the one after it (the slacks change), the mu change, the tick without a torque
    # map and the one after it.
    assert compiled_ticks == 8 * (16 - 6)


@pytest.mark.parametrize("name", sorted(QP_VARIANTS))
def test_compiled_distribution_gives_the_general_path_bytes(name: str) -> None:
    """QPDistribution with its compiled tick, derived DAQP arguments and merged post-check
    against the general path: the same forces, status, iterations, active set, slack."""
    settings = QP_VARIANTS[name]
    fast = QPDistribution(settings)
    general = QPDistribution(settings, backend=RederivingDaqpBackend(settings))
    general._builder = GeneralPathBuilder(settings)
    statuses = set()
    for req in held_stances(172) + requests(173, 30, saturating=True):
        a, b = fast.solve(req), general.solve(req)
        assert a.forces.tobytes() == b.forces.tobytes()
        assert (a.status, a.iterations, a.active_constraints) == (
            b.status,
            b.iterations,
            b.active_constraints,
        )
        assert np.float64(a.slack).tobytes() == np.float64(b.slack).tobytes()
        statuses.add(a.status)
    assert DistributionStatus.SOLVED in statuses


def test_a_request_of_another_point_count_skips_the_compiled_tick(monkeypatch) -> None:
    """A foot released or landed changes the point count: the general path builds the
    new shape without a call of the compiled tick (write_tick would refuse it at its
    first check), with the general path's bytes."""
    from wbc.distribution.qp_tick import CompiledTick

    rng = np.random.default_rng(174)
    double, single = (
        sample_request(rng, double=True, torque=True),
        sample_request(rng, double=False, torque=True),
    )
    fast, general = QPDistribution(), QPDistribution()
    general._builder = GeneralPathBuilder(general.settings)
    for req in (double, double):
        fast.solve(req), general.solve(req)
    assert fast._compiled_tick is not None and fast._compiled_tick.n_points == 8
    calls = []
    solve = CompiledTick.solve
    monkeypatch.setattr(CompiledTick, "solve", lambda self, r: calls.append(r) or solve(self, r))
    a, b = fast.solve(single), general.solve(single)
    assert not calls
    assert a.forces.tobytes() == b.forces.tobytes() and a.status == b.status
    fast.solve(single)  # the new shape's compiled tick, armed by the general path
    assert len(calls) == 1
