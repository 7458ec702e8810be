"""Many solves at once: seeds or targets stacked, their decompositions run in parallel.

:func:`solve_batch` runs :func:`~redik.solve` for B problems that share their
tasks and differ by the seed q0 and, optionally, by the primary's target.
Each iteration evaluates the tasks of every active problem into stacked
buffers (B, L, n), then resolves them all with one compiled call whose loop
runs on every core. Each problem goes through the very same compiled
iteration as :func:`~redik.solve`, so its result is bit for bit the one the
single path returns. With limits that give rows (:class:`~redik.Collisions`),
whose number differs from problem to problem, each problem is solved by
:func:`~redik.solve` in turn.

The task evaluations are Python calls into Pinocchio, which holds the GIL;
``workers=N`` splits the batch over N processes so that they run on N cores
too. The processes start on first use (a second or two: they import redik)
and are kept for later batches.
"""

from __future__ import annotations

import atexit
import copy
import os
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, RedikError
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from ..resolve._kernel import COST, RESIDUAL_NORM, set_threads
from ..resolve.methods import Method
from ..tasks.base import Task
from .options import OptionKeywords, Options
from .solve import solve
from .stack import Stack, stack_arguments, task_views

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor

    from typing_extensions import Unpack


@dataclass(frozen=True)
class BatchResult:
    """The outcome of :func:`solve_batch`, one row per problem."""

    q: np.ndarray
    """(B, nq) the last iterate of each problem."""
    converged: np.ndarray
    """(B,) whether each problem converged (as in :class:`~redik.Result`)."""
    iterations: np.ndarray
    """(B,) the steps each problem took."""
    primary: np.ndarray
    """(B,) the primary residual norm at the last iterate."""
    cost: np.ndarray
    """(B,) the secondary cost at the last iterate (zeros without one)."""
    method: Method
    """The null-space method used."""

    def __len__(self) -> int:
        return int(self.q.shape[0])


