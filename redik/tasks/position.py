"""Positions in the world along chosen axes: of a frame's origin, and the shared form of point tasks."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..model.robot import Robot
from .base import NativeTask


class PointTask(NativeTask):
    """``r(q) = p(q)[axes] - target`` for a point p(q) of the world: the form of every position task.

    The point is a frame's origin (``frame`` >= 0) or the robot's centre of
    mass (``frame = -1``); the axes, the target and its feed-forward rate are
    the same for all. The compiled task is ``native/tasks/point.cpp``.
    """

    native: _native.tasks.PointTask

    def __init__(
        self, robot: Robot, frame: int, target: ArrayLike, axes: str, weight: ArrayLike | None
    ) -> None:
        self.axes = axes
        rows = _checks.axis_indices(axes)
        super().__init__(robot, len(rows), weight)
        self._point = frame
        self._rows = list(rows)
        self._target = _checks.vector(target, self.dim, "target")
        self.native = self._compile()

    def _compile(self) -> _native.tasks.PointTask:
        return _native.tasks.PointTask(self.robot.native, self._point, self._rows, self._target, repr(self))

    def _sync(self) -> None:
        self._target = self.target

    @property
    def target(self) -> np.ndarray:
        """Target coordinates along ``axes`` (dim,): where a [`Controller`][] last moved them."""
        return np.array(self.native.target)

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = _checks.vector(value, self.dim, "target")
        self.native.target = self._target

    def residual_rate(self, kinematics: object, velocity: ArrayLike) -> np.ndarray:
        """``-velocity`` (dim,), the target's velocity along ``axes``: r = p - target falls as it moves."""
        return -_checks.vector(velocity, self.dim, "velocity", copy=False)


class PositionTask(PointTask):
    """``r(q) = p(q)[axes] - target``: the world position of a frame's origin.

    With ``axes="xy"`` on a planar arm this is the paper's primary task p(q).
    As a secondary task (an elbow frame, say) it pulls that point towards
    ``target``.
    """

    def __init__(
        self,
        robot: Robot,
        frame: str | int,
        target: ArrayLike,
        axes: str = "xyz",
        weight: ArrayLike | None = None,
    ) -> None:
        self.frame_id = robot.frame_id(frame)
        self.frame = robot.model.frames[self.frame_id].name
        super().__init__(robot, self.frame_id, target, axes, weight)

    def __repr__(self) -> str:
        target = self.target if hasattr(self, "native") else self._target
        return f"PositionTask(frame={self.frame!r}, axes={self.axes!r}, target={target.tolist()})"
