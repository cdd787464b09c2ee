"""The force QP of one tick, the blocks stacked, apart from any solver (docs/qp.md): the
compiled `fill` writes the request bound in a shape's context (`bind_request`) into its
arrays, calling every block's fill; `post_check` measures a solution against its rows."""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
from numba import literal_unroll
from numba.experimental import structref
from numba.extending import overload

from wbc import kernel_cache
from wbc.distribution import blocks, hull
from wbc.distribution.blocks.base import INF, ForceQP, Placement, Shape, fill_block
from wbc.distribution.blocks.limits import Unilateral, relaxations
from wbc.distribution.settings import QPSettings
from wbc.distribution.types import DistributionRequest
from wbc.kernel_context import ContextType, KernelContext

MAX_SHAPES = 16  # shapes whose arrays a builder keeps (a controller meets a few)
EQUALITY = 5  # DAQP's constraint kind of an equality row (active and immutable)


@structref.register
class ShapeTickType(ContextType):
    """numba type of `ShapeTick`."""


class ShapeTick(KernelContext):
    """A shape's arrays, its blocks' fill data and the arrays of the request bound last,
    bound once (wbc.kernel_context); feet: the last seen, slot: their numbers."""

    __slots__ = ()


REQUEST = "points feet_in cop_des gaf_des T bias limit".split()  # noqa: SIM905
_FIELDS = "f_min n_feet n_joints relax feet slot rows lower upper lb ub blocks".split()  # noqa: SIM905
structref.define_proxy(ShapeTick, ShapeTickType, _FIELDS + REQUEST)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def bind_shape(*fields):
    """The `ShapeTick` of `fields` (a cached constructor, see wbc.kernel_context)."""
    return ShapeTick(*fields)


def _bind(st, *arrays):
    """Bind a request's arrays in `st` if they are of its fields' types (compiled only)."""


@overload(_bind)
def _bind_typed(st, points, feet_in, cop_des, gaf_des, T, bias, limit):
    arrays = (points, feet_in, cop_des, gaf_des, T, bias, limit)
    if any(st.field_dict[name] != typ for name, typ in zip(REQUEST, arrays, strict=True)):
        return lambda st, points, feet_in, cop_des, gaf_des, T, bias, limit: False

    def bind(st, points, feet_in, cop_des, gaf_des, T, bias, limit):
        st.points, st.feet_in, st.cop_des, st.gaf_des = points, feet_in, cop_des, gaf_des
        st.T, st.bias, st.limit = T, bias, limit
        return True

    return bind


@numba.njit(cache=True, no_cfunc_wrapper=True)
def bind_request(st, points, feet_in, cop_des, gaf_des, T, bias, limit):
    """Bind a request's arrays in its shape's context, for `fill`; False, binding nothing,
    for arrays of other numba types than the context's (dtype, layout, writeable)."""
    return _bind(st, points, feet_in, cop_des, gaf_des, T, bias, limit)


FILLED, NEW_SHAPE = 0, 1  # a fill's outcomes: written; the request is of another shape
ACTIVE_TOL = 1e-6  # a bound or inequality this near its limit is active [N, N m]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def fill(st, mu):
    """Write the request bound in `st` into the arrays of its shape, or say it is of
    another shape (points, feet, joints or slacks; then nothing is written)."""
    points, feet, cop_des, gaf_des = st.points, st.feet_in, st.cop_des, st.gaf_des
    T, bias, limit, k, na, known = st.T, st.bias, st.limit, st.slot.shape[0], st.n_joints, st.feet
    if points.shape[0] != k or feet.shape[0] != k or T.shape[0] != na or T.shape[1] != 3 * k:
        return NEW_SHAPE
    if bias.shape[0] != na or limit.shape[0] != na:
        return NEW_SHAPE
    changed = False
    for j in range(k):
        changed |= feet[j] != known[j]
    slot = st.slot
    if changed:  # number the feet in order of first appearance
        slot, n_feet = np.empty(k, dtype=np.int64), 0
        for j in range(k):
            slot[j] = n_feet
            for i in range(j):
                if feet[i] == feet[j]:
                    slot[j] = slot[i]
                    break
            n_feet += slot[j] == n_feet
        if n_feet != st.n_feet:
            return NEW_SHAPE
    relax = relaxations(T, bias, limit, st.f_min)
    if relax[0] != st.relax[0] or relax[1] != st.relax[1]:
        return NEW_SHAPE
    if changed:
        for j in range(k):  # loops, not slices: no error paths to compile
            known[j], st.slot[j] = feet[j], slot[j]
    slot, rows, lo, up = st.slot, st.rows, st.lower, st.upper
    for data in literal_unroll(st.blocks):
        fill_block(data, points, slot, changed, cop_des, gaf_des, T, bias, limit, mu, rows, lo, up)
    return FILLED


