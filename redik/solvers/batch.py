"""Many solves at once: seeds or targets, their runs shared out over threads.

[`solve_batch`][] runs [`solve`][redik.solvers.solve.solve] for B problems that share their
tasks and differ by the seed q0 and, optionally, by the primary's target.
Every problem is the same compiled run as in [`solve`][redik.solvers.solve.solve]
([`redik.solvers.runs`][redik.solvers.runs]); one compiled call shares the problems out over the
cores, each thread stepping them in a kinematics pass of its own without the
GIL, so each result is bit for bit the one the single path returns. A stack
holding a task or a limit written in Python runs its problems on one thread,
since each of its steps calls back into Python.

``workers=N`` splits the batch over N processes instead, and ``executor`` over
any `concurrent.futures.Executor` (a cluster's); the processes start on
first use (a second or two: they import redik) and are kept for later batches.
"""

from __future__ import annotations

import copy
import os
import pickle
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput, RedikError
from ..model.robot import Robot
from ..resolve.methods import Method
from ..tasks.base import Task
from .calls import stack_arguments
from .options import OptionKeywords, Options
from .runs import run_settings
from .solve import StepControl, control_of
from .stack import Stack

set_threads = _native.solvers.set_threads
"""Run batches on at most ``threads`` threads (0, the default: one per core)."""

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from typing_extensions import Unpack


