"""Constrained-QP contact-force distribution: constraints, agreement, exactness, fallbacks.

Requests: tests/qp_requests.py. Tolerances:
- Hard constraints: 1e-6 N, N m (1e-6 m for a CoP): the post-check's own tolerance.
- Agreement of proxsuite with the active-set solvers: 1e-3 N per component. The cost is
  strongly convex with curvature at least 2 eps = 2e-4 per N^2 (the regularisation) and
  proxsuite stops at a dual residual of eps_abs = 1e-8 (inf-norm), so its distance to the
  unique optimum is about sqrt(n) 1e-8 / 2e-4 ~ 2.5e-4 N for n = 24..52 variables, times a
  safety factor of 4 for the primal residual and complementarity: 1e-3 N, i.e. 5e-7 of a
  2000 N load. Measured: <= 1e-4 N.
- Active-set solvers (DAQP through daqp.Model, DAQP and quadprog through qpsolvers)
  against each other: 1e-6 N; they solve the KKT system exactly up to round-off
  (cond ~ 1e5 times 1e-16 of 2000 N).
"""

from __future__ import annotations

import math

import daqp
import numpy as np
import pytest
from qp_requests import (
    CONSTRAINT_SETS,
    TOL,
    assert_hard_constraints,
    requests,
    sample_request,
    violations,
)

from wbc.distribution.blocks.limits import friction_faces
from wbc.distribution.closed_form import closed_form_forces
from wbc.distribution.polygon import support_polygon
from wbc.distribution.problem import ForceQP, ForceQPBuilder, post_check
from wbc.distribution.qp import QPDistribution
from wbc.distribution.settings import ContactConstraints, QPSettings, QPWeights, TrackingMode
from wbc.distribution.solvers import (
    DaqpBackend,
    ProxsuiteBackend,
    SolverOutput,
    available_solvers,
)
from wbc.distribution.types import DistributionRequest, DistributionStatus, TorqueMap, cop_of

AGREE_PROXSUITE = 1e-3
AGREE_ACTIVE_SET = 1e-6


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
        assert out.forces.shape == (len(req.contact_points), 3)
        assert np.isfinite(out.forces).all()
        if out.status is DistributionStatus.SOLVED:
            assert_hard_constraints(req, out.forces, c, out.slack)
    solved = statuses.count(DistributionStatus.SOLVED)
    assert solved >= (0.97 if solver == "proxsuite" else 1.0) * len(statuses)


def test_slacks_only_when_hard_constraints_conflict() -> None:
    """The QP is feasible by construction: a slack variable exists only where the effort
    limits rule the uniform distribution out, and the unrelaxed constraints hold exactly
    wherever there is none."""
    c = ContactConstraints(f_min=20.0)
    dist = QPDistribution(QPSettings(constraints=c))
    builder = ForceQPBuilder(dist.settings)
    used = relaxed = 0
    reqs = requests(5, 80, torque=True, saturating=True) + requests(6, 40, torque=True)
    for req in reqs:
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert_hard_constraints(req, out.forces, c, out.slack)
        shape = builder.shape_of(req)
        relaxed += shape.relax_fmin or shape.relax_torque
        used += out.slack > 0.0
        if not (shape.relax_fmin or shape.relax_torque):
            assert out.slack == 0.0
            v = violations(req, out.forces, c)
            assert v["normal"] <= TOL and v["torque"] <= TOL
    assert used > 0 and relaxed < len(reqs)  # the sample exercises both


def test_slack_is_zero_when_the_unrelaxed_problem_is_feasible() -> None:
    """The exact (linear) penalty: slacks in the QP but a feasible point without them."""
    rng = np.random.default_rng(8)
    c = ContactConstraints(f_min=10.0)
    checked = 0
    builder = ForceQPBuilder(QPSettings(constraints=c))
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
        if not builder.shape_of(req).relax_torque:
            continue
        heavy = QPWeights(torque_slack=1e7)
        out = QPDistribution(QPSettings(constraints=c, weights=heavy)).solve(req)
        relaxed = QPDistribution(QPSettings(constraints=c)).solve(req)
        assert out.status is relaxed.status is DistributionStatus.SOLVED
        if violations(req, out.forces, c)["torque"] <= TOL and out.slack <= TOL:
            # Same optimum with the default and a much heavier penalty: exactness.
            assert relaxed.slack <= TOL
            np.testing.assert_allclose(relaxed.forces, out.forces, atol=1e-6)
            checked += 1
    assert checked >= 20


