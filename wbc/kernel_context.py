"""Arrays bound once for a compiled kernel: a numba structref that costs one argument.

numba's dispatcher types and unboxes every array of a call, about 0.1 us each: a kernel
that a tick calls with thirty to fifty arrays that never change from tick to tick (the
QP's matrices, the robot's tables, scratch buffers) pays 3-5 us for them every tick, more
than the arithmetic it then does. A context holds such arrays (and tuples of them, and
scalars) in one `numba.experimental.structref`: the kernel reads them as fields
(``bound.limits``), and passing it costs about 0.9 us whatever it holds.

- **Shared, not copied.** A field is the array it was bound from: the kernel's writes
  through it land in the caller's array, and the caller's writes are what it reads.
- **Typed in C.** A structref proxy carries its numba type (`_numba_type_`), which the
  dispatcher's C typeof reads directly: no Python runs to type it.
- **Cached.** A context type is a module-level class pair (a `ContextType` and a
  `KernelContext`, registered with `structref.register` and `structref.define_proxy`),
  so kernels that take it are cached like any other. Build contexts with an
  ``@numba.njit(cache=True)`` function that calls the proxy class: numba compiles
  `define_proxy`'s own constructor anew in every process (1.5 s), a cached builder once.

A context's fields are fixed when it is built: rebuild it when the arrays it should hold
change (a new QP shape, say), never rebind them in place. It pays only where a call takes
dozens of arrays: its 0.9 us is what ten arrays cost as arguments (passing three or four
arrays through one made those calls slower, docs/performance.md).
"""

from __future__ import annotations

from numba.core import types
from numba.experimental import structref


class ContextType(types.StructRef):
    """Base of the numba types of kernel contexts: the fields as given, literals widened
    (an int field takes any int, not only the one it was built with)."""

    def preprocess_fields(self, fields: tuple) -> tuple:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class KernelContext(structref.StructRefProxy):
    """Base of the Python side of kernel contexts (see the module's docstring)."""

    __slots__ = ()
