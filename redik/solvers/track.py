r"""Tracking: targets that follow trajectories in time, one step per control period.

The paper's methods are kinematic control laws; here they run at a fixed
period ``dt``. A level whose target follows a trajectory wants the increment

.. math:: dp = -k_p r_P - \Delta t \, \frac{\partial r_P}{\partial t}, \qquad
          ds = -k_s W s - \Delta t \, \frac{\partial s}{\partial t},

the usual resolved-rate law with the target's feed-forward velocity: for a
point, ``-dr/dt`` is the target's velocity (``dp = v_d dt - kp r_P``); for a
pose, the target's twist seen from the frame through ``Jlog6``
(:meth:`redik.Task.residual_rate`). The primary is met through the weighted
pseudoinverse, the lower levels through the chosen method, exactly as in a
step of :class:`~redik.Stack`, whose options (method, gains, weighting,
limits) the controller keeps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from ..limits import VelocityLimit
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from ..resolve.methods import Method
from ..tasks.base import Task
from ..trajectory import Trajectory, TrajectoryLike
from .stack import Stack
from .step import Step


class _Followed(Task):
    """A task whose target follows a trajectory, with the feed-forward folded into its residual.

    The stack asks the primary for ``-gain r`` and a lower level for
    ``-gain W r``. Run at gain 1, this task hands over ``kp r + dt dr/dt``
    (primary) or ``ks r + W^{-1} dt dr/dt`` (lower level), so that the
    stack resolves the tracking law of the module documentation; the task's
    own residual is kept in :attr:`residual_now` for the error and the cost.
    """

    def __init__(
        self, robot: Robot, task: Task, trajectory: TrajectoryLike, gain: float, dt: float, primary: bool
    ) -> None:
        super().__init__(robot, task.dim, task.weight)
        self.task = task
        self.trajectory = trajectory
        self.gain = gain
        self._rate_scale = dt if primary else dt / task.weight
        self.residual_now = np.full(task.dim, np.nan)
        """(dim,) the task's residual at the last configuration written."""
        self.norm_now = math.nan
        """Its norm |r|."""
        self.cost_now = math.nan
        """Its cost 1/2 r^T W r."""
        weights = task.weight
        # A scalar weight, where all are equal (the usual case), turns the cost into one product.
        self._cost_weight = float(weights[0]) if np.all(weights == weights[0]) else weights
        self._velocity: object = None
        self._time = math.nan

    def follow(self, time: float) -> None:
        """Move the task's target to where the trajectory is at ``time``."""
        sample = self.trajectory(time)
        if not isinstance(sample, (tuple, list)) or len(sample) != 2:
            raise InvalidInput(
                f"the trajectory of {self.task!r} must return (target, velocity), got {sample!r} at t={time}"
            )
        try:
            self.task.target = sample[0]  # type: ignore[attr-defined]
        except InvalidInput as exc:
            raise InvalidInput(f"the trajectory of {self.task!r} at t={time}: {exc}") from exc
        self._velocity = sample[1]
        self._time = time

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """The task's Jacobian, and its residual turned into the tracking law's."""
        task = self.task
        task.write(kinematics, residual, jacobian)
        self.residual_now[:] = residual
        square = float(residual @ residual)
        self.norm_now = math.sqrt(square)
        weight = self._cost_weight
        self.cost_now = 0.5 * (
            weight * square if type(weight) is float else float(residual @ (weight * residual))
        )
        try:
            rate = task.residual_rate(kinematics, self._velocity)  # type: ignore[arg-type]
        except InvalidInput as exc:
            raise InvalidInput(f"the trajectory of {task!r} at t={self._time}: {exc}") from exc
        if self.gain != 1.0:
            residual *= self.gain
        rate *= self._rate_scale
        residual += rate

    def __repr__(self) -> str:
        return f"followed {self.task!r}"


