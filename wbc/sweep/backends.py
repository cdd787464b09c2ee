"""Where the runs of a sweep execute: in process, a local process pool, or a Ray cluster.

Every backend runs `fn(arg)` for module-level (picklable) `fn`; results come back in any
order, and the driver feeds each to its own bisection, so the envelope does not depend on
the backend or the number of workers.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
from collections.abc import Callable
from typing import Any

from wbc.errors import ConfigError


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops the pool and keeps finished runs."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _Deferred:
    """A call to make when its result is asked for (hashed by identity)."""

    def __init__(self, fn: Callable[[Any], Any], arg: Any) -> None:
        self.fn, self.arg = fn, arg


class SerialBackend:
    """In the calling process, one run at a time (workers = 1; tests, debugging)."""

    name = "serial"

    def __init__(self) -> None:
        self.workers = 1

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> _Deferred:
        return _Deferred(fn, arg)

    def wait(self, handles: list) -> list:
        return handles[:1]

    def result(self, handle: _Deferred) -> Any:
        return handle.fn(handle.arg)

    def close(self, cancel: bool = False) -> None:
        pass


class LocalBackend:
    """A spawn-context process pool over the local cores."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.pool = cf.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_ignore_sigint,
        )

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> cf.Future:
        return self.pool.submit(fn, arg)

    def wait(self, handles: list) -> list:
        done, _ = cf.wait(handles, return_when=cf.FIRST_COMPLETED)
        return [h for h in handles if h in done]

    def result(self, handle: cf.Future) -> Any:
        return handle.result()

    def close(self, cancel: bool = False) -> None:
        if cancel:
            # Stop the runs in progress now: their results are not needed (not stored).
            processes = list(getattr(self.pool, "_processes", {}).values())
            self.pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                if process.is_alive():
                    process.terminate()
            for process in processes:
                process.join(timeout=5)
        else:
            self.pool.shutdown(wait=True)


class RayBackend:
    """Ray tasks on a cluster (`address`) or, without one, a local Ray instance.

    An already initialised Ray (e.g. a test's ray.init(num_cpus=2)) is used as it is.
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError(
                "--backend ray: ray is not installed; pip install -e '.[cluster]'"
            ) from None
        self.ray = ray
        self._owns = False
        if not ray.is_initialized():
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
            self._owns = True
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.workers = workers or cpus
        self._remote: dict[Callable, Any] = {}

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Any:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self.ray.remote(num_cpus=1)(fn)
        return remote.remote(arg)

    def wait(self, handles: list) -> list:
        done, _ = self.ray.wait(handles, num_returns=1)
        return done

    def result(self, handle: Any) -> Any:
        return self.ray.get(handle)

    def close(self, cancel: bool = False) -> None:
        if self._owns:
            self.ray.shutdown()


def make_backend(name: str, workers: int | None, address: str | None):
    """'local' (workers = 1: in process), or 'ray'."""
    if workers is not None and workers < 1:
        raise ConfigError("--workers: must be at least 1")
    if name == "local":
        return SerialBackend() if workers == 1 else LocalBackend(workers)
    if name == "ray":
        return RayBackend(address, workers)
    raise ConfigError(f"--backend: {name!r} is not one of local, ray")
