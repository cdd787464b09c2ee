"""plot.png in the layout of the paper's Fig. 4/6: CoP, CoM and feet against time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from wbc.runner.log import RunLog
from wbc.runner.summary import RunSummary


def plot_run(log: RunLog, summary: RunSummary, path: Path) -> None:
    """x and y of CoP (actual, desired), CoM and both soles; normal GRF per foot."""
    t = log["t"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for axis, (ax, label) in enumerate(zip(axes[:2], ("x", "y"), strict=True)):
        ax.plot(t, log["cop"][:, axis], color="tab:green", lw=1, label=f"{label}_P")
        ax.plot(t, log["cop_des"][:, axis], color="tab:orange", lw=1, ls="--", label=f"{label}_P.d")
        ax.plot(t, log["com"][:, axis], color="tab:red", lw=1.5, label=f"{label}_C")
        ax.plot(t, log["foot_left"][:, axis], color="tab:blue", lw=1, label=f"{label} left sole")
        ax.plot(
            t, log["foot_right"][:, axis], color="tab:purple", lw=1, label=f"{label} right sole"
        )
        ax.set_ylabel(f"{label} [m]")
        ax.legend(loc="upper right", fontsize=7, ncol=5)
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
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=7, ncol=4)
    ax.grid(alpha=0.3)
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
