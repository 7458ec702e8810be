"""Inverse kinematics of any serial arm: reach a pose inside the joint limits, then serve a secondary task.

:func:`ik` documents the algorithm; :mod:`redik.benchmarks.ik` measures it on every arm of the zoo.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import ChainError, InvalidInput, RedundancyWarning
from ..limits import Collisions, Limit, PositionLimit
from ..limits.position import clamp, wrap
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from ..resolve._kernel import COST, RESIDUAL_NORM
from ..tasks import PoseTask, PositionTask, Task
from .options import OptionKeywords, Options
from .solve import History, Result
from .stack import Stack

if TYPE_CHECKING:
    from typing_extensions import Unpack

# Levenberg-Marquardt: damping^2 = lambda E; lambda adapts to the trial outcomes.
_LAMBDA_START = 1e-2
_LAMBDA_DOWN = 2.0
_LAMBDA_UP = 8.0
_LAMBDA_MIN = 1e-12
# Stuck: E has not fallen below _STALL_RATIO times its value _STALL_WINDOW trials ago.
_STALL_WINDOW = 5
_STALL_RATIO = 0.5
# Secondary phase: trust radius on max |dq_i|, and the corrector's iteration budget.
_RADIUS_START = 0.25
_RADIUS_MAX = 1.0
_CORRECTOR_ITER = 10
# Relative change of every secondary cost below which the walk has converged.
_COST_RTOL = 1e-10
# Random draws allowed to find one collision-free restart.
_RESTART_DRAWS = 100


@dataclass(frozen=True)
class IKResult(Result):
    """The outcome of :func:`ik`: a :class:`~redik.Result` with the IK's own verdict.

    ``converged`` is ``success`` and, with a secondary task, the secondary
    walk stopping by its own criterion rather than its iteration budget.
    ``iterations`` counts every trial step (one kinematics pass each) over all
    attempts and both phases; ``history`` holds the accepted iterates of the
    attempt that produced ``q``, then those of the secondary walk.
    """

    success: bool
    """The target is met within ``tol`` (position and rotation) with q inside the limits."""
    restarts: int
    """Random restarts used before the primary converged (or all of them)."""
    position_error: float
    """|p(q) - p_target| at the returned q, in metres."""
    rotation_error: float | None
    """Rotation angle between the frame and the target at q, in radians (None for a point)."""


@dataclass(frozen=True)
class _Attempt:
    q: np.ndarray
    energy: float
    steps: int
    converged: bool


class _Clearance:
    """The margins of the :class:`~redik.Collisions` limits, checked by coal at every iterate of ik.

    A configuration keeps them when each pair is at least at its *floor*:
    the margin, or its distance at the iterate before if that was already
    closer (a start allowed in collision must not get deeper).
    """

    def __init__(self, limits: tuple[Limit, ...]) -> None:
        self.limits = [limit for limit in limits if isinstance(limit, Collisions)]

    def floors(self, q: np.ndarray) -> list[np.ndarray] | None:
        """Each limit's floors at q (after its start check); ``None`` without collision limits."""
        if not self.limits:
            return None
        kinematics = self.limits[0].robot.kinematics(q)
        floors = []
        for limit in self.limits:
            distance = limit.pairs.signed_distances(kinematics)
            limit.check_distances(distance)
            floors.append(np.minimum(distance, limit.margin))
        return floors

    def keeps(
        self, q: np.ndarray, floors: list[np.ndarray] | None
    ) -> list[np.ndarray] | Literal[False] | None:
        """The floors at q if q keeps ``floors``, else ``False``; ``None`` without collision limits."""
        if floors is None:
            return None
        kinematics = self.limits[0].robot.kinematics(q)
        new = []
        for limit, floor in zip(self.limits, floors, strict=True):
            distance = limit.pairs.signed_distances(kinematics)
            if not (distance >= floor).all():
                return False
            new.append(np.minimum(distance, limit.margin))
        return new

    def clear(self, q: np.ndarray) -> bool:
        """Whether q keeps every pair at the margin."""
        margins = [np.full(len(limit.pairs), limit.margin) for limit in self.limits]
        return not self.limits or self.keeps(q, margins) is not False


