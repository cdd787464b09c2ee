"""The per-tick log of a run: preallocated arrays, first axis time, saved as log.npz.

Everything here is a deterministic function of the scenario. Wall-clock timings are
kept apart (timing.npz) so the same scenario gives the same log.npz, bit for bit.

A tick's float signals are written by one compiled call (`write_row`, compiled for the
signatures below when this module is first imported, machine code cached next to this
file): copying some twenty small arrays into the row with numpy, one call each or one
np.concatenate, costs several times more than the copy itself.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numba
import numpy as np
from numba import types
from numba.experimental import structref

from tasks.stepping import Phase
from wbc.kernel_context import ContextType, KernelContext
from wbc.runner.pivot import PIVOT_FORCES, log_pivot

DERIVED_SIGNALS = tuple(PIVOT_FORCES)
"""Signals of log.npz computed from the recorded ones when the log is written
(wbc/runner/pivot.py): the measured and the desired centroidal moment pivot."""

PHASE_NAMES = {int(phase): phase.name.lower() for phase in Phase}
"""Phase codes of the `phase` signal (tasks.stepping.Phase), e.g. 0: double_support."""


def float_signals(n_actuated: int, n_points: int, nq: int, nv: int) -> dict[str, tuple[int, ...]]:
    """Shape of one tick of every float signal, in the order of the log's row (`write_row`)."""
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
        "angular_momentum": (3,),
        "moment_des": (3,),
        "qp_slack": (),
    }


def _row_signature(vector: types.Array, matrix: types.Array) -> types.Signature:
    """write_row's signature with its vectors and matrices of the given array types."""
    return types.int64(
        vector,  # row (width,): out
        types.float64,  # t
        # com, com_vel, com_des, cop, cop_des_local, cop_unlimited_local, gaf_des
        *(vector,) * 7,
        *(matrix,) * 4,  # grf, contact_forces_des, contact_points, soles
        # support_centre, base_position, qpos, qvel, swing_target, tau, tau_commanded,
        # angular_momentum, moment_des
        *(vector,) * 9,
        types.float64,  # qp_slack
    )


# One signature, arrays of any layout (the runner's contiguous ones and views): a second
# one for contiguous arrays, matched exactly, saved about half a microsecond a tick and
# cost the cold first run as much compile time again.
_ROW_SIGNATURES = [_row_signature(types.float64[:], types.float64[:, :])]


@numba.njit(_ROW_SIGNATURES, cache=True, no_cfunc_wrapper=True)
def write_row(
    row,
    t,
    com,
    com_vel,
    com_des,
    cop,
    cop_des_local,
    cop_unlimited_local,
    gaf_des,
    grf,
    contact_forces_des,
    contact_points,
    soles,
    support_centre,
    base_position,
    qpos,
    qvel,
    swing_target,
    tau,
    tau_commanded,
    angular_momentum,
    moment_des,
    qp_slack,
):
    """One tick's float signals into `row`, in `float_signals` order.

    Every argument is that signal's value, except: the desired CoPs come in the frame of
    the support centre, as the balance law gives them, and are logged world (plus
    support_centre[:2]); `grf` (n_feet, 3) holds grf_left and grf_right, `soles` (n_feet,
    3) foot_left and foot_right.

    Returns:
        The number of values the arguments hold, -1 if a desired CoP has more
        coordinates than the support centre; nothing is written unless it is row's
        length.
    """
    if max(cop_des_local.size, cop_unlimited_local.size) > support_centre.size:
        return -1
    # Row order: t, `first`, the two desired CoPs, gaf_des, `matrices`, `last`, qp_slack.
    first = (com, com_vel, com_des, cop)
    matrices = (grf, contact_forces_des, contact_points, soles)
    last = (
        support_centre, base_position, qpos, qvel, swing_target, tau, tau_commanded,
        angular_momentum, moment_des,
    )  # fmt: skip
    size = 2 + cop_des_local.size + cop_unlimited_local.size + gaf_des.size
    for values in first:
        size += values.size
    for values in matrices:
        size += values.size
    for values in last:
        size += values.size
    if size != row.shape[0]:
        return size
    row[0] = t
    k = 1
    for values in first:
        for value in values.flat:
            row[k], k = value, k + 1
    for local in (cop_des_local, cop_unlimited_local):
        for j in range(local.size):
            row[k], k = local[j] + support_centre[j], k + 1
    for value in gaf_des.flat:
        row[k], k = value, k + 1
    for values in matrices:
        for value in values.flat:
            row[k], k = value, k + 1
    for values in last:
        for value in values.flat:
            row[k], k = value, k + 1
    row[k] = qp_slack
    return size


