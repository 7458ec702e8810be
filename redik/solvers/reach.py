r"""The reach phase of IK, compiled: Levenberg-Marquardt on a frame's pose or point, with restarts.

[`redik.ik`][redik.solvers.ik.ik] documents the algorithm. Everything of one solve runs in one
compiled call (``native/solvers/reach.cpp``): the trial steps, their
kinematics, the restarts and their random configurations. Every trial step is
a step of the compiled stack that a [`solve`][redik.solvers.solve.solve] of the primary alone
would take: the same compiled pose or point task, the same position limits
(full-turn joints wrapped by whole turns instead of stopped), the same
`redik.limits` objects (a [`Collisions`][redik.Collisions] among them gives its
velocity damper's rows and its guarantee), resolved at the trial's damping.

The restarts draw their configurations from SplitMix64 (Steele, Lea and
Flood, OOPSLA 2014) seeded with one 64-bit integer, so a solve is a
deterministic function of its seed on every platform.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .. import _native
from ..errors import ChainError, InvalidInput
from ..limits import Limit
from ..model.robot import Robot
from ..tasks import PoseTask, PositionTask
from .stack import Stack


class Solved(NamedTuple):
    """A whole reach phase: the attempt it kept, what it cost, and the exact errors where it ends.

    A named tuple rather than a dataclass: it is built once per solve, where a
    microsecond counts.
    """

    q: np.ndarray
    """(nq,) the converged attempt's last iterate, or that of the attempt with the lowest E."""
    converged: bool
    """That attempt met the target within tol."""
    iterates: np.ndarray
    """(k, nq) its accepted iterates, its start first."""
    norms: np.ndarray
    """(k,) their residual norms |r|."""
    iterations: int
    """Trial steps of all attempts."""
    restarts: int
    """Restarts used."""
    position_error: float
    """|p(q) - p_target| in metres."""
    rotation_error: float
    """The rotation angle between the frame and the target in radians (0 for a point)."""


class Attempt(NamedTuple):
    """One descent: where it ended and the accepted iterates on the way."""

    q: np.ndarray
    """(nq,) the last accepted iterate."""
    energy: float
    """``E = 1/2 |r|^2`` there."""
    steps: int
    """Trial steps taken (one kinematics pass each)."""
    converged: bool
    """The residual is within tol."""
    iterates: np.ndarray
    """(k, nq) the accepted iterates, the start first."""


class Solutions(NamedTuple):
    """Many reach phases ([`Reach.solve_batch`][]): one row per problem, as [`Solved`][] has it."""

    q: np.ndarray
    """(n, nq)"""
    converged: np.ndarray
    """(n,) bool"""
    iterations: np.ndarray
    """(n,)"""
    restarts: np.ndarray
    """(n,)"""
    position_error: np.ndarray
    """(n,) m"""
    rotation_error: np.ndarray
    """(n,) rad, zeros for points"""


class Walk(NamedTuple):
    """The secondary phase of [`ik`][redik.solvers.ik.ik]: where it ended, and the iterates it accepted."""

    q: np.ndarray
    steps: int
    converged: bool
    iterates: np.ndarray
    """(k, nq)"""
    norms: np.ndarray
    """(k,) the primary residual norm at each"""
    costs: np.ndarray
    """(k, levels) the lower levels' costs at each"""


