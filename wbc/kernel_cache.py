"""numba's cache and kernels that call other files' kernels.

numba checks a cached kernel against its own source file only, while the kernels it calls
from other files are compiled into it: after an edit of, say, wbc/distribution/polygon.py
a cache elsewhere would keep the old `project_one`, and a compiled path would silently
differ from the one it stands for. A module whose kernels make such calls keeps the
callees' files in `CALLEE_FILES` and calls `drop_stale_cache` on import (a test,
tests/test_kernel_caches.py, fails for any such call without it).
"""

from __future__ import annotations

import contextlib
import hashlib
from pathlib import Path

from numba.core.registry import CPUDispatcher


def drop_stale_cache(
    kernels: tuple[CPUDispatcher, ...], callee_files: tuple[Path, ...], module_file: str
) -> bool:
    """Drop the cached `kernels` of `module_file` if a callee file changed; whether it did.

    A digest of the callees' files is kept beside the cache (`<module>.callees`).
    """
    digest = hashlib.sha256(b"".join(path.read_bytes() for path in callee_files)).hexdigest()
    stamp = Path(kernels[0]._cache.cache_path) / f"{Path(module_file).stem}.callees"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass  # no stamp yet
    for kernel in kernels:
        kernel._cache.flush()
    with contextlib.suppress(OSError):  # read-only: numba does not cache there either
        stamp.write_text(digest)
    return True
