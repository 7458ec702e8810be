"""The task interface: a residual and its Jacobian at a configuration.

A task is one class here and, for the built-in ones, one class of the compiled
core (``native/tasks/``): [`NativeTask`][redik.tasks.base.NativeTask] holds it, and the compiled loop
evaluates it with no Python in between. Any other [`Task`][redik.tasks.base.Task] subclass, one
a user writes in Python, works everywhere a built-in one does: the compiled
loop calls its [`write`][redik.tasks.base.Task.write] back, with the GIL, on the kinematics pass
it already holds (the documented slower path; a stack holding one runs its
batches on one thread).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple, TypeVar

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..lie import checked_placement
from ..model.kinematics import Kinematics
from ..model.robot import Robot

_T = TypeVar("_T", bound="Task")


class TaskValue(NamedTuple):
    """A task evaluated at one configuration."""

    residual: np.ndarray
    """(dim,) the task coordinates to drive to zero."""
    jacobian: np.ndarray
    """(dim, nv) d residual / d q in the tangent space."""


class Task(ABC):
    """A function r(q) of dimension ``dim`` with its analytic Jacobian.

    Any task can be the primary (its residual is driven to zero through the
    weighted pseudoinverse) or a secondary level (its cost
    ``c = 1/2 r^T W r`` is decreased in the null space of the levels above).
    ``weight`` is the diagonal of W: a positive scalar or a ``(dim,)`` vector.
    It weighs a task's coordinates when the task is a lower level; a primary
    task is met in full (dp = -kp r_P, unweighted), so its weight only enters
    its reported cost.
    """

    def __new__(cls: type[_T], robot: Robot, *args: object, **kwargs: object) -> _T:
        """Check the robot, every task's first argument, before a subclass reads frames from it."""
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        return super().__new__(cls)

    def __getnewargs__(self) -> tuple[Robot]:
        # Unpickling calls __new__ too: hand it the robot it checks.
        return (self.robot,)

    def __init__(self, robot: Robot, dim: int, weight: ArrayLike | None = None) -> None:
        self.robot = robot
        self.dim = dim
        weights = _checks.weights(weight, dim)
        # Read-only: a Stack copies the weights once, so they must not change under it.
        weights.flags.writeable = False
        self._weight = weights

    @property
    def weight(self) -> np.ndarray:
        """The diagonal of W, shape (dim,), read-only; make a new task to change it."""
        return self._weight

    @abstractmethod
    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """Write r(q) into ``residual`` (dim,) and d r/d q into ``jacobian`` (dim, nv).

        Reads only from ``kinematics``, already computed at q. Writing into
        the caller's buffers lets a solver fill its stacked matrices in place.
        """

    def evaluate(self, kinematics: Kinematics) -> TaskValue:
        """Residual and Jacobian from kinematics already computed at q."""
        residual = np.empty(self.dim)
        jacobian = np.empty((self.dim, self.robot.nv))
        self.write(kinematics, residual, jacobian)
        return TaskValue(residual, jacobian)

    def residual(self, q: ArrayLike) -> np.ndarray:
        """The residual r(q), shape (dim,)."""
        return self.evaluate(self.robot.kinematics(q)).residual

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """The Jacobian d r / d q in the tangent space, shape (dim, nv)."""
        return self.evaluate(self.robot.kinematics(q)).jacobian

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        r"""How fast the residual changes, (dim,), when the target moves at ``velocity`` and q stays.

        This is $\partial r / \partial t$, what a tracking controller
        feeds forward ([`Controller`][redik.Controller]): ``dp = -kp r - dt dr/dt``.
        Only tasks with a target that a trajectory can move have one; the
        ``velocity`` each expects is documented with its ``target``.

        Raises:
            InvalidInput: the task has no target to move.
        """
        raise InvalidInput(f"{type(self).__name__} has no target that a trajectory can move")

    def cost(self, q: ArrayLike) -> float:
        """The secondary cost c(q) = 1/2 r^T W r."""
        return self.cost_at(self.robot.kinematics(q))

    def cost_at(self, kinematics: Kinematics) -> float:
        """The secondary cost from kinematics already computed at q."""
        residual = self.evaluate(kinematics).residual
        return 0.5 * float(residual @ (self._weight * residual))

    def compiled(self) -> _native.tasks.Task:
        """The task as the compiled loop evaluates it: calls to [`write`][] and [`residual_rate`][]."""
        return _native.tasks.PythonTask(self.robot.native, self.dim, repr(self), self, _Bridge)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dim={self.dim})"