class Reach:
    """Levenberg-Marquardt on the pose or the position of one frame, within the limits.

    Built once per robot, frame, kind of target, tolerance and limits
    ([`cached_reach`][]); [`aim`][] sets the target of the calls that follow.

    Raises:
        ChainError: no joint of the robot moves the frame.
    """

    def __init__(self, robot: Robot, frame_id: int, tol: float, pose: bool, limits: Sequence[Limit]) -> None:
        frame = robot.model.frames[frame_id]
        if frame.parentJoint == 0:
            raise ChainError(
                f"no joint of {robot.name!r} moves frame {frame.name!r}: it is fixed to the base, "
                "so it cannot be placed; choose a frame on the chain"
            )
        self.robot = robot
        self.frame_id = frame_id
        self.tol = tol
        self.limits = list(limits)
        """The limits beyond the position limits (which every reach keeps)."""
        self.task: PoseTask | PositionTask = (
            PoseTask(robot, frame_id, pin.SE3.Identity())
            if pose
            else PositionTask(robot, frame_id, np.zeros(3))
        )
        """The primary, whose target [`aim`][redik.solvers.reach.Reach.aim] moves."""
        self.native = _native.solvers.Reach(self.task.native, [limit.compiled() for limit in limits], tol)

    def aim(self, target: pin.SE3 | np.ndarray) -> None:
        """Set the target of the calls that follow: a pose, or a point (3,).

        Raises:
            InvalidInput: a pose that is not a finite SE3 with a proper rotation matrix.
        """
        # Straight to the compiled task, which checks the placement (the task's Python target reads it back).
        try:
            self.task.native.target = target.homogeneous if isinstance(target, pin.SE3) else target
        except InvalidInput:
            raise InvalidInput("target must be a finite SE3 with a proper rotation matrix") from None

    def descend(self, q: np.ndarray, max_iter: int) -> Attempt:
        """One attempt from q (within the limits): until converged, stuck or ``max_iter`` trial steps."""
        return Attempt(*self.native.descend(q, max_iter))

    def solve(self, q: np.ndarray, max_iter: int, restarts: int, seed: int) -> Solved:
        """Bring q within the limits and descend from it, then from random configurations drawn from ``seed``.

        Stops at the first attempt that converges, or after ``restarts``
        restarts with the attempt of lowest E. Restarts start only where every
        limit holds (every collision pair at its margin); if none of 100 draws
        does, the restarts end.
        """
        return Solved._make(self.native.solve(q, _settings(max_iter, restarts), seed))

    def errors(self, q: np.ndarray) -> tuple[float, float]:
        """The exact position error (m) and rotation angle error (rad, 0 for a point) at q."""
        return self.native.errors(q)

    def serve(self, stack: Stack, q: np.ndarray, max_iter: int) -> Walk:
        """The secondary walk of [`ik`][redik.solvers.ik.ik] from q, with the predictor steps of ``stack``."""
        return Walk(*self.native.serve(stack.native, q, max_iter))

    def solve_batch(
        self,
        starts: np.ndarray,
        targets: np.ndarray | Sequence[np.ndarray],
        seeds: np.ndarray,
        budget: tuple[int, int],
        threads: int = 0,
    ) -> Solutions:
        """[`solve`][] for each row of ``starts`` (n, nq) to its target, a point (3,) or a placement (4, 4).

        ``budget`` is ``(max_iter, restarts)``. The solves share out over
        ``threads`` threads (0: those of [`redik.solvers.batch.set_threads`][redik.solvers.batch.set_threads])
        without the GIL; no iterates are kept. Each row is what [`solve`][] gives for it.
        """
        settings = _settings(*budget)
        settings.threads = threads
        aims = [
            np.asarray(target, dtype=float).reshape(3, 1) if np.size(target) == 3 else target
            for target in targets
        ]
        q, converged, iterations, restarts_used, position, rotation = self.native.solve_batch(
            list(starts), aims, [int(seed) for seed in seeds], settings
        )
        return Solutions(
            q, converged, iterations.astype(np.int64), restarts_used.astype(np.int64), position, rotation
        )


def _settings(max_iter: int, restarts: int) -> _native.solvers.ReachSettings:
    settings = _native.solvers.ReachSettings()
    settings.max_iter = max_iter
    settings.restarts = restarts
    return settings


def cached_reach(
    robot: Robot, frame: str | int, tol: float, pose: bool, limits: Sequence[Limit] = ()
) -> Reach:
    """The [`Reach`][] of a robot's frame, built on first use and kept with the robot (per thread).

    The key holds the types of ``frame`` and ``tol`` beside their values, so
    that ``tol=True`` never finds the Reach of ``tol=1``, and the identity of
    each limit.

    Raises:
        FrameNotFound: ``frame`` is not a frame of the robot.
        ChainError: no joint of the robot moves it.
    """
    key = (Reach, frame, type(frame), tol, type(tol), pose, *map(id, limits))
    cache = robot.workspace.cache
    try:
        found = cache.get(key)
    except TypeError:  # an unhashable frame: robot.frame_id names what is wrong with it
        return Reach(robot, robot.frame_id(frame), tol, pose, limits)
    # A limit's id may be a dead limit's: the reach must hold these very limits.
    if found is None or any(a is not b for a, b in zip(found.limits, limits, strict=True)):
        found = cache[key] = Reach(robot, robot.frame_id(frame), tol, pose, limits)
    return found