class Controller:
    """Resolved-rate tracking at a fixed period: one :class:`~redik.Step` per :meth:`update`.

    For a loop driven by the user's clock or simulator: at each period, call
    ``step = controller.update(q, t)`` and command ``step.dq / dt`` (or move
    to ``q (+) step.dq``). :func:`track` runs that loop. Each update sets the
    ``target`` of every followed task to the trajectory's, and hands the
    previous update's increment to the limits (an acceleration limit reads it).

    Args:
        stack: the tasks and options (method, gains, weighting, limits).
        dt: the control period in seconds, > 0; a :class:`~redik.VelocityLimit`
            of the stack must have the same.
        trajectory: the trajectory of the primary's target (a
            :class:`redik.trajectory.Trajectory` or a callable
            ``t -> (target, velocity)``), or a mapping from tasks of the stack
            to their trajectories; ``None`` leaves every target where it is.

    Raises:
        InvalidInput: a bad period, a task without a target to follow, a
            trajectory for a task outside the stack.
    """

    def __init__(
        self,
        stack: Stack,
        dt: float,
        trajectory: TrajectoryLike | Mapping[Task, TrajectoryLike] | None = None,
    ) -> None:
        if not isinstance(stack, Stack):
            raise InvalidInput(f"a Controller needs a redik.Stack, got {type(stack).__name__}")
        self.dt = _checks.number(dt, "dt", positive=True)
        for limit in stack.limits:
            if isinstance(limit, VelocityLimit) and not math.isclose(limit.dt, self.dt, rel_tol=1e-12):
                raise InvalidInput(
                    f"the stack's VelocityLimit has dt={limit.dt} but the controller runs at dt={self.dt}: "
                    "give both the same control period"
                )
        self.robot = stack.robot
        tasks = list(stack.tasks)
        gains = [float(gain) for gain in stack.gains]
        self._followed: list[tuple[int, _Followed]] = []
        for level, source in sorted(_by_level(stack, trajectory).items()):
            task = tasks[level]
            if type(task).residual_rate is Task.residual_rate:
                raise InvalidInput(f"{task!r} (level {level}) has no target that a trajectory can move")
            followed = _Followed(self.robot, task, source, gains[level], self.dt, level == 0)
            self._followed.append((level, followed))
            tasks[level] = followed
            gains[level] = 1.0
        options = stack.options.replace(kp=gains[0], ks=tuple(gains[1:])) if self._followed else stack.options
        self.stack = Stack(tasks, options)
        """The stack that resolves each update: the given one, followed tasks wrapped."""
        self.method: Method = stack.method
        self._previous: np.ndarray | None = None
        self._last: Step | None = None

    @property
    def span(self) -> tuple[float, float]:
        """The times all the trajectories cover, ``(-inf, inf)`` if none says."""
        spans = [f.trajectory.span for _, f in self._followed if isinstance(f.trajectory, Trajectory)]
        if not spans:
            return -math.inf, math.inf
        return max(start for start, _ in spans), min(end for _, end in spans)

    def reset(self) -> None:
        """Forget the previous step, which an acceleration limit reads: the next update starts at rest."""
        self._previous = None

    def update(self, q: ArrayLike, t: float) -> Step:
        """The step to take at configuration q (nq,) and time t, targets moved to where they are at t.

        The step's residual norms and costs are those of the tasks themselves
        (for a followed level, its tracking error), as :attr:`errors` and
        :attr:`costs` give them.

        Raises:
            InvalidInput: a bad q or t, a time outside a trajectory's span,
                or a trajectory that returns a bad target or velocity.
            NumericalError: the step is not finite.
        """
        time = _checks.number(t, "t")
        for _, followed in self._followed:
            followed.follow(time)
        step = self.stack.step(q, self._previous)  # which checks q
        # The stack saw the tracking law's residuals: report the tasks' own.
        norms, costs = step.residual_norms, step.costs
        for level, followed in self._followed:
            norms[level] = followed.norm_now
            costs[level] = followed.cost_now
        self._last = step
        self._previous = step.dq
        return step

    @property
    def errors(self) -> np.ndarray:
        """(k,) each level's residual norm at the last update, NaN before any.

        For a level that follows a trajectory, this is its tracking error.
        """
        return self._field("residual_norms")

    @property
    def costs(self) -> np.ndarray:
        """(k,) each level's cost ``1/2 r^T W r`` at the last update, NaN before any."""
        return self._field("costs")

    def _field(self, name: str) -> np.ndarray:
        if self._last is None:
            return np.full(len(self.stack.tasks), np.nan)
        return np.array(getattr(self._last, name))


def _by_level(stack: Stack, trajectory: object) -> dict[int, TrajectoryLike]:
    if trajectory is None:
        return {}
    if isinstance(trajectory, Mapping):
        levels = {}
        for task, source in trajectory.items():
            matches = [level for level, candidate in enumerate(stack.tasks) if candidate is task]
            if not matches:
                raise InvalidInput(f"trajectory given for {task!r}, which is not a task of the stack")
            levels[matches[0]] = _callable(source)
        return levels
    return {0: _callable(trajectory)}


def _callable(source: object) -> TrajectoryLike:
    if not callable(source):
        raise InvalidInput(
            "a trajectory must be a redik.trajectory.Trajectory or a callable t -> (target, velocity), "
            f"got {type(source).__name__}"
        )
    return source