class _Reach:
    """Levenberg-Marquardt on the primary alone, saturated at the joint limits.

    Two buffer sets hold the residual and Jacobian of the current point and
    of the trial point, so that a rejected trial costs one kinematics pass and
    nothing else; the step is one compiled call (:func:`redik.resolve.damped.damped_step`).

    The convergence test reads the residual: for a pose, ``r = log6 = (v, w)``
    gives the rotation angle ``|w|`` exactly and bounds the position error,
    ``|p - p_target| = |V(w) v| <= |v|`` (the singular values of the SO(3)
    Jacobian V are 1 and ``sinc(|w|/2)``), so the test is conservative by a
    factor ``1 - |w|^2/24`` at most. :meth:`errors` gives the exact errors.
    """

    def __init__(self, task: PoseTask | PositionTask, tol: float, clearance: _Clearance) -> None:
        self.task = task
        self.clearance = clearance
        self.robot = task.robot
        self.tol = tol
        nv = self.robot.nv
        linear = 3
        self._buffers = []
        for _ in range(2):
            residual = np.empty(task.dim)
            self._buffers.append((residual, np.empty((task.dim, nv)), residual[:linear], residual[linear:]))
        self._step = np.empty(nv)
        self._step_lower = np.empty(nv)
        self._step_upper = np.empty(nv)
        # Full-turn joints are wrapped by whole turns instead of being stopped at a limit.
        index = self.robot.limit_index.copy()
        index[(index >= 0) & self.robot.periodic[np.maximum(index, 0)]] = -1
        self._index = index

    def errors(self, q: np.ndarray) -> tuple[float, float]:
        """The exact position error (m) and rotation angle error (rad) at q."""
        kinematics = Kinematics(self.robot, q)
        if isinstance(self.task, PoseTask):
            return self.task.errors(kinematics)
        offset = kinematics.placement(self.task.frame_id).translation - self.task.target
        return math.sqrt(offset @ offset), 0.0

    def descend(self, q: np.ndarray, max_iter: int, iterates: list[tuple[np.ndarray, float]]) -> _Attempt:
        """Iterate from q (within the limits) until converged, stuck or ``max_iter`` trials.

        Appends every accepted iterate (q, |r|) to ``iterates``, starting with q.
        With collision limits, a trial that takes a pair below its floor
        (:class:`_Clearance`) is rejected like one that raises the residual.
        """
        robot, task = self.robot, self.task
        tol2 = self.tol * self.tol
        model, lower, upper, index, periodic = (
            robot.model,
            robot.lower,
            robot.upper,
            self._index,
            robot.periodic,
        )
        step, step_lower, step_upper = self._step, self._step_lower, self._step_upper
        current, trial = self._buffers
        task.write(Kinematics(robot, q), current[0], current[1])
        energy = 0.5 * current[0].dot(current[0])
        iterates.append((q, math.sqrt(2.0 * energy)))
        converged = _within(current, tol2)
        floors = self.clearance.floors(q)
        scale = _LAMBDA_START
        energies = [energy]
        steps = 0
        while not converged and steps < max_iter:
            _trial_step(current[1], current[0], math.sqrt(scale * energy), q, lower, upper, index,
                        step_lower, step_upper, step)  # fmt: skip
            candidate = pin.integrate(model, q, step)
            wrap(candidate, lower, upper, periodic)
            task.write(Kinematics(robot, candidate), trial[0], trial[1])
            trial_energy = 0.5 * trial[0].dot(trial[0])
            steps += 1
            kept = self.clearance.keeps(candidate, floors) if trial_energy < energy else False
            if kept is not False:
                floors = kept
                current, trial = trial, current
                q, energy = candidate, trial_energy
                converged = _within(current, tol2)
                iterates.append((q, math.sqrt(2.0 * energy)))
                scale = max(scale / _LAMBDA_DOWN, _LAMBDA_MIN)
            else:
                scale *= _LAMBDA_UP
            energies.append(energy)
            if len(energies) > _STALL_WINDOW and energy > _STALL_RATIO * energies[-1 - _STALL_WINDOW]:
                break
        return _Attempt(q, energy, steps, converged)


def _within(buffers: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], tol2: float) -> bool:
    """Both parts of the residual (linear, angular) are within tol."""
    linear, angular = buffers[2], buffers[3]
    return bool(linear.dot(linear) <= tol2 and angular.dot(angular) <= tol2)


def _trial_step(
    jacobian: np.ndarray,
    residual: np.ndarray,
    damping: float,
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    index: np.ndarray,
    step_lower: np.ndarray,
    step_upper: np.ndarray,
    step: np.ndarray,
) -> None:
    """The saturated Levenberg-Marquardt step at q, in one compiled call."""
    _native.trial_step(jacobian, residual, damping, q, lower, upper, index, step_lower, step_upper, step)