def test_every_solver_agrees_on_a_bank_of_problems() -> None:
    """DAQP (daqp.Model), proxsuite (reused) and every active-set solver qpsolvers has,
    on the same requests: the same forces."""
    others = [s for s in ("daqp", "quadprog") if s in available_solvers()]
    assert others, "no active-set solver installed for the cross-check"
    c = ContactConstraints(f_min=5.0)
    reqs = requests(21, 80, saturating=True) + requests(22, 60)
    dists = {
        s: QPDistribution(QPSettings(solver=s, constraints=c))
        for s in ["proxsuite", "daqp_direct", *others]
    }
    compared = 0
    for req in reqs:
        outs = {s: d.solve(req) for s, d in dists.items()}
        ref = outs["daqp_direct"]
        assert ref.status is DistributionStatus.SOLVED
        for s in others:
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
        if max(violations(req, closed_form_forces(req), c).values()) <= 0.0:
            out.append(req)
    return out


@pytest.mark.parametrize("solver", ["proxsuite", "daqp_direct", "quadprog"])
def test_min_norm_qp_returns_the_minimum_norm_forces_when_feasible(solver: str) -> None:
    """Eqs. (11)-(13) as equalities and ||f_S||^2 alone: where the closed form meets the
    inequalities the QP returns its normal forces (eq. 14, the minimum-norm solution of
    eq. 13) and the minimum-norm shear, an equal share of the horizontal GAF per point
    (eq. 15 as written shares it in proportion to the normal forces instead)."""
    dist = QPDistribution(QPSettings(solver=solver, mode=TrackingMode.MIN_NORM))
    for req in closed_form_feasible_requests(31, 60):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        closed_form = closed_form_forces(req)
        k = len(closed_form)
        np.testing.assert_allclose(out.forces[:, 2], closed_form[:, 2], rtol=0, atol=1e-6)
        shear = np.tile(req.gaf_des[:2] / k, (k, 1))
        np.testing.assert_allclose(out.forces[:, :2], shear, rtol=0, atol=1e-6)
        assert out.slack <= 1e-9


def test_cost_mode_tracks_a_feasible_wrench_closely() -> None:
    """The default (COST) mode: its only bias on a feasible wrench is the regularisation."""
    dist = QPDistribution()
    for req in closed_form_feasible_requests(32, 40):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        # Relative bias ~ eps / (w_F k) = 1e-4 / 4 at most, on up to 2000 N.
        np.testing.assert_allclose(out.forces.sum(axis=0), req.gaf_des, rtol=0, atol=0.06)
        np.testing.assert_allclose(cop_of(req.contact_points, out.forces), req.cop_des, atol=1e-4)


def test_min_norm_without_a_feasible_wrench_falls_back() -> None:
    """Equalities the constraints cannot meet: a failed solve, reported, not raised."""
    rng = np.random.default_rng(41)
    req = sample_request(rng, torque=False, cop_inside=False)
    req = req._replace(gaf_des=np.array([800.0, 0.0, 500.0]), mu=0.3)  # shear beyond mu
    for solver in ("proxsuite", "daqp_direct"):
        out = QPDistribution(QPSettings(solver=solver, mode=TrackingMode.MIN_NORM)).solve(req)
        assert out.status is DistributionStatus.FALLBACK_PROJECTED
        assert_hard_constraints(req, out.forces, ContactConstraints())


class FailingBackend:
    """Returns the given garbage (repeated to the QP's length, unless `fit` is False)."""

    def __init__(self, x: np.ndarray | None, converged: bool = True, fit: bool = True) -> None:
        self.x, self.converged, self.fit = x, converged, fit

    def solve(self, qp: ForceQP) -> SolverOutput:
        x = self.x if self.x is None or not self.fit else np.resize(self.x, qp.q.shape)
        return SolverOutput(x, self.converged, 3, "mock")