@dataclass(frozen=True)
class TrackResult:
    """The time series of :func:`track`: n updates at ``time``, n + 1 configurations."""

    time: np.ndarray
    """(n,) the time of each update."""
    q: np.ndarray
    """(n + 1, nq) the configuration at each update, then the last one, dt after."""
    dq: np.ndarray
    """(n, nv) the increment of each update."""
    errors: np.ndarray
    """(n, k) each level's residual norm at each update (column 0: the primary's tracking error)."""
    costs: np.ndarray
    """(n, k) each level's cost ``1/2 r^T W r`` at each update."""
    saturated: np.ndarray
    """(n, nv) which joints each step's saturation fixed at a bound (:attr:`redik.Step.saturated`)."""
    method: Method
    """The null-space method used."""
    dt: float
    """The control period."""

    @property
    def velocity(self) -> np.ndarray:
        """(n, nv) the joint velocities ``dq / dt`` commanded."""
        return self.dq / self.dt

    def rms_error(self, level: int = 0) -> float:
        """Root mean square of one level's residual norm over the run."""
        return math.sqrt(float(np.mean(self.errors[:, level] ** 2)))

    @property
    def saturation_count(self) -> int:
        """How many joint-steps were held at a bound: the sum of :attr:`saturated`."""
        return int(self.saturated.sum())


#: Most updates :func:`track` runs: it records each (a few hundred bytes), 2.8 hours at 1 kHz.
MAX_UPDATES = 10_000_000


def track(
    stack: Stack,
    trajectory: TrajectoryLike | Mapping[Task, TrajectoryLike],
    q0: ArrayLike,
    dt: float,
    duration: float | None = None,
    *,
    start_time: float | None = None,
) -> TrackResult:
    """Follow a trajectory from q0 for ``duration`` seconds at period dt: :class:`Controller` in a loop.

    Each update ``k`` at time ``start_time + k dt`` moves q to ``q (+) dq``
    (projected back within the limits, as :func:`~redik.solve` does).

    Args:
        stack: the tasks and options.
        trajectory: as for :class:`Controller`.
        q0: the configuration at ``start_time`` (nq,).
        dt: the control period, > 0.
        duration: how long to run; default: to the end of the trajectories'
            span, which a callable does not have.
        start_time: the first update's time; default: the start of the
            trajectories' span (0 for callables).

    Raises:
        InvalidInput: bad arguments, or a run that leaves a trajectory's span.
    """
    controller = Controller(stack, dt, trajectory)
    robot = controller.robot
    first, last = controller.span
    if start_time is None:
        start = first if math.isfinite(first) else 0.0
    else:
        start = _checks.number(start_time, "start_time")
    if duration is None:
        if not math.isfinite(last):
            raise InvalidInput("give a duration: the trajectory does not say when it ends")
        duration = last - start
    duration = _checks.number(duration, "duration", positive=True)
    if not duration / controller.dt <= MAX_UPDATES:
        raise InvalidInput(
            f"duration={duration} at dt={controller.dt} makes {duration / controller.dt:.3g} updates; track "
            f"records at most {MAX_UPDATES:,} (call Controller.update in a loop of your own for more)"
        )
    # The tolerance keeps a duration that is a whole number of periods from losing its last one to rounding.
    steps = math.floor(duration / controller.dt + 1e-9)
    if steps < 1:
        raise InvalidInput(f"duration={duration} is shorter than one period dt={controller.dt}")
    times = start + controller.dt * np.arange(steps)
    if start < first or times[-1] > last:
        raise InvalidInput(
            f"updates from t={start} to t={times[-1]} leave the span [{first}, {last}] of the trajectories"
        )
    q = robot.configuration(q0, "q0")
    levels = len(controller.stack.tasks)
    configurations = np.empty((steps + 1, robot.nq))
    increments = np.empty((steps, robot.nv))
    errors = np.empty((steps, levels))
    costs = np.empty((steps, levels))
    saturated = np.empty((steps, robot.nv), dtype=np.bool_)
    configurations[0] = q
    for index, time in enumerate(times.tolist()):
        step = controller.update(q, time)
        errors[index] = step.residual_norms
        costs[index] = step.costs
        saturated[index] = step.saturated
        increments[index] = step.dq
        q = pin.integrate(robot.model, q, step.dq)
        controller.stack.project(q)
        configurations[index + 1] = q
    return TrackResult(
        times, configurations, increments, errors, costs, saturated, controller.method, controller.dt
    )
