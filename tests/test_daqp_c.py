"""DAQP through its C API (wbc/distribution/daqp_c.py) is daqp.Model without the Python.

The same C calls on the same arrays: every answer must be the same bits, tick after tick
(warm starts, shape changes, a step), and a failed setup must refuse to solve rather than
read freed memory.
"""

from __future__ import annotations

import gc
from pathlib import Path

import daqp
import numpy as np
import pytest
from test_qp_distribution import CONSTRAINT_SETS, requests, sample_request

import wbc.distribution.qp as qp_module
from wbc.config.scenario import DistributionKind, load_scenario
from wbc.distribution import daqp_c
from wbc.distribution.constraints import ContactConstraints
from wbc.distribution.qp import DaqpBackend, QPDistribution
from wbc.distribution.qp_problem import QPSettings
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_the_c_api_is_used_with_the_pinned_daqp() -> None:
    """pyproject.toml pins the daqp release the structs were mirrored from."""
    assert daqp_c.AVAILABLE
    assert DaqpBackend(QPSettings()).c_api


def test_another_daqp_falls_back_to_daqp_model(monkeypatch) -> None:
    """The mirror holds for one release: any other version is not driven through C."""
    monkeypatch.setattr(daqp_c.importlib.metadata, "version", lambda name: "0.12.0")
    assert not daqp_c._layout_holds()
    monkeypatch.setattr(qp_module, "C_API_AVAILABLE", False)
    assert not DaqpBackend(QPSettings()).c_api
    with pytest.raises(ValueError, match="C API"):
        DaqpBackend(QPSettings(), c_api=True)


def pair(settings: QPSettings) -> tuple[QPDistribution, QPDistribution]:
    """The same QP distribution on DAQP's C API and on daqp.Model."""
    return (
        QPDistribution(settings, DaqpBackend(settings, c_api=True)),
        QPDistribution(settings, DaqpBackend(settings, c_api=False)),
    )


def test_c_api_ticks_are_daqp_models_bit_for_bit() -> None:
    """Warm-started sequences, jumps, slacks, shape changes and the degenerate tick that
    daqp.Model leaves unsolved (exitflag 4, then daqp.solve from scratch)."""
    rng = np.random.default_rng(171)
    base = sample_request(rng, double=True, torque=True, cop_inside=True)
    sequence = [
        base._replace(gaf_des=base.gaf_des + np.array([4.0 * i, -3.0 * i, 6.0 * np.sin(i)]))
        for i in range(30)
    ]
    degenerate = (requests(11, 100, saturating=True) + requests(111, 60))[146]
    ticks = (
        sequence
        + requests(172, 40, saturating=True)
        + requests(173, 20, torque=False)
        + [degenerate, *sequence[:5]]
    )
    for constraints in (ContactConstraints(f_min=5.0), CONSTRAINT_SETS["default"]):
        c_dist, model_dist = pair(QPSettings(constraints=constraints))
        for request in ticks:
            a, b = c_dist.solve(request), model_dist.solve(request)
            assert a.status == b.status
            assert (a.iterations, a.active_constraints) == (b.iterations, b.active_constraints)
            assert a.forces.tobytes() == b.forces.tobytes()
            assert a.slack == b.slack or (np.isnan(a.slack) and np.isnan(b.slack))
            x_c, x_model = c_dist.last_solver_output.x, model_dist.last_solver_output.x
            assert (x_c is None) == (x_model is None)
            if x_c is not None:
                assert x_c.tobytes() == x_model.tobytes()


def test_a_push_run_logs_the_same_bytes_on_either_interface(monkeypatch) -> None:
    """A 40 N s push that takes a step (shapes change in single support) through the C API
    and through daqp.Model: every logged signal the same bits."""
    scenario = load_scenario(SCENARIOS / "push_back_40Ns_qp.yaml")
    scenario = scenario.model_copy(update={"duration": 2.2})
    direct = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    monkeypatch.setattr(qp_module, "C_API_AVAILABLE", False)
    through_model = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    assert direct.summary.steps == through_model.summary.steps == 1
    for name, signal in direct.log.signals.items():
        assert signal.tobytes() == through_model.log.signals[name].tobytes(), name


def test_a_failed_setup_refuses_to_solve() -> None:
    """A Hessian that is not positive definite fails DAQP's setup, as in daqp.Model; the
    workspace then raises instead of solving on freed memory, and is freed safely."""
    n = 3
    H, f = -np.eye(n), np.zeros(n)
    A = np.ones((1, n))
    upper, lower = np.ones(1), -np.ones(1)
    sense = np.zeros(1, dtype=np.intc)
    model_flag, _ = daqp.Model().setup(H, f, A, upper, lower, sense)
    work = daqp_c.DaqpWorkspace(
        daqp_c.ProblemArrays(H, f, A, upper, lower), sense.copy(), 1e-10, 1000
    )
    assert work.setup_flag == model_flag < 0
    with pytest.raises(RuntimeError, match="setup failed"):
        work.solve(0)
    del work
    gc.collect()


def test_an_infeasible_problem_gives_daqp_models_exitflag() -> None:
    """x0 + x1 >= 2 with x0, x1 <= 0.5: infeasible; both interfaces say so alike."""
    H, f = np.eye(2), np.zeros(2)
    A = np.array([[1.0, 1.0]])
    upper = np.array([0.5, 0.5, 1e30])
    lower = np.array([-1e30, -1e30, 2.0])
    sense = np.zeros(3, dtype=np.intc)
    model = daqp.Model()
    model.setup(H, f, A, upper, lower, sense.copy())
    _, _, model_exitflag, _ = model.solve()
    work = daqp_c.DaqpWorkspace(
        daqp_c.ProblemArrays(H, f, A, upper, lower), sense.copy(), 1e-6, 10000
    )
    exitflag, _, _ = work.solve(0)
    assert exitflag == model_exitflag < 0


def test_updated_arrays_are_read_in_place() -> None:
    """A tick writes into the arrays set up and names them in the mask: the answer moves."""
    H, f = np.eye(2), np.array([-1.0, -1.0])
    A = np.array([[1.0, 0.0]])
    upper, lower = np.array([0.25]), np.array([-1e30])
    sense = np.zeros(1, dtype=np.intc)
    work = daqp_c.DaqpWorkspace(daqp_c.ProblemArrays(H, f, A, upper, lower), sense, 1e-10, 1000)
    assert work.solve(0)[0] == 1
    np.testing.assert_allclose(work.x, [0.25, 1.0], atol=1e-12)
    f[:] = [-0.1, -2.0]
    upper[:] = 0.5
    assert work.solve(daqp_c.UPDATE_V | daqp_c.UPDATE_D)[0] == 1
    np.testing.assert_allclose(work.x, [0.1, 2.0], atol=1e-12)


def test_a_workspace_is_not_copied_with_its_pointers() -> None:
    """A pickled or copied workspace would point into this process's memory: refused."""
    import copy
    import pickle

    H, f = np.eye(2), np.zeros(2)
    work = daqp_c.DaqpWorkspace(
        daqp_c.ProblemArrays(H, f, np.ones((1, 2)), np.ones(1), -np.ones(1)),
        np.zeros(1, dtype=np.intc),
        1e-10,
        1000,
    )
    for duplicate in (pickle.dumps, copy.copy, copy.deepcopy):
        with pytest.raises(TypeError, match="C pointers"):
            duplicate(work)
