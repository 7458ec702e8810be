"""Inverse kinematics of any serial arm: reach a pose inside the joint limits, then serve a secondary task.

:func:`ik` documents the algorithm; :mod:`redik.benchmarks.ik` measures it on every arm of the zoo.
"""

from __future__ import annotations

import secrets
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput, RedundancyWarning
from ..limits import Collisions, Limit, PositionLimit
clamp = None  # TEMP
from ..model.lie import rigid_inverse
from ..model.robot import Robot
COST, RESIDUAL_NORM = 1, 0  # TEMP
from ..tasks import PoseTask, PositionTask, Task
from .options import OptionKeywords, Options
from .reach import Reach, cached_reach
from .solve import History, Result
from .stack import Stack

if TYPE_CHECKING:
    from typing_extensions import Unpack

# Secondary phase: trust radius on max |dq_i|, and the corrector's iteration budget.
_RADIUS_START = 0.25
_RADIUS_MAX = 1.0
_CORRECTOR_ITER = 10
# Relative change of every secondary cost below which the walk has converged.
_COST_RTOL = 1e-10
# What the secondary walk resolves its steps with when no option is given.
_DEFAULT_OPTIONS = Options().replace(limits=True)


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


class Goal(NamedTuple):
    """A checked IK target, as given and as :class:`~redik.solvers.reach.Reach` reads it."""

    target: pin.SE3 | np.ndarray
    """The pose, or the point (3,)."""
    values: np.ndarray
    """``T^{-1}`` flattened (16,) for a pose, the point (3,) for a point."""


