"""The per-tick log of a run: preallocated arrays, first axis time, saved as log.npz.

Everything here is a deterministic function of the scenario. Wall-clock timings are
kept apart (timing.npz) so the same scenario gives the same log.npz, bit for bit.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np

from tasks.stepping import Phase

PHASE_NAMES = {int(phase): phase.name.lower() for phase in Phase}
"""Phase codes of the `phase` signal (tasks.stepping.Phase), e.g. 0: double_support."""


def float_signals(n_actuated: int, n_points: int, nq: int, nv: int) -> dict[str, tuple[int, ...]]:
    """Shape of one tick of every float signal, in the order `RunLog.record` takes them."""
    return {
        "t": (),
        "com": (3,),
        "com_vel": (3,),
        "com_des": (3,),
        "cop": (2,),
        "cop_des": (2,),
        "cop_des_unlimited": (2,),
        "gaf_des": (3,),
        "grf_left": (3,),
        "grf_right": (3,),
        "contact_forces_des": (n_points, 3),
        "contact_points": (n_points, 3),
        "foot_left": (3,),
        "foot_right": (3,),
        "support_centre": (3,),
        "base_position": (3,),
        "qpos": (nq,),
        "qvel": (nv,),
        "swing_target": (3,),
        "tau": (n_actuated,),
        "tau_commanded": (n_actuated,),
        "qp_slack": (),
    }


INT_SIGNALS = {
    "phase": np.int8,
    "distribution_status": np.int8,
    "qp_iterations": np.int32,
    "qp_active_constraints": np.int32,
}
"""Integer signals (one value per tick) and their dtypes; phase and status are -1 unset."""


class RunLog:
    """Arrays for every logged signal (shapes in docs/outputs.md).

    The float signals are column blocks of one (n_ticks, width) table, so that a tick is
    recorded by writing one row (`record`); `signals` holds views of the table shaped per
    signal, and the integer signals.
    """

    def __init__(self, n_ticks: int, n_actuated: int, n_points: int, nq: int, nv: int) -> None:
        self.n = 0
        shapes = float_signals(n_actuated, n_points, nq, nv)
        sizes = [math.prod(shape) for shape in shapes.values()]
        self.width = sum(sizes)
        self.table = np.full((n_ticks, self.width), np.nan)
        self.signals: dict[str, np.ndarray] = {}
        start = 0
        for (name, shape), size in zip(shapes.items(), sizes, strict=True):
            view = self.table[:, start : start + size].view()
            view.shape = (n_ticks, *shape)  # raises rather than copy: a view of the table
            self.signals[name] = view
            start += size
        for name, dtype in INT_SIGNALS.items():
            unset = -1 if name in ("phase", "distribution_status") else 0
            self.signals[name] = np.full(n_ticks, unset, dtype=dtype)
        self._int_arrays = tuple(self.signals[name] for name in INT_SIGNALS)
        self.timing: dict[str, np.ndarray] = {
            "controller_tick_us": np.full(n_ticks, np.nan),
            "distribution_solve_us": np.full(n_ticks, np.nan),
            "distribution_call_us": np.full(n_ticks, np.nan),
        }

    def record(
        self, i: int, floats: tuple[np.ndarray | tuple[float], ...], ints: tuple[int, ...]
    ) -> None:
        """Tick i: every float signal in `float_signals` order (a scalar as a 1-tuple),
        then the integer signals in `INT_SIGNALS` order."""
        row = np.concatenate(floats, axis=None)
        if row.shape[0] != self.width:
            raise ValueError(f"a log row has {row.shape[0]} values, the layout {self.width}")
        self.table[i] = row
        for array, value in zip(self._int_arrays, ints, strict=True):
            array[i] = value
        self.n = i + 1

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
