"""The QP's arrays and DAQP's models of each shape are kept across support changes.

A step changes the QP's shape twice (the release: one foot's points; the touchdown: both
feet's). The builder keeps each shape's arrays, and makes those of each foot alone with
the first shape of two feet; the DAQP backend keeps a model per shape, set up ahead for
those. What that must not change: the QP's bytes (against arrays made new) and DAQP's
answers (against a model set up anew at every change).
"""

from __future__ import annotations

import numpy as np
import pytest
from qp_requests import CONSTRAINT_SETS, sample_request

from wbc.distribution.problem import MAX_SHAPES, ForceQP, ForceQPBuilder
from wbc.distribution.qp import QPDistribution
from wbc.distribution.settings import QPSettings
from wbc.distribution.solvers import DaqpBackend, SolverOutput
from wbc.distribution.types import DistributionRequest, ForceDistribution

ARRAYS = ("P", "q", "rows", "limits_lower", "limits_upper", "sense")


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


class NewModelBackend(DaqpBackend):
    """DaqpBackend that sets a new model up at every change of shape."""

    def solve(self, qp: ForceQP) -> SolverOutput:
        if qp is not self._last:
            self._models.clear()
        return super().solve(qp)

    def prepare(self, qp: ForceQP) -> None:
        pass


def test_a_shape_met_again_reuses_its_arrays_with_the_bytes_of_new_ones() -> None:
    settings = QPSettings()
    builder = ForceQPBuilder(settings)
    first: dict[int, np.ndarray] = {}
    for request in alternating_supports(31):
        qp = builder.build(request)
        rows = first.setdefault(len(request.contact_points), qp.rows)
        assert qp.rows is rows  # the shape's own arrays, not new ones
        fresh = ForceQPBuilder(settings).build(request)
        for name in ARRAYS:
            assert getattr(qp, name).tobytes() == getattr(fresh, name).tobytes(), name
    assert sorted(first) == [4, 8]


@pytest.mark.parametrize("name", ["default", "fmin_hexagon", "half_friction"])
def test_a_kept_model_taken_up_again_answers_as_a_new_one(name: str) -> None:
    """Forces, iterations and the whole primal x, bit for bit, tick for tick; each shape's
    model set up once."""
    settings = QPSettings(constraints=CONSTRAINT_SETS[name])
    kept, new = QPDistribution(settings), QPDistribution(settings, NewModelBackend(settings))
    for request in alternating_supports(32):
        assert_same_answers(kept.solve(request), new.solve(request))
        assert kept.last_output is not None and new.last_output is not None
        assert kept.last_output.x.tobytes() == new.last_output.x.tobytes()
    backend = kept._backend
    assert isinstance(backend, DaqpBackend)
    assert len(backend._models) == 2
    assert len({id(model) for _, model in backend._models.values()}) == 2


class WarmBackend(DaqpBackend):
    """DaqpBackend that takes a kept model up without the cold restart: only its rows
    updated, as on the usual tick."""

    def solve(self, qp: ForceQP) -> SolverOutput:
        kept = self._models.get(qp.shape)
        if qp is not self._last and kept is not None and kept[0] is qp:
            self._last, self._model = qp, kept[1]
        return super().solve(qp)


def test_without_the_cold_restart_a_kept_model_starts_warm() -> None:
    """The restart (`update(sense=...)`) is what makes the test above hold: a kept model
    taken up without it starts from its old working set, and its iterations differ from
    a new model's on some ticks."""
    settings = QPSettings()
    warm, new = (
        QPDistribution(settings, WarmBackend(settings)),
        QPDistribution(settings, NewModelBackend(settings)),
    )
    differ = 0
    for request in alternating_supports(32):
        differ += warm.solve(request).iterations != new.solve(request).iterations
    assert differ > 0


def test_each_foot_alone_is_made_with_the_first_shape_of_two_feet() -> None:
    """The first double-support request makes the single-support arrays and DAQP model
    too; the first single-support request takes them up, with a new one's answers."""
    rng = np.random.default_rng(33)
    double = sample_request(rng, double=True, torque=True, cop_inside=True)
    single = sample_request(rng, double=False, torque=True, cop_inside=True)
    dist, fresh = QPDistribution(), QPDistribution()
    dist.solve(double)
    backend = dist._backend
    assert isinstance(backend, DaqpBackend)
    shapes = dict(dist._builder._shapes)
    assert sorted(shape.n_points for shape in shapes) == [4, 8]
    assert len(backend._models) == 2 and not dist._builder.prepared
    prepared_qp, prepared_model = next(v for s, v in backend._models.items() if s.n_points == 4)
    assert_same_answers(dist.solve(single), fresh.solve(single))
    assert dist.last_qp is prepared_qp and backend._model is prepared_model


def test_the_builder_keeps_the_last_max_shapes() -> None:
    """A shape beyond MAX_SHAPES pushes out the one used longest ago (shapes here: torque
    maps of 1, 2, ... joints)."""
    builder = ForceQPBuilder(QPSettings())
    base = sample_request(np.random.default_rng(34), double=False, torque=True, cop_inside=True)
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
    rows = [builder.build(request).rows for request in shapes]
    assert len(builder._shapes) == MAX_SHAPES
    assert builder.build(shapes[-1]).rows is rows[-1]
    assert builder.build(shapes[2]).rows is rows[2]
    assert builder.build(shapes[0]).rows is not rows[0]  # pushed out: made again
    # Made again, shapes[0] pushed out the one used longest ago: shapes[3], not shapes[2]
    # (used since).
    assert builder.build(shapes[2]).rows is rows[2]
    assert builder.build(shapes[3]).rows is not rows[3]


def test_the_model_reads_the_limits_in_place() -> None:
    """The backend updates a model with the rows only (the limits' arrays are the ones it
    was set up on, read in place): a tick whose limits alone changed is solved on them."""
    rng = np.random.default_rng(35)
    request = sample_request(rng, double=True, torque=True, cop_inside=False)
    dist = QPDistribution()
    first = dist.solve(request)
    qp = dist.last_qp
    tm = request.torque_map
    assert tm is not None and qp is not None
    # Tighten the effort limits below the torques just planned, above the bias torques
    # (no slack: the same shape): new upper and lower limits, the same rows.
    tau = tm.tau_bias + tm.force_to_torque @ first.forces.ravel()
    limit = np.maximum(np.abs(tm.tau_bias) + 1.0, 0.9 * np.abs(tau))
    assert np.any(limit < np.abs(tau))
    tight = request._replace(torque_map=tm._replace(effort_limit=limit))
    second = dist.solve(tight)
    assert dist.last_qp is qp  # the same shape's arrays, the model only updated
    fresh = QPDistribution().solve(tight)
    assert np.abs(tm.tau_bias + tm.force_to_torque @ second.forces.ravel()).max() > 0.0
    assert np.all(np.abs(tm.tau_bias + tm.force_to_torque @ second.forces.ravel()) <= limit + 1e-6)
    np.testing.assert_allclose(second.forces, fresh.forces, rtol=0, atol=1e-6)
