"""The LIPM capture-point bound of a stance, and the sweep's outputs: envelope.json,
envelope.md, envelope.png.

Bound (linear inverted pendulum, no step, no angular momentum): a push of impulse J gives
the CoM a velocity v = J/M; the instantaneous capture point x + v/omega, omega = sqrt(g/z_C),
must stay inside the support polygon. Along a direction u, with d(u) the distance from the
CoM's ground projection to the polygon's edge, the largest such impulse is
J_bound(u) = M omega d(u).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wbc.config.robot import load_robot
from wbc.config.scenario import ScenarioConfig
from wbc.distribution.polygon import convex_hull
from wbc.errors import ConfigError
from wbc.runner.outputs import begin_set, write_atomic, write_text_atomic
from wbc.runner.survival import BOUNDS
from wbc.sweep.config import Sweep
from wbc.sweep.driver import SweepRun

ROUND = 9

WORLD_BODY = "world"
"""MuJoCo's name of body 0, which a push cannot act on."""

ENVELOPE_MARKER = "envelope.json"
"""The file that marks a sweep's outputs complete, written last (wbc.runner.outputs)."""


@dataclass(frozen=True)
class StanceBound:
    """What the bound needs of a stance: mass, CoM, support polygon (world frame)."""

    mass: float
    gravity: float
    com: tuple[float, float, float]
    polygon: tuple[tuple[float, float], ...]
    """Convex hull of the sole corner points, counter-clockwise [m]."""

    @property
    def omega(self) -> float:
        return math.sqrt(self.gravity / self.com[2])

    def edge_distance(self, direction_deg: float) -> float:
        """Distance from the CoM ground projection to the polygon edge along a direction [m]."""
        return edge_distance(np.array(self.com[:2]), np.array(self.polygon), direction_deg)

    def impulse(self, direction_deg: float) -> float:
        """J_bound = M omega d [N s]."""
        return self.mass * self.omega * self.edge_distance(direction_deg)


def edge_distance(origin: np.ndarray, polygon: np.ndarray, direction_deg: float) -> float:
    """Distance along the ray from `origin` (inside the convex `polygon`) to its boundary."""
    angle = math.radians(direction_deg)
    u = np.array([math.cos(angle), math.sin(angle)])
    best = math.inf
    for k in range(len(polygon)):
        a, b = polygon[k], polygon[(k + 1) % len(polygon)]
        e = b - a
        det = u[0] * (-e[1]) + u[1] * e[0]  # solve origin + t u = a + s e
        if abs(det) < 1e-15:
            continue
        r = a - origin
        t = (r[0] * (-e[1]) + r[1] * e[0]) / det
        s = (u[0] * r[1] - u[1] * r[0]) / det
        if t >= 0.0 and -1e-12 <= s <= 1.0 + 1e-12:
            best = min(best, t)
    return float(best)


def stance_bound(scenario: ScenarioConfig, scenario_dir: Path, bodies: set[str]) -> StanceBound:
    """Solve the scenario's stance (wbc.model.stance) and read the sole corners from the
    pinocchio model. Also checks that the push `bodies` exist (ConfigError)."""
    import pinocchio as pin

    from wbc.model.robot_model import RobotModel
    from wbc.model.stance import solve_stance

    robot_config = load_robot(scenario.robot, relative_to=scenario_dir)
    robot = RobotModel(robot_config)
    for body in sorted(bodies):
        # MuJoCo's world body is not the robot's (pinocchio names it "universe").
        if body == WORLD_BODY or not robot.has_body(body):
            raise ConfigError(f"push.body: {body!r} is not a body of {robot_config.name}")
    stance = scenario.stance or robot_config.nominal_stance
    q = solve_stance(robot, stance)
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    com = pin.centerOfMass(model, data, q)
    corners = np.array([data.oMf[f].translation for frames in robot.contact_frames for f in frames])
    floor = float(np.mean(corners[:, 2]))
    hull = convex_hull(corners[:, :2])
    return StanceBound(
        mass=robot.total_mass,
        gravity=float(np.linalg.norm(model.gravity.linear)),
        com=(float(com[0]), float(com[1]), float(com[2] - floor)),
        polygon=tuple((float(x), float(y)) for x, y in hull),
    )


def bounds_of(sweep: Sweep) -> dict[str, StanceBound]:
    """The bound of each variant's stance (variants sharing a stance share the solve)."""
    solved: dict[str, StanceBound] = {}
    out = {}
    for variant, scenario in sweep.variants.items():
        body, _ = sweep.push_body(variant)
        stance_key = json.dumps([scenario.robot, scenario.model_dump(mode="json")["stance"]])
        if stance_key not in solved:
            bodies = {sweep.push_body(v)[0] for v in sweep.variants}
            solved[stance_key] = stance_bound(scenario, sweep.scenario_dir, bodies | {body})
        out[variant] = solved[stance_key]
    return out