class SwitchableBackend:
    """A real backend that can be told to fail (NaN) on the next ticks."""

    def __init__(self, inner: DaqpBackend) -> None:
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
        FailingBackend(np.zeros(3), converged=True, fit=False),  # of another length
    ],
    ids=["nan", "no-solution", "infeasible-answer", "wrong-length"],
)
def test_failure_without_history_projects_the_closed_form(backend: FailingBackend) -> None:
    c = ContactConstraints(f_min=5.0)
    dist = QPDistribution(QPSettings(constraints=c), backend=backend)
    for req in requests(51, 40, torque=False):
        out = dist.solve(req)
        assert out.status is DistributionStatus.FALLBACK_PROJECTED
        v = violations(req, out.forces, c)
        assert v["normal"] <= TOL and v["pyramid"] <= TOL and v["cop"] <= TOL
        # The repair keeps the total normal force of the clipped closed form.
        clipped = np.maximum(closed_form_forces(req)[:, 2], c.f_min).sum()
        assert out.forces[:, 2].sum() == pytest.approx(clipped, rel=1e-12)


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
    # A slipperier floor puts them outside the friction pyramid: repair instead.
    tangential = np.hypot(good.forces[:, 0], good.forces[:, 1]) / good.forces[:, 2]
    icy = nudged._replace(mu=0.5 * float(np.max(tangential)))
    out = dist.solve(icy)
    assert out.status is DistributionStatus.FALLBACK_PROJECTED
    assert violations(icy, out.forces, c)["pyramid"] <= TOL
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
            assert dist.last_output is not None
            assert dist.last_output.status == "PROXQP_MAX_ITER_REACHED"
        v = violations(req, out.forces, c)
        assert v["pyramid"] <= TOL and v["cop"] <= TOL and v["normal"] <= TOL
    assert statuses.count(DistributionStatus.SOLVED) < len(statuses) // 2


def test_a_raising_backend_does_not_crash_the_tick() -> None:
    class Raising:
        def solve(self, qp: ForceQP) -> SolverOutput:
            raise RuntimeError("solver exploded")

    dist = QPDistribution(backend=Raising())
    out = dist.solve(requests(72, 1)[0])
    assert out.status is DistributionStatus.FALLBACK_PROJECTED
    assert dist.last_output is not None
    assert "solver exploded" in dist.last_output.status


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
    """active_constraints and slack, against numpy on the QP's arrays."""
    dist = QPDistribution(QPSettings(constraints=ContactConstraints(f_min=10.0)))
    slacked = 0
    for req in requests(91, 40, cop_inside=False, saturating=True):
        out = dist.solve(req)
        qp, solved = dist.last_qp, dist.last_output
        assert qp is not None and solved is not None and solved.x is not None
        assert out.status is DistributionStatus.SOLVED
        x = solved.x
        np.testing.assert_array_equal(out.forces.ravel(), x[: 3 * len(req.contact_points)])
        # Bounds and inequality rows within 1e-6 of a limit (absent ones are at 1e30).
        value = np.concatenate([x, qp.rows[qp.n_eq :] @ x])
        lower = np.concatenate([qp.lb, qp.lower[qp.n_eq :]])
        upper = np.concatenate([qp.ub, qp.upper[qp.n_eq :]])
        manual = np.count_nonzero(upper - value <= 1e-6) + np.count_nonzero(value - lower <= 1e-6)
        assert out.active_constraints == manual >= 1
        slacks = [
            x[at.variables]
            for b, at in zip(qp.blocks, qp.placements, strict=True)
            if b.variables_are_slacks
        ]
        expected = max([0.0, *np.concatenate(slacks).tolist()]) if slacks else 0.0
        assert out.slack == expected
        slacked += out.slack > 0.0
    assert slacked > 0


