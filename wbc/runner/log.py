"""The per-tick log of a run: preallocated arrays, first axis time, saved as log.npz.

Everything here is a deterministic function of the scenario. Wall-clock timings are
kept apart (timing.npz) so the same scenario gives the same log.npz, bit for bit.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from tasks.stepping import Phase

PHASE_NAMES = {int(phase): phase.name.lower() for phase in Phase}
"""Phase codes of the `phase` signal (tasks.stepping.Phase), e.g. 0: double_support."""


class RunLog:
    """Arrays for every logged signal (shapes in docs/outputs.md)."""

    def __init__(
        self, n_ticks: int, n_actuated: int, n_points: int, nq: int, nv: int
    ) -> None:
        nan = np.nan
        self.n = 0
        self.signals: dict[str, np.ndarray] = {
            "t": np.full(n_ticks, nan),
            "com": np.full((n_ticks, 3), nan),
            "com_vel": np.full((n_ticks, 3), nan),
            "com_des": np.full((n_ticks, 3), nan),
            "cop": np.full((n_ticks, 2), nan),
            "cop_des": np.full((n_ticks, 2), nan),
            "cop_des_unlimited": np.full((n_ticks, 2), nan),
            "gaf_des": np.full((n_ticks, 3), nan),
            "grf_left": np.full((n_ticks, 3), nan),
            "grf_right": np.full((n_ticks, 3), nan),
            "contact_forces_des": np.full((n_ticks, n_points, 3), nan),
            "contact_points": np.full((n_ticks, n_points, 3), nan),
            "foot_left": np.full((n_ticks, 3), nan),
            "foot_right": np.full((n_ticks, 3), nan),
            "support_centre": np.full((n_ticks, 3), nan),
            "base_position": np.full((n_ticks, 3), nan),
            "qpos": np.full((n_ticks, nq), nan),
            "qvel": np.full((n_ticks, nv), nan),
            "swing_target": np.full((n_ticks, 3), nan),
            "tau": np.full((n_ticks, n_actuated), nan),
            "tau_commanded": np.full((n_ticks, n_actuated), nan),
            "phase": np.full(n_ticks, -1, dtype=np.int8),
            "distribution_status": np.full(n_ticks, -1, dtype=np.int8),
            "qp_iterations": np.zeros(n_ticks, dtype=np.int32),
            "qp_active_constraints": np.zeros(n_ticks, dtype=np.int32),
            "qp_slack": np.zeros(n_ticks),
        }
        self.timing: dict[str, np.ndarray] = {
            "controller_tick_us": np.full(n_ticks, nan),
            "distribution_solve_us": np.full(n_ticks, nan),
            "distribution_call_us": np.full(n_ticks, nan),
        }

    def __getitem__(self, name: str) -> np.ndarray:
        """The recorded part of one signal."""
        return self.signals[name][: self.n]

    def save(self, directory: Path) -> None:
        """Write log.npz and timing.npz, trimmed to the ticks recorded."""
        directory.mkdir(parents=True, exist_ok=True)
        write_npz(directory / "log.npz", {k: v[: self.n] for k, v in self.signals.items()})
        write_npz(directory / "timing.npz", {k: v[: self.n] for k, v in self.timing.items()})


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """np.savez_compressed with fixed zip timestamps, so equal arrays give equal bytes."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.ascontiguousarray(array), allow_pickle=False)