def r(x: float | None) -> float | None:
    return None if x is None else round(float(x), ROUND)


def envelope(run: SweepRun, bounds: dict[str, StanceBound]) -> dict:
    """The envelope as a JSON-able dict (no timing: identical for any backend)."""
    sweep = run.sweep
    cfg = sweep.config
    variants = []
    first_bound = next(iter(bounds.values()))
    for v in cfg.variants:
        bound = bounds[v.name]
        scenario = sweep.variants[v.name]
        body, point = sweep.push_body(v.name)
        rows = []
        for d in cfg.direction_angles():
            b = run.bisections[(v.name, d)]
            best = b.largest_recovered
            j_bound = bound.impulse(d)
            failing = next(
                (
                    rec
                    for (j, _), rec in zip(b.runs, run.records[(v.name, d)], strict=True)
                    if j == b.failing
                ),
                None,
            )
            failing_fell = None if failing is None else bool(failing.get("fallen"))
            # What a first failing run broke, if it recovered (criterion clean)
            broken = (
                list(failing.get("clean_failures") or [])
                if failing is not None and failing.get("recovered")
                else None
            )
            rows.append(
                {
                    "direction_deg": d,
                    "largest_recovered_Ns": r(best),
                    "delta_v_mps": r(best / bound.mass) if best is not None else None,
                    "first_failing_Ns": r(b.failing),
                    "first_failing_fell": failing_fell,
                    "first_failing_clean_failures": broken,
                    "censored": b.censored,
                    "bound_Ns": r(j_bound),
                    "ratio_to_bound": r(best / j_bound) if best is not None and j_bound else None,
                    "non_monotone": [
                        {"failed_Ns": f, "recovered_Ns": ok} for f, ok in b.non_monotone
                    ],
                    "runs": [
                        {
                            "impulse_Ns": j,
                            "success": ok,
                            "recovered": bool(rec.get("recovered")),
                            "clean": bool(rec.get("clean")),
                            "fallen": bool(rec.get("fallen")),
                            "steps": int(rec.get("steps", 0)),
                            "error": rec.get("error"),
                        }
                        for (j, ok), rec in zip(b.runs, run.records[(v.name, d)], strict=True)
                    ],
                }
            )
        ratios = [row["ratio_to_bound"] for row in rows if row["ratio_to_bound"] is not None]
        variants.append(
            {
                "name": v.name,
                "stepping": scenario.controller.stepping.enabled,
                "distribution": scenario.controller.distribution.value,
                "body": body,
                "point": list(point),
                "overrides": v.overrides,
                "mean_ratio_to_bound": r(sum(ratios) / len(ratios)) if ratios else None,
                "directions": rows,
            }
        )
    return {
        "sweep": sweep.name,
        "description": cfg.description,
        "base": str(cfg.base),
        "assumption": "recover/fail is monotone in the impulse (bisection); "
        "runs contradicting it are listed under non_monotone",
        "complete": not run.interrupted,
        "criterion": cfg.criterion,
        "push": cfg.push.model_dump(mode="json"),
        "impulse": cfg.impulse.model_dump(mode="json"),
        "duration_s": sweep.base.duration,
        "mass_kg": r(first_bound.mass),
        "bound": {
            name: {
                "formula": "J = M * omega * d(direction), omega = sqrt(g / z_C)",
                "com_height_m": r(b.com[2]),
                "omega_1ps": r(b.omega),
                "com_xy_m": [r(b.com[0]), r(b.com[1])],
                "support_polygon_m": [[r(x), r(y)] for x, y in b.polygon],
                "per_direction": [
                    {
                        "direction_deg": d,
                        "edge_distance_m": r(b.edge_distance(d)),
                        "impulse_Ns": r(b.impulse(d)),
                        "velocity_mps": r(b.impulse(d) / b.mass),
                    }
                    for d in cfg.direction_angles()
                ],
            }
            for name, b in bounds.items()
        },
        "non_monotone_cells": sum(
            1 for v in variants for row in v["directions"] if row["non_monotone"]
        ),
        "runs": sum(len(b.runs) for b in run.bisections.values()),
        "variants": variants,
    }


BROKEN_CODES = dict(zip(BOUNDS, "JTFSBP", strict=True))
"""envelope.md's letter for each `clean` bound a first failing run broke."""


def fmt(x: float | None, spec: str = ".1f") -> str:
    return "-" if x is None else format(x, spec)