def test_qp_matrices_encode_the_documented_cost() -> None:
    """1/2 x'Px + q'x equals the cost of the tracking block's docstring, up to a constant,
    with P diagonal, q and P the same for every request of a shape."""
    rng = np.random.default_rng(101)
    s = QPSettings(
        weights=QPWeights(force=(1.0, 2.0, 0.5), moment=3.0, regularisation=1e-3),
        constraints=ContactConstraints(f_min=8.0),
    )
    for _ in range(20):
        req = sample_request(rng, torque=True, saturating=True)
        qp = ForceQPBuilder(s).build(req)
        np.testing.assert_array_equal(qp.P, np.diag(np.diag(qp.P)))
        assert np.diag(qp.P).min() > 0.0
        again = ForceQPBuilder(s).build(
            req._replace(gaf_des=2.0 * req.gaf_des, cop_des=-req.cop_des)
        )
        np.testing.assert_array_equal(again.P, qp.P)
        np.testing.assert_array_equal(again.q, qp.q)
        tracking = qp.placement("tracking")
        w = np.array(s.weights.force)
        for _ in range(5):
            x = rng.normal(0.0, 100.0, qp.q.shape[0])
            f = x[: 3 * len(req.contact_points)].reshape(-1, 3)
            moment = (req.contact_points[:, :2] - req.cop_des).T @ f[:, 2]
            # The errors as the equalities tie them to the forces.
            x[tracking.variables] = np.concatenate([f.sum(axis=0) - req.gaf_des, moment])
            rows = qp.rows[: qp.n_eq] @ x
            np.testing.assert_allclose(rows, qp.upper[: qp.n_eq], atol=1e-9)
            slacks = [
                x[at.variables]
                for b, at in zip(qp.blocks, qp.placements, strict=True)
                if b.variables_are_slacks
            ]
            cost = (
                w @ (f.sum(axis=0) - req.gaf_des) ** 2
                + s.weights.moment * moment @ moment
                + s.weights.regularisation * np.sum(f**2)
            )
            for block_slacks, rho in zip(
                slacks, (s.weights.fmin_slack, s.weights.torque_slack), strict=False
            ):
                cost += (
                    rho * block_slacks.sum()
                    + s.weights.slack_quadratic * block_slacks @ block_slacks
                )
            assert 0.5 * x @ qp.P @ x + qp.q @ x == pytest.approx(cost, rel=1e-10)


def test_qp_rows_are_the_physical_constraints() -> None:
    rng = np.random.default_rng(102)
    c = ContactConstraints(n_faces=6, friction_share=0.8)
    for _ in range(20):
        req = sample_request(rng, torque=True)
        qp, k = ForceQPBuilder(QPSettings(constraints=c)).build(req), len(req.contact_points)
        f = rng.normal(0.0, 50.0, (k, 3))
        f[:, 2] = rng.uniform(0.0, 400.0, k)
        x = np.zeros(qp.q.shape[0])
        x[: f.size] = f.ravel()
        value = qp.rows @ x
        friction = qp.placement("friction").rows
        faces = friction_faces(req.mu * c.friction_share, c.n_faces)
        np.testing.assert_allclose(value[friction], (f @ faces.T).ravel(), atol=1e-9)
        # The total CoP's distance beyond each shrunk edge of the support polygon.
        support = qp.placement("support_cop").rows
        poly = support_polygon(req.contact_points)
        in_use = qp.upper[support] == 0.0
        assert np.count_nonzero(in_use) == len(poly.vertices)
        assert not qp.rows[support][~in_use].any()  # the padding reads 0 <= 1
        assert np.all(qp.upper[support][~in_use] == 1.0)
        depth = -poly.edge_excess(req.contact_points[:, :2].mean(axis=0))
        margin = c.cop_margin if k == 8 else max(c.cop_margin, c.sole_margin)
        margin = min(margin, 0.5 * depth)  # capped
        excess = value[support][in_use] / f[:, 2].sum()
        worst_edge = poly.edge_excess(cop_of(req.contact_points, f)) + margin
        assert excess.max() == pytest.approx(worst_edge, abs=1e-12)
        tm = req.torque_map
        assert tm is not None
        effort = qp.placement("effort").rows
        tau = tm.tau_bias + tm.force_to_torque @ f.ravel()
        np.testing.assert_allclose(
            value[effort] - qp.upper[effort], tau - tm.effort_limit, atol=1e-9
        )
        np.testing.assert_allclose(
            qp.lower[effort] - value[effort], -tau - tm.effort_limit, atol=1e-9
        )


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
    dist = QPDistribution(QPSettings(constraints=c))
    for req in requests(111, 30):
        out = dist.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert_hard_constraints(req, out.forces, c, out.slack)
        # Every polygon kept a non-empty interior: the uniform distribution fits.
        qp = dist.last_qp
        assert qp is not None
        k = len(req.contact_points)
        for name in ("support_cop", "sole_cop"):
            rows = qp.placement(name).rows
            in_use = qp.upper[rows] == 0.0
            uniform = qp.rows[rows][in_use][:, 2 : 3 * k : 3] @ np.ones(k)
            assert np.all(uniform < 0.0)