def solve_batch(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q0: ArrayLike | None = None,
    *,
    targets: Sequence[object] | None = None,
    options: Options | None = None,
    max_iter: int = 1000,
    tol: float = 1e-10,
    workers: int = 1,
    **keywords: Unpack[OptionKeywords],
) -> BatchResult:
    """:func:`~redik.solve` for many seeds, or many targets, at once.

    ``q0`` is (B, nq), one seed per problem, or (nq,) for one seed shared by
    every target. ``targets`` (B items, optional) are assigned in turn to the
    primary task's ``target`` (a point for a :class:`~redik.PositionTask`, a
    ``pinocchio.SE3`` for a :class:`~redik.PoseTask`) of a copy of the
    primary task; the task itself never changes. ``workers`` > 1 splits the
    batch over that many processes (``0``: one per core). Every other argument
    is that of :func:`~redik.solve`, and the results equal those of B separate calls.
    """
    tasks, q0 = stack_arguments(primary, secondary, q0)
    if targets is not None:
        # The targets go to a copy: the caller's task, which other threads may be reading, never changes.
        tasks[0] = copy.copy(tasks[0])
    stack = Stack(tasks, options, **keywords)
    robot = stack.robot
    max_iter = _checks.count(max_iter, "max_iter")
    tol = _checks.number(tol, "tol", positive=True)
    workers = _checks.count(workers, "workers") or (os.cpu_count() or 1)
    seeds, target_list = _problems(robot, q0, targets, tasks[0])
    if workers > 1 and seeds.shape[0] >= 2 * workers:
        return _in_processes(tasks, seeds, target_list, stack.options, max_iter, tol, workers)
    if stack.stepwise:
        return _one_by_one(tasks, seeds, target_list, stack, max_iter, tol)
    count, nv, levels = seeds.shape[0], robot.nv, len(tasks)
    rows = int(stack.dims.sum())
    workspace = stack.workspace(count)
    jacobians = np.empty((count, rows, nv))
    residuals = np.empty((count, rows))
    increments, summary, step_norms = workspace.increments, workspace.summary, workspace.step_norms
    step_lower = np.full((count, nv), -np.inf)
    step_upper = np.full((count, nv), np.inf)
    weighted = stack.weighting.kind != "identity"
    limited = bool(stack.limits)
    matrices = np.empty((count, nv, nv) if weighted else (count, 0, 0))
    q = seeds.copy()
    # Per-problem views, built once: indexing the stacked arrays costs more than using them.
    problems = [
        (
            q[b],
            increments[b, 0],
            step_lower[b],
            step_upper[b],
            matrices[b],
            task_views(tasks, jacobians[b], residuals[b]),
        )
        for b in range(count)
    ]
    active = np.ones(count, dtype=np.bool_)
    converged = np.zeros(count, dtype=np.bool_)
    iterations = np.zeros(count, dtype=np.int64)
    model = robot.model
    indices = list(range(count))
    while indices:
        for b in indices:
            q_b, _, lower_b, upper_b, matrix_b, views = problems[b]
            if target_list is not None:
                tasks[0].target = target_list[b]  # type: ignore[attr-defined]
            kinematics = Kinematics(robot, q_b)
            for task, residual, jacobian in views:
                task.write(kinematics, residual, jacobian)
            if weighted:
                matrix_b[:] = stack.weighting.at(kinematics)[0]
            if limited:
                lower_b[:], upper_b[:] = stack.bounds(kinematics)
        workspace.iterate_batch(jacobians, residuals, matrices, step_lower, step_upper, active)
        if not np.isfinite(step_norms[active]).all():
            bad = int(np.flatnonzero(active & ~np.isfinite(step_norms))[0])
            raise stack.not_finite(q[bad], int(workspace.bad_rows[bad]))
        # The stopping rule of solve(), for the whole batch at once.
        done = active & (summary[:, RESIDUAL_NORM, 0] <= tol) & (step_norms <= tol)
        converged |= done
        active &= ~done & (iterations < max_iter)
        indices = np.flatnonzero(active).tolist()
        for b in indices:
            q_b, dq_b = problems[b][0], problems[b][1]
            q_b[:] = pin.integrate(model, q_b, dq_b)
            stack.project(q_b)
        iterations[active] += 1
    costs = summary[:, COST, 1] if levels > 1 else np.zeros(count)
    return BatchResult(
        q, converged, iterations, summary[:, RESIDUAL_NORM, 0].copy(), costs.copy(), stack.method
    )


def _one_by_one(
    tasks: list[Task],
    seeds: np.ndarray,
    target_list: list[object] | None,
    stack: Stack,
    max_iter: int,
    tol: float,
) -> BatchResult:
    """:func:`~redik.solve` for each problem in turn: their rows differ in number from problem to problem."""
    results = []
    for b, seed in enumerate(seeds):
        if target_list is not None:  # tasks[0] is solve_batch's copy of the primary
            tasks[0].target = target_list[b]  # type: ignore[attr-defined]
        results.append(solve(tasks, seed, options=stack.options, max_iter=max_iter, tol=tol))
    levels = len(tasks)
    return BatchResult(
        np.array([result.q for result in results]),
        np.array([result.converged for result in results]),
        np.array([result.iterations for result in results], dtype=np.int64),
        np.array([result.history.primary[-1] for result in results]),
        np.array([result.history.cost[-1] if levels > 1 else 0.0 for result in results]),
        stack.method,
    )


