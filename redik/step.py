"""One step of redundancy resolution: tasks at q in, a joint increment out."""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from . import _checks, limits, methods
from .errors import InvalidInput, NumericalError
from .kinematics import Kinematics
from .robot import Robot
from .tasks.base import Task
from .weighting import Weighting, WeightingLike

# What Weighting.at returns for A = I, without the call.
_UNWEIGHTED = (np.zeros((0, 0)), False)


class Step:
    """The joint increment of one step and how it splits between the levels.

    Built from one copy of the stack's buffers; the named parts are views of
    it, made on access.
    """

    __slots__ = ("_increments", "_summary")

    def __init__(self, increments: np.ndarray, summary: np.ndarray) -> None:
        self._increments = increments
        self._summary = summary

    @property
    def dq(self) -> np.ndarray:
        """(nv,) the whole increment, dq_primary + dq_secondary."""
        return self._increments[0]

    @property
    def levels(self) -> np.ndarray:
        """(k, nv) the increment of each level, primary first."""
        return self._increments[1:]

    @property
    def dq_primary(self) -> np.ndarray:
        """(nv,) the particular solution J_PA^+ dp."""
        return self._increments[1]

    @property
    def dq_secondary(self) -> np.ndarray:
        """(nv,) everything the lower levels add, all in the null space of J_P."""
        return self._increments[2:].sum(axis=0)

    @property
    def redundancy(self) -> int:
        """D = nv - rank(J_P), the degree of redundancy left by the primary, eq. (13)."""
        return int(self._summary[3, 0])

    @property
    def ranks(self) -> tuple[int, ...]:
        """Numerical rank of each level's Jacobian in the null space of the levels above."""
        return tuple(int(rank) for rank in self._summary[2])

    def __repr__(self) -> str:
        return f"Step(dq={self.dq.tolist()}, redundancy={self.redundancy}, ranks={self.ranks})"


def task_views(
    tasks: Sequence[Task], jacobians: np.ndarray, residuals: np.ndarray
) -> list[tuple[Task, np.ndarray, np.ndarray]]:
    """Each task with the rows of the stacked ``residuals`` (L,) and ``jacobians`` (L, nv) it writes."""
    views = []
    start = 0
    for task in tasks:
        stop = start + task.dim
        views.append((task, residuals[start:stop], jacobians[start:stop]))
        start = stop
    return views


def stack_arguments(
    primary: Task | Sequence[Task], secondary: Task | ArrayLike | None, q: ArrayLike | None
) -> tuple[list[Task], ArrayLike]:
    """Accept both ``f(P, S, q)`` and the priority-stack form ``f([T1, T2, ...], q)``."""
    candidates: list[object]
    if isinstance(primary, Task):
        candidates = [primary] if secondary is None else [primary, secondary]
    elif isinstance(primary, Sequence) and not isinstance(primary, str):
        if q is not None:
            raise InvalidInput("with a list of tasks, pass the configuration as the second argument")
        candidates = list(primary)
        q = cast("ArrayLike | None", secondary)
    else:
        raise InvalidInput(f"expected a Task or a list of Tasks, got {type(primary).__name__}")
    if not candidates:
        raise InvalidInput("the task list is empty: give at least a primary task")
    tasks: list[Task] = []
    for position, task in enumerate(candidates):
        if not isinstance(task, Task):
            raise InvalidInput(f"task {position} must be a redik Task, got {type(task).__name__}")
        tasks.append(task)
    if q is None:
        raise InvalidInput("a configuration q is required")
    return tasks, q


