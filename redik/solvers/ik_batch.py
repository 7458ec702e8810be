"""IK for many targets at once: a dataset of poses, a reachability map.

[`ik_batch`][] gives, target by target, what [`redik.ik`][redik.solvers.ik.ik] gives: the
same reach phase ([`redik.solvers.reach`][redik.solvers.reach]), from the same seeds, with the
same restarts. Where the robot's kinematics are compiled (the serial arms),
the solves run in one compiled loop shared out over this process's cores,
without the GIL; otherwise, or on request, they are split into work units
that run in processes of this machine or in any ``concurrent.futures.Executor``
([`redik.solvers.executors`][redik.solvers.executors]: Dask, Ray).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, RedikError
from ..lie import rigid_inverse
from ..model.robot import Robot
from .ik import _check_robot, _middle, counts, restart_seed
from .reach import Solutions, cached_reach

if TYPE_CHECKING:
    # concurrent.futures brings logging and threading: imported where a batch uses it.
    from concurrent.futures import Executor

_SEEDS = 2**64


@dataclass(frozen=True)
class IKBatchResult:
    """The outcome of [`ik_batch`][], one row per target: what [`IKResult`][] says of each."""

    q: np.ndarray
    """(n, nq) the configuration found for each target."""
    success: np.ndarray
    """(n,) bool: the target is met within ``tol`` with q inside the limits."""
    iterations: np.ndarray
    """(n,) trial steps over all attempts."""
    restarts: np.ndarray
    """(n,) random restarts used."""
    position_error: np.ndarray
    """(n,) |p(q) - p_target| in metres."""
    rotation_error: np.ndarray | None
    """(n,) the rotation angle between the frame and each target in radians (None for points)."""

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def success_rate(self) -> float:
        """The share of the targets met."""
        return float(self.success.mean())


def ik_batch(
    robot: Robot,
    frame: str | int,
    targets: Sequence[pin.SE3] | ArrayLike,
    q0: ArrayLike | None = None,
    *,
    tol: float = 1e-6,
    max_iter: int = 100,
    restarts: int = 200,
    rng: np.random.Generator | int | None = None,
    workers: int = 1,
    executor: Executor | None = None,
) -> IKBatchResult:
    """[`redik.ik`][redik.solvers.ik.ik] for many targets, with the results of separate calls.

    Target i gets exactly what ``ik(robot, frame, targets[i], q0[i], tol=tol,
    max_iter=max_iter, restarts=restarts, rng=generator)`` returns when the
    calls are made in turn with one ``generator = np.random.default_rng(rng)``
    (the same Generator if ``rng`` is one): the same q, success, iterations,
    restarts and errors, to the bit. Each call draws one seed from the
    generator, so the seeds are drawn up front, one per target, and the
    solves can run in any order and place. There is no secondary task here:
    call [`redik.ik`][redik.solvers.ik.ik] with the returned q as ``q0`` for that.

    Where they run:

    * ``workers=1`` and no ``executor``: in this process. For a robot of
      revolute and prismatic joints (every arm of [`redik.zoo`][redik.zoo]) the solves
      share out over the compiled kernels' threads (one per core, or what
      [`redik.solvers.batch.set_threads`][redik.solvers.batch.set_threads] allows) without the GIL; other
      robots call Pinocchio through Python, one target after another.
    * ``workers=N`` (``0``: one per core): the targets are split into N work
      units, solved in N processes of this machine (started on first use and
      kept).
    * ``executor``: any ``concurrent.futures.Executor``, such as a Dask
      ``client.get_executor()`` or a [`RayExecutor`][redik.solvers.executors.RayExecutor],
      as [`redik.solve_batch`][redik.solve_batch] takes one: the targets are split into two
      work units per core of this machine, each one submitted call, which
      receives the robot without its meshes. It is not shut down.

    Args:
        robot: the robot (from [`redik.load`][redik.load]).
        frame: the frame to place, by name or index.
        targets: n poses (a sequence of ``pinocchio.SE3``, or homogeneous
            transforms (n, 4, 4)) or n points (n, 3), in the world frame.
        q0: each target's first seed (n, nq), one seed for all (nq,), or None
            for the middle of every joint range; brought within the limits as
            [`redik.ik`][redik.solvers.ik.ik] does.
        tol: the target is met when the position error (m) and the rotation
            angle error (rad) are both at most ``tol``.
        max_iter: trial steps per attempt.
        restarts: random restarts allowed per target.
        rng: a seed, a numpy Generator, or None (fresh entropy): see above.
        workers: processes to split the targets over (see above).
        executor: where the work units run (see above).

    Raises:
        FrameNotFound: ``frame`` is not a frame of the robot.
        ChainError: no joint of the robot moves ``frame``.
        InvalidInput: malformed targets, seeds or parameters.
        RedikError: a worker process died.
    """
    _check_robot(robot)
    tol = _checks.number(tol, "tol", positive=True)
    values, pose = _targets(targets)
    reach = cached_reach(robot, frame, tol, pose)
    count = values.shape[0]
    starts = _starts(robot, q0, count)
    max_iter, restarts = counts(max_iter, restarts)
    seeds = _seeds(rng, count)
    workers = _checks.count(workers, "workers") or (os.cpu_count() or 1)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInput(
            f"executor must be a concurrent.futures.Executor (with submit), got {type(executor).__name__}"
        )
    problem = _Problem(reach.frame_id, reach.tol, max_iter, restarts, pose)
    if executor is None and workers == 1:
        solved = reach.solve_batch(starts, values, seeds, (max_iter, restarts))
    else:
        # As solve_batch does: on an executor, two work units per core of this machine.
        units = workers if executor is None else max(1, min(count, 2 * (os.cpu_count() or 1)))
        solved = _in_units(robot, problem, values, starts, seeds, units, executor)
    return IKBatchResult(
        q=solved.q,
        success=solved.converged,
        iterations=solved.iterations,
        restarts=solved.restarts,
        position_error=solved.position_error,
        rotation_error=solved.rotation_error if pose else None,
    )


@dataclass(frozen=True)
class _Problem:
    """What every target of a batch shares: the frame, the tolerance and the budgets."""

    frame_id: int
    tol: float
    max_iter: int
    restarts: int
    pose: bool


def solve_unit(
    robot: Robot, problem: _Problem, values: np.ndarray, starts: np.ndarray, seeds: np.ndarray
) -> Solutions:
    """One work unit of [`ik_batch`][], where an executor runs it: its rows, on one thread."""
    reach = cached_reach(robot, problem.frame_id, problem.tol, problem.pose)
    # A work unit is one core's already: it spawns no threads of its own.
    return reach.solve_batch(starts, values, seeds, (problem.max_iter, problem.restarts), threads=1)


def _in_units(
    robot: Robot,
    problem: _Problem,
    values: np.ndarray,
    starts: np.ndarray,
    seeds: np.ndarray,
    units: int,
    executor: Executor | None,
) -> Solutions:
    """The batch in ``units`` parts, on ``executor`` or on a pool of as many processes of this machine."""
    from concurrent.futures.process import BrokenProcessPool

    from .executors import discard_pool, process_pool

    pool = process_pool(units) if executor is None else executor
    # Workers need the kinematics, not the meshes that would make a robot hundreds of megabytes.
    light = robot.without_geometry()
    chunks = [chunk for chunk in np.array_split(np.arange(values.shape[0]), units) if chunk.size]
    try:
        futures = [pool.submit(solve_unit, light, problem, values[u], starts[u], seeds[u]) for u in chunks]
        parts = [future.result() for future in futures]
    except BrokenProcessPool as exc:
        if executor is None:
            discard_pool(units)
        raise RedikError(f"a worker process of ik_batch died ({exc})") from exc
    for unit, (part, chunk) in enumerate(zip(parts, chunks, strict=True)):
        _check_unit(part, unit, chunk, robot.nq)
    return Solutions(*(np.concatenate(rows) for rows in zip(*parts, strict=True)))


def _check_unit(part: object, unit: int, chunk: np.ndarray, nq: int) -> None:
    """Refuse what an executor returns for a work unit unless it is the unit's [`Solutions`][]."""
    where = f"the executor's result for work unit {unit} (targets {chunk[0]} to {chunk[-1]})"
    if not isinstance(part, Solutions):
        raise InvalidInput(f"{where} is {type(part).__name__}, not the Solutions that solve_unit returns")
    for field, rows in zip(Solutions._fields, part, strict=True):
        expected = (len(chunk), nq) if field == "q" else (len(chunk),)
        if np.shape(rows) != expected:
            raise InvalidInput(f"{where} has {field} of shape {np.shape(rows)}, not {expected}")