def ik(
    robot: Robot,
    frame: str | int,
    target: pin.SE3 | ArrayLike,
    q0: ArrayLike | None = None,
    secondary: Task | Sequence[Task] | None = None,
    *,
    options: Options | None = None,
    tol: float = 1e-6,
    max_iter: int = 100,
    restarts: int = 200,
    rng: np.random.Generator | int | None = None,
    **keywords: Unpack[OptionKeywords],
) -> IKResult:
    r"""Joint configuration that puts ``frame`` at ``target`` inside the joint limits.

    It runs in two phases.

    **Reach** (the primary alone). Levenberg-Marquardt on the residual r of a
    :class:`~redik.PoseTask` (``log6`` of the pose error, with its exact
    Jacobian) or of a :class:`~redik.PositionTask`. Each trial step is the damped
    least-squares increment

    .. math:: dq = \arg\min |J dq + r|^2 + \lambda E |dq|^2, \qquad E = \tfrac12 |r|^2,

    saturated at the joint limits (below), one compiled call
    (:func:`redik.resolve.damped.damped_step`). A trial is accepted when it lowers E;
    ``lambda`` then halves, else it grows eightfold and the step is retried from
    the same point. The damping scales with E, so the iteration turns into
    Gauss-Newton, with its quadratic convergence, near the solution. An attempt
    is *stuck* when E has not halved over the last 5 trials (a local minimum,
    often with a joint pressed against its limit, or a crawl near a
    singularity); ``ik`` then restarts from a configuration drawn uniformly within
    the limits, up to ``restarts`` times.

    **Joint limits** are saturated in the null space (SNS; Flacco, De Luca and
    Khatib, ICRA 2012): when the increment would take joints out of their range,
    the most critical one is fixed at its limit, its column is removed, and the
    other joints solve for what it no longer provides; repeat until the step is
    feasible. Revolute joints whose range spans a full turn (UR arms: +-2 pi or
    +-pi) are not stopped at a limit but wrapped by whole turns, which moves no
    frame. Every iterate, the first included (q0 is clipped, or wrapped), lies
    within ``robot.lower`` and ``robot.upper``; continuous joints are unbounded.

    **Secondary** (only once the primary has converged). A predictor-corrector
    walk on the configurations that meet the primary: the predictor is the step
    of the stack ``[primary, *secondary]`` by the chosen ``method`` (best
    projection by default, eq. (29)), saturated at the limits
    (:func:`redik.resolve.saturation.saturate`) and capped by a trust radius on its largest
    joint increment; the corrector is the reach phase, without restarts, from the
    predicted point. A step is accepted only if the corrected point meets the
    primary within ``tol`` and lowers the secondary costs (lexicographically,
    highest level first); the radius then doubles, else it shrinks fourfold. The
    walk stops (converged) when the wanted step or the radius falls below
    ``tol``, or when the costs no longer change. Every accepted iterate meets the
    primary within ``tol`` and the limits.

    Never raises for an unreachable target: the result then has
    ``success=False`` and the best q found (lowest residual of all attempts).

    Args:
        robot: the robot (from :func:`redik.load`).
        frame: the frame to place, by name or index.
        target: a ``pinocchio.SE3`` pose (a 6-D task) or a 3-D point for the
            frame's origin, in the world frame.
        q0: the first seed (nq,), brought within the limits (clipped, or
            wrapped for full-turn joints). Default: the middle of every joint
            range (neutral for unbounded joints).
        secondary: a task, or a priority list of tasks, to serve with the
            redundancy left once the target is met (see :mod:`redik.tasks`).
        tol: the target is met when the position error (m) and the rotation
            angle error (rad) are both at most ``tol``.
        max_iter: trial steps per attempt; also the number of predictor steps
            of the secondary walk.
        restarts: random restarts allowed when an attempt is stuck.
        rng: seed or generator for the restarts (``None``: fresh entropy).
        options: how the secondary walk resolves its predictor steps
            (:class:`~redik.Options`: the method, the gains, the weighting...);
            the keyword arguments build one. The position limits always hold.
        **keywords: fields of :class:`~redik.Options`.

    Raises:
        FrameNotFound: ``frame`` is not a frame of the robot.
        ChainError: no joint of the robot moves ``frame``.
        InvalidInput: a malformed target, seed, task list or parameter.

    Warns:
        RedundancyWarning: a secondary task was given, but the target uses
            every degree of freedom (a 6-D pose on a 6-joint arm); it is skipped.
    """
    if not isinstance(robot, Robot):
        raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
    primary = _primary_task(robot, frame, target)
    lower_levels = _secondary_tasks(robot, secondary)
    user_options = Options.build(options, keywords)
    user_limits = () if isinstance(user_options.limits, bool) else user_options.limits
    others = (limit for limit in user_limits if not isinstance(limit, PositionLimit))
    walk_limits = (PositionLimit(robot), *others)
    walk_options = user_options.replace(limits=walk_limits)
    tol = _checks.number(tol, "tol", positive=True)
    max_iter = _checks.count(max_iter, "max_iter", minimum=1)
    restarts = _checks.count(restarts, "restarts")
    _checks.seed(rng)
    start = _middle(robot) if q0 is None else robot.configuration(q0, "q0").copy()
    wrap(start, robot.lower, robot.upper, robot.periodic)

    clearance = _Clearance(walk_limits)
    clearance.floors(start)
    reach = _Reach(primary, tol, clearance)
    outcome, iterates, iterations, used = _reach_with_restarts(reach, start, max_iter, restarts, rng)
    qs = [row[0] for row in iterates]
    norms = [row[1] for row in iterates]
    q, converged = outcome.q, outcome.converged
    walk_rows: list[tuple[np.ndarray, float, np.ndarray]] = []
    if outcome.converged and lower_levels:
        if robot.nv <= primary.dim:
            warnings.warn(
                f"the {primary.dim}-D target uses all {robot.nv} degrees of freedom of {robot.name!r}: "
                "no redundancy is left, so the secondary task is skipped",
                RedundancyWarning,
                stacklevel=2,
            )
        else:
            stack = Stack([primary, *lower_levels], walk_options)
            walk = _serve(reach, stack, outcome, max_iter)
            iterations += walk.steps
            q, converged = walk.q, walk.converged
            walk_rows = walk.rows
    # One kinematics pass per iterate, shared by every lower level's cost.
    costs = np.array(
        [[task.cost_at(kinematics) for task in lower_levels] for kinematics in map(robot.kinematics, qs)]
    ).reshape(len(qs), -1)
    if walk_rows:
        qs += [row[0] for row in walk_rows]
        norms += [row[1] for row in walk_rows]
        costs = np.vstack([costs, *[row[2] for row in walk_rows]])
    errors = reach.errors(q)
    return IKResult(
        q=q,
        converged=converged,
        iterations=iterations,
        # ik records neither its step norms nor the stationarity of its iterates.
        history=History(
            np.array(qs), np.array(norms), costs, np.full(len(qs), np.nan), np.full(costs.shape, np.nan)
        ),
        method=walk_options.method,
        evaluations=iterations,
        success=outcome.converged,
        restarts=used,
        position_error=errors[0],
        rotation_error=errors[1] if isinstance(primary, PoseTask) else None,
    )


