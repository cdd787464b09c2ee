"""DAQP's C functions called from compiled code: a tick's update and solve without Python.

`daqp.Model`, DAQP's Python interface, keeps one workspace from tick to tick, as
`DaqpBackend` needs. Each of its calls costs Python around the C work: in the closed loop
of a push run (benchmarks/tick.py's scenario, session 6) `update(f=, A=, bupper=,
blower=)` took 12 us and `solve()` 6.5 us, where the C functions they call
(`daqp_update_ldp`, `daqp_solve`) take about 8 us together. `DaqpWorkspace` holds a
workspace of its own and `update_and_solve` calls the same two C functions from a numba
kernel, on the same arrays in the same order: the answers are DAQP's, bit for bit
(tests/test_daqp_c.py replays a push run's QPs through both).

DAQP's Python wheel exports its C API (the symbols of csrc/src/api.c and utils.c); the
kernels bind them by name (`llvmlite.binding.add_symbol`, `numba.types.ExternalFunction`),
so numba's cache keeps working across processes. What is mirrored here by hand, from
DAQP 0.11.0's csrc/include/types.h and api.h, is only what crosses the boundary:

- `DAQPProblem` (80 bytes), written here once per setup: sizes and the pointers to the
  backend's arrays (H, f, A, bupper, blower, sense);
- `DAQPResult` (64 bytes): the pointers to x and lambda, read back exitflag and iter;
- of `DAQPWorkspace` (328 bytes) only its size, to allocate it, and where its pointer to
  `DAQPSettings` sits (offset 224), to set two settings: primal_tol (byte 0) and
  iter_limit (byte 44). Everything else in the workspace is DAQP's own.

`AVAILABLE` says whether this applies: the C functions are found, the installed daqp is
0.11.0 (the version the mirror was read from; pyproject.toml pins it) and a workspace's
default settings read back where the mirror puts them. Where it does not, `DaqpBackend`
keeps `daqp.Model`.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import time
import weakref
from typing import NamedTuple

import daqp
import llvmlite.binding as llvm
import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

MIRRORED_VERSION = "0.11.0"
"""The daqp release whose headers the layouts below were read from."""

PROBLEM_BYTES = 80
# DAQPProblem: int n, m, ms; then the pointers H, f, A, bupper, blower, sense,
# break_points (8 bytes each from offset 16); int nh (72), problem_type (76).
N_AT, M_AT, MS_AT = 0, 1, 2  # as int32 indices; nh and problem_type stay 0 (a plain QP)
H_AT, F_AT, A_AT, BUPPER_AT, BLOWER_AT, SENSE_AT = 2, 3, 4, 5, 6, 7  # as int64 indices
RESULT_BYTES = 64
# DAQPResult: x (0), lam (8), fval, soft_slack; int exitflag (32), iter (36), nodes.
RESULT_EXITFLAG, RESULT_ITER = 8, 9  # as int32 indices
WORKSPACE_BYTES = 328
SETTINGS_OFFSET = 224  # DAQPWorkspace.settings, a DAQPSettings*
SETTINGS_BYTES = 136
# DAQPSettings: double primal_tol (byte 0); int cycle_tol (40), iter_limit (44).
PRIMAL_TOL_AT = 0  # as a float64 index
CYCLE_TOL_AT, ITER_LIMIT_AT = 10, 11  # as int32 indices
DEFAULT_PRIMAL_TOL, DEFAULT_CYCLE_TOL, DEFAULT_ITER_LIMIT = 1e-6, 10, 10000
UPDATE_RINV, UPDATE_M, UPDATE_V, UPDATE_D, UPDATE_SENSE = 1, 2, 4, 8, 16
"""daqp_update_ldp's mask bits (constants.h): new H, A, f, bounds, constraint kinds
(DAQP keeps a copy of `sense` and marks the active constraints in it: the working set
a solve starts from)."""
UPDATE_TICK = UPDATE_M | UPDATE_V | UPDATE_D
"""What a tick of one QP shape changes: the constraint rows, the cost vector, the limits."""

_C_FUNCTIONS = {
    "setup_daqp": (ctypes.c_int, [ctypes.c_void_p] * 3),
    "allocate_daqp_settings": (None, [ctypes.c_void_p]),
    "free_daqp_workspace": (None, [ctypes.c_void_p]),
    "free_daqp_ldp": (None, [ctypes.c_void_p]),
    "reset_daqp_workspace": (None, [ctypes.c_void_p]),
    "daqp_update_ldp": (ctypes.c_int, [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]),
    "daqp_solve": (None, [ctypes.c_void_p] * 2),
}
MONOTONIC = getattr(time, "CLOCK_MONOTONIC", 1)
"""The clock of time.perf_counter on Linux, read inside the kernel (`clock_gettime`) so
that a tick's solver time is the C calls' alone."""


def _bind() -> ctypes.CDLL | None:
    """DAQP's library with the C functions' types set, each (and the C library's
    clock_gettime) made known to numba's linker by name; None if one is missing."""
    try:
        library, libc = ctypes.CDLL(daqp.__file__), ctypes.CDLL(None)
        functions = {name: getattr(library, name) for name in _C_FUNCTIONS}
        functions["clock_gettime"] = libc.clock_gettime
    except (OSError, AttributeError):
        return None
    types_of = {**_C_FUNCTIONS, "clock_gettime": (ctypes.c_int, [ctypes.c_int, ctypes.c_void_p])}
    for name, function in functions.items():
        function.restype, function.argtypes = types_of[name]
        llvm.add_symbol(name, ctypes.cast(function, ctypes.c_void_p).value)
    return library