class NativeTask(Task):
    """A built-in task: its residual, Jacobian and rate come from its compiled twin, [`native`][].

    Each built-in task keeps its settings in Python attributes and builds its
    compiled twin from them (`_compile`), so that a copy or an unpickled
    task gets a twin of its own. A subclass that overrides [`write`][redik.tasks.base.NativeTask.write] is
    evaluated through that override instead, as any task written in Python is.
    """

    native: _native.tasks.Task
    """The compiled task."""

    def _compile(self) -> _native.tasks.Task:
        """The compiled twin of the task's settings."""
        raise NotImplementedError

    def _sync(self) -> None:
        """Read back into the Python attributes what the compiled task changed: a moved target."""

    def __copy__(self) -> NativeTask:
        copy = type(self).__new__(type(self), self.robot)
        copy.__dict__.update(self.__dict__)
        copy.native = self.native.clone()
        return copy

    def __getstate__(self) -> dict[str, object]:
        self._sync()
        state = dict(self.__dict__)
        del state["native"]
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self.native = self._compile()

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """Write r(q) and dr/dq, from the compiled task."""
        self.native.write(kinematics.native, residual, jacobian)

    def compiled(self) -> _native.tasks.Task:
        """The compiled task itself, unless a subclass overrides [`write`][]."""
        if type(self).write is NativeTask.write:
            return self.native
        return super().compiled()


class PlacementTask(NativeTask):
    """A built-in task whose target is a placement, held by its compiled pose task.

    [`PoseTask`][redik.PoseTask] (a frame in the world) and
    [`RelativePoseTask`][redik.RelativePoseTask] (frame b in frame a) share their compiled
    task (``native/tasks/pose.cpp``) and so their target and its rate.
    """

    native: _native.tasks.PoseTask
    _target: pin.SE3

    def _sync(self) -> None:
        self._target = self.target

    @property
    def target(self) -> pin.SE3:
        """The target placement, where a [`Controller`][redik.Controller] last moved it.

        In the world for a [`PoseTask`][redik.PoseTask], of frame b in frame a for a
        [`RelativePoseTask`][redik.RelativePoseTask]. It is a copy: assign a new one to move the target.
        """
        return pin.SE3(self.native.target)

    @target.setter
    def target(self, value: pin.SE3) -> None:
        self._target, _ = checked_placement(value)
        self.native.target = self._target.homogeneous

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        """How fast the residual changes (6,) when the target moves at ``velocity`` (6,).

        ``velocity`` is ``(dp/dt, w)`` of the target, the velocity of its
        origin and its angular velocity: in world axes for a
        [`PoseTask`][redik.PoseTask] (what [`redik.trajectory`][redik.trajectory] returns for
        poses), relative to frame a and in its axes for a
        [`RelativePoseTask`][redik.RelativePoseTask]. The residual lives in the (b) frame's
        axes, so the rate is the target's motion seen from that frame, through
        ``Jlog6`` ([`redik.lie.pose_residual_rate`][redik.lie.pose_residual_rate]).
        """
        return self.native.rate(kinematics.native, _checks.vector(velocity, 6, "velocity", copy=False))


class _Bridge:
    """How the compiled loop calls a task written in Python: on the kinematics pass it holds."""

    @staticmethod
    def write(
        task: Task, native: _native.model.Kinematics, residual: np.ndarray, jacobian: np.ndarray
    ) -> None:
        task.write(Kinematics.borrow(task.robot, native), residual, jacobian)

    @staticmethod
    def rate(task: Task, native: _native.model.Kinematics, velocity: np.ndarray) -> np.ndarray:
        rate = task.residual_rate(Kinematics.borrow(task.robot, native), velocity)
        return _checks.vector(rate, task.dim, f"{task!r}.residual_rate")


def refuse_mimics(robot: Robot, task: str, needs: str) -> None:
    """Refuse a robot with mimic joints for a task built on ``needs``, which Pinocchio lacks for them.

    Pinocchio 4.1 computes neither kinematic Hessians nor gravity derivatives
    for a model with mimic joints; a task built on them would fail on its
    first evaluation, so it is refused when it is made.
    """
    if robot.mimic_joints:
        raise InvalidInput(
            f"{task} needs {needs}, which Pinocchio {pin.__version__} does not compute for mimic "
            f"joints, and {robot.name!r} has mimic joints {list(robot.mimic_joints)}: cut the chain "
            "(load with tip=) so that they are locked, or use another task"
        )