# fastmath: vectorised row sums
@numba.njit(cache=True, no_cfunc_wrapper=True, fastmath={"reassoc", "contract"})
def post_check(x, rows, limits_lower, limits_upper, n_eq, equalities, slack_columns, forces):
    """Worst violation by x of the bounds and rows (equalities if `equalities`), active
    bounds and inequalities (within ACTIVE_TOL), largest slack; x's forces into `forces`.
    Infinite for an x of another size or whose squares do not sum to a finite number."""
    n, m = rows.shape[1], rows.shape[0]
    if x.shape[0] != n:
        return np.inf, 0, 0.0
    squares = 0.0
    for c in range(n):
        squares += x[c] * x[c]
    if not np.isfinite(squares):
        return np.inf, 0, 0.0
    for c in range(3 * forces.shape[0]):
        forces[c // 3, c % 3] = x[c]
    worst, active = 0.0, 0
    for i in range(n + m):  # limits_*: [bounds; rows]
        if i < n:
            value = x[i]
        else:
            value = 0.0
            for c in range(n):
                value += rows[i - n, c] * x[c]
        above, below = limits_upper[i] - value, value - limits_lower[i]
        inequality = i < n or i >= n + n_eq
        if inequality or equalities:  # conditionals, not max(): less to compile
            worst = -above if -above > worst else worst
            worst = -below if -below > worst else worst
        if inequality:
            active += (above <= ACTIVE_TOL) + (below <= ACTIVE_TOL)
    slack = 0.0
    for c in slack_columns:
        slack = x[c] if x[c] > slack else slack
    return worst, active, slack


KERNELS = (bind_shape, bind_request, fill, post_check)
CALLEE_FILES = tuple(
    sorted({*Path(blocks.__file__).parent.glob("*.py"), Path(hull.__file__).resolve()})
)
"""The block files whose fills and kernels `fill` compiles in, and the hull they call."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)


class ShapeQP:
    """A shape's QP, its compiled context and bound request, `post_check`'s arguments after x
    (and without the equalities, for the fallback), its forces' shape, an empty torque map."""

    __slots__ = ("bound", "check", "check_inequalities", "context", "forces_shape", "no_torque")
    __slots__ += ("qp", "tick")

    def __init__(self, qp: ForceQP, context: tuple, check: tuple, terms: tuple) -> None:
        self.qp, self.context, self.bound = qp, context, None
        self.check, self.check_inequalities = check, (*check[:-2], False, check[-1])
        k = qp.shape.n_points
        self.forces_shape, self.no_torque = (k, 3), (np.zeros((0, 3 * k)), np.zeros(0), np.zeros(0))
        self.tick = bind_shape(*context, *terms)

    def fill(self, r: DistributionRequest) -> bool:
        """Write `r` into the shape's arrays (False: of another shape), its arrays bound first
        if new; arrays of other numba types (dtype, layout, writeable): a context of their own."""
        if r is not self.bound:
            torque = self.no_torque if r.torque_map is None else r.torque_map
            terms = (r.contact_points, r.foot_of_point, r.cop_des, r.gaf_des, *torque)
            if not bind_request(self.tick, *terms):
                self.tick = bind_shape(*self.context, *terms)
            self.bound = r
        return fill(self.tick, r.mu) == FILLED


class ForceQPBuilder:
    """Builds each tick's QP (:meth:`build`) in its shape's arrays, made when the shape is
    first met and kept (the MAX_SHAPES used last). A shape of several feet comes with those
    of each foot alone, in `prepared` for the solver: a step's release costs no build."""

    def __init__(self, settings: QPSettings) -> None:
        self.blocks = settings.blocks()
        self._f_min = next((b.f_min for b in self.blocks if isinstance(b, Unilateral)), 0.0)
        self._shapes: dict[Shape, ShapeQP] = {}
        self.current: ShapeQP | None = None  # the last built QP's shape
        self.prepared: list[ForceQP] = []  # shapes made ahead, not yet shown the solver

    def build(self, request: DistributionRequest) -> ForceQP:
        """The tick's QP: the request written into its shape's arrays (bound in the shape's
        context once per request object: its arrays rewritten in place cost nothing)."""
        current = self.current
        if current is not None and current.fill(request):
            return current.qp
        return self._switch(request)

    def violation(self, forces: np.ndarray) -> float:
        """The last built QP's worst violation by (k, 3) forces, every block variable 0
        (no slack) and the equalities aside: the fallback's test of forces."""
        current = self.current  # type: ignore[union-attr]
        x = np.zeros(current.qp.q.shape[0])
        x[: forces.size] = forces.ravel()
        return post_check(x, *current.check_inequalities, np.empty(current.forces_shape))[0]

    def shape_of(self, request: DistributionRequest) -> Shape:
        """The request's shape (checking its arrays)."""
        points, feet, tm = request.contact_points, request.foot_of_point, request.torque_map
        k = points.shape[0]
        if k == 0 or points.shape != (k, 3) or not np.isfinite(points).all():
            raise ValueError(f"contact_points must be finite, (k >= 1, 3), got {points.shape}")
        if feet.shape != (k,) or not request.mu > 0.0:
            raise ValueError(f"foot_of_point must be ({k},), mu > 0: {feet.shape}, {request.mu}")
        n_feet = len(set(feet.tolist()))
        if tm is None:
            return Shape(k, n_feet, 0, False, False)
        na = tm.tau_bias.shape[0]
        if tm.force_to_torque.shape != (na, 3 * k) or tm.effort_limit.shape != (na,):
            raise ValueError(f"torque_map.force_to_torque must be ({na}, {3 * k})")
        relax = relaxations(tm.force_to_torque, tm.tau_bias, tm.effort_limit, self._f_min)
        return Shape(k, n_feet, na, *relax)

    def _switch(self, request: DistributionRequest) -> ForceQP:
        shape = self.shape_of(request)
        current = self._shapes.pop(shape, None)  # re-inserted last: the most recent
        if current is None:
            current = self._allocate(shape)
            if shape.n_feet > 1:  # each foot alone, as a step's release will ask
                _, counts = np.unique(request.foot_of_point, return_counts=True)
                for alone in {shape._replace(n_points=k, n_feet=1) for k in counts.tolist()}:
                    if alone not in self._shapes:
                        self._keep(alone, self._allocate(alone))
                        self.prepared.append(self._shapes[alone].qp)
        self._keep(shape, current)
        self.current = current
        if not current.fill(request):
            raise RuntimeError(f"the arrays of shape {shape} refused its own request")
        return current.qp

    def _keep(self, shape: Shape, arrays: ShapeQP) -> None:
        """Keep a shape's arrays as the most recent (pushing out the oldest)."""
        if len(self._shapes) >= MAX_SHAPES:
            del self._shapes[next(iter(self._shapes))]
        self._shapes[shape] = arrays

    def _allocate(self, shape: Shape) -> ShapeQP:
        """A new shape's arrays, each block's constant entries written."""
        sizes = [b.size(shape) for b in self.blocks]
        k, placements = shape.n_points, []
        var, eq, row = 3 * k, 0, sum(s.equalities for s in sizes)
        for s in sizes:
            at = (var, var + s.variables), (eq, eq + s.equalities), (row, row + s.rows)
            placements.append(Placement(*(slice(*bounds) for bounds in at)))
            var, eq, row = var + s.variables, eq + s.equalities, row + s.rows
        n, n_eq, m = var, eq, row
        lower, upper = np.full(n + m, -INF), np.full(n + m, INF)
        sense = np.zeros(n + m, dtype=np.intc)
        sense[n : n + n_eq] = EQUALITY
        arrays = (np.zeros((n, n)), np.zeros(n), np.zeros((m, n)), lower[n:], upper[n:])
        bounds = (lower[:n], upper[:n], lower, upper, sense, n_eq, shape, self.blocks)
        qp = ForceQP(*arrays, *bounds, tuple(placements))
        data, slacks = [], [np.zeros(0, dtype=np.int64)]
        for block, at in zip(self.blocks, placements, strict=True):
            block.write(qp, at, shape)
            own = block.tick_data(qp, at, shape)
            if own is not None and not type(block).__module__.startswith("wbc."):
                name = type(block).__name__
                raise ValueError(f"{name}: a compiled fill outside the wbc package (no cache)")
            data += [] if own is None else [own]
            if block.variables_are_slacks:
                slacks.append(np.arange(at.variables.start, at.variables.stop))
        relax = np.array([shape.relax_fmin, shape.relax_torque])
        feet = np.full(k, np.iinfo(np.int64).min)  # none seen yet
        context = (self._f_min, shape.n_feet, shape.n_joints, relax, feet, np.zeros(k, np.int64))
        context += (qp.rows, qp.lower, qp.upper, qp.lb, qp.ub, tuple(data))
        na = shape.n_joints  # a request's arrays until one is bound, for their types
        terms = (np.zeros((k, 3)), np.zeros(k, np.int64), np.zeros(2), np.zeros(3))
        terms += (np.zeros((na, 3 * k)), np.zeros(na), np.zeros(na))
        check = (qp.rows, qp.limits_lower, qp.limits_upper, n_eq)
        slacks = np.concatenate(slacks).astype(np.int64)
        return ShapeQP(qp, context, (*check, True, slacks), terms)
