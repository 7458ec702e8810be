"""Positions in the world along chosen axes: of a frame's origin, and the shared form of point tasks."""

from __future__ import annotations

from abc import abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Task


class PointTask(Task):
    """``r(q) = p(q)[axes] - target`` for a point p(q) of the world: the form of every position task.

    A subclass says which point (:meth:`point`) and its Jacobian
    (:meth:`point_jacobian`); the axes, the target and its feed-forward rate
    are the same for all.
    """

    def __init__(self, robot: Robot, target: ArrayLike, axes: str, weight: ArrayLike | None) -> None:
        self.axes = axes
        self._rows = _checks.axis_indices(axes)
        super().__init__(robot, len(self._rows), weight)
        self.target = target

    @abstractmethod
    def point(self, kinematics: Kinematics) -> np.ndarray:
        """The point p(q) (3,), in world coordinates."""

    @abstractmethod
    def point_jacobian(self, kinematics: Kinematics) -> np.ndarray:
        """Its Jacobian d p / d q (at least 3 rows, the first three those of p; nv columns)."""

    @property
    def target(self) -> np.ndarray:
        """Target coordinates along ``axes``, shape (dim,)."""
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = _checks.vector(value, self.dim, "target")

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """r = p[axes] - target; J = those rows of the point's Jacobian."""
        np.subtract(self.point(kinematics)[self._rows], self._target, out=residual)
        jacobian[:] = self.point_jacobian(kinematics)[self._rows]

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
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
        super().__init__(robot, target, axes, weight)

    def point(self, kinematics: Kinematics) -> np.ndarray:
        """The frame's origin."""
        return kinematics.placement(self.frame_id).translation

    def point_jacobian(self, kinematics: Kinematics) -> np.ndarray:
        """The world-aligned frame Jacobian (6, nv), linear rows first."""
        return kinematics.jacobian(self.frame_id)

    def __repr__(self) -> str:
        return f"PositionTask(frame={self.frame!r}, axes={self.axes!r}, target={self._target.tolist()})"
