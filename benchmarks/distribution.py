"""Time the contact-force distributions on the requests of a closed-loop run.

Usage:
    .venv/bin/python benchmarks/distribution.py [--scenario scenarios/side_push_step.yaml]
        [--repeat 3] [--json out.json]

The scenario is run once with the QP, its controller's distribution requests recorded
(arrays copied). They are then replayed, per distribution: the closed form (eq. 15, the
baseline every ratio is taken against, measured in the same run) and the QP with DAQP
(the default) and with proxsuite, each two ways: one request object per point count with
its arrays rewritten in place every tick (as the controller asks), and a new request
object every tick. Printed per way, median [us] and ratio to the closed form: every tick,
the double-support ticks, the single-support ticks, the ticks whose point count changed
(support changes: the release of a step, a touchdown) and the first tick (a new
distribution; numba's kernels loaded). Then every backend on copies of the QPs, each a
new QP object (so DAQP sets a model up for each, as ``daqp.solve`` does; proxsuite
updates its one object): median [us] and the largest force difference from the QP
distribution's [N].
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import qpsolvers

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.distribution.qp import QPDistribution
from wbc.distribution.settings import DAQP_DIRECT, PROXSUITE, QPSettings
from wbc.distribution.solvers import make_backend
from wbc.distribution.types import DistributionRequest, TorqueMap
from wbc.runner import run

REPO = Path(__file__).resolve().parents[1]
#: qpsolvers solvers too slow for a few thousand calls to be worth waiting for.
SKIP_SLOW = ("cvxopt", "ecos", "scs", "gurobi", "mosek", "cplex", "osqp", "clarabel")


def record(path: Path) -> tuple[list[tuple], QPSettings]:
    """The distribution requests of a closed-loop QP run of the scenario (copies), and
    its QP settings."""
    scenario = load_scenario(path)
    seen: list[tuple] = []
    make_setup = run.make_setup

    def recording_setup(*args, **kwargs):
        setup = make_setup(*args, **kwargs)
        solve = setup.controller.distribution.solve

        def recorded(request: DistributionRequest):
            tm = request.torque_map
            assert tm is not None  # the controller always maps forces to torques
            arrays = (request.contact_points, request.foot_of_point, request.gaf_des)
            seen.append((*(np.array(a) for a in (*arrays, request.cop_des, *tm)), request.mu))
            return solve(request)

        setup.controller.distribution.solve = recorded
        return setup

    run.make_setup = recording_setup
    try:
        result = run.run_scenario(scenario, path.parent, None, DistributionKind.QP)
        if result.failure is not None:
            raise result.failure
    finally:
        run.make_setup = make_setup
    return seen, run.make_distribution(DistributionKind.QP, scenario.controller.qp).settings


def as_request(arrays: tuple) -> DistributionRequest:
    points, feet, gaf, cop, T, bias, limit, mu = arrays
    return DistributionRequest(points, feet, gaf, cop, mu, TorqueMap(T, bias, limit))


def in_place(recorded: list[tuple]) -> list[DistributionRequest]:
    """One request object per point count, its arrays rewritten before each of its ticks
    (the rewrite is done by `replay`, untimed): the objects, tick after tick."""
    objects: dict[int, DistributionRequest] = {}
    out = []
    for arrays in recorded:
        k = arrays[0].shape[0]
        if k not in objects:
            objects[k] = as_request((*(np.array(a) for a in arrays[:7]), arrays[7]))
        out.append(objects[k])
    return out


def replay(solve: Callable, requests: list, recorded: list[tuple], rewrite: bool) -> np.ndarray:
    """Wall time of solve on each request [us] (the in-place rewrite untimed)."""
    times = np.empty(len(requests))
    clock = time.perf_counter
    gc.disable()
    try:
        for i, request in enumerate(requests):
            if rewrite:
                tm = request.torque_map
                held = (request.contact_points, request.foot_of_point, request.gaf_des)
                for a, b in zip((*held, request.cop_des, *tm), recorded[i][:7], strict=True):
                    a[...] = b
            start = clock()
            solve(request)
            times[i] = clock() - start
    finally:
        gc.enable()
    return times * 1e6


def figures(times: np.ndarray, k: np.ndarray) -> dict[str, float]:
    change = np.flatnonzero(np.diff(k) != 0) + 1
    rows = {"all": times, "double support": times[k > 4], "single support": times[k <= 4]}
    rows["support changes"] = times[change]
    out = {name: float(np.median(t)) for name, t in rows.items() if t.size}
    out["first tick"] = float(times[0])
    return out


def run_distributions(recorded: list[tuple], settings: QPSettings, repeat: int) -> dict:
    """Median figures of each distribution and way, the smallest of `repeat` replays."""
    k = np.array([a[0].shape[0] for a in recorded])
    new_objects = [as_request(a) for a in recorded]
    makers: dict[str, Callable] = {
        "closed form (eq. 15)": ClosedFormDistribution,
        f"QP [{DAQP_DIRECT}]": lambda: QPDistribution(settings),
        f"QP [{PROXSUITE}]": lambda: QPDistribution(
            dataclasses.replace(settings, solver=PROXSUITE)
        ),
    }
    rows: dict[str, dict] = {}
    for name, make in makers.items():
        for way, requests, rewrite in (
            ("in place", in_place(recorded), True),
            ("new objects", new_objects, False),
        ):
            best: dict[str, float] = {}
            for _ in range(repeat):  # a new distribution each time: its first tick too
                row = figures(replay(make().solve, requests, recorded, rewrite), k)
                best = {key: min(best.get(key, np.inf), value) for key, value in row.items()}
            rows[f"{name}, {way}"] = best
    for name, row in rows.items():
        base = rows["closed form (eq. 15), " + name.rsplit(", ", 1)[1]]
        row["ratio"] = {key: value / base[key] for key, value in row.items() if key in base}
    return rows


def run_solvers(recorded: list[tuple], settings: QPSettings) -> dict:
    """Every backend on copies of the QPs of the recorded requests."""
    dist = QPDistribution(settings)
    qps, reference = [], []
    for arrays in recorded:
        out = dist.solve(as_request(arrays))
        qp = dist.last_qp
        assert qp is not None
        n, lower, upper = qp.q.shape[0], qp.limits_lower.copy(), qp.limits_upper.copy()
        arrays = {f: getattr(qp, f).copy() for f in ("P", "q", "rows", "sense")}
        views = {"lb": lower[:n], "lower": lower[n:], "ub": upper[:n], "upper": upper[n:]}
        qps.append(qp._replace(**arrays, **views, limits_lower=lower, limits_upper=upper))
        reference.append(out.forces.ravel())
    names = [DAQP_DIRECT, PROXSUITE]
    names += [s for s in qpsolvers.available_solvers if s not in SKIP_SLOW]
    rows = {}
    for name in names:
        backend = make_backend(dataclasses.replace(settings, solver=name))
        outputs: list = []
        times = replay(lambda qp, b=backend, o=outputs: o.append(b.solve(qp)), qps, [], False)
        diffs = [
            float(np.abs(o.x[: f.size] - f).max())
            for o, f in zip(outputs, reference, strict=True)
            if o.converged and o.x is not None
        ]
        rows[name] = {
            "median_us": float(np.median(times)),
            "failed": len(outputs) - len(diffs),
            "max_diff_vs_daqp_n": max(diffs) if diffs else None,
        }
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios/side_push_step.yaml")
    parser.add_argument("--repeat", type=int, default=3, help="replays; the smallest median")
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    recorded, settings = record(args.scenario)
    k = np.array([a[0].shape[0] for a in recorded])
    print(
        f"{args.scenario.name}: {len(recorded)} requests, {np.sum(k > 4)} of double support, "
        f"{np.sum(k <= 4)} single, {np.count_nonzero(np.diff(k))} support changes"
    )
    distributions = run_distributions(recorded, settings, args.repeat)
    keys = ["all", "double support", "single support", "support changes", "first tick"]
    print(f"\nmedian us (x closed form, same way)  {'  '.join(f'{key:>22s}' for key in keys)}")
    for name, row in distributions.items():
        cells = [
            f"{row[key]:11.1f} ({row['ratio'][key]:6.1f}x)" if key in row else " " * 22
            for key in keys
        ]
        print(f"{name:36s} {'  '.join(cells)}")
    solvers = run_solvers(recorded, settings)
    print("\nbackends on copies of the QPs   median us    failed   max |f - f_daqp| N")
    for name, row in solvers.items():
        diff = row["max_diff_vs_daqp_n"]
        diff = "-" if diff is None else f"{diff:.1e}"
        print(f"{name:32s} {row['median_us']:9.1f} {row['failed']:9d}   {diff}")
    if args.json is not None:
        machine = {"python": sys.version.split()[0], "platform": platform.platform()}
        payload = {"machine": machine, "distributions": distributions, "solvers": solvers}
        args.json.write_text(json.dumps(payload, indent=2))
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