def _targets(targets: Sequence[pin.SE3] | ArrayLike) -> tuple[np.ndarray, bool]:
    """The targets as [`Reach`][redik.solvers.reach.Reach] reads them, (n, 4, 4) or (n, 3), and if poses."""
    if isinstance(targets, pin.SE3):
        raise InvalidInput("targets must be a sequence of poses or points; for one target, call redik.ik")
    items = list(targets) if isinstance(targets, Sequence) and not isinstance(targets, str) else []
    poses = [item for item in items if isinstance(item, pin.SE3)]
    if items and len(poses) == len(items):
        homogeneous = np.array([pose.homogeneous for pose in poses])
    else:
        array = _as_array(targets)
        if array.ndim == 2 and array.shape[1] == 3 and array.shape[0] >= 1:
            _checks.finite(array, "targets")
            return np.ascontiguousarray(array), False
        if not (array.ndim == 3 and array.shape[1:] == (4, 4) and array.shape[0] >= 1):
            raise InvalidInput(
                "targets must be n >= 1 poses (pinocchio.SE3 objects, or homogeneous transforms of shape "
                f"(n, 4, 4)) or points of shape (n, 3), got shape {array.shape}"
            )
        bottom = np.flatnonzero((array[:, 3] != [0.0, 0.0, 0.0, 1.0]).any(axis=1))
        if bottom.size:
            last = array[bottom[0], 3].tolist()
            raise InvalidInput(
                f"targets[{bottom[0]}] is no homogeneous transform: its last row is {last}, not [0, 0, 0, 1]"
            )
        homogeneous = array
    for index, placement in enumerate(homogeneous):
        if rigid_inverse(placement) is None:
            raise InvalidInput(f"targets[{index}] must be a finite SE3 with a proper rotation matrix")
    return np.ascontiguousarray(homogeneous, dtype=float), True


