"""Inverse kinematics of any serial arm: reach a pose inside the joint limits, then serve a secondary task.

[`ik`][] documents the algorithm; `redik.benchmarks.ik` measures it on every arm of the zoo.
"""

from __future__ import annotations

import secrets
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, RedundancyWarning
from ..limits import Limit, PositionLimit
from ..model.robot import Robot
from ..tasks import PoseTask, PositionTask, Task
from .options import OptionKeywords, Options
from .reach import cached_reach
from .solve import History, Result
from .stack import Stack

if TYPE_CHECKING:
    from typing_extensions import Unpack

# What the secondary walk resolves its steps with when no option is given.
_DEFAULT_OPTIONS = Options().replace(limits=True)


@dataclass(frozen=True)
class IKResult(Result):
    """The outcome of [`ik`][redik.solvers.ik.ik]: a [`Result`][redik.Result] with the IK's own verdict.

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
    [`PoseTask`][redik.PoseTask]), or of the point, ``p(q) - p_target`` (as
    [`PositionTask`][redik.PositionTask]). Each trial step is the damped
    least-squares increment

    $$
    dq = \arg\min |J dq + r|^2 + \lambda E |dq|^2, \qquad E = \tfrac12 |r|^2,
    $$

    saturated at the joint limits (below; [`redik.resolve.damped.damped_step`][]).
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
    call ([`redik.solvers.reach`][redik.solvers.reach], which also says where its kinematics
    come from).

    **Joint limits** are saturated in the null space (SNS; Flacco, De Luca and
    Khatib, ICRA 2012): when the increment would take joints out of their range,
    the most critical one is fixed at its limit, its column is removed, and the
    other joints solve for what it no longer provides; repeat until the step is
    feasible. Revolute joints whose range spans a full turn (UR arms: +-2 pi or
    +-pi) are not stopped at a limit but wrapped by whole turns, which moves no
    frame. Every iterate, the first included (q0 is clipped, or wrapped), lies
    within ``robot.lower`` and ``robot.upper``; continuous joints are unbounded.

    **Limits, as in** [`solve`][redik.solvers.solve.solve]. Every trial step is the step that
    the compiled stack of the primary alone takes under the limits, at the
    trial's damping: ``limits=`` means in ``ik`` what it means in ``solve``. A
    [`VelocityLimit`][redik.VelocityLimit] bounds every trial step; with
    [`Collisions`][redik.Collisions] among the limits, each trial is resolved under
    the velocity damper's rows and shortened by its guarantee, so that every
    iterate keeps every pair at the margin (or, for a start allowed in
    collision, no closer than before), as coal measures it; restarts draw until
    a configuration clears every margin (at most 100 draws), and a start closer
    than the margin raises [`CollisionError`][redik.CollisionError] unless allowed.

    **Secondary** (only once the primary has converged). A predictor-corrector
    walk on the configurations that meet the primary: the predictor is the step
    of the stack ``[primary, *secondary]`` by the chosen ``method`` (best
    projection by default, eq. (29)), saturated at the limits
    ([`redik.resolve.saturation`][redik.resolve.saturation]) and capped by a trust radius on its largest
    joint increment; the corrector is the reach phase, without restarts, from the
    predicted point. A step is accepted only if the corrected point meets the
    primary within ``tol`` and lowers the secondary costs (lexicographically,
    highest level first); the radius then doubles, else it shrinks fourfold. The
    walk stops (converged) when the wanted step or the radius falls below
    ``tol``, or when the costs no longer change. Every accepted iterate meets the
    primary within ``tol`` and the limits.

    Never raises for an unreachable target: the result then has
    ``success=False`` and the best q found (lowest residual of all attempts).
    [`redik.ik_batch`][redik.solvers.ik_batch.ik_batch] solves many targets at once, with the same results.

    Args:
        robot: the robot (from [`redik.load`][redik.load]).
        frame: the frame to place, by name or index.
        target: a ``pinocchio.SE3`` pose (a 6-D task) or a 3-D point for the
            frame's origin, in the world frame.
        q0: the first seed (nq,), brought within the limits (clipped, or
            wrapped for full-turn joints). Default: the middle of every joint
            range (neutral for unbounded joints).
        secondary: a task, or a priority list of tasks, to serve with the
            redundancy left once the target is met (see `redik.tasks`).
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
            ([`Options`][redik.Options]: the method, the gains, the weighting...);
            the keyword arguments build one. The position limits always hold.
        **keywords: fields of [`Options`][redik.Options].

    Raises:
        FrameNotFound: ``frame`` is not a frame of the robot.
        ChainError: no joint of the robot moves ``frame``.
        InvalidInput: a malformed target, seed, task list or parameter.

    Warns:
        RedundancyWarning: a secondary task was given, but the target uses
            every degree of freedom (a 6-D pose on a 6-joint arm); it is skipped.
    """
    _check_robot(robot)
    tol = _checks.number(tol, "tol", positive=True)
    goal = goal_of(target)
    lower_levels = _secondary_tasks(robot, secondary)
    # Options are built only when asked for: building them costs a tenth of a solve.
    extra: tuple[Limit, ...] = ()
    if options is None and not keywords:
        walk_options = _DEFAULT_OPTIONS
    else:
        user_options = Options.build(options, keywords)
        user_limits = () if isinstance(user_options.limits, bool) else user_options.limits
        extra = tuple(limit for limit in user_limits if not isinstance(limit, PositionLimit))
        walk_options = user_options.replace(limits=(PositionLimit(robot), *extra))
    reach = cached_reach(robot, frame, tol, isinstance(goal, pin.SE3), extra)
    reach.aim(goal)
    max_iter, restarts = counts(max_iter, restarts)
    start = _middle(robot) if q0 is None else robot.configuration(q0, "q0", copy=False)
    solved = reach.solve(start, max_iter, restarts, restart_seed(rng))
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
                walk = reach.serve(Stack([primary, *lower_levels], walk_options), solved.q, max_iter)
                iterations += walk.steps
                q, converged = walk.q, walk.converged
                position_error, rotation_error = reach.errors(q)
                if len(walk.iterates):
                    qs = np.vstack([qs, walk.iterates])
                    norms = np.concatenate([norms, walk.norms])
                    costs = np.vstack([costs, walk.costs])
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
        rotation_error=rotation_error if isinstance(goal, pin.SE3) else None,
    )