def test_cop_rows_are_the_hulls_of_the_support_and_of_every_sole() -> None:
    """As many rows in use as hull edges (support_polygon's), each row's coefficients on
    its polygon's points only; a sole on a line has none."""
    rng = np.random.default_rng(123)
    c = ContactConstraints(cop_margin=0.02, sole_margin=0.01)
    for trial in range(200):
        req = sample_request(rng)
        points = req.contact_points.copy()
        if trial % 4 == 0:  # the first foot's points on a line
            points[:4, 1] = points[0, 1]
        req = req._replace(contact_points=points)
        qp = ForceQPBuilder(QPSettings(constraints=c)).build(req)
        feet = req.foot_of_point
        soles = [feet == f for f in np.unique(feet)]
        expected = {"support_cop": [np.ones(len(feet), bool)] if len(soles) > 1 else soles}
        expected["sole_cop"] = soles if len(soles) > 1 else []
        for name, members in expected.items():
            rows = qp.placement(name).rows
            in_use = qp.upper[rows] == 0.0
            coefficients = qp.rows[rows][in_use][:, 2 : 3 * len(req.contact_points) : 3]
            edges = [support_polygon(points[m]) for m in members]
            count = sum(0 if e.is_degenerate else len(e.vertices) for e in edges)
            assert coefficients.shape[0] == count
            # Each row acts on the points of one polygon.
            for row in coefficients:
                on = row != 0.0
                assert any(np.array_equal(on & ~m, np.zeros_like(on)) for m in members)


def test_a_tick_in_place_builds_what_a_fresh_build_builds() -> None:
    """The builder's arrays, rewritten tick after tick (the same request object with new
    contents, or new objects; stances held, then changed; slacks coming and going; mu
    changing), hold exactly what arrays made for each request alone hold."""
    rng = np.random.default_rng(171)
    settings = QPSettings(constraints=ContactConstraints(f_min=15.0, n_faces=6))
    builder = ForceQPBuilder(settings)
    buffers: dict[int, DistributionRequest] = {}
    for s in range(8):
        base = sample_request(rng, double=s % 3 != 2, torque=True, cop_inside=s % 2 == 0)
        tm = base.torque_map
        assert tm is not None
        k = len(base.contact_points)
        if k not in buffers:  # one request object per point count, rewritten in place
            buffers[k] = DistributionRequest(
                np.zeros((k, 3)),
                base.foot_of_point.copy(),
                np.zeros(3),
                np.zeros(2),
                base.mu,
                TorqueMap(np.zeros((15, 3 * k)), np.zeros(15), np.zeros(15)),
            )
        for i in range(12):
            req = base._replace(
                contact_points=base.contact_points + 1e-5 * math.sin(i),
                gaf_des=base.gaf_des + np.array([3.0 * i, -2.0 * i, 5.0 * math.sin(i)]),
                cop_des=base.cop_des + 1e-3 * np.array([math.cos(i), math.sin(i)]),
                mu=base.mu if i < 6 else 0.8 * base.mu,
            )
            if i in (4, 5):
                req = req._replace(
                    torque_map=tm._replace(tau_bias=tm.tau_bias + 1.2 * tm.effort_limit)
                )
            if i % 2 and req.mu == base.mu:
                buffer = buffers[k]
                for field in ("contact_points", "gaf_des", "cop_des"):
                    getattr(buffer, field)[:] = getattr(req, field)
                assert req.torque_map is not None
                for a, b in zip(buffer.torque_map, req.torque_map, strict=True):
                    a[:] = b
                req = buffer
            qp, fresh = builder.build(req), ForceQPBuilder(settings).build(req)
            assert qp.shape == fresh.shape
            for field in ("P", "q", "rows", "limits_lower", "limits_upper", "sense"):
                assert getattr(qp, field).tobytes() == getattr(fresh, field).tobytes(), field