class _Clearance:
    """The margins of the :class:`~redik.Collisions` limits, checked by coal at every iterate of ik.

    A configuration keeps them when each pair is at least at its *floor*:
    the margin, or its distance at the iterate before if that was already
    closer (a start allowed in collision must not get deeper). The compiled
    reach phase calls :meth:`begin` at the start of each attempt, :meth:`keeps`
    on each trial that lowers the residual, and :meth:`clear` on each restart
    it draws (:meth:`compiled`).
    """

    def __init__(self, robot: Robot, limits: Sequence[Limit]) -> None:
        self.robot = robot
        self.limits = [limit for limit in limits if isinstance(limit, Collisions)]
        self._floors: list[np.ndarray] = []

    def __bool__(self) -> bool:
        return bool(self.limits)

    def begin(self, q: np.ndarray) -> None:
        """Take the floors at q, the start of an attempt (after its start check)."""
        kinematics = self.robot.kinematics(q)
        self._floors = []
        for limit in self.limits:
            distance = limit.pairs.signed_distances(kinematics)
            limit.check_distances(distance)
            self._floors.append(np.minimum(distance, limit.margin))

    def keeps(self, q: np.ndarray) -> bool:
        """Whether q keeps every pair at its floor; if it does, the floors move to q."""
        floors = self._at_least(q, self._floors)
        if floors is None:
            return False
        self._floors = floors
        return True

    def clear(self, q: np.ndarray) -> bool:
        """Whether q keeps every pair at the margin."""
        margins = [np.full(len(limit.pairs), limit.margin) for limit in self.limits]
        return self._at_least(q, margins) is not None

    def compiled(self) -> _native.PythonClearance | None:
        """The checks as the compiled reach phase calls them, or None without collision limits."""
        if not self.limits:
            return None
        return _native.PythonClearance(self.begin, self.keeps, self.clear, self.robot.nq)

    def _at_least(self, q: np.ndarray, floors: list[np.ndarray]) -> list[np.ndarray] | None:
        """The floors at q if every pair of q is at least at ``floors``, else None."""
        kinematics = self.robot.kinematics(q)
        new = []
        for limit, floor in zip(self.limits, floors, strict=True):
            distance = limit.pairs.signed_distances(kinematics)
            if not (distance >= floor).all():
                return None
            new.append(np.minimum(distance, limit.margin))
        return new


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

    **Reach** (the primary alone). Levenberg-Marquardt on the residual r of the
    pose, ``log6(T^{-1} M(q))`` with its exact Jacobian (as
    :class:`~redik.PoseTask`), or of the point, ``p(q) - p_target`` (as
    :class:`~redik.PositionTask`). Each trial step is the damped
    least-squares increment

    .. math:: dq = \arg\min |J dq + r|^2 + \lambda E |dq|^2, \qquad E = \tfrac12 |r|^2,

    saturated at the joint limits (below; :func:`redik.resolve.damped.damped_step`).
    A trial is accepted when it lowers E; ``lambda`` then halves, else it grows
    eightfold and the step is retried from the same point. The damping scales
    with E, so the iteration turns into Gauss-Newton, with its quadratic
    convergence, near the solution. The target is met when the linear and the
    angular parts of r are both within ``tol``: ``|w|`` is the rotation angle,
    and ``|v|`` bounds the position error (``p - p_target = V(w) v``, whose
    singular values are 1 and ``sinc(|w|/2)``). An attempt is *stuck* when E
    has not halved over the last 5 trials (a local minimum, often with a joint
    pressed against its limit), or over the last 10 once ``E < 1e-4`` (|r|
    below 1.4 cm or 0.8 degrees), where the iteration may crawl towards a
    target that only a singular configuration reaches, at the edge of the
    workspace; ``ik`` then restarts from a configuration drawn uniformly
    within the limits, up to ``restarts`` times. The whole phase, restarts included, is one compiled
    call (:mod:`redik.solvers.reach`, which also says where its kinematics
    come from).

    **Joint limits** are saturated in the null space (SNS; Flacco, De Luca and
    Khatib, ICRA 2012): when the increment would take joints out of their range,
    the most critical one is fixed at its limit, its column is removed, and the
    other joints solve for what it no longer provides; repeat until the step is
    feasible. Revolute joints whose range spans a full turn (UR arms: +-2 pi or
    +-pi) are not stopped at a limit but wrapped by whole turns, which moves no
    frame. Every iterate, the first included (q0 is clipped, or wrapped), lies
    within ``robot.lower`` and ``robot.upper``; continuous joints are unbounded.

    **Obstacles.** With :class:`~redik.Collisions` among the limits, a trial
    that lowers E is accepted only if it keeps every pair at the margin (or,
    for a start allowed in collision, no closer than before), measured by coal;
    restarts draw until a configuration clears every margin (at most 100
    draws), and a start closer than the margin raises
    :class:`~redik.CollisionError` unless allowed. These checks call Python, so
    they cost what coal's distances cost at every trial.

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
    :func:`redik.ik_batch` solves many targets at once, with the same results.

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
        rng: where the restarts' configurations come from: an integer seeds
            them (the same seed, the same result); a numpy Generator gives one
            seed, drawn at every call whether restarts are needed or not; ``None``
            fresh entropy.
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
    _check_robot(robot)
    reach = cached_reach(robot, frame, tol)
    goal = goal_of(target)
    lower_levels = _secondary_tasks(robot, secondary)
    # Options are built only when asked for: building them costs a tenth of a solve.
    if options is None and not keywords:
        walk_options = _DEFAULT_OPTIONS
    else:
        user_options = Options.build(options, keywords)
        user_limits = () if isinstance(user_options.limits, bool) else user_options.limits
        others = (limit for limit in user_limits if not isinstance(limit, PositionLimit))
        walk_options = user_options.replace(limits=(PositionLimit(robot), *others))
    clearance = _Clearance(robot, () if isinstance(walk_options.limits, bool) else walk_options.limits)
    max_iter, restarts = counts(max_iter, restarts)
    start = _middle(robot) if q0 is None else robot.configuration(q0, "q0", copy=False)
    solved = reach.solve(start, goal.values, max_iter, restarts, restart_seed(rng), clearance.compiled())
    q, converged, iterations = solved.q, solved.converged, solved.iterations
    position_error, rotation_error = solved.position_error, solved.rotation_error
    qs, norms = solved.iterates, solved.norms
    costs = np.empty((len(qs), 0))
    if lower_levels:
        # One kinematics pass per iterate, shared by every lower level's cost.
        costs = np.array(
            [[task.cost_at(kinematics) for task in lower_levels] for kinematics in map(robot.kinematics, qs)]
        ).reshape(len(qs), -1)
        if solved.converged:
            primary = _primary_task(robot, reach.frame_id, goal)
            if robot.nv <= primary.dim:
                warnings.warn(
                    f"the {primary.dim}-D target uses all {robot.nv} degrees of freedom of {robot.name!r}: "
                    "no redundancy is left, so the secondary task is skipped",
                    RedundancyWarning,
                    stacklevel=2,
                )
            else:
                stack = Stack([primary, *lower_levels], walk_options)
                walk = _serve(reach, goal, stack, clearance, solved.q, max_iter)
                iterations += walk.steps
                q, converged = walk.q, walk.converged
                position_error, rotation_error = reach.errors(q, goal.values)
                if walk.rows:
                    qs = np.vstack([qs, *[row[0] for row in walk.rows]])
                    norms = np.concatenate([norms, [row[1] for row in walk.rows]])
                    costs = np.vstack([costs, *[row[2] for row in walk.rows]])
    return IKResult(
        q=q,
        converged=converged,
        iterations=iterations,
        # ik records neither its step norms nor the stationarity of its iterates.
        history=History(qs, norms, costs, np.full(len(qs), np.nan), np.full(costs.shape, np.nan)),
        method=walk_options.method,
        evaluations=iterations,
        success=solved.converged,
        restarts=solved.restarts,
        position_error=position_error,
        rotation_error=rotation_error if isinstance(goal.target, pin.SE3) else None,
    )