def goal_of(target: pin.SE3 | ArrayLike) -> pin.SE3 | np.ndarray:
    """Check the target of an IK problem: a pose, or a finite point (3,).

    A pose's placement is checked where it is set ([`Reach.aim`][redik.solvers.reach.Reach.aim]).
    """
    if isinstance(target, pin.SE3):
        return target
    if np.shape(target) != (3,):
        raise InvalidInput(
            f"target must be a pinocchio.SE3 pose or a 3-D point (x, y, z), got {type(target).__name__} "
            f"of shape {np.shape(target)}"
        )
    return _checks.vector(target, 3, "target")


def counts(max_iter: int, restarts: int) -> tuple[int, int]:
    """Check the reach phase's budgets (see [`ik`][redik.solvers.ik.ik])."""
    return _checks.count(max_iter, "max_iter", minimum=1), _checks.count(restarts, "restarts")


def restart_seed(rng: np.random.Generator | int | None) -> int:
    """The 64-bit seed of a solve's restarts (see ``rng`` in [`ik`][redik.solvers.ik.ik]).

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


def _primary_task(robot: Robot, frame_id: int, goal: pin.SE3 | np.ndarray) -> PoseTask | PositionTask:
    """The reach phase's residual as a task, for the secondary walk's stack."""
    if isinstance(goal, pin.SE3):
        return PoseTask(robot, frame_id, goal)
    return PositionTask(robot, frame_id, goal)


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