@structref.register
class LogBoundType(ContextType):
    """numba type of `LogBound`."""


class LogBound(KernelContext):
    """`record_tick`'s arrays that stay for a run, bound once (`wbc.kernel_context`), by
    `RunLog.bind_plant`.

    Fields:
        table: the log's (n_ticks, width) float table.
        phase, status, iterations, active: its integer signals (`INT_SIGNALS`).
        controller_tick_us, distribution_solve_us, distribution_call_us: its timings.
        qpos, qvel: MjData's (its buffers never move).
        grf, cop, base_position: the plant's sample buffers (`MujocoPlant.sample`, which
            rewrites them every tick).
    """

    __slots__ = ()


_f8, _f8_2d = types.float64[::1], types.float64[:, ::1]
_LOG_FIELDS = (
    ("table", _f8_2d),
    ("phase", types.int8[::1]),
    ("status", types.int8[::1]),
    ("iterations", types.int32[::1]),
    ("active", types.int32[::1]),
    ("controller_tick_us", _f8),
    ("distribution_solve_us", _f8),
    ("distribution_call_us", _f8),
    ("qpos", _f8),
    ("qvel", _f8),
    ("grf", _f8_2d),
    ("cop", _f8),
    ("base_position", _f8),
)
structref.define_proxy(LogBound, LogBoundType, [name for name, _ in _LOG_FIELDS])
_LOG_BOUND = LogBoundType(list(_LOG_FIELDS))


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _bind_log(*fields):
    """The `LogBound` of `fields`, in the order of `_LOG_FIELDS` (a cached constructor: see
    wbc.kernel_context)."""
    return LogBound(*fields)


def _tick_signature(vector: types.Array, matrix: types.Array) -> types.Signature:
    """record_tick's signature with the controller's vectors and matrices of the given
    array types."""
    return types.int64(
        _LOG_BOUND,
        types.int64,  # i
        types.float64,  # t
        # com, com_vel, com_des, cop_des_local, cop_unlimited_local, gaf_des
        *(vector,) * 6,
        *(matrix,) * 3,  # contact_forces_des, contact_points, soles
        # support_centre, swing_target, tau, tau_commanded, angular_momentum, moment_des
        *(vector,) * 6,
        types.float64,  # qp_slack
        *(types.int64,) * 4,  # phase, status, iterations, active
        *(types.float64,) * 3,  # the three timings [us]
    )


