"""The QP's compiled tick (wbc/distribution/qp_tick.py) is the general path in one call.

It must run on the usual tick, give the general path's bits, and hand every other tick
(a new shape, a failed solve, a failed post-check) back to the general path.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from test_qp_distribution import TOL, sample_request

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.distribution import daqp_c
from wbc.distribution.constraints import ContactConstraints, constraint_violation
from wbc.distribution.qp import QPDistribution
from wbc.distribution.types import DistributionStatus
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def sequence(seed: int, n: int):
    """n requests of one shape (two feet, a torque map), the GAF moving tick by tick."""
    rng = np.random.default_rng(seed)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    step = np.array([5.0, -4.0, 8.0])
    return [base._replace(gaf_des=base.gaf_des + i * step) for i in range(n)]


def test_the_usual_tick_runs_compiled_and_gives_the_general_paths_bits(monkeypatch) -> None:
    compiled, general = QPDistribution(), QPDistribution()
    monkeypatch.setattr(general, "_arm", lambda qp: None)  # never armed: the general path
    runs = []
    original = QPDistribution._solve_compiled

    def counted(self, tick, request):
        done = original(self, tick, request)
        runs.append(done is not None)
        return done

    monkeypatch.setattr(QPDistribution, "_solve_compiled", counted)
    for request in sequence(181, 40):
        a, b = compiled.solve(request), general.solve(request)
        assert a.status == b.status == DistributionStatus.SOLVED
        assert a.forces.tobytes() == b.forces.tobytes()
        assert (a.iterations, a.active_constraints, a.slack) == (
            b.iterations,
            b.active_constraints,
            b.slack,
        )
        assert compiled.last_solver_output.x.tobytes() == general.last_solver_output.x.tobytes()
    assert runs == [True] * 39  # every tick after the first


def test_a_new_layout_takes_the_general_path_and_rearms() -> None:
    """Other feet (new hull edges): write_tick refuses, the general path builds the QP,
    and the tick after runs compiled again."""
    dist = QPDistribution()
    first, second = sequence(182, 3), sequence(183, 3)
    for request in first:
        dist.solve(request)
    armed = dist._compiled_tick
    assert armed is not None
    for n, request in enumerate(second):
        out = dist.solve(request)
        assert out.status == DistributionStatus.SOLVED
        assert constraint_violation(request, out.forces, ContactConstraints()).is_satisfied(TOL)
        if n == 0:
            assert dist._compiled_tick is not armed  # built anew, armed anew
    assert dist._compiled_tick is not None and dist._compiled_tick.qp is dist.last_qp


def test_a_failed_compiled_solve_is_solved_from_scratch() -> None:
    """The armed workspace capped at one iteration fails the next tick: daqp.solve from
    scratch answers it, as the general path's backend would, and the next tick rearms."""
    dist = QPDistribution()
    ticks = sequence(184, 4)
    dist.solve(ticks[0])
    dist.solve(ticks[1])
    tick = dist._compiled_tick
    assert tick is not None
    _, ints = daqp_c.settings_of(tick._workspace._work)
    ints[daqp_c.ITER_LIMIT_AT] = 1
    far = ticks[2]._replace(gaf_des=ticks[2].gaf_des * np.array([-1.0, -1.0, 0.5]))
    out = dist.solve(far)
    # The workspace stopped at its limit: dropped, the tick solved by daqp.solve.
    assert dist._compiled_tick is None and dist._backend._model is None
    assert dist.last_solver_output.iterations > 1
    assert out.status == DistributionStatus.SOLVED
    assert constraint_violation(far, out.forces, ContactConstraints()).is_satisfied(TOL)
    reference = QPDistribution().solve(far)
    np.testing.assert_allclose(out.forces, reference.forces, atol=1e-6)
    assert dist._compiled_tick is not tick  # a fresh workspace, armed again
    assert dist.solve(ticks[3]).status == DistributionStatus.SOLVED


def test_a_push_run_logs_the_same_bytes_compiled_or_not(monkeypatch) -> None:
    """A 40 N s push with a step, the QP's usual ticks compiled and not."""
    scenario = load_scenario(SCENARIOS / "push_back_40Ns_qp.yaml")
    scenario = scenario.model_copy(update={"duration": 2.2})
    compiled = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    monkeypatch.setattr(QPDistribution, "_arm", lambda self, qp: None)
    general = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    assert compiled.summary.steps == general.summary.steps == 1
    for name, signal in compiled.log.signals.items():
        assert signal.tobytes() == general.log.signals[name].tobytes(), name