def _problems(
    robot: Robot, q0: ArrayLike, targets: Sequence[object] | None, primary: Task
) -> tuple[np.ndarray, list[object] | None]:
    nq = robot.nq
    seeds = _checks.real_array(q0, "q0", f"an array of shape (B, {nq}) of seeds")
    if targets is not None:
        if not hasattr(primary, "target"):
            raise InvalidInput(f"targets were given, but the primary task {primary!r} has no target")
        target_list = list(targets)
        if not target_list:
            raise InvalidInput("targets is empty: give one target per problem")
        if seeds.ndim == 1:
            seeds = np.broadcast_to(seeds, (len(target_list), seeds.shape[0]))
        if seeds.shape[0] != len(target_list):
            raise InvalidInput(f"q0 has {seeds.shape[0]} seeds but there are {len(target_list)} targets")
        # Assigning each target once here validates it, before any work.
        original = primary.target
        try:
            for target in target_list:
                primary.target = target
        finally:
            primary.target = original
    else:
        target_list = None
    if seeds.ndim != 2 or seeds.shape[1] != nq or seeds.shape[0] == 0:
        raise InvalidInput(
            f"q0 must be an array of shape (B, {nq}) with B >= 1 seeds, got shape {seeds.shape}"
        )
    # Each seed passes the checks solve() makes, so that the results can match it.
    checked = np.array([robot.configuration(seed, f"q0[{b}]") for b, seed in enumerate(seeds)])
    return checked, target_list


def _in_processes(
    tasks: list[Task],
    seeds: np.ndarray,
    target_list: list[object] | None,
    options: Options,
    max_iter: int,
    tol: float,
    workers: int,
) -> BatchResult:
    chunks = np.array_split(np.arange(seeds.shape[0]), workers)
    # The robot pickles as where it came from (a few hundred bytes) and is loaded again in the worker.
    payloads = [
        (tasks, seeds[chunk], None if target_list is None else [target_list[i] for i in chunk],
         options, max_iter, tol)
        for chunk in chunks
    ]  # fmt: skip
    from concurrent.futures.process import BrokenProcessPool

    pool = _pool(workers)
    try:
        parts = list(pool.map(_solve_chunk, payloads))
    except BrokenProcessPool as exc:
        # A dead worker breaks its pool for good: forget it, so the next batch starts afresh.
        _pools.pop(workers, None)
        pool.shutdown(wait=False, cancel_futures=True)
        raise RedikError(f"a worker process of solve_batch died ({exc}); the pool was discarded") from exc
    return BatchResult(
        np.concatenate([part.q for part in parts]),
        np.concatenate([part.converged for part in parts]),
        np.concatenate([part.iterations for part in parts]),
        np.concatenate([part.primary for part in parts]),
        np.concatenate([part.cost for part in parts]),
        parts[0].method,
    )


_Payload = tuple[list[Task], np.ndarray, "list[object] | None", Options, int, float]

# The tasks of the last chunk a worker solved: they hold its robot, so that the
# next batch of the same robot finds it alive instead of loading it again.
_last_tasks: list[Task] = []


def _solve_chunk(payload: _Payload) -> BatchResult:
    tasks, seeds, targets, options, max_iter, tol = payload
    _last_tasks[:] = tasks
    return solve_batch(tasks, seeds, targets=targets, options=options, max_iter=max_iter, tol=tol)


_pools: dict[int, ProcessPoolExecutor] = {}
_POOLS_LOCK = threading.Lock()


@atexit.register
def _shut_down_pools() -> None:
    for pool in _pools.values():
        pool.shutdown(wait=False, cancel_futures=True)
    _pools.clear()


def _pool(workers: int) -> ProcessPoolExecutor:
    """A pool of worker processes, started once and reused by later batches (from any thread)."""
    with _POOLS_LOCK:
        pool = _pools.get(workers)
        if pool is None:
            # Imported here: multiprocessing and concurrent.futures weigh on `import redik` otherwise.
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # spawn, not fork: the OpenMP threads of this process's batches do not survive a fork.
            context = multiprocessing.get_context("spawn")
            pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_single_threaded)
            _pools[workers] = pool
    return pool


def _single_threaded() -> None:
    # Each worker is one core already: its kernel loop must not spawn threads of its own.
    set_threads(1)