class Stack:
    """A validated priority stack, built once and stepped at many configurations.

    ``Stack([P, S], method="best")`` checks its arguments once; :meth:`step`
    then costs one kinematics pass, one task evaluation each and one compiled
    call, with every buffer allocated here. Use it in control loops;
    :func:`step` and :func:`~redik.solve` build one per call.

    With ``limits=True`` every step is saturated at the joint position limits
    (:func:`redik.methods.saturate`), so that ``q (+) dq`` stays within
    ``robot.lower`` and ``robot.upper`` whenever q does.
    """

    def __init__(
        self,
        tasks: Sequence[Task],
        *,
        method: str = "best",
        kp: float = 1.0,
        ks: float | Sequence[float] = 1.0,
        weighting: WeightingLike = None,
        damping: float = 0.0,
        rtol: float = methods.RTOL,
        limits: bool = False,
    ) -> None:
        if not isinstance(tasks, Sequence) or isinstance(tasks, str):
            raise InvalidInput(f"a Stack needs a list of redik Tasks, primary first; got {tasks!r}")
        self.tasks = list(tasks)
        if not self.tasks or not all(isinstance(task, Task) for task in self.tasks):
            raise InvalidInput("a Stack needs a non-empty list of redik Tasks, primary first")
        self.robot: Robot = self.tasks[0].robot
        for task in self.tasks[1:]:
            if task.robot is not self.robot:
                raise InvalidInput("all tasks must belong to the same Robot object")
        self._code = _checks.method(method)
        self.method = method
        lower_levels = len(self.tasks) - 1
        if np.ndim(ks) == 0:
            secondary_gains = [_checks.number(ks, "ks", minimum=0.0)] * lower_levels
        else:
            secondary_gains = list(_checks.vector(ks, lower_levels, "ks"))
            if min(secondary_gains, default=0.0) < 0.0:
                raise InvalidInput(f"ks must be >= 0, got {secondary_gains}")
        self.gains = np.array([_checks.number(kp, "kp", minimum=0.0), *secondary_gains])
        self.weighting = Weighting(weighting, self.robot)
        self._weighted = self.weighting.kind != "identity"
        self.damping = _checks.number(damping, "damping", minimum=0.0)
        self.rtol = _checks.number(rtol, "rtol", positive=True)
        if not isinstance(limits, bool):
            raise InvalidInput(f"limits must be True or False, got {limits!r}")
        self.limits = limits
        # Bounds on dq: recomputed at every q with limits, infinite without.
        self._step_lower = np.full(self.robot.nv, -np.inf)
        self._step_upper = np.full(self.robot.nv, np.inf)
        self.dims = np.array([task.dim for task in self.tasks], dtype=np.int64)
        rows = int(self.dims.sum())
        self.weights = np.concatenate([task.weight for task in self.tasks])
        self._jacobians = np.empty((rows, self.robot.nv))
        self._residuals = np.empty(rows)
        self._increments = np.empty((len(self.tasks) + 1, self.robot.nv))
        self._summary = np.empty((4, len(self.tasks)))
        self.step_norm = math.nan
        self._views = task_views(self.tasks, self._jacobians, self._residuals)

    def iterate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate every task at a validated q and resolve.

        Returns views of this stack's buffers, overwritten by the next call:
        ``increments`` (k + 1, nv), the total then each level, and ``summary``
        (4, k), each level's residual norm, cost, rank and remaining nullity.
        ``step_norm`` then holds the norm of the total increment.
        """
        robot = self.robot
        kinematics = Kinematics(robot, q)
        for task, residual, jacobian in self._views:
            task.write(kinematics, residual, jacobian)
        matrix, weighted = self.weighting.at(kinematics) if self._weighted else _UNWEIGHTED
        if self.limits:
            limits.tangent_bounds(
                q, robot.lower, robot.upper, robot.limit_index, self._step_lower, self._step_upper
            )
        self.step_norm = methods.iteration(
            self._jacobians, self._residuals, self.weights, self.dims, self.gains, self._code,
            matrix, weighted, self.damping, self.rtol, self.limits, self._step_lower, self._step_upper,
            self._increments, self._summary,
        )  # fmt: skip
        if not math.isfinite(self.step_norm):
            raise self.not_finite(q)
        return self._increments, self._summary

    def not_finite(self, q: np.ndarray) -> NumericalError:
        """The error for a step that came out NaN or infinite at q."""
        return NumericalError(
            f"the {self.method!r} step is not finite at q={q.tolist()}: the task residuals or "
            "Jacobians hold NaN or inf, or the weighting is not positive definite there"
        )

    def step(self, q: ArrayLike) -> Step:
        """The :class:`Step` at configuration q."""
        # q is only read during the call: validating it is enough, no copy needed.
        increments, summary = self.iterate(self.robot.configuration(q, copy=False))
        return Step(increments.copy(), summary.copy())


_CACHE_SIZE = 32
_stacks: OrderedDict[tuple[object, ...], Stack] = OrderedDict()


def cached_stack(
    tasks: Sequence[Task],
    method: str,
    kp: float,
    ks: float | Sequence[float],
    weighting: WeightingLike,
    damping: float,
    rtol: float,
    limits: bool,
) -> Stack:
    """A :class:`Stack` of these tasks and options, reused by later calls with the same.

    :func:`step` is often called in a loop with the same tasks; building the
    Stack (validation and buffers) costs more than the step itself. Stacks
    are keyed by the identity of the tasks and by the options, and never go
    stale: tasks are read at every step (targets included) and their weights
    are read-only. Unhashable options (a weighting array, say) get a new
    Stack. The 32 most recently built stacks are kept. Like the robot's
    Pinocchio data, a Stack is not meant to be shared between threads.
    """
    key = (*tasks, method, kp, ks, weighting, damping, rtol, limits)
    try:
        stack = _stacks.get(key)
        hashable = True
    except TypeError:
        stack, hashable = None, False
    if stack is None:
        stack = Stack(
            tasks, method=method, kp=kp, ks=ks, weighting=weighting, damping=damping, rtol=rtol, limits=limits
        )
        if hashable:
            _stacks[key] = stack
            if len(_stacks) > _CACHE_SIZE:
                _stacks.popitem(last=False)
    return stack


def step(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q: ArrayLike | None = None,
    *,
    method: str = "best",
    kp: float = 1.0,
    ks: float | Sequence[float] = 1.0,
    weighting: WeightingLike = None,
    damping: float = 0.0,
    rtol: float = methods.RTOL,
    limits: bool = False,
) -> Step:
    """One joint increment that meets the primary and serves the secondary.

    ``step(P, S, q)`` or, for a priority stack, ``step([T1, T2, ...], q)``.

    Args:
        primary: the primary task, or the whole stack highest first.
        secondary: the secondary task (``None`` for none).
        q: the configuration (nq,).
        method: ``"best"`` (best projection, eqs. (25)/(29)), ``"gradient"``
            (gradient projection, eq. (28)) or ``"priority"`` (eq. (16)).
        kp: primary gain, dp = -kp r_P.
        ks: secondary gain (or one per lower level), ds = -ks W s.
        weighting: ``None`` (A = I), ``"inertia"`` (A = M(q)) or an SPD array.
        damping: lambda of the damped least-squares pseudoinverses.
        rtol: relative rank tolerance of every decomposition.
        limits: saturate the step at the joint position limits (see :class:`Stack`).
    """
    tasks, q = stack_arguments(primary, secondary, q)
    stack = cached_stack(tasks, method, kp, ks, weighting, damping, rtol, limits)
    return stack.step(q)