def _reach_with_restarts(
    reach: _Reach, start: np.ndarray, max_iter: int, restarts: int, rng: np.random.Generator | int | None
) -> tuple[_Attempt, list[tuple[np.ndarray, float]], int, int]:
    """Descend from ``start``, then from random configurations until one converges.

    Returns the converged attempt (or the one with the lowest residual) with
    its iterates, the trial steps of all attempts and the restarts used.
    """
    robot = reach.robot
    generator: np.random.Generator | None = None
    best: tuple[_Attempt, list[tuple[np.ndarray, float]]] | None = None
    iterations = 0
    attempt = 0
    while True:
        if attempt == 0:
            seed = start
        else:
            # Built only when needed: default_rng costs as much as a few trial steps.
            generator = np.random.default_rng(rng) if generator is None else generator
            drawn = _clear_configuration(robot, reach.clearance, generator)
            if drawn is None:
                assert best is not None
                return best[0], best[1], iterations, attempt - 1
            seed = drawn
        iterates: list[tuple[np.ndarray, float]] = []
        outcome = reach.descend(seed, max_iter, iterates)
        iterations += outcome.steps
        if outcome.converged:
            return outcome, iterates, iterations, attempt
        if best is None or outcome.energy < best[0].energy:
            best = (outcome, iterates)
        if attempt == restarts:
            return best[0], best[1], iterations, attempt
        attempt += 1


