r"""Tracking: targets that follow trajectories in time, one step per control period.

The paper's methods are kinematic control laws; here they run at a fixed
period ``dt``. A level whose target follows a trajectory wants the increment

$$
dp = -k_p r_P - \Delta t \, \frac{\partial r_P}{\partial t}, \qquad
ds = -k_s W s - \Delta t \, \frac{\partial s}{\partial t},
$$

the usual resolved-rate law with the target's feed-forward velocity: for a
point, ``-dr/dt`` is the target's velocity (``dp = v_d dt - kp r_P``); for a
pose, the target's twist seen from the frame through ``Jlog6``
([`redik.Task.residual_rate`][redik.tasks.base.Task.residual_rate]). The primary is met through the weighted
pseudoinverse, the lower levels through the chosen method, exactly as in a
step of [`Stack`][redik.Stack], whose options (method, gains, weighting,
limits) the controller keeps. The feed-forward term is an input of the
compiled step ([`redik.resolve.kernel`][redik.resolve.kernel]), and each update is one compiled
call (``native/solvers/controller.cpp``): the trajectories of
[`redik.trajectory`][redik.trajectory] are sampled there too, a callable written in Python is
called back.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..limits import VelocityLimit
from ..resolve.methods import Method
from ..tasks.base import Task
from ..trajectory import Trajectory, TrajectoryLike
from .stack import Stack
from .step import Step


class Controller:
    """Resolved-rate tracking at a fixed period: one [`Step`][] per [`update`][].

    For a loop driven by the user's clock or simulator: at each period, call
    ``step = controller.update(q, t)`` and command ``step.dq / dt`` (or move
    to ``q (+) step.dq``). [`track`][redik.solvers.track.track] runs that loop. Each update sets the
    ``target`` of every followed task to the trajectory's, and hands the
    previous update's increment to the limits (an acceleration limit reads
    it; the first update, and the first after [`reset`][redik.solvers.track.Controller.reset], start at rest).
    A Controller may be shared by threads: their updates take turns.

    Args:
        stack: the tasks and options (method, gains, weighting, limits).
        dt: the control period in seconds, > 0; a [`VelocityLimit`][redik.VelocityLimit]
            of the stack must have the same.
        trajectory: the trajectory of the primary's target (a
            [`redik.trajectory.Trajectory`][redik.trajectory.Trajectory] or a callable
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
        self.stack = stack
        """The stack that resolves each update."""
        self.robot = stack.robot
        self.method: Method = stack.method
        self._followed = sorted(_by_level(stack, trajectory).items())
        for level, _ in self._followed:
            task = stack.tasks[level]
            if type(task).residual_rate is Task.residual_rate:
                raise InvalidInput(f"{task!r} (level {level}) has no target that a trajectory can move")
        self.native = _native.solvers.Controller(
            stack.native,
            self.dt,
            [(level, _compiled(source, stack.tasks[level])) for level, source in self._followed],
        )
        """The compiled controller."""
        self._last: Step | None = None

    @property
    def span(self) -> tuple[float, float]:
        """The times all the trajectories cover, ``(-inf, inf)`` if none says."""
        spans = [source.span for _, source in self._followed if isinstance(source, Trajectory)]
        if not spans:
            return -math.inf, math.inf
        return max(start for start, _ in spans), min(end for _, end in spans)

    def reset(self) -> None:
        """Forget the previous step, which an acceleration limit reads: the next update starts at rest."""
        self.native.reset()

    def update(self, q: ArrayLike, t: float) -> Step:
        """The step to take at configuration q (nq,) and time t, targets moved to where they are at t.

        The step's residual norms and costs are those of the tasks themselves
        (for a followed level, its tracking error), as [`errors`][redik.solvers.track.Controller.errors] and
        [`costs`][redik.solvers.track.Controller.costs] give them.

        Raises:
            InvalidInput: a bad q or t, a time outside a trajectory's span,
                or a trajectory that returns a bad target or velocity.
            NumericalError: the step is not finite.
        """
        step = Step(self.native.update(self.robot.configuration(q, copy=False), _checks.number(t, "t")))
        self._last = step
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


def _compiled(source: TrajectoryLike, task: Task) -> _native.trajectory.Trajectory:
    """A trajectory as the compiled controller samples it: its own, or a callback to a callable."""
    if isinstance(source, Trajectory) and type(source).sample is Trajectory.sample:
        return source.native
    start, end = source.span if isinstance(source, Trajectory) else (-math.inf, math.inf)
    bridge = _Bridge(task)
    bridge.source = source
    return _native.trajectory.PythonTrajectory(bridge, _Bridge.sample, start, end)


class _Bridge:
    """How the compiled controller calls a trajectory written in Python, its answer checked for the task."""

    def __init__(self, task: Task) -> None:
        self.task = task
        self.source: TrajectoryLike | None = None

    @staticmethod
    def sample(bridge: _Bridge, time: float) -> tuple[bool, np.ndarray, np.ndarray]:
        task, source = bridge.task, bridge.source
        assert source is not None
        sample = source(time)
        if not isinstance(sample, (tuple, list)) or len(sample) != 2:
            raise InvalidInput(
                f"the trajectory of {task!r} must return (target, velocity), got {sample!r} at t={time}"
            )
        target, velocity = sample
        try:
            task.target = target  # type: ignore[attr-defined]
            checked = _checks.vector(velocity, 6 if isinstance(target, pin.SE3) else task.dim, "velocity")
        except InvalidInput as exc:
            raise InvalidInput(f"the trajectory of {task!r} at t={time}: {exc}") from exc
        if isinstance(target, pin.SE3):
            return True, target.homogeneous, checked
        point: np.ndarray = task.target  # type: ignore[attr-defined]  # the target as the task checked it
        return False, point.reshape(-1, 1), checked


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
    """The time series of [`track`][]: n updates at ``time``, n + 1 configurations."""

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
    """(n, nv) which joints each step's saturation fixed at a bound ([`Step.saturated`][])."""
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
        """How many joint-steps were held at a bound: the sum of [`saturated`][]."""
        return int(self.saturated.sum())


#: Most updates [`track`][] runs: it records each (a few hundred bytes), 2.8 hours at 1 kHz.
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
    """Follow a trajectory from q0 for ``duration`` seconds at period dt: [`Controller`][] in a loop.

    Each update ``k`` at time ``start_time + k dt`` moves q to ``q (+) dq``
    (projected back within the limits, as [`solve`][redik.solvers.solve.solve] does).

    Args:
        stack: the tasks and options.
        trajectory: as for [`Controller`][redik.solvers.track.Controller].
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
    configurations, increments, errors, costs, saturated = controller.native.track(q, start, steps)
    return TrackResult(
        times, configurations, increments, errors, costs, saturated, controller.method, controller.dt
    )
