"""Time the contact-force distributions: closed form, QP build, QP solvers.

Usage:
    .venv/bin/python benchmarks/distribution.py [--n 300] [--seed 0] [--json out.json]

Two request sets of double support (two 0.15 m x 0.10 m soles, 4 corners each: 8
points, 24 force variables) with a dense (15, 24) torque map:

- "sequence": what a 1 kHz controller produces: a few stances, each held for 50 ticks
  while the desired GAF and CoP drift smoothly (warm starts and cached hulls apply);
- "independent": every request a new random stance and command (worst case for warm
  starts; the hulls are recomputed every call).

Per call it prints the median, 90th percentile and maximum [us] of: the closed form
(eq. 15, the package's compiled ``closed_form_forces``), the support polygon of the
request's points, the QP build alone, every solver on the same prebuilt QPs (copies;
proxsuite reused with warm start, DAQP through one reused ``daqp.Model``, which then
compares each copy's Hessian with its own, about a microsecond that the
``QPDistribution`` path, reusing one array, skips; and every solver installed for
qpsolvers), and the full ``QPDistribution.solve`` (build, solve, post-check), each also
as a median ratio to the closed form measured in the same run (the machine is shared:
compare ratios).

Then "support changes": double and single support by turns, 6 ticks each, every stance
new. ``QPDistribution.solve`` on the ticks that change the QP's shape, with each shape's
arrays and DAQP workspace kept (the package, session 11) and made anew at each change
(the code before, subclassed here), in the same run, and their ratio.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import platform
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import qpsolvers

from wbc.distribution.closed_form import closed_form_forces
from wbc.distribution.constraints import CopRows
from wbc.distribution.polygon import support_polygon
from wbc.distribution.qp import (
    DaqpBackend,
    ProxsuiteBackend,
    QPDistribution,
    QpsolversBackend,
    SolverBackend,
)
from wbc.distribution.qp_problem import (
    DAQP_DIRECT,
    ForceQP,
    ForceQPBuilder,
    QPSettings,
    ShapeArrays,
)
from wbc.distribution.types import DistributionRequest, TorqueMap

SOLE = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])
N_JOINTS = 15
#: qpsolvers solvers too slow for a few hundred calls to be worth waiting for.
SKIP_SLOW = ("cvxopt", "ecos", "scs", "gurobi", "mosek", "cplex")


def stance(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """8 corner points of two soles, relative to their centre; foot index per point."""
    half = np.array([rng.uniform(-0.08, 0.08), rng.uniform(0.08, 0.16)])
    points = []
    for centre in (half, -half):
        a = rng.uniform(-0.4, 0.4)
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        points.append(np.column_stack([SOLE @ rot.T + centre, np.zeros(4)]))
    return np.vstack(points), np.repeat([0, 1], 4)


def torque_map(rng: np.random.Generator) -> TorqueMap:
    """Dense (15, 24) map, lever arms ~0.1 m: ~40 N m at body weight, limits 150 N m."""
    return TorqueMap(
        force_to_torque=rng.normal(0.0, 0.1, (N_JOINTS, 24)),
        tau_bias=rng.normal(0.0, 5.0, N_JOINTS),
        effort_limit=np.full(N_JOINTS, 150.0),
    )


def command(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    gaf = np.array([rng.uniform(-150, 150), rng.uniform(-150, 150), rng.uniform(500, 1200)])
    return gaf, rng.uniform(-0.06, 0.06, 2)


def sequence_requests(rng: np.random.Generator, n: int, hold: int = 50) -> list:
    out: list[DistributionRequest] = []
    while len(out) < n:
        points, feet = stance(rng)
        tm = torque_map(rng)
        gaf0, cop0 = command(rng)
        mu = float(rng.uniform(0.4, 1.0))
        phase = rng.uniform(0, 2 * np.pi, 4)
        for i in range(hold):
            t = i * 1e-3
            wobble = np.sin(2 * np.pi * np.array([1.3, 0.7, 1.1, 0.9]) * t + phase)
            gaf = gaf0 + np.array([40.0, 40.0, 80.0]) * wobble[:3]
            cop = cop0 + 0.01 * wobble[2:]
            jitter = 1e-5 * np.sin(2 * np.pi * 5 * t)  # kinematics noise on the points
            out.append(DistributionRequest(points + jitter, feet, gaf, cop, mu, tm))
    return out[:n]


def independent_requests(rng: np.random.Generator, n: int) -> list:
    out: list[DistributionRequest] = []
    for _ in range(n):
        points, feet = stance(rng)
        gaf, cop = command(rng)
        mu = float(rng.uniform(0.4, 1.0))
        out.append(DistributionRequest(points, feet, gaf, cop, mu, torque_map(rng)))
    return out


def stepping_requests(rng: np.random.Generator, n: int, hold: int = 6) -> list:
    """A controller that steps: double support and single support (the first foot's 4
    points, its torque map's columns) by turns, each held `hold` ticks; every stance
    new, so the double support hulls differ, their shapes (edge counts) repeat."""
    out: list[DistributionRequest] = []
    while len(out) < n:
        points, feet = stance(rng)
        tm = torque_map(rng)
        gaf, cop = command(rng)
        single = DistributionRequest(
            points[:4],
            feet[:4],
            gaf,
            points[:4, :2].mean(axis=0),
            0.7,
            tm._replace(force_to_torque=tm.force_to_torque[:, :12].copy()),
        )
        for request in (DistributionRequest(points, feet, gaf, cop, 0.7, tm), single):
            for i in range(hold):
                drift = np.array([3.0 * i, -2.0 * i, 5.0 * math.sin(i)])
                out.append(request._replace(gaf_des=request.gaf_des + drift))
    return out[:n]


class NewShapeBuilder(ForceQPBuilder):
    """The builder allocating every new shape's arrays (as before session 11)."""

    def _arrays_of(self, key: tuple, cop: CopRows) -> ShapeArrays:
        self._shapes.clear()
        return super()._arrays_of(key, cop)


class NewShapeBackend(DaqpBackend):
    """DaqpBackend setting a workspace up at every change of shape (as before)."""

    def _switch(self, shape: tuple[int, int, int, int, int]) -> None:
        self._shapes.clear()
        super()._switch(shape)


def run_support_changes(reqs: list, settings: QPSettings, hold: int = 6) -> dict:
    """QPDistribution.solve on the ticks that change the shape, with each shape's arrays
    and workspace kept (the package) and made anew (the baseline), in the same run."""
    rows: dict[str, dict] = {}
    for name in ("made anew at each change", "kept per shape"):
        dist = QPDistribution(settings)
        if name.startswith("made"):
            dist = QPDistribution(settings, NewShapeBackend(settings))
            dist._builder = NewShapeBuilder(settings)
        times = time_calls(dist.solve, reqs)
        change = times[::hold][2:]  # the first two changes meet new shapes in both
        usual = np.delete(times, np.arange(0, len(times), hold))
        rows[name] = {
            "change_median_us": float(np.median(change)),
            "change_p90_us": float(np.percentile(change, 90)),
            "usual_median_us": float(np.median(usual)),
        }
    kept, anew = rows["kept per shape"], rows["made anew at each change"]
    kept["change_ratio_to_anew"] = kept["change_median_us"] / anew["change_median_us"]
    print(f"\nsupport changes: {len(reqs)} requests, double and single support by turns")
    print(f"{'shape arrays and DAQP workspace':38s} {'change med':>10s} {'p90':>9s} {'usual':>9s}")
    for name, row in rows.items():
        print(
            f"{name:38s} {row['change_median_us']:10.1f} {row['change_p90_us']:9.1f} "
            f"{row['usual_median_us']:9.1f}"
        )
    print(f"{'kept / made anew, support changes':38s} {kept['change_ratio_to_anew']:10.2f}")
    return rows


def time_calls(fn: Callable, args: Sequence) -> np.ndarray:
    """Wall time of fn(a) for each a [us], after one untimed warm-up pass."""
    for a in args[: min(20, len(args))]:
        fn(a)
    times = np.empty(len(args))
    gc_was = gc.isenabled()
    gc.disable()
    try:
        clock = time.perf_counter
        for i, a in enumerate(args):
            t0 = clock()
            fn(a)
            times[i] = clock() - t0
    finally:
        if gc_was:
            gc.enable()
    return times * 1e6


def frozen_qps(reqs: Sequence[DistributionRequest], settings: QPSettings) -> list[ForceQP]:
    """The requests' QPs in independent arrays (the builder reuses its own)."""
    builder = ForceQPBuilder(settings)
    out = []
    for r in reqs:
        qp = builder.build(r)
        arrays = ("P", "q", "stacked", "h", "b", "lb", "ub")
        out.append(qp._replace(**{f: getattr(qp, f).copy() for f in arrays}))
    return out


def backends(settings: QPSettings) -> dict[str, Callable[[], SolverBackend]]:
    out: dict[str, Callable[[], SolverBackend]] = {
        "proxsuite (reused, warm)": lambda: ProxsuiteBackend(settings),
        "daqp direct (warm)": lambda: DaqpBackend(settings),
    }
    for name in qpsolvers.available_solvers:
        if name in SKIP_SLOW:
            continue
        s = QPSettings(solver=name, constraints=settings.constraints)
        out[f"qpsolvers:{name}"] = lambda s=s: QpsolversBackend(s)
    return out


def run_set(label: str, reqs: list, settings: QPSettings) -> dict:
    rows: dict[str, dict] = {}

    def record(name: str, times: np.ndarray, **extra) -> None:
        rows[name] = {
            "median_us": float(np.median(times)),
            "p90_us": float(np.percentile(times, 90)),
            "max_us": float(times.max()),
            **extra,
        }

    record("closed form (eq. 15)", time_calls(closed_form_forces, reqs))
    record("support polygon", time_calls(lambda r: support_polygon(r.contact_points), reqs))
    builder = ForceQPBuilder(settings)
    record("QP build", time_calls(builder.build, reqs))
    qps = frozen_qps(reqs, settings)
    reference = None
    for name, make in backends(settings).items():
        backend = make()
        outputs = []
        times = time_calls(lambda qp, b=backend, o=outputs: o.append(b.solve(qp)), qps)
        outputs = outputs[-len(qps) :]
        xs = [o.x if o.converged and o.x is not None else None for o in outputs]
        if name.startswith("daqp direct"):
            reference = xs
        iterations = float(np.median([o.iterations for o in outputs]))
        record(name, times, failures=sum(x is None for x in xs), iterations=iterations, _xs=xs)
    for solver in ("proxsuite", DAQP_DIRECT):
        dist = QPDistribution(QPSettings(solver=solver, constraints=settings.constraints))
        outcomes: list = []
        times = time_calls(lambda r, d=dist, o=outcomes: o.append(d.solve(r).status.name), reqs)
        statuses = Counter(outcomes[-len(reqs) :])
        record(f"QPDistribution.solve [{solver}]", times, statuses=dict(statuses))
    # Agreement with DAQP (exact active set) on the same QPs [N].
    for row in rows.values():
        xs = row.pop("_xs", None)
        if xs is None or reference is None:
            continue
        diffs = [np.abs(a - b).max() for a, b in zip(xs, reference, strict=True) if a is not None]
        row["max_diff_vs_daqp_N"] = float(max(diffs)) if diffs else None
    base = rows["closed form (eq. 15)"]["median_us"]
    for row in rows.values():
        row["ratio_to_closed_form"] = row["median_us"] / base
    print(f"\n{label}: {len(reqs)} requests, 8 points, 24 forces, torque map (15, 24)")
    print(f"{'':38s} {'median us':>10s} {'p90 us':>9s} {'max us':>9s} {'x closed':>9s}  notes")
    for name, row in rows.items():
        notes = []
        if row.get("failures"):
            notes.append(f"{row['failures']} failed")
        if row.get("iterations"):
            notes.append(f"{row['iterations']:.0f} it")
        if row.get("max_diff_vs_daqp_N") is not None and "daqp direct" not in name:
            notes.append(f"max |f - f_daqp| {row['max_diff_vs_daqp_N']:.1e} N")
        if "statuses" in row:
            notes.append(", ".join(f"{k} {v}" for k, v in row["statuses"].items()))
        print(
            f"{name:38s} {row['median_us']:10.1f} {row['p90_us']:9.1f} {row['max_us']:9.0f} "
            f"{row['ratio_to_closed_form']:9.1f}  {'; '.join(notes)}"
        )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="requests per set")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    args = parser.parse_args(argv)
    settings = QPSettings()
    rng = np.random.default_rng(args.seed)
    results = {
        "machine": {"python": sys.version.split()[0], "platform": platform.platform()},
        "n": args.n,
        "seed": args.seed,
        "sets": {
            "sequence": run_set("sequence", sequence_requests(rng, args.n), settings),
            "independent": run_set("independent", independent_requests(rng, args.n), settings),
        },
        "support_changes": run_support_changes(stepping_requests(rng, args.n), settings),
    }
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=2))
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
