"""Position of a frame's origin in the world, along chosen axes."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Task


class PositionTask(Task):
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
        self.axes = axes
        self._rows = _checks.axis_indices(axes)
        super().__init__(robot, len(self._rows), weight)
        self.target = target

    @property
    def target(self) -> np.ndarray:
        """Target coordinates along ``axes``, shape (dim,)."""
        return self._target

    @target.setter
    def target(self, value: ArrayLike) -> None:
        self._target = _checks.vector(value, self.dim, "target")

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """r = p[axes] - target; J = those rows of the world-aligned frame Jacobian."""
        position = kinematics.placement(self.frame_id).translation
        np.subtract(position[self._rows], self._target, out=residual)
        jacobian[:] = kinematics.jacobian(self.frame_id)[self._rows]

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        """``-velocity`` (dim,), the target's velocity along ``axes``: r = p - target falls as it moves."""
        return -_checks.vector(velocity, self.dim, "velocity", copy=False)

    def __repr__(self) -> str:
        return f"PositionTask(frame={self.frame!r}, axes={self.axes!r}, target={self._target.tolist()})"