def markdown(env: dict) -> str:
    """envelope.md: one row per direction, per variant J_max (dv) / first failing / ratio."""
    names = [v["name"] for v in env["variants"]]
    first = env["variants"][0]["name"]
    lines = [
        f"# Push-recovery envelope: {env['sweep']}",
        "",
        f"Push on `{env['push']['body']}` at t = {env['push']['start']} s, varying the "
        f"{env['push']['vary']}; impulse bisected in [{env['impulse']['lower']}, "
        f"{env['impulse']['upper']}] N s to {env['impulse']['resolution']} N s; "
        f"{env['runs']} runs of {env['duration_s']:g} s; M = {env['mass_kg']:.1f} kg; "
        f"criterion `{env['criterion']}`.",
        "",
        "Each cell: largest recovered impulse [N s] (CoM velocity change [m/s]) / first "
        "failing impulse [N s] (`*`: it did not fall but had not settled by the end of "
        "the run; letters: it recovered but broke these `clean` bounds, J joint range, "
        "T torque limit, F foot force, S loaded foot's slide, B base tilt, P posture) / "
        "ratio to the LIPM capture-point bound. `>=` marks a variant that recovered at the "
        "upper bound.",
        "",
        "| direction [deg] | LIPM bound [N s] | " + " | ".join(names) + " |",
        "| ---: | ---: | " + " | ".join("---" for _ in names) + " |",
    ]
    bound_rows = env["bound"][first]["per_direction"]
    for k, brow in enumerate(bound_rows):
        cells = []
        for v in env["variants"]:
            row = v["directions"][k]
            prefix = ">=" if row["censored"] == "upper" else ""
            flag = " (non-monotone)" if row["non_monotone"] else ""
            broken = row.get("first_failing_clean_failures")
            if broken is not None:  # recovered, not clean
                unsettled = " " + "".join(BROKEN_CODES.get(name, "?") for name in broken)
            else:
                unsettled = "*" if row["first_failing_fell"] is False else ""
            cells.append(
                f"{prefix}{fmt(row['largest_recovered_Ns'])} ({fmt(row['delta_v_mps'], '.2f')})"
                f" / {fmt(row['first_failing_Ns'])}{unsettled}"
                f" / {fmt(row['ratio_to_bound'], '.2f')}{flag}"
            )
        lines.append(
            f"| {brow['direction_deg']:g} | {brow['impulse_Ns']:.1f} | " + " | ".join(cells) + " |"
        )
    lines.append(
        "| mean ratio | | "
        + " | ".join(fmt(v["mean_ratio_to_bound"], ".2f") for v in env["variants"])
        + " |"
    )
    b = env["bound"][first]
    lines += [
        "",
        f"Bound: J = M omega d, omega = sqrt(g / z_C) = {b['omega_1ps']:.3f} 1/s at "
        f"z_C = {b['com_height_m']:.3f} m; d = distance from the CoM ground projection "
        f"({b['com_xy_m'][0]:.3f}, {b['com_xy_m'][1]:.3f}) m to the edge of the support "
        "polygon (sole corners of the solved stance).",
    ]
    if env["non_monotone_cells"]:
        lines.append(
            f"\n**Non-monotone evidence in {env['non_monotone_cells']} cell(s)**: see "
            "envelope.json (non_monotone)."
        )
    if not env["complete"]:
        lines.append("\n**Incomplete** (interrupted): rerun the sweep to resume.")
    return "\n".join(lines) + "\n"


def plot(env: dict, path: Path) -> None:
    """envelope.png: polar plot, one curve per variant and the LIPM bound (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 8))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")  # forward (+x) up, left (+y) to the left

    def closed(values: list[float]) -> list[float]:
        return [*values, values[0]]

    curves: dict[tuple, list[str]] = {}  # variants sharing a stance share the bound
    for name, b in env["bound"].items():
        key = tuple((p["direction_deg"], p["impulse_Ns"]) for p in b["per_direction"])
        curves.setdefault(key, []).append(name)
    for key, names in curves.items():
        theta = [math.radians(d) for d, _ in key]
        label = "LIPM capture-point bound"
        if len(curves) > 1:
            label += f" ({', '.join(names)})"
        ax.plot(closed(theta), closed([j for _, j in key]), "k--", lw=1.5, label=label)
    for v in env["variants"]:
        theta = [math.radians(row["direction_deg"]) for row in v["directions"]]
        values = [row["largest_recovered_Ns"] or 0.0 for row in v["directions"]]
        ax.plot(closed(theta), closed(values), "o-", ms=3, label=v["name"])
    ax.set_title(
        f"{env['sweep']}: largest recovered impulse [N s]\n(0 deg = push forward, "
        "90 deg = to the left)",
        fontsize=10,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=2, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_outputs(env: dict, timing: dict, out_dir: Path) -> None:
    """envelope.md, envelope.png, timing.json, then envelope.json last, as one set
    (`wbc.runner.outputs`: the old envelope.json is removed first, each file renamed into
    place)."""
    begin_set(out_dir, ENVELOPE_MARKER)
    write_text_atomic(out_dir / "envelope.md", markdown(env))
    write_atomic(out_dir / "envelope.png", lambda path: plot(env, path))
    write_text_atomic(out_dir / "timing.json", json.dumps(timing, indent=2) + "\n")
    write_text_atomic(out_dir / ENVELOPE_MARKER, json.dumps(env, indent=2) + "\n")