@numba.njit(
    [_tick_signature(types.float64[:], types.float64[:, :])], cache=True, no_cfunc_wrapper=True
)
def record_tick(
    bound,
    i,
    t,
    com,
    com_vel,
    com_des,
    cop_des_local,
    cop_unlimited_local,
    gaf_des,
    contact_forces_des,
    contact_points,
    soles,
    support_centre,
    swing_target,
    tau,
    tau_commanded,
    angular_momentum,
    moment_des,
    qp_slack,
    phase,
    status,
    iterations,
    active,
    controller_tick_us,
    distribution_solve_us,
    distribution_call_us,
):
    """Tick i of a closed loop in one call: `write_row` of the controller's signals given
    and the plant's bound ones, then the integer signals and the timings.

    Returns:
        `write_row`'s size; nothing is written unless it is the table's width.
    """
    size = write_row(
        bound.table[i],
        t,
        com,
        com_vel,
        com_des,
        bound.cop,
        cop_des_local,
        cop_unlimited_local,
        gaf_des,
        bound.grf,
        contact_forces_des,
        contact_points,
        soles,
        support_centre,
        bound.base_position,
        bound.qpos,
        bound.qvel,
        swing_target,
        tau,
        tau_commanded,
        angular_momentum,
        moment_des,
        qp_slack,
    )
    if size != bound.table.shape[1]:
        return size
    bound.phase[i] = phase
    bound.status[i] = status
    bound.iterations[i] = iterations
    bound.active[i] = active
    bound.controller_tick_us[i] = controller_tick_us
    bound.distribution_solve_us[i] = distribution_solve_us
    bound.distribution_call_us[i] = distribution_call_us
    return size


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
        self._phase, self._status, self._iterations, self._active = (
            self.signals[name] for name in INT_SIGNALS
        )
        self.timing: dict[str, np.ndarray] = {
            "controller_tick_us": np.full(n_ticks, np.nan),
            "distribution_solve_us": np.full(n_ticks, np.nan),
            "distribution_call_us": np.full(n_ticks, np.nan),
        }

    def record(self, i: int, floats: tuple, ints: tuple[int, int, int, int]) -> None:
        """Tick i: the float signals as `write_row` takes them after the row, then the
        integer signals in `INT_SIGNALS` order."""
        self.check_row(write_row(self.table[i], *floats))
        phase, status, iterations, active = ints
        self._phase[i] = phase
        self._status[i] = status
        self._iterations[i] = iterations
        self._active[i] = active
        self.n = i + 1

    def check_row(self, size: int) -> None:
        """ValueError unless `size`, what `write_row` (or `record_tick`) returned, is the
        row's width."""
        if size != self.width:
            held = "a CoP longer than the support centre" if size < 0 else f"{size} values"
            raise ValueError(f"a log row has {held}, the layout {self.width}")

    def bind_plant(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        grf: np.ndarray,
        cop: np.ndarray,
        base_position: np.ndarray,
    ) -> LogBound:
        """`record_tick`'s context: this log's arrays and the plant's buffers of the
        signals it logs (MjData's qpos and qvel; the measured GRF, CoP and base position
        of `MujocoPlant.sample`, which it rewrites every tick). After `record_tick(bound,
        i, ...)` the caller sets `n = i + 1`."""
        bound = _bind_log(
            self.table,
            self._phase,
            self._status,
            self._iterations,
            self._active,
            *self.timing.values(),
            qpos,
            qvel,
            grf,
            cop,
            base_position,
        )
        if bound._type != _LOG_BOUND:  # record_tick's signatures take this type only
            raise TypeError(f"RunLog.bind_plant: the arrays make {bound._type}, not {_LOG_BOUND}")
        return bound

    def __getitem__(self, name: str) -> np.ndarray:
        """The recorded part of one signal, or of a derived one (`DERIVED_SIGNALS`)."""
        if name in DERIVED_SIGNALS:
            return log_pivot(self.__getitem__, name)
        return self.signals[name][: self.n]

    def files(self) -> dict[str, dict[str, np.ndarray]]:
        """The arrays of log.npz (the recorded signals, then the derived ones) and
        timing.npz, trimmed to the ticks recorded, by file name
        (`wbc.runner.outputs.write_run_set` writes them)."""
        recorded = {k: v[: self.n] for k, v in self.signals.items()}
        derived = {name: log_pivot(recorded.__getitem__, name) for name in DERIVED_SIGNALS}
        return {
            "log.npz": {**recorded, **derived},
            "timing.npz": {k: v[: self.n] for k, v in self.timing.items()},
        }


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """np.savez_compressed with fixed zip timestamps, so equal arrays give equal bytes."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.ascontiguousarray(array), allow_pickle=False)