@dataclass(frozen=True)
class _Walk:
    q: np.ndarray
    steps: int
    converged: bool
    rows: list[tuple[np.ndarray, float, np.ndarray]]


def _serve(reach: _Reach, stack: Stack, start: _Attempt, max_iter: int) -> _Walk:
    """The secondary phase: at most ``max_iter`` predictor-corrector steps, the primary within tol."""
    robot = stack.robot
    tol = reach.tol
    q = start.q
    increments, summary = stack.iterate(q)
    direction = increments[0].copy()
    costs = summary[COST, 1:].copy()
    radius = _RADIUS_START
    rows: list[tuple[np.ndarray, float, np.ndarray]] = []
    steps = 0
    for _ in range(max_iter):
        largest = float(np.abs(direction).max())
        if largest <= tol or radius <= tol:
            return _Walk(q, steps, True, rows)
        candidate = pin.integrate(robot.model, q, min(1.0, radius / largest) * direction)
        clamp(candidate, robot.lower, robot.upper)
        if not reach.clearance.clear(candidate):
            steps += 1
            radius /= 4.0
            continue
        corrected = reach.descend(candidate, _CORRECTOR_ITER, [])
        steps += 1 + corrected.steps
        if corrected.converged:
            increments, summary = stack.iterate(corrected.q)
            new_costs = summary[COST, 1:]
            if _lower(new_costs, costs):
                settled = bool(np.all(np.abs(new_costs - costs) <= _COST_RTOL * np.abs(costs)))
                q, direction, costs = corrected.q, increments[0].copy(), new_costs.copy()
                rows.append((q, float(summary[RESIDUAL_NORM, 0]), costs))
                if settled:
                    return _Walk(q, steps, True, rows)
                radius = min(2.0 * radius, _RADIUS_MAX)
                continue
        radius /= 4.0
    return _Walk(q, steps, False, rows)


def _clear_configuration(
    robot: Robot, clearance: _Clearance, generator: np.random.Generator
) -> np.ndarray | None:
    """A configuration drawn uniformly within the limits that keeps every collision margin, or None."""
    for _ in range(_RESTART_DRAWS):
        q = robot.random_configuration(generator)
        if clearance.clear(q):
            return q
    return None


def _lower(new: np.ndarray, old: np.ndarray) -> bool:
    """Whether the ``new`` level costs are lexicographically lower: the first that changes falls."""
    for candidate, reference in zip(new, old, strict=True):
        margin = 1e-12 * max(1.0, abs(reference))
        if candidate < reference - margin:
            return True
        if candidate > reference + margin:
            return False
    return False


def _primary_task(robot: Robot, frame: str | int, target: pin.SE3 | ArrayLike) -> PoseTask | PositionTask:
    frame_id = robot.frame_id(frame)
    if robot.model.frames[frame_id].parentJoint == 0:
        name = robot.model.frames[frame_id].name
        raise ChainError(
            f"no joint of {robot.name!r} moves frame {name!r}: it is fixed to the base, "
            "so it cannot be placed; choose a frame on the chain"
        )
    if isinstance(target, pin.SE3):
        return PoseTask(robot, frame_id, target)
    if np.shape(target) != (3,):
        raise InvalidInput(
            f"target must be a pinocchio.SE3 pose or a 3-D point (x, y, z), got {type(target).__name__} "
            f"of shape {np.shape(target)}"
        )
    return PositionTask(robot, frame_id, target)


def _secondary_tasks(robot: Robot, secondary: Task | Sequence[Task] | None) -> list[Task]:
    if secondary is None:
        return []
    candidates = [secondary] if isinstance(secondary, Task) else secondary
    if isinstance(candidates, str) or not isinstance(candidates, Sequence):
        raise InvalidInput(f"secondary must be a Task or a list of Tasks, got {type(secondary).__name__}")
    tasks = list(candidates)
    for position, task in enumerate(tasks):
        if not isinstance(task, Task):
            raise InvalidInput(f"secondary task {position} must be a redik Task, got {type(task).__name__}")
        if task.robot is not robot:
            raise InvalidInput(f"secondary task {position} belongs to another Robot object")
    return tasks


def _middle(robot: Robot) -> np.ndarray:
    """The middle of every bounded joint range, neutral for the unbounded coordinates."""
    q = robot.neutral()
    bounded = np.isfinite(robot.lower) & np.isfinite(robot.upper)
    q[bounded] = 0.5 * (robot.lower[bounded] + robot.upper[bounded])
    return q
