"""The QP's arrays and DAQP's workspace of each shape are kept across support changes.

A step changes the QP's shape twice (the release: one foot's points; the touchdown: both
feet's), and the hull of two feet gains or loses an edge as they move. The builder keeps
each shape's arrays and the DAQP backend each shape's workspace, so a shape met before is
taken up again without allocating or setting up. What that must not change: the QP's
bytes (against arrays made new) and DAQP's answers (against a workspace set up anew,
which is what the backend did before it kept them).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_qp_distribution import CONSTRAINT_SETS, sample_request

import wbc.distribution.qp as qp_module
from wbc.distribution.qp import DaqpBackend, QPDistribution
from wbc.distribution.qp_problem import (
    MAX_SHAPES,
    ForceQPBuilder,
    QPSettings,
    build_force_qp,
)
from wbc.distribution.types import DistributionRequest, ForceDistribution

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

ARRAYS = ("P", "q", "stacked", "h", "b", "lb", "ub")


def alternating_supports(seed: int, rounds: int = 4, ticks: int = 6) -> list[DistributionRequest]:
    """Double support, then single support, again and again, the command drifting: the
    shapes of a controller that steps `rounds` times."""
    rng = np.random.default_rng(seed)
    double = sample_request(rng, double=True, torque=True, cop_inside=True)
    single = sample_request(rng, double=False, torque=True, cop_inside=True)
    out = []
    for r in range(rounds):
        for base in (double, single):
            for i in range(ticks):
                drift = np.array([5.0 * (i + r), -4.0 * i, 8.0 * np.sin(i + r)])
                out.append(base._replace(gaf_des=base.gaf_des + drift))
    return out


def assert_same_answers(a: ForceDistribution, b: ForceDistribution) -> None:
    """The same status, iterations, active set and forces, bit for bit."""
    assert (a.status, a.iterations, a.active_constraints) == (
        b.status,
        b.iterations,
        b.active_constraints,
    )
    assert a.forces.tobytes() == b.forces.tobytes()


class ForgetfulBackend(DaqpBackend):
    """DaqpBackend that sets a workspace up anew at every change of shape."""

    def _switch(self, shape: tuple[int, int, int, int, int]) -> None:
        self._shapes.clear()
        super()._switch(shape)


def test_a_shape_met_again_reuses_its_arrays_with_the_bytes_of_new_ones() -> None:
    settings = QPSettings()
    builder = ForceQPBuilder(settings)
    first: dict[int, np.ndarray] = {}
    for request in alternating_supports(31):
        qp = builder.build(request)
        k = request.contact_points.shape[0]
        stacked = first.setdefault(k, qp.stacked)
        assert qp.stacked is stacked  # the shape's own arrays, not new ones
        fresh = build_force_qp(request, settings)
        assert qp.layout == fresh.layout
        for name in ARRAYS:
            assert getattr(qp, name).tobytes() == getattr(fresh, name).tobytes(), name
    assert sorted(first) == [4, 8]


@pytest.mark.parametrize("name", ["default", "fmin_hexagon", "half_friction"])
def test_a_restarted_workspace_answers_as_a_new_one(name: str) -> None:
    """Forces, iterations and the whole primal x, bit for bit, tick for tick."""
    settings = QPSettings(constraints=CONSTRAINT_SETS[name])
    kept, forgetful = QPDistribution(settings), QPDistribution(settings, ForgetfulBackend(settings))
    for request in alternating_supports(32):
        assert_same_answers(kept.solve(request), forgetful.solve(request))
        x_kept, x_new = kept.last_solver_output.x, forgetful.last_solver_output.x
        assert x_kept.tobytes() == x_new.tobytes()
    # Both shapes' workspaces were kept, and each was set up once: taken up again, the
    # one of double support is the object made at the first tick.
    backend = kept._backend
    assert len(backend._shapes) == 2
    models = [state.model for state in backend._shapes.values()]
    assert all(model is not None for model in models)
    assert len({id(model) for model in models}) == 2


def test_without_the_restart_a_kept_workspace_starts_warm(monkeypatch) -> None:
    """The restart is what makes the test above hold: a kept workspace that is not
    restarted starts from its old working set, and its iterations differ from a new
    workspace's on some ticks."""

    def warm(self) -> None:
        self._fresh = False

    monkeypatch.setattr(qp_module._CWorkspace, "restart", warm)
    settings = QPSettings()
    kept, forgetful = QPDistribution(settings), QPDistribution(settings, ForgetfulBackend(settings))
    differ = 0
    for request in alternating_supports(32):
        differ += kept.solve(request).iterations != forgetful.solve(request).iterations
    assert differ > 0


def test_the_builder_keeps_the_last_max_shapes() -> None:
    """A shape beyond MAX_SHAPES pushes out the one used longest ago (shapes here: torque
    maps of 1, 2, ... joints)."""
    builder = ForceQPBuilder(QPSettings())
    base = sample_request(np.random.default_rng(34), double=True, torque=True, cop_inside=True)
    tm = base.torque_map
    assert tm is not None
    shapes = [
        base._replace(
            torque_map=tm._replace(
                force_to_torque=tm.force_to_torque[:1].repeat(na, axis=0),
                tau_bias=np.zeros(na),
                effort_limit=np.full(na, 1e4),
            )
        )
        for na in range(1, MAX_SHAPES + 3)
    ]
    stacked = [builder.build(request).stacked for request in shapes]
    assert len(builder._shapes) == MAX_SHAPES
    assert builder.build(shapes[-1]).stacked is stacked[-1]
    assert builder.build(shapes[2]).stacked is stacked[2]
    assert builder.build(shapes[0]).stacked is not stacked[0]  # pushed out: made again
    # Made again, shapes[0] pushed out the one used longest ago: shapes[3], not shapes[2]
    # (used since).
    assert builder.build(shapes[2]).stacked is stacked[2]
    assert builder.build(shapes[3]).stacked is not stacked[3]


def test_shapes_taken_from_another_distribution_change_no_answer() -> None:
    """A distribution handed a twin's shapes (as by tasks/warm_up.py) answers as a new one,
    and its first support changes take up the handed arrays and workspaces."""
    settings = QPSettings()
    twin, taker, fresh = (QPDistribution(settings) for _ in range(3))
    ticks = alternating_supports(35)
    for request in alternating_supports(36, rounds=1):  # the twin's own stances
        twin.solve(request)
    handed = dict(twin._builder._shapes)
    assert taker.take_shapes(twin)
    assert not twin._builder._shapes and not twin._backend._shapes
    for request in ticks:
        assert_same_answers(taker.solve(request), fresh.solve(request))
    assert all(taker._builder._shapes[key] is arrays for key, arrays in handed.items())
    with pytest.raises(ValueError, match="settings differ"):
        taker.take_shapes(QPDistribution(QPSettings(constraints=CONSTRAINT_SETS["fmin_hexagon"])))
