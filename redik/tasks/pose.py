"""Full placement (position and orientation) of a frame."""

from __future__ import annotations

import math

import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _native
from ..lie import checked_placement
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import PlacementTask


class PoseTask(PlacementTask):
    r"""``r(q) = log6(T^{-1} M(q))``: the twist from the target T to the frame M.

    The residual (linear, angular) is expressed in the frame itself. Its
    Jacobian is ``Jlog6(T^{-1} M) J_local(q)``, exact, since
    d(T^{-1} M) = T^{-1} M [v_local]. It vanishes exactly when M = T.
    The compiled task is ``native/tasks/pose.cpp``, on Pinocchio's ``log6``
    and ``Jlog6`` ([`redik.lie`][redik.lie]).
    """

    def __init__(
        self, robot: Robot, frame: str | int, target: pin.SE3, weight: ArrayLike | None = None
    ) -> None:
        self.frame_id = robot.frame_id(frame)
        self.frame = robot.model.frames[self.frame_id].name
        super().__init__(robot, 6, weight)
        self._target, _ = checked_placement(target)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.PoseTask:
        return _native.tasks.PoseTask(
            self.robot.native, self.frame_id, -1, self._target.homogeneous, repr(self)
        )

    def errors(self, kinematics: Kinematics) -> tuple[float, float]:
        """Position error |p - p_target| and rotation angle error, in m and rad."""
        placement = kinematics.placement(self.frame_id)
        target = self.target
        offset = placement.translation - target.translation
        rotation = pin.log3(target.rotation.T @ placement.rotation)
        return math.sqrt(offset @ offset), math.sqrt(rotation @ rotation)

    def __repr__(self) -> str:
        return f"PoseTask(frame={self.frame!r})"