def test_the_compiled_tick_checks_against_the_qps_own_arrays() -> None:
    """solve_tick reads the QP's rows and limits from the builder's and the backend's
    arguments: arming it on arrays that are not the QP's is refused."""
    from wbc.distribution.qp_tick import CompiledTick

    dist = QPDistribution()
    for request in sequence(185, 2):
        dist.solve(request)
    qp = dist.last_qp
    built, solved = dist._builder.tick_arguments(qp), dist._backend.tick_arguments(qp)
    assert built is not None and solved is not None
    CompiledTick(qp, *built, *solved)  # the QP's own arrays: fine
    with pytest.raises(ValueError, match="not qp's"):
        CompiledTick(qp._replace(h=qp.h.copy()), *built, *solved)


@numba.njit
def fields_of(bound):
    """Two of a TickBound's fields (a structref's fields are read in compiled code)."""
    return bound.x, bound.tick[-2]


def test_the_tick_holds_the_qps_own_arrays_bound_once() -> None:
    """`TickBound` shares the QP's and the workspace's arrays (wbc.kernel_context): the
    kernel solves into the workspace's x, and one context serves every tick of a shape."""
    qp_distribution = QPDistribution()
    requests = sequence(7, 5)
    qp_distribution.solve(requests[0])
    tick = qp_distribution._compiled_tick
    assert tick is not None
    bound = tick.bound
    x, stacked = fields_of(bound)
    assert np.shares_memory(x, tick.x)
    assert np.shares_memory(stacked, tick.qp.stacked)
    for request in requests[1:]:
        qp_distribution.solve(request)
        assert qp_distribution._compiled_tick is tick and tick.bound is bound
        # The forces come from the x the kernel wrote through the context.
        np.testing.assert_array_equal(qp_distribution.last_solver_output.x, tick.x)


@numba.njit
def terms_of(request_tick):
    """A RequestTick's bound request arrays (its `terms` field)."""
    return request_tick.terms


def test_one_request_asked_again_is_solved_with_its_terms_bound() -> None:
    """A controller that asks with one request object, its arrays rewritten in place (the
    compiled double-support tick's), has the request's arrays bound from its second
    compiled tick on (`RequestTick`): the general path's bits, tick after tick; a new
    request object is passed as arguments again, nothing bound."""
    bound, general = QPDistribution(), QPDistribution()
    general._arm = lambda qp: None  # never armed: the general path
    ticks = sequence(186, 12)
    asked = ticks[0]._replace(gaf_des=ticks[0].gaf_des.copy())  # one object, rewritten
    for n, request in enumerate(ticks):
        asked.gaf_des[:] = request.gaf_des
        a, b = bound.solve(asked), general.solve(request)
        assert a.status == b.status == DistributionStatus.SOLVED
        assert a.forces.tobytes() == b.forces.tobytes()
        assert bound.last_solver_output.x.tobytes() == general.last_solver_output.x.tobytes()
        tick = bound._compiled_tick
        assert tick is not None
        # Tick 0 arms; tick 1 passes the terms as arguments; from tick 2 on they are bound.
        assert (tick._request_tick is not None) == (n >= 2)
    terms = terms_of(tick._request_tick)
    assert all(np.shares_memory(t, a) for t, a in zip(terms, tick.terms(asked), strict=True))
    other = sequence(186, 13)[-1]  # another request object of the same shape
    out = bound.solve(other)
    assert out.forces.tobytes() == general.solve(other).forces.tobytes()
    assert bound._compiled_tick is tick and tick._request_tick is None


def test_the_bound_tick_loads_from_the_cache_in_a_fresh_process() -> None:
    """A context type is a module-level class: kernels that take it are cached like any
    other, and so is its constructor (numba's own would compile in every process)."""
    qp_distribution = QPDistribution()
    requests = sequence(3, 3)
    for request in [*requests, requests[-1]]:  # compiled and saved here, if stale
        qp_distribution.solve(request)
    code = (
        "import sys; sys.path.insert(0, 'tests')\n"
        "from test_qp_tick import sequence\n"
        "from wbc.distribution.qp import QPDistribution\n"
        "from wbc.distribution import qp_tick\n"
        "d = QPDistribution()\n"
        "r = sequence(3, 3)\n"
        "for q in [*r, r[-1]]: d.solve(q)\n"
        "for name in ('bind_tick', 'solve_tick', 'bind_request_tick', 'solve_request_tick'):\n"
        "    k = getattr(qp_tick, name)\n"
        "    print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    )
    assert run.stdout.split() == ["1", "0"] * 4  # hits, misses of each