_library = _bind()

_clock_gettime = types.ExternalFunction("clock_gettime", types.int32(types.int32, types.voidptr))
_update_ldp = types.ExternalFunction(
    "daqp_update_ldp", types.int32(types.int32, types.voidptr, types.voidptr)
)
_solve = types.ExternalFunction("daqp_solve", types.void(types.voidptr, types.voidptr))


@intrinsic
def _pointer(typingctx, address):
    """The address (an integer) as a void*."""

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.voidptr))

    return types.voidptr(types.intp), codegen


@numba.njit(cache=True)
def _now_ns(timespec: np.ndarray) -> int:
    """CLOCK_MONOTONIC now [ns], through `timespec` (2 int64: seconds, nanoseconds)."""
    _clock_gettime(MONOTONIC, _pointer(timespec.ctypes.data))
    return timespec[0] * 1_000_000_000 + timespec[1]


@numba.njit(cache=True)
def update_and_solve(
    mask: int,
    work: int,
    problem: int,
    result: int,
    result_ints: np.ndarray,
    timespec: np.ndarray,
) -> tuple[int, int, int]:
    """`daqp.Model.update` (with the arrays `mask` names, in place) then `solve`, in C.

    Args:
        mask: daqp_update_ldp's bits for what changed (UPDATE_*); 0: no update.
        work, problem, result: addresses of a DaqpWorkspace's three structs.
        result_ints: the result struct as int32 (exitflag, iterations are read back).
        timespec: (2,) int64 scratch for the clock.

    Returns:
        (exitflag, iterations, elapsed): daqp_update_ldp's flag and 0 if it failed
        (< 0), else daqp_solve's exitflag (1: solved) and iterations; the wall time of
        the two C calls [ns].
    """
    start = _now_ns(timespec)
    if mask != 0:  # as daqp.Model: solve() right after setup() updates nothing
        flag = _update_ldp(mask, _pointer(work), _pointer(problem))
        if flag < 0:
            return flag, 0, _now_ns(timespec) - start
    _solve(_pointer(result), _pointer(work))
    elapsed = _now_ns(timespec) - start
    return result_ints[RESULT_EXITFLAG], result_ints[RESULT_ITER], elapsed


_MATRIX, _VECTOR = numba.float64[:, ::1], numba.float64[::1]


@numba.njit(numba.void(numba.int64[::1], _MATRIX, _VECTOR, _MATRIX, _VECTOR, _VECTOR), cache=True)
def _point_problem(pointers, H, f, A, bupper, blower):
    """A DAQPProblem's data pointers (`pointers`: the struct as int64) at these arrays;
    the signature admits C-contiguous float64 arrays only."""
    pointers[H_AT] = H.ctypes.data
    pointers[F_AT] = f.ctypes.data
    pointers[A_AT] = A.ctypes.data
    pointers[BUPPER_AT] = bupper.ctypes.data
    pointers[BLOWER_AT] = blower.ctypes.data


class ProblemArrays(NamedTuple):
    """The arrays of min 1/2 x^T H x + f^T x s.t. blower <= [x[:ms]; A x] <= bupper:
    H (n, n), f (n,), A (mA, n), bupper and blower (m,), C-contiguous float64."""

    H: np.ndarray
    f: np.ndarray
    A: np.ndarray
    bupper: np.ndarray
    blower: np.ndarray