def test_closed_form_breaks_constraints_the_qp_keeps() -> None:
    c = ContactConstraints()
    dist = QPDistribution(QPSettings(constraints=c))
    broken = 0
    for req in requests(131, 60, cop_inside=False, torque=False):
        broken += max(violations(req, closed_form_forces(req), c).values()) > TOL
        assert_hard_constraints(req, dist.solve(req).forces, c)
    assert broken >= 50


def test_settings_are_validated() -> None:
    with pytest.raises(ValueError, match="solver must be one of"):
        QPDistribution(QPSettings(solver="no-such-solver"))
    with pytest.raises(ValueError, match="n_faces"):
        ContactConstraints(n_faces=3)
    with pytest.raises(ValueError, match="f_min"):
        ContactConstraints(f_min=-1.0)
    with pytest.raises(ValueError, match="margin"):
        ContactConstraints(sole_margin=-0.01)
    with pytest.raises(ValueError, match="regularisation"):
        QPWeights(regularisation=0.0)
    with pytest.raises(ValueError, match="torque_slack"):
        QPWeights(torque_slack=-1.0)
    with pytest.raises(ValueError, match="mode"):
        QPSettings(mode="cost")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="mu"):
        ForceQPBuilder(QPSettings()).build(requests(1, 1)[0]._replace(mu=0.0))
    with pytest.raises(ValueError, match="contact_points"):
        ForceQPBuilder(QPSettings()).build(
            requests(1, 1)[0]._replace(contact_points=np.zeros((0, 3)))
        )


def test_the_daqp_model_agrees_with_a_fresh_solve_every_tick() -> None:
    """Warm-started daqp.Model ticks (sequences and jumps) against daqp.solve from scratch."""
    c = ContactConstraints(f_min=5.0)
    dist = QPDistribution(QPSettings(constraints=c))
    rng = np.random.default_rng(151)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    sequence = [
        base._replace(gaf_des=base.gaf_des + np.array([3.0 * i, -2.0 * i, 5.0 * math.sin(i)]))
        for i in range(20)
    ]
    for req in sequence + requests(152, 40, saturating=True) + requests(153, 10, torque=False):
        out = dist.solve(req)
        qp = dist.last_qp
        assert out.status is DistributionStatus.SOLVED and qp is not None
        x, _, exitflag, _ = daqp.solve(
            qp.P, qp.q, qp.rows, qp.limits_upper, qp.limits_lower, qp.sense.copy(), primal_tol=1e-10
        )
        assert exitflag == 1
        np.testing.assert_allclose(
            out.forces.ravel(), x[: out.forces.size], rtol=0, atol=AGREE_ACTIVE_SET
        )


class _Stopping:
    """A daqp.Model whose solve stops short (exitflag 4, as a degenerate QP once did)."""

    def __init__(self, model: daqp.Model) -> None:
        self.model = model

    def update(self, **arrays: np.ndarray) -> int:
        return self.model.update(**arrays)

    def solve(self) -> tuple:
        x, fval, _, info = self.model.solve()
        return x, fval, 4, info


def test_the_daqp_backend_solves_what_its_model_does_not() -> None:
    """A model that stops unsolved: the tick is solved again from scratch, and the next
    tick of the shape restarts its model cold."""
    backend = DaqpBackend(QPSettings())
    dist = QPDistribution(backend=backend)
    reqs = requests(11, 6, double=True, torque=True)
    dist.solve(reqs[0])
    backend._model = _Stopping(backend._model)  # type: ignore[assignment]
    out = dist.solve(reqs[1])
    assert out.status is DistributionStatus.SOLVED
    assert_hard_constraints(reqs[1], out.forces, ContactConstraints(), out.slack)
    assert backend._model is None  # the next tick takes the kept model up again, cold
    assert dist.solve(reqs[2]).status is DistributionStatus.SOLVED
    assert isinstance(backend._model, daqp.Model)