def _as_array(targets: object) -> np.ndarray:
    # Bools, numeric strings and complex numbers are refused, not converted by accident.
    return _checks.real_array(
        targets, "targets", "pinocchio.SE3 poses, homogeneous transforms (n, 4, 4) or points (n, 3)"
    )


def _starts(robot: Robot, q0: ArrayLike | None, count: int) -> np.ndarray:
    """Each target's first seed (n, nq), checked as [`redik.ik`][redik.solvers.ik.ik] checks its own."""
    if q0 is None:
        return np.tile(_middle(robot), (count, 1))
    shape = np.shape(q0)
    if shape == (robot.nq,):
        return np.tile(robot.configuration(q0, "q0"), (count, 1))
    if shape != (count, robot.nq):
        raise InvalidInput(
            f"q0 must be one seed of shape ({robot.nq},) or one per target, ({count}, {robot.nq}); "
            f"got {shape}"
        )
    return np.array([robot.configuration(seed, f"q0[{index}]") for index, seed in enumerate(np.asarray(q0))])


def _seeds(rng: np.random.Generator | int | None, count: int) -> np.ndarray:
    """One restart seed per target (n,), as ``count`` calls of [`ik`][redik.solvers.ik.ik] draw from rng."""
    if isinstance(rng, np.random.Generator):
        return rng.integers(0, _SEEDS, size=count, dtype=np.uint64)
    if rng is None:
        return np.array([restart_seed(None) for _ in range(count)], dtype=np.uint64)
    _checks.seed(rng)
    return np.random.default_rng(rng).integers(0, _SEEDS, size=count, dtype=np.uint64)
