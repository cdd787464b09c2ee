"""Two runs of one scenario side by side, compare.md and compare.png: the closed form (eqs.
13-15) against the QP, or the scenario as written against `preset: paper`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wbc.config.scenario import DistributionKind, ScenarioConfig
from wbc.runner.outputs import begin_set, write_atomic, write_text_atomic
from wbc.runner.run import RunResult, run_scenario

COMPARE_MARKER = "compare.md"
"""The file that marks a comparison's directory complete, written last."""

ROWS: tuple[tuple[str, str, str], ...] = (
    # (summary key, label, format; a list's items each in it)
    ("distribution", "distribution", "{}"),
    ("recovered", "recovered", "{}"),
    ("fallen", "fallen", "{}"),
    ("simulated_s", "simulated [s]", "{:.3f}"),
    ("steps", "steps", "{}"),
    ("trigger_times_s", "trigger times [s]", "{:.3f}"),
    ("touchdown_times_s", "touchdown times [s]", "{:.3f}"),
    ("step_lengths_m", "step lengths [m]", "{:.2f}"),
    ("final_stance", "final soles (x, y, z) [m]", "{:+.2f}"),
    ("clean", "clean (a real robot would survive it)", "{}"),
    ("clean_failures", "  clean bounds broken", "{}"),
    ("max_joint_excess_deg", "  largest joint excess past its range [deg]", "{:.1f}"),
    ("peak_foot_force_over_weight", "  peak one-foot force / weight", "{:.2f}"),
    ("max_loaded_foot_slide_m", "  largest slide of a loaded foot [m]", "{:.4f}"),
    ("max_loaded_foot_slide_loaded_s", "    its foot loaded at [s]", "{:.3f}"),
    ("max_loaded_foot_slide_at_s", "    largest at [s]", "{:.3f}"),
    ("max_landing_speed_m_s", "  fastest landing, horizontal [m/s]", "{:.2f}"),
    ("max_landing_sink_m_s", "  fastest landing, down [m/s]", "{:.2f}"),
    ("posture_back_after_s", "posture back after the last touchdown or push [s]", "{:.2f}"),
    ("max_base_tilt_deg", "largest base tilt [deg]", "{:.1f}"),
    ("ticks", "ticks", "{}"),
    ("ticks_negative_normal", "ticks with a pulling (negative) normal force", "{}"),
    ("worst_negative_normal_n", "  worst pulling force [N]", "{:.1f}"),
    ("ticks_outside_friction_cone", "ticks outside the friction cone", "{}"),
    ("worst_friction_excess_n", "  worst tangential excess [N]", "{:.1f}"),
    ("ticks_cop_outside_polygon", "ticks with the CoP outside the support polygon", "{}"),
    ("worst_cop_outside_m", "  worst CoP excess [m]", "{:.4f}"),
    ("ticks_foot_cop_outside_sole", "ticks with a foot's CoP outside its sole", "{}"),
    ("worst_foot_cop_outside_m", "  worst foot CoP excess [m]", "{:.4f}"),
    ("ticks_torque_beyond_limit", "ticks with a torque beyond its limit", "{}"),
    ("worst_torque_excess_nm", "  worst torque excess [N m]", "{:.1f}"),
    ("gaf_error_rms_n", "GAF tracking error, RMS [N]", "{:.3g}"),
    ("gaf_error_max_n", "GAF tracking error, worst [N]", "{:.3g}"),
    ("cop_error_rms_m", "CoP tracking error, RMS [m]", "{:.3g}"),
    ("cop_error_max_m", "CoP tracking error, worst [m]", "{:.3g}"),
    ("grf_minus_desired_rms_n", "measured minus desired foot force, RMS [N]", "{:.1f}"),
    ("grf_minus_desired_max_n", "measured minus desired foot force, worst [N]", "{:.1f}"),
    ("peak_torque_nm", "peak applied torque [N m]", "{:.1f}"),
    ("max_com_error_m", "max CoM error [m]", "{:.4f}"),
    ("distribution_fallbacks", "QP fallbacks", "{}"),
    ("controller_tick_us_median", "controller tick, median [us]", "{:.0f}"),
    ("controller_tick_us_p90", "controller tick, p90 [us]", "{:.0f}"),
    ("controller_tick_us_max", "controller tick, largest [us]", "{:.0f}"),
    ("realtime_factor", "real-time factor", "{:.2f}"),
)


@dataclass(frozen=True)
class Arm:
    """One run of a comparison.

    Attributes:
        label: its column heading and legend entry.
        directory: its run's directory under the comparison's.
        scenario: what it runs.
        distribution: the distribution it runs with, or None for the scenario's own.
        colour: its colour in compare.png.
    """

    label: str
    directory: str
    scenario: ScenarioConfig
    distribution: DistributionKind | None
    colour: str


def distribution_arms(scenario: ScenarioConfig) -> tuple[Arm, Arm]:
    """The closed form and the QP on `scenario` (the default comparison)."""
    return (
        Arm(
            "closed form (eqs. 13-15)",
            "closed-form",
            scenario,
            DistributionKind.CLOSED_FORM,
            "tab:red",
        ),
        Arm("QP", "qp", scenario, DistributionKind.QP, "tab:blue"),
    )


def preset_arms(
    scenario: ScenarioConfig, under_preset: ScenarioConfig, name: str
) -> tuple[Arm, Arm]:
    """`scenario` as written against the same file loaded under the preset `name`."""
    return (
        Arm("as written", "as-written", scenario, None, "tab:blue"),
        Arm(f"preset: {name}", f"preset-{name}", under_preset, None, "tab:red"),
    )