class DaqpWorkspace:
    """One DAQP workspace on caller-owned arrays, as `daqp.Model.setup` makes it.

    The problem is set up on the arrays given, not on copies: write new values into them
    and call `solve` with the mask of what changed. `point_to` re-points the problem at
    other arrays of the same shapes. `x` holds the last solution (overwritten by the
    next solve).

    Args:
        arrays: the problem, held while pointed at.
        sense: (m,) int32 constraint kinds (5 for an equality), held for the
            workspace's life.
        primal_tol, iter_limit: DAQP's settings of those names.

    Attributes:
        setup_flag: DAQP's setup exitflag; below 0 the setup failed and `solve` raises.
    """

    def __init__(
        self, arrays: ProblemArrays, sense: np.ndarray, primal_tol: float, iter_limit: int
    ) -> None:
        n, m = arrays.f.shape[0], arrays.bupper.shape[0]
        self._work = np.zeros(WORKSPACE_BYTES, dtype=np.uint8)
        self._problem = np.zeros(PROBLEM_BYTES, dtype=np.uint8)
        sizes = self._problem.view(np.int32)
        sizes[N_AT], sizes[M_AT], sizes[MS_AT] = n, m, m - arrays.A.shape[0]
        self._sense = sense
        self._pointers = self._problem.view(np.int64)
        self.point_to(arrays)
        self._pointers[SENSE_AT] = sense.ctypes.data
        self.x, self._lam = np.zeros(n), np.zeros(m)
        self._result = np.zeros(RESULT_BYTES, dtype=np.uint8)
        self._result.view(np.int64)[0:2] = self.x.ctypes.data, self._lam.ctypes.data
        self._result_ints = self._result.view(np.int32)
        work = self._work.ctypes.data
        # Freed with the object, as daqp.Model's __dealloc__ does (both calls are safe
        # on what a failed setup has already freed).
        weakref.finalize(self, _free_workspace, self._work)
        self.setup_flag = int(_library.setup_daqp(self._problem.ctypes.data, work, None))
        self.solver_arguments = (
            work,
            self._problem.ctypes.data,
            self._result.ctypes.data,
            self._result_ints,
            np.zeros(2, dtype=np.int64),
        )
        """`update_and_solve`'s arguments after the mask: addresses, valid while this
        object lives (keep it, not only these)."""
        if self.setup_flag < 0:
            return  # DAQP has freed what it allocated; solve() refuses
        doubles, ints = settings_of(self._work)
        doubles[PRIMAL_TOL_AT], ints[ITER_LIMIT_AT] = primal_tol, iter_limit
        self._sense_after_setup = sense.copy()

    def restart(self) -> None:
        """Forget the working set, as a new setup would: no constraint active
        (`reset_daqp_workspace`), and `sense` as setup had it. The next solve must then
        update the constraint kinds from `sense` with what else changed since
        (`UPDATE_SENSE | UPDATE_TICK`): it starts cold, from the state of a new
        workspace's first solve (tests/test_daqp_c.py compares their answers bit for
        bit; without UPDATE_SENSE the solve starts from DAQP's copy of the kinds, which
        marks the last working set).
        """
        if self.setup_flag < 0:
            raise RuntimeError(f"DAQP setup failed (exitflag {self.setup_flag})")
        self._sense[:] = self._sense_after_setup
        _library.reset_daqp_workspace(self._work.ctypes.data)

    def __reduce__(self):
        """Refused: the copy would hold this process's addresses (pickle, copy)."""
        raise TypeError("DaqpWorkspace holds C pointers: it cannot be pickled or copied")

    def point_to(self, arrays: ProblemArrays) -> None:
        """Set the problem on these arrays (the shapes of setup's).

        Raises:
            TypeError: an array that is not C-contiguous float64 (numba's message).
        """
        _point_problem(self._pointers, *arrays)
        self._arrays = arrays  # alive while pointed at

    def solve(self, mask: int) -> tuple[int, int, int]:
        """Refresh what `mask` names (UPDATE_*) from the arrays, then solve.

        Returns:
            (exitflag, iterations, elapsed [ns]) of `update_and_solve`; exitflag 1:
            solved, the solution in `x`.

        Raises:
            RuntimeError: if the setup failed (a solve would read freed memory).
        """
        if self.setup_flag < 0:
            raise RuntimeError(f"DAQP setup failed (exitflag {self.setup_flag})")
        return update_and_solve(mask, *self.solver_arguments)


def _free_workspace(work: np.ndarray) -> None:
    _library.free_daqp_workspace(work.ctypes.data)
    _library.free_daqp_ldp(work.ctypes.data)


def settings_of(work: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The DAQPSettings a workspace (its bytes) points to, as float64 and as int32 views of
    DAQP's memory (index them with *_AT)."""
    address = int(work[SETTINGS_OFFSET : SETTINGS_OFFSET + 8].view(np.int64)[0])
    if address == 0:
        raise RuntimeError("DAQP workspace has no settings")
    settings = np.frombuffer((ctypes.c_char * SETTINGS_BYTES).from_address(address), np.uint8)
    return settings.view(np.float64), settings.view(np.int32)


def _layout_holds() -> bool:
    """Whether this daqp is the mirrored one and its default settings read back where
    the mirror puts them (a workspace's settings pointer, primal_tol, cycle_tol,
    iter_limit)."""
    if _library is None:
        return False
    try:
        if importlib.metadata.version("daqp") != MIRRORED_VERSION:
            return False
    except importlib.metadata.PackageNotFoundError:
        return False
    work = np.zeros(WORKSPACE_BYTES, dtype=np.uint8)
    _library.allocate_daqp_settings(work.ctypes.data)
    try:
        doubles, ints = settings_of(work)
        return (
            doubles[PRIMAL_TOL_AT] == DEFAULT_PRIMAL_TOL
            and ints[CYCLE_TOL_AT] == DEFAULT_CYCLE_TOL
            and ints[ITER_LIMIT_AT] == DEFAULT_ITER_LIMIT
        )
    finally:
        _free_workspace(work)


AVAILABLE = _layout_holds()
"""Whether `DaqpWorkspace` may be used with the installed daqp."""