@dataclass(frozen=True)
class BatchResult:
    """The outcome of [`solve_batch`][redik.solvers.batch.solve_batch], one row per problem."""

    q: np.ndarray
    """(B, nq) the last iterate of each problem."""
    converged: np.ndarray
    """(B,) whether each problem converged (as in [`Result`][redik.Result])."""
    iterations: np.ndarray
    """(B,) the steps each problem took."""
    primary: np.ndarray
    """(B,) the primary residual norm at the last iterate."""
    cost: np.ndarray
    """(B,) the secondary cost at the last iterate (zeros without one)."""
    method: Method
    """The null-space method used."""
    evaluations: np.ndarray
    """(B,) the kinematics evaluations of each problem ([`Result.evaluations`][])."""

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
    step_control: StepControl = "fixed",
    workers: int = 1,
    executor: Executor | None = None,
    **keywords: Unpack[OptionKeywords],
) -> BatchResult:
    """[`solve`][redik.solvers.solve.solve] for many seeds, or many targets, at once.

    ``q0`` is (B, nq), one seed per problem, or (nq,) for one seed shared by
    every target. ``targets`` (B items, optional) are assigned in turn to the
    primary task's ``target`` (a point for a [`PositionTask`][redik.PositionTask], a
    ``pinocchio.SE3`` for a [`PoseTask`][redik.PoseTask]) of a copy of the
    primary task; the task itself never changes. ``workers`` > 1 splits the
    batch over that many processes (``0``: one per core), kept for later
    batches; ``executor`` (any `concurrent.futures.Executor`, such as a
    Dask client's ``get_executor()``) runs the same chunks elsewhere. Every
    other argument is that of [`solve`][redik.solvers.solve.solve], and the results equal
    those of B separate calls, bit for bit.
    """
    tasks, q0 = stack_arguments(primary, secondary, q0)
    if targets is not None:
        # The targets go to a copy: the caller's task, which other threads may be reading, never changes.
        tasks[0] = copy.copy(tasks[0])
    stack = Stack(tasks, options, **keywords)
    robot = stack.robot
    max_iter = _checks.count(max_iter, "max_iter")
    tol = _checks.number(tol, "tol", positive=True)
    control = control_of(step_control)
    workers = _checks.count(workers, "workers") or (os.cpu_count() or 1)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInput(
            f"executor must be a concurrent.futures.Executor (with submit), got {type(executor).__name__}"
        )
    seeds, target_list = _problems(robot, q0, targets, tasks[0])
    if executor is not None or (workers > 1 and seeds.shape[0] >= 2 * workers):
        chunks = workers if executor is None else max(1, min(seeds.shape[0], 2 * (os.cpu_count() or 1)))
        settings = (stack.options, max_iter, tol, step_control)
        return _in_chunks(tasks, seeds, target_list, settings, chunks, executor)
    primaries = []
    if target_list is not None:
        for target in target_list:
            task = copy.copy(tasks[0])
            task.target = target  # type: ignore[attr-defined]
            primaries.append(task.compiled())
    outcomes = _native.solvers.run_batch(
        stack.native, list(seeds), run_settings(max_iter, tol, control, record=False), primaries
    )
    return BatchResult(
        np.array([outcome.q for outcome in outcomes]),
        np.array([outcome.converged for outcome in outcomes]),
        np.array([outcome.iterations for outcome in outcomes], dtype=np.int64),
        np.array([outcome.primary for outcome in outcomes]),
        np.array([outcome.cost for outcome in outcomes]),
        stack.method,
        np.array([outcome.evaluations for outcome in outcomes], dtype=np.int64),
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


def _in_chunks(
    tasks: list[Task],
    seeds: np.ndarray,
    target_list: list[object] | None,
    settings: tuple[Options, int, float, StepControl],
    chunks: int,
    executor: Executor | None,
) -> BatchResult:
    """Solve the batch in ``chunks`` parts on ``executor`` (default: redik's own pool of processes)."""
    parts_of = np.array_split(np.arange(seeds.shape[0]), chunks)
    # The robot pickles as where it came from (a few hundred bytes) and is loaded again in the worker.
    parts_of = [part for part in parts_of if part.size]
    payloads = [
        _pickled(
            tasks,
            (tasks, seeds[part], None if target_list is None else [target_list[i] for i in part], *settings),
        )
        for part in parts_of
    ]
    from concurrent.futures.process import BrokenProcessPool

    from .executors import discard_pool, process_pool

    pool = process_pool(chunks) if executor is None else executor
    try:
        futures = [pool.submit(_solve_chunk, payload) for payload in payloads]
        parts = [future.result() for future in futures]
    except BrokenProcessPool as exc:
        if executor is None:
            # A dead worker breaks its pool for good: forget it, so the next batch starts afresh.
            discard_pool(chunks)
        raise RedikError(f"a worker process of solve_batch died ({exc}); the pool was discarded") from exc
    for chunk, (part, problems) in enumerate(zip(parts, parts_of, strict=True)):
        _check_chunk(part, chunk, problems, seeds.shape[1])
    return BatchResult(
        np.concatenate([part.q for part in parts]),
        np.concatenate([part.converged for part in parts]),
        np.concatenate([part.iterations for part in parts]),
        np.concatenate([part.primary for part in parts]),
        np.concatenate([part.cost for part in parts]),
        parts[0].method,
        np.concatenate([part.evaluations for part in parts]),
    )


def _check_chunk(part: object, chunk: int, problems: np.ndarray, nq: int) -> None:
    """Refuse what an executor returns for a chunk unless it is its [`BatchResult`][redik.BatchResult]."""
    where = f"the executor's result for chunk {chunk} (problems {problems[0]} to {problems[-1]})"
    if not isinstance(part, BatchResult):
        raise InvalidInput(f"{where} is {type(part).__name__}, not the BatchResult a chunk's solve returns")
    for field in ("q", "converged", "iterations", "primary", "cost", "evaluations"):
        shape = np.shape(getattr(part, field))
        expected = (len(problems), nq) if field == "q" else (len(problems),)
        if shape != expected:
            raise InvalidInput(f"{where} has {field} of shape {shape}, not {expected}")


_Payload = tuple[list[Task], np.ndarray, "list[object] | None", Options, int, float, StepControl]

# The tasks of the last chunk a worker solved: they hold its robot, so that the
# next batch of the same robot finds it alive instead of loading it again.
_last_tasks: list[Task] = []

_HOW = (
    "a task's class must be importable by the worker processes: define it at the top level of a "
    "module (not inside a function, nor in an interactive session's __main__), or use workers=1"
)


def _pickled(tasks: list[Task], payload: _Payload) -> bytes:
    """The work of one chunk, pickled here, so that what cannot travel is named before any worker starts."""
    try:
        return pickle.dumps(payload)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        failing = next((task for task in tasks if not _pickles(task)), None)
        what = "the batch" if failing is None else f"the task {failing!r} ({type(failing).__qualname__})"
        raise InvalidInput(f"{what} cannot be sent to worker processes ({exc}): {_HOW}") from exc


def _pickles(task: Task) -> bool:
    try:
        pickle.dumps(task)
    except (pickle.PicklingError, AttributeError, TypeError):
        return False
    return True


def _solve_chunk(blob: bytes) -> BatchResult:
    # Unpickled here rather than by the pool, whose worker dies on a failure: raised, it reaches the caller.
    try:
        payload: _Payload = pickle.loads(blob)
    except (AttributeError, ImportError) as exc:
        raise InvalidInput(f"a worker process cannot rebuild the tasks ({exc}): {_HOW}") from exc
    tasks, seeds, targets, options, max_iter, tol, step_control = payload
    _last_tasks[:] = tasks
    return solve_batch(
        tasks, seeds, targets=targets, options=options, max_iter=max_iter, tol=tol, step_control=step_control
    )