def goal_of(target: pin.SE3 | ArrayLike) -> Goal:
    """Check the target of an IK problem: a proper pose, or a finite point."""
    if isinstance(target, pin.SE3):
        inverse = np.empty((4, 4))
        if not rigid_inverse(target.homogeneous, inverse):
            raise InvalidInput("target must be a finite SE3 with a proper rotation matrix")
        return Goal(target, inverse.reshape(16))
    if np.shape(target) != (3,):
        raise InvalidInput(
            f"target must be a pinocchio.SE3 pose or a 3-D point (x, y, z), got {type(target).__name__} "
            f"of shape {np.shape(target)}"
        )
    point = _checks.vector(target, 3, "target")
    return Goal(point, point)


def counts(max_iter: int, restarts: int) -> tuple[int, int]:
    """Check the reach phase's budgets (see :func:`ik`)."""
    return _checks.count(max_iter, "max_iter", minimum=1), _checks.count(restarts, "restarts")


def restart_seed(rng: np.random.Generator | int | None) -> int:
    """The 64-bit seed of a solve's restarts (see ``rng`` in :func:`ik`).

    An integer is the seed itself (modulo 2^64); a Generator gives one draw
    (``integers(0, 2**64, dtype=uint64)``, so that n calls draw what one call
    with ``size=n`` would); any other seed of numpy goes through ``default_rng``.
    """
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(0, _SEEDS, dtype=np.uint64))
    _checks.seed(rng)
    if rng is None:
        return secrets.randbits(64)
    if isinstance(rng, (int, np.integer)):
        return int(rng) % _SEEDS
    return int(np.random.default_rng(rng).integers(0, _SEEDS, dtype=np.uint64))


_SEEDS = 2**64


def _check_robot(robot: object) -> None:
    if not isinstance(robot, Robot):
        raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")


@dataclass(frozen=True)
class _Walk:
    q: np.ndarray
    steps: int
    converged: bool
    rows: list[tuple[np.ndarray, float, np.ndarray]]


def _serve(
    reach: Reach, goal: Goal, stack: Stack, clearance: _Clearance, q: np.ndarray, max_iter: int
) -> _Walk:
    """The secondary phase: at most ``max_iter`` predictor-corrector steps, the primary within tol."""
    robot = stack.robot
    tol = reach.tol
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
        if clearance and not clearance.clear(candidate):
            steps += 1
            radius /= 4.0
            continue
        corrected = reach.descend(candidate, goal.values, _CORRECTOR_ITER, clearance.compiled())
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


def _lower(new: np.ndarray, old: np.ndarray) -> bool:
    """Whether the ``new`` level costs are lexicographically lower: the first that changes falls."""
    for candidate, reference in zip(new, old, strict=True):
        margin = 1e-12 * max(1.0, abs(reference))
        if candidate < reference - margin:
            return True
        if candidate > reference + margin:
            return False
    return False


def _primary_task(robot: Robot, frame_id: int, goal: Goal) -> PoseTask | PositionTask:
    """The reach phase's residual as a task, for the secondary walk's stack."""
    if isinstance(goal.target, pin.SE3):
        return PoseTask(robot, frame_id, goal.target)
    return PositionTask(robot, frame_id, goal.target)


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
