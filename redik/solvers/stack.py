"""One step of redundancy resolution: tasks at q in, a joint increment out."""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import TYPE_CHECKING, cast, overload

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, NumericalError
from ..limits import Limit, PositionLimit
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from ..model.weighting import Weighting
from ..resolve._kernel import COST, NULLITY, RANK, RESIDUAL_NORM, STATIONARITY, Workspace
from ..resolve.methods import method_code
from ..tasks.base import Task
from .options import OptionKeywords, Options

if TYPE_CHECKING:
    from typing_extensions import Unpack

# The weighting matrix the kernel reads for A = I: none.
_UNWEIGHTED = np.zeros((0, 0))


class Step:
    """The joint increment of one step, how it splits between the levels, and the limits that acted.

    Built from one copy of the stack's buffers; the named parts are views of
    it, made on access.
    """

    __slots__ = ("_active", "_increments", "_saturated", "_summary", "scale")

    def __init__(
        self,
        increments: np.ndarray,
        summary: np.ndarray,
        saturated: np.ndarray,
        active: tuple[tuple[str, str], ...] = (),
        scale: float = 1.0,
    ) -> None:
        self._increments = increments
        self._summary = summary
        self._saturated = saturated
        self._active = active
        self.scale = scale
        """The fraction of the resolved step that the limits admitted (1: all of it; see
        :meth:`redik.limits.Limit.admit`); every increment here is already shortened by it."""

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
        return int(self._summary[NULLITY, 0])

    @property
    def ranks(self) -> tuple[int, ...]:
        """Numerical rank of each level's Jacobian in the null space of the levels above."""
        return tuple(int(rank) for rank in self._summary[RANK])

    @property
    def residual_norms(self) -> np.ndarray:
        """(k,) each level's residual norm ``|r|`` at the step's configuration."""
        return self._summary[RESIDUAL_NORM]

    @property
    def costs(self) -> np.ndarray:
        """(k,) each level's cost ``1/2 r^T W r`` at the step's configuration."""
        return self._summary[COST]

    @property
    def stationarity(self) -> np.ndarray:
        """(k,) each level's projected gradient norm ``|Z^T J^T W s|``.

        See :data:`redik.resolve._kernel.STATIONARITY`. Zero for a lower level
        that has reached a stationary point of its cost on what the levels
        above leave free; for the primary, ``|J_P^T W r_P|``.
        """
        return self._summary[STATIONARITY]

    @property
    def saturated(self) -> np.ndarray:
        """(nv,) bool: the joints that the saturation fixed at a bound of dq (all False without limits).

        A saturated joint's increment is its bound, and it is not redundancy:
        :attr:`redundancy` does not count it.
        """
        return self._saturated

    @property
    def active(self) -> tuple[tuple[str, str], ...]:
        """The inequality rows that the step met as equalities, by the names of their two bodies.

        For :class:`~redik.Collisions`, the pairs held at their velocity
        damper's bound (:mod:`redik.resolve.active_set`); empty without such
        limits, or when no row was reached.
        """
        return self._active

    def __repr__(self) -> str:
        return (
            f"Step(dq={self.dq.tolist()}, redundancy={self.redundancy}, ranks={self.ranks}, "
            f"saturated={np.flatnonzero(self._saturated).tolist()}, active={list(self._active)}, "
            f"scale={self.scale})"
        )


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

    ``Stack([P, S], method="best")`` (or ``Stack([P, S], options)``) checks
    its arguments once; :meth:`step` then costs one kinematics pass, one task
    evaluation each and one compiled call, with every buffer allocated here.
    Use it in control loops; :func:`step` and :func:`~redik.solve` build one
    per call. The options are those of :class:`~redik.Options`.

    With limits (``limits=True`` for the position limits, or a list of
    :mod:`redik.limits` objects), every step is saturated at the box of
    increments that all of them allow (:func:`redik.resolve.saturation.saturate`),
    so that with position limits ``q (+) dq`` stays within ``robot.lower``
    and ``robot.upper`` whenever q does. A limit with rows, such as
    :class:`~redik.Collisions`, has them resolved above every task by an
    active set (:mod:`redik.resolve.active_set`), and may shorten the step
    (:attr:`Step.scale`): with collisions, ``q (+) dq`` keeps every pair at
    the margin whenever q does, as coal measures it.
    """

    def __init__(
        self, tasks: Sequence[Task], options: Options | None = None, **keywords: Unpack[OptionKeywords]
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
        self.options = Options.build(options, keywords)
        self.method = self.options.method
        self._code = method_code(self.method)
        lower_levels = len(self.tasks) - 1
        ks = self.options.ks
        if isinstance(ks, Sequence):
            if len(ks) != lower_levels:
                raise InvalidInput(
                    f"ks must be one gain or a vector of shape ({lower_levels},), one per lower level; "
                    f"got {len(ks)} gains"
                )
            secondary_gains = list(ks)
        else:
            secondary_gains = [float(ks)] * lower_levels
        self.gains = np.array([float(self.options.kp), *secondary_gains])
        self.weighting = Weighting(self.options.weighting, self.robot)
        self._weighted = self.weighting.kind != "identity"
        self.damping = float(self.options.damping)
        self.rtol = float(self.options.rtol)
        self.limits = _robot_limits(self.options.limits, self.robot)
        # The limits with rows or a guard; none for boxes alone, whose steps stay those of the box path.
        self._row_limits = tuple(limit for limit in self.limits if _overrides(limit, "inequalities"))
        self._guards = tuple(limit for limit in self.limits if _overrides(limit, "admit"))
        self._no_rows = np.zeros((0, self.robot.nv))
        self._no_bounds = np.zeros(0)
        self._no_active = np.zeros(0, dtype=np.bool_)
        self.active: tuple[tuple[str, str], ...] = ()
        """The rows active in the last step, by name (see :attr:`Step.active`)."""
        self.scale = 1.0
        """The fraction of the last resolved step that the limits admitted (see :attr:`Step.scale`)."""
        # Bounds on dq: narrowed by every limit at each q; infinite without limits.
        self._step_lower = np.full(self.robot.nv, -np.inf)
        self._step_upper = np.full(self.robot.nv, np.inf)
        self.dims = np.array([task.dim for task in self.tasks], dtype=np.int64)
        rows = int(self.dims.sum())
        self.weights = np.concatenate([task.weight for task in self.tasks])
        self._jacobians = np.empty((rows, self.robot.nv))
        self._residuals = np.empty(rows)
        workspace = self.workspace()
        self._iterate = workspace.iterate
        self._increments = workspace.increments[0]
        self._summary = workspace.summary[0]
        self._saturated = workspace.saturated[0]
        self._bad_rows = workspace.bad_rows
        self.step_norm = math.nan
        self._views = task_views(self.tasks, self._jacobians, self._residuals)

    @property
    def jacobians(self) -> np.ndarray:
        """(L, nv) the stacked task Jacobians of the last :meth:`iterate`, a view of the stack's buffer."""
        return self._jacobians

    @property
    def residuals(self) -> np.ndarray:
        """(L,) the stacked task residuals of the last :meth:`iterate`, a view of the stack's buffer."""
        return self._residuals

    @property
    def stepwise(self) -> bool:
        """Whether a limit gives rows or shortens steps: such a stack resolves one configuration at a time."""
        return bool(self._row_limits or self._guards)

    def workspace(self, count: int = 1) -> Workspace:
        """The compiled :class:`~redik.resolve._kernel.Workspace` of this stack for ``count`` problems."""
        return Workspace(
            self.dims, self.weights, self.gains, self._code, self._weighted, self.damping, self.rtol,
            bool(self.limits), self.robot.nv, count,
        )  # fmt: skip

    def bounds(
        self, kinematics: Kinematics, previous: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The box ``lower <= dq <= upper`` (nv,) that every limit allows at this configuration."""
        lower, upper = self._step_lower, self._step_upper
        lower.fill(-np.inf)
        upper.fill(np.inf)
        for limit in self.limits:
            limit.bound(kinematics, lower, upper, previous)
        return lower, upper

    def iterate(self, q: np.ndarray, previous: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate every task at a validated q and resolve.

        Returns views of this stack's buffers, overwritten by the next call:
        ``increments`` (k + 1, nv), the total then each level, and ``summary``
        (5, k), each level's residual norm, cost, rank, remaining nullity and stationarity
        (rows named in :mod:`redik.resolve._kernel`). ``step_norm`` then holds
        the norm of the total increment. ``previous`` (nv,), the increment of
        the step before, is what rate limits read.

        Raises:
            NumericalError: a task residual or Jacobian holds NaN or inf, or the
                step came out not finite.
        """
        kinematics = Kinematics(self.robot, q)
        for task, residual, jacobian in self._views:
            task.write(kinematics, residual, jacobian)
        matrix = self.weighting.at(kinematics)[0] if self._weighted else _UNWEIGHTED
        if self.limits:
            self.bounds(kinematics, previous)
        rows, bounds, active = self._no_rows, self._no_bounds, self._no_active
        names: list[tuple[str, str]] = []
        if self._row_limits:
            rows, bounds, names = self.inequalities(kinematics)
            active = np.zeros(len(bounds), dtype=np.bool_)
        self.step_norm = self._iterate(
            self._jacobians, self._residuals, matrix, self._step_lower, self._step_upper, rows, bounds, active
        )
        if not math.isfinite(self.step_norm):
            raise self.not_finite(q, int(self._bad_rows[0]))
        self.active = tuple(name for name, on in zip(names, active.tolist(), strict=True) if on)
        self.scale = 1.0
        if self._guards:
            self._admit(q, kinematics)
        return self._increments, self._summary

    def inequalities(self, kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray, list[tuple[str, str]]]:
        """Every limit's rows ``G dq >= h`` at this configuration, stacked: G (r, nv), h (r,), their names."""
        parts = [limit.inequalities(kinematics) for limit in self._row_limits]
        present = [part for part in parts if part is not None]
        if len(present) == 1:
            return np.ascontiguousarray(present[0].matrix), present[0].lower, present[0].names
        if not present:
            return self._no_rows, self._no_bounds, []
        names = [name for part in present for name in part.names]
        return np.vstack([p.matrix for p in present]), np.concatenate([p.lower for p in present]), names

    def _admit(self, q: np.ndarray, kinematics: Kinematics) -> None:
        """Shorten the resolved step, every level alike, to the fraction that every guard admits."""
        direction = self._increments[0].copy()
        model = self.robot.model

        def landing(fraction: float) -> np.ndarray:
            reached = pin.integrate(model, q, (self.scale * fraction) * direction)
            self.project(reached)
            return reached

        for limit in self._guards:
            self.scale *= limit.admit(kinematics, self.scale * direction, landing)
        if self.scale < 1.0:
            self._increments *= self.scale
            self.step_norm *= self.scale

    def project(self, q: np.ndarray) -> None:
        """Bring a configuration reached by a step back within every limit, in place (rounding only)."""
        for limit in self.limits:
            limit.project(q)

    def not_finite(self, q: np.ndarray, bad_row: int) -> NumericalError:
        """The error for a step at q whose input row ``bad_row`` was not finite (-1: the step itself)."""
        if bad_row >= 0:
            start = 0
            for level, task in enumerate(self.tasks):
                if bad_row < start + task.dim:
                    return NumericalError(
                        f"level {level} ({task!r}) gave a residual or Jacobian holding NaN or inf "
                        f"(its row {bad_row - start}) at q={q.tolist()}; nothing was resolved"
                    )
                start += task.dim
        return NumericalError(
            f"the {self.method!r} step is not finite at q={q.tolist()}: the weighting is not "
            "positive definite there, or the task values are too large to resolve"
        )

    def step(self, q: ArrayLike, previous: ArrayLike | None = None) -> Step:
        """The :class:`Step` at configuration q; ``previous`` (nv,) is the last increment, for rate limits."""
        # q is only read during the call: validating it is enough, no copy needed.
        configuration = self.robot.configuration(q, copy=False)
        last = None if previous is None else _checks.vector(previous, self.robot.nv, "previous")
        increments, summary = self.iterate(configuration, last)
        return Step(increments.copy(), summary.copy(), self._saturated.copy(), self.active, self.scale)


def _robot_limits(limits: bool | Sequence[Limit], robot: Robot) -> tuple[Limit, ...]:
    if limits is True:
        return (PositionLimit(robot),)
    if limits is False:
        return ()
    for position, limit in enumerate(limits):
        if limit.robot is not robot:
            raise InvalidInput(f"limits[{position}] belongs to another Robot object than the tasks")
    return tuple(limits)


def _overrides(limit: Limit, method: str) -> bool:
    return getattr(type(limit), method) is not getattr(Limit, method)


_CACHE_SIZE = 32


def cached_stack(tasks: Sequence[Task], options: Options | None, keywords: OptionKeywords) -> Stack:
    """A :class:`Stack` of these tasks and options, reused by later calls with the same.

    :func:`step` is often called in a loop with the same tasks; building the
    Stack (validation and buffers) costs more than the step itself. Stacks
    are kept per robot and per thread (in the robot's
    :class:`~redik.model.robot.Workspace`: two threads never share the
    buffers of one, and they go with the robot), keyed by the identity of the
    tasks and of ``options`` and by the keyword arguments with the types of
    their values, down into lists (so that ``kp=True`` or ``ks=[True]`` never
    finds the Stack of ``kp=1`` or ``ks=[1]``, and is refused). They never go
    stale: tasks are read at every step (targets included) and their weights
    are read-only. Options that cannot be keyed (a weighting array, say) get
    a new Stack. The 32 most recently built stacks of a robot and thread are kept.
    """
    try:
        key = (*tasks, options, *((name, *_typed(value)) for name, value in keywords.items()))
        cache: OrderedDict[tuple[object, ...], Stack] = tasks[0].robot.workspace.cache.setdefault(
            cached_stack, OrderedDict()
        )
        stack = cache.get(key)
    except TypeError:  # an unhashable option: a weighting array, say
        return Stack(tasks, options, **keywords)
    if stack is None:
        stack = cache[key] = Stack(tasks, options, **keywords)
        if len(cache) > _CACHE_SIZE:
            cache.popitem(last=False)
    return stack


def _typed(value: object) -> tuple[object, object]:
    """``value`` with its type, and the types of its items for a list or tuple: a cache key."""
    if isinstance(value, (list, tuple)):
        return type(value), tuple(_typed(item) for item in value)
    return type(value), value


@overload
def step(
    primary: Task,
    secondary: Task | None = None,
    q: ArrayLike | None = None,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step: ...
@overload
def step(
    primary: Sequence[Task],
    secondary: ArrayLike,
    /,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step: ...
def step(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q: ArrayLike | None = None,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step:
    """One joint increment that meets the primary and serves the secondary.

    ``step(P, S, q)`` or, for a priority stack, ``step([T1, T2, ...], q)``.

    Args:
        primary: the primary task, or the whole stack highest first.
        secondary: the secondary task (``None`` for none).
        q: the configuration (nq,).
        options: a :class:`~redik.Options`; the keyword arguments (``method``,
            ``kp``, ``ks``, ``weighting``, ``damping``, ``rtol``, ``limits``)
            build one, or change the given one.
        **keywords: fields of :class:`~redik.Options`.
    """
    tasks, q = stack_arguments(primary, secondary, q)
    return cached_stack(tasks, options, keywords).step(q)