def test_post_check_measures_every_constraint() -> None:
    """The compiled post-check against numpy: rows, bounds, active set, slack."""
    rng = np.random.default_rng(161)
    settings = QPSettings(constraints=ContactConstraints(f_min=8.0))
    for req in requests(162, 30, saturating=True):
        builder = ForceQPBuilder(settings)
        qp = builder.build(req)
        n, n_eq = qp.q.shape[0], qp.n_eq
        for scale in (1e-3, 1.0, 100.0):
            x = rng.normal(0.0, scale, n)
            x[2 : 3 * len(req.contact_points) : 3] += 50.0
            value = np.concatenate([x, qp.rows @ x])
            worst = max(0.0, np.max(value - qp.limits_upper), np.max(qp.limits_lower - value))
            inequality = np.ones(len(value), bool)
            inequality[n : n + n_eq] = False
            active = np.count_nonzero((qp.limits_upper - value <= 1e-6) & inequality)
            active += np.count_nonzero((value - qp.limits_lower <= 1e-6) & inequality)
            forces = np.empty((len(req.contact_points), 3))
            got_worst, got_active, _ = post_check(x, *builder.current.check, forces)
            assert got_worst == pytest.approx(worst, rel=1e-9, abs=1e-9)
            assert got_active == active
            assert forces.tobytes() == x[: 3 * len(req.contact_points)].reshape(-1, 3).tobytes()
            assert not np.shares_memory(forces, x)
        x[0] = np.nan
        assert post_check(x, *builder.current.check, forces)[0] == np.inf
        assert post_check(x[:-1], *builder.current.check, forces)[0] == np.inf


def test_a_request_object_reused_answers_as_new_objects_do() -> None:
    """The same request object, its arrays rewritten each tick (bound once in the compiled
    fill), against a new object each tick: the same bytes, tick for tick."""
    rng = np.random.default_rng(175)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    tm = base.torque_map
    assert tm is not None
    reused = DistributionRequest(
        base.contact_points.copy(),
        base.foot_of_point,
        base.gaf_des.copy(),
        base.cop_des.copy(),
        base.mu,
        TorqueMap(tm.force_to_torque.copy(), tm.tau_bias.copy(), tm.effort_limit.copy()),
    )
    a, b = QPDistribution(), QPDistribution()
    for i in range(30):
        gaf = base.gaf_des + np.array([4.0 * math.sin(i), 3.0 * i, 10.0 * math.cos(i)])
        points = base.contact_points + 1e-5 * math.sin(3 * i)
        reused.gaf_des[:] = gaf
        reused.contact_points[:] = points
        x, y = a.solve(reused), b.solve(base._replace(gaf_des=gaf, contact_points=points))
        assert x.forces.tobytes() == y.forces.tobytes()
        assert (x.status, x.iterations, x.active_constraints) == (
            y.status,
            y.iterations,
            y.active_constraints,
        )


def _strided(req: DistributionRequest) -> DistributionRequest:
    """`req` with strided (k, 3) points and torque map views and int32 feet."""
    tm = req.torque_map
    assert tm is not None
    wide = np.zeros((len(req.contact_points), 6))
    wide[:, ::2] = req.contact_points
    big_T = np.zeros((tm.force_to_torque.shape[0], 2 * tm.force_to_torque.shape[1]))
    big_T[:, ::2] = tm.force_to_torque
    return req._replace(
        contact_points=wide[:, ::2],
        foot_of_point=req.foot_of_point.astype(np.int32),
        torque_map=tm._replace(force_to_torque=big_T[:, ::2]),
    )


def _read_only(req: DistributionRequest) -> DistributionRequest:
    frozen = req.cop_des.copy()
    frozen.flags.writeable = False
    return req._replace(cop_des=frozen)


def test_requests_of_other_array_types_answer_as_contiguous_ones_do() -> None:
    """A request whose arrays are strided views, read-only or of int32 feet is bound in a
    context of its own types, with the same answers as its contiguous copy."""
    rng = np.random.default_rng(176)
    reqs = [sample_request(rng, double=True, torque=True, cop_inside=True) for _ in range(2)]
    reqs = [r._replace(foot_of_point=reqs[0].foot_of_point) for r in reqs]  # one shape
    assert not _strided(reqs[0]).contact_points.flags.c_contiguous
    a, b = QPDistribution(), QPDistribution()
    answers = [b.solve(r).forces for r in reqs]
    assert np.abs(answers[0] - answers[1]).max() > 1.0
    for kind, i in [(None, 0), (_strided, 1), (_strided, 0), (_read_only, 1), (None, 0)]:
        x = a.solve(reqs[i] if kind is None else kind(reqs[i]))
        assert x.status is DistributionStatus.SOLVED
        np.testing.assert_allclose(x.forces, answers[i], rtol=0.0, atol=1e-8)  # [N]
