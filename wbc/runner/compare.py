"""Closed form (eqs. 13-15) against the QP on one scenario: compare.md and compare.png."""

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
    # (summary key, label, format)
    ("recovered", "recovered", "{}"),
    ("fallen", "fallen", "{}"),
    ("steps", "steps", "{}"),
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


@dataclass
class Comparison:
    """The two runs and where the report went."""

    closed_form: RunResult
    qp: RunResult
    report: Path
    figure: Path


def table(closed_form: dict, qp: dict) -> str:
    """The side-by-side markdown table of two summaries."""
    lines = ["| | closed form (eqs. 13-15) | QP |", "| --- | ---: | ---: |"]
    for key, label, fmt in ROWS:
        values = []
        for summary in (closed_form, qp):
            value = summary.get(key)
            values.append("-" if value is None else fmt.format(value))
        lines.append(f"| {label} | {values[0]} | {values[1]} |")
    return "\n".join(lines)


def compare(scenario: ScenarioConfig, scenario_dir: Path, out_dir: Path) -> Comparison:
    """Run `scenario` with each distribution and write the report under `out_dir`.

    The scenario is deterministic, so both runs see the same push at the same instant.
    compare.md marks the directory complete: the old one is removed before the runs, the
    new one written last (wbc.runner.outputs); each run's own directory is a set of its own.

    Raises:
        KeyboardInterrupt: a run was interrupted (its directory holds its log so far); the
            comparison is not written.
    """
    begin_set(out_dir, COMPARE_MARKER)
    runs = {}
    for kind in (DistributionKind.CLOSED_FORM, DistributionKind.QP):
        runs[kind] = run_scenario(scenario, scenario_dir, out_dir / kind.value, kind)
        if runs[kind].summary.interrupted:  # Ctrl-C in its tick loop: the run kept its log
            raise KeyboardInterrupt
    closed_form, qp = runs[DistributionKind.CLOSED_FORM], runs[DistributionKind.QP]
    cf_summary, qp_summary = closed_form.summary.to_json_dict(), qp.summary.to_json_dict()
    report = out_dir / COMPARE_MARKER
    figure = out_dir / "compare.png"
    text = [
        f"# {scenario.name}: closed-form vs QP contact-force distribution",
        "",
        scenario.description.strip(),
        "",
        "Constraint counts audit the *desired* contact forces each distribution commanded,",
        "against the physical constraints (true friction cone, polygon without margin, effort",
        f"limits), beyond {1e-6:g}. Runs: `{out_dir / 'closed-form'}`, `{out_dir / 'qp'}`.",
        "",
        table(cf_summary, qp_summary),
        "",
    ]
    for name, summary in (("closed form", cf_summary), ("QP", qp_summary)):
        if summary["error"]:
            text.append(f"- {name} run stopped: {summary['error']}")
    mu = scenario.floor.friction
    write_atomic(figure, lambda path: plot_comparison(closed_form, qp, path, mu))
    write_text_atomic(report, "\n".join(text).rstrip() + "\n")
    return Comparison(closed_form=closed_form, qp=qp, report=report, figure=figure)


def plot_comparison(closed_form: RunResult, qp: RunResult, path: Path, mu: float) -> None:
    """Four panels over time, both distributions: what the desired forces ask of physics."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for result, label, colour in ((closed_form, "closed form", "tab:red"), (qp, "QP", "tab:blue")):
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
    fig.suptitle("closed form (red) vs QP (blue): desired contact forces")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
