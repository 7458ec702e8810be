"""Where batched work runs: a pool of this machine's processes, or any ``concurrent.futures.Executor``.

[`redik.ik_batch`][redik.solvers.ik_batch.ik_batch], [`redik.solve_batch`][redik.solve_batch] and
[`redik.experiments.workspace.run_study`][] take an ``executor``: anything
with ``submit(fn, *args)`` returning a ``concurrent.futures.Future``. A Dask
cluster has one, ``client.get_executor()`` (``pip install "redik[cluster]"``).
Ray has none of its own: ``ray.util.multiprocessing.Pool`` offers ``map`` and
``apply_async``, not ``submit``. [`RayExecutor`][redik.solvers.executors.RayExecutor] is the adaptor, a few
lines over ``ray.remote``::

    import ray
    from redik.solvers.executors import RayExecutor

    ray.init()
    result = redik.ik_batch(robot, "panda_hand_tcp", targets, executor=RayExecutor())
"""

from __future__ import annotations

import atexit
import os
import threading
from collections.abc import Callable
from concurrent.futures import Executor, Future
from typing import TYPE_CHECKING, Any

from .._native.solvers import set_threads

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor


class RayExecutor(Executor):
    """A ``concurrent.futures.Executor`` that runs each submitted call as a Ray task.

    ``submit(fn, *args, **kwargs)`` runs ``ray.remote(fn)`` with the options
    given here (``num_cpus=1``, say) and returns the task's future. Ray is
    imported on construction, and initialised with its defaults unless it
    already is (call ``ray.init(address=...)`` first to join a cluster).
    ``shutdown`` stops taking work; it leaves Ray running.
    """

    def __init__(self, **options: Any) -> None:
        import ray

        if not ray.is_initialized():
            ray.init()
        self._ray = ray
        self._options = options
        self._remote: dict[Callable[..., Any], Any] = {}
        self._closed = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Run ``fn(*args, **kwargs)`` as a Ray task; its ``concurrent.futures.Future``."""
        if self._closed:
            raise RuntimeError("cannot submit to a RayExecutor after shutdown")
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._ray.remote(**self._options)(fn) if self._options else self._ray.remote(fn)
            self._remote[fn] = remote
        return remote.remote(*args, **kwargs).future()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Take no more work; running tasks finish (Ray itself stays up)."""
        self._closed = True


_pools: dict[int, ProcessPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes of this machine, started on first use and kept for later batches.

    The one registry of redik's pools, shared by [`redik.solve_batch`][redik.solve_batch] and
    [`redik.ik_batch`][redik.solvers.ik_batch.ik_batch], from any thread. The processes start by spawn, not
    fork (a forked child inherits the parent's locks and libraries' states), and
    each runs its compiled batches on one thread, since it is one core already.
    They end with the interpreter. A process forked from one that has pools
    starts without any, and makes its own.
    """
    with _POOLS_LOCK:
        pool = _pools.get(workers)
        if pool is None:
            # Imported here: multiprocessing and concurrent.futures.process weigh on `import redik` otherwise.
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            context = multiprocessing.get_context("spawn")
            pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_single_threaded)
            _pools[workers] = pool
    return pool


def _single_threaded() -> None:
    set_threads(1)


def discard_pool(workers: int) -> None:
    """Forget the pool of ``workers`` processes (one of them died: a broken pool stays broken)."""
    with _POOLS_LOCK:
        pool = _pools.pop(workers, None)
    if pool is not None:
        pool.shutdown(wait=False, cancel_futures=True)


# The pools a fork()ed child inherits: the parent's, whose workers and queues it must not touch.
_inherited: list[ProcessPoolExecutor] = []


def _forget_pools_in_child() -> None:
    """In a forked child, start without pools: the parent's answer to the parent, and a batch hung on them.

    They are kept (not shut down, which would write to queues the parent's workers read) and the lock
    is made anew (a thread of the parent may have held it at the fork).
    """
    global _POOLS_LOCK
    _inherited.extend(_pools.values())
    _pools.clear()
    _POOLS_LOCK = threading.Lock()


os.register_at_fork(after_in_child=_forget_pools_in_child)


@atexit.register
def _shut_down_pools() -> None:
    for pool in _pools.values():
        pool.shutdown(wait=False, cancel_futures=True)
    _pools.clear()
