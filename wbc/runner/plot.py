"""plot.png in the layout of the paper's Fig. 4/6: CoP, CMP, CoM and feet against time, then
what the hardware went through: joint margins, torque over limit, foot force over weight."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from wbc.runner.log import RunLog
from wbc.runner.summary import RunSummary
from wbc.runner.survival import Motion


def plot_run(log: RunLog, summary: RunSummary, path: Path, motion: Motion | None = None) -> None:
    """x and y of CoP and CMP (actual, desired; wbc/runner/pivot.py), CoM and both soles;
    normal GRF per foot; with `motion`, a fourth panel: the smallest joint margin, the
    largest torque over its limit and each foot's force over the weight, against the
    `clean` bounds."""
    t = log["t"]
    rows = 3 if motion is None else 4
    fig, axes = plt.subplots(rows, 1, figsize=(8, 3 * rows), sharex=True)
    pivot, pivot_des = log["cmp"], log["cmp_des"]
    for axis, (ax, label) in enumerate(zip(axes[:2], ("x", "y"), strict=True)):
        ax.plot(t, log["cop"][:, axis], color="tab:green", lw=1, label=f"{label}_P")
        ax.plot(t, log["cop_des"][:, axis], color="tab:orange", lw=1, ls="--", label=f"{label}_P.d")
        ax.plot(t, pivot[:, axis], color="tab:cyan", lw=1, label=f"{label} CMP")
        ax.plot(t, pivot_des[:, axis], color="tab:cyan", lw=1, ls="--", label=f"{label} CMP.d")
        ax.plot(t, log["com"][:, axis], color="tab:red", lw=1.5, label=f"{label}_C")
        ax.plot(t, log["foot_left"][:, axis], color="tab:blue", lw=1, label=f"{label} left sole")
        ax.plot(
            t, log["foot_right"][:, axis], color="tab:purple", lw=1, label=f"{label} right sole"
        )
        ax.set_ylabel(f"{label} [m]")
        ax.legend(loc="upper right", fontsize=7, ncol=4)
        ax.grid(alpha=0.3)
    ax = axes[2]
    forces = log["contact_forces_des"]
    half = forces.shape[1] // 2
    for name, grf, des, colour in (
        ("left", log["grf_left"], forces[:, :half, 2], "tab:blue"),
        ("right", log["grf_right"], forces[:, half:, 2], "tab:purple"),
    ):
        ax.plot(t, grf[:, 2], color=colour, lw=1, label=f"GRF z {name}")
        desired = np.where(np.all(np.isnan(des), axis=1), np.nan, np.nansum(des, axis=1))
        ax.plot(t, desired, color=colour, lw=1, ls="--", label=f"desired {name}")
    ax.set_ylabel("normal force [N]")
    ax.legend(loc="upper right", fontsize=7, ncol=4)
    ax.grid(alpha=0.3)
    if motion is not None:
        _hardware_panel(axes[3], motion, summary)
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        for trigger in summary.trigger_times_s:
            ax.axvline(trigger, color="k", lw=0.8, ls=":")
        for touchdown in summary.touchdown_times_s:
            ax.axvline(touchdown, color="k", lw=0.8, ls="-.")
    state = "recovered" if summary.recovered else ("fallen" if summary.fallen else "not recovered")
    fig.suptitle(f"{summary.scenario} ({summary.distribution}): {state}, {summary.steps} steps")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _hardware_panel(ax, motion: Motion, summary: RunSummary) -> None:
    """Smallest joint margin [deg] (negative: past a stop); on the right axis the largest
    |commanded torque| / limit and each foot's measured normal force / weight."""
    margin = motion.joint_margin_deg.min(axis=1) if motion.joint_margin_deg.size else None
    if margin is not None:
        ax.plot(motion.t, margin, color="tab:brown", lw=1, label="smallest joint margin")
    ax.axhline(0.0, color="tab:brown", lw=0.8, ls=":")
    ax.set_ylabel("joint margin [deg]")
    ax.grid(alpha=0.3)
    right = ax.twinx()
    right.plot(motion.t, motion.torque_ratio, color="tab:red", lw=1, label="|torque| / limit")
    for foot, colour in enumerate(("tab:blue", "tab:purple")):
        right.plot(
            motion.t,
            motion.foot_force_over_weight[:, foot],
            color=colour,
            lw=1,
            label=f"{('left', 'right')[foot]} foot force / weight",
        )
    right.axhline(1.0, color="tab:red", lw=0.8, ls=":")
    right.set_yscale("log")
    right.set_ylim(1e-2, max(10.0, 2.0 * float(np.nanmax(motion.torque_ratio, initial=1.0))))
    right.set_ylabel("ratio (log)")
    lines = ax.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    right.legend(lines, [line.get_label() for line in lines], loc="upper right", fontsize=7)
    verdict = (
        "clean"
        if summary.clean
        else "not clean: " + ", ".join(summary.survival.failures or ("not recovered",))
    )
    ax.set_title(verdict, fontsize=8, loc="left")