@dataclass
class Comparison:
    """The runs, by their arm's label, and where the report went."""

    runs: dict[str, RunResult]
    report: Path
    figure: Path


def _cell(value: object, fmt: str) -> str:
    """One table cell: '-' for none, a list's items joined, a mapping's as name (value)."""
    if value is None:
        return "-"
    if isinstance(value, list):
        return ", ".join(fmt.format(v) for v in value) or "-"
    if isinstance(value, dict):
        return "; ".join(f"{name} ({_cell(v, fmt)})" for name, v in value.items())
    return fmt.format(value)


def table(summaries: dict[str, dict]) -> str:
    """The side-by-side markdown table of the summaries (by column heading)."""
    labels = list(summaries)
    lines = ["| | " + " | ".join(labels) + " |", "| --- |" + " ---: |" * len(labels)]
    for key, label, fmt in ROWS:
        values = [_cell(summaries[name].get(key), fmt) for name in labels]
        lines.append(f"| {label} | " + " | ".join(values) + " |")
    return "\n".join(lines)


def compare(
    scenario: ScenarioConfig,
    scenario_dir: Path,
    out_dir: Path,
    arms: tuple[Arm, ...] | None = None,
) -> Comparison:
    """Run each arm (default: `distribution_arms(scenario)`) and write the report under
    `out_dir`.

    The scenario is deterministic, so every run sees the same push at the same instant.
    compare.md marks the directory complete: the old one is removed before the runs, the
    new one written last (wbc.runner.outputs); each run's own directory is a set of its own.

    Raises:
        KeyboardInterrupt: a run was interrupted (its directory holds its log so far); the
            comparison is not written.
        Exception: what an exception of the code that stopped a run raised (its directory
            holds its log so far; `RunResult.failure`); the comparison is not written.
    """
    arms = distribution_arms(scenario) if arms is None else arms
    begin_set(out_dir, COMPARE_MARKER)
    runs: dict[str, RunResult] = {}
    for arm in arms:
        run = run_scenario(arm.scenario, scenario_dir, out_dir / arm.directory, arm.distribution)
        runs[arm.label] = run
        if run.summary.interrupted:  # Ctrl-C in its tick loop: the run kept its log
            raise KeyboardInterrupt
        if run.failure is not None:  # a bug stopped it: its log is kept, no comparison
            raise run.failure
    summaries = {label: run.summary.to_json_dict() for label, run in runs.items()}
    report = out_dir / COMPARE_MARKER
    figure = out_dir / "compare.png"
    directories = ", ".join(f"`{out_dir / arm.directory}`" for arm in arms)
    text = [
        f"# {scenario.name}: " + " vs ".join(arm.label for arm in arms),
        "",
        scenario.description.strip(),
        "",
        "Constraint counts audit the *desired* contact forces each run commanded,",
        "against the physical constraints (true friction cone, polygon without margin, effort",
        f"limits), beyond {1e-6:g}. Runs: {directories}.",
        "",
        table(summaries),
        "",
    ]
    for label, summary in summaries.items():
        if summary["error"]:
            text.append(f"- {label} run stopped: {summary['error']}")
    mu = scenario.floor.friction
    plotted = [(runs[arm.label], arm.label, arm.colour) for arm in arms]
    write_atomic(figure, lambda path: plot_comparison(plotted, path, mu))
    write_text_atomic(report, "\n".join(text).rstrip() + "\n")
    return Comparison(runs=runs, report=report, figure=figure)


def plot_comparison(runs: list[tuple[RunResult, str, str]], path: Path, mu: float) -> None:
    """Four panels over time, each (run, label, colour): what the desired forces ask of
    physics, and where the CoM went."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for result, label, colour in runs:
        log = result.log
        t = log["t"]
        forces = log["contact_forces_des"]
        fz = forces[:, :, 2]
        ft = np.linalg.norm(forces[:, :, :2], axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(fz > 0.0, ft / (mu * fz), np.where(ft > 0.0, np.inf, 0.0))
        axes[0, 0].plot(t, np.nanmin(fz, axis=1), color=colour, lw=1, label=label)
        axes[0, 1].plot(t, np.nanmax(ratio, axis=1), color=colour, lw=1, label=label)
        axes[1, 0].plot(t, log["com"][:, 0], color=colour, lw=1, label=f"{label} x_C")
        axes[1, 0].plot(t, log["com"][:, 1], color=colour, lw=1, ls="--", label=f"{label} y_C")
        axes[1, 1].plot(t, np.max(np.abs(log["tau_commanded"]), axis=1), color=colour, lw=1)
    axes[0, 0].axhline(0.0, color="k", lw=0.8)
    axes[0, 0].set_ylabel("smallest desired normal force [N]")
    axes[0, 1].axhline(1.0, color="k", lw=0.8)
    axes[0, 1].set_ylim(0.0, 3.0)
    axes[0, 1].set_ylabel("worst |f_t| / (mu f_z)  (>1: slips)")
    axes[1, 0].set_ylabel("CoM [m]")
    axes[1, 1].set_ylabel("largest |commanded torque| [N m]")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=7, ncol=2)
    axes[1, 0].set_xlabel("time [s]")
    axes[1, 1].set_xlabel("time [s]")
    fig.suptitle(" vs ".join(label for _, label, _ in runs) + ": desired contact forces")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
