"""Contacts: frames held where they are, the feet of a standing robot or a hand on a support."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Task
from .pose import PoseTask


class ContactTask(Task):
    """Several frames held at their placements at q, as one level of dimension ``6 * len(frames)``.

    Each frame is a :class:`~redik.PoseTask` whose target is where the frame is
    at ``q``; their residuals are stacked. Put it at the top of a stack so that
    nothing below can slide or tilt a foot: the rest of the body then moves
    in the null space of the contacts.
    """

    def __init__(
        self, robot: Robot, frames: Sequence[str | int], q: ArrayLike, weight: ArrayLike | None = None
    ) -> None:
        if isinstance(frames, (str, int)) or not isinstance(frames, Sequence) or not frames:
            raise InvalidInput(f"frames must be a non-empty list of frame names, got {frames!r}")
        kinematics = robot.kinematics(q)
        self.poses = [
            PoseTask(robot, frame, kinematics.placement(robot.frame_id(frame)).copy()) for frame in frames
        ]
        """The :class:`~redik.PoseTask` holding each frame."""
        names = [pose.frame for pose in self.poses]
        if len(set(names)) != len(names):
            raise InvalidInput(f"frames must be distinct, got {names}")
        self.frames = names
        super().__init__(robot, 6 * len(self.poses), weight)

    @property
    def placements(self) -> list[pin.SE3]:
        """Where each frame is held, in the world."""
        return [pose.target for pose in self.poses]

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """Each frame's pose residual and Jacobian, six rows each, in the order of ``frames``."""
        for index, pose in enumerate(self.poses):
            rows = slice(6 * index, 6 * index + 6)
            pose.write(kinematics, residual[rows], jacobian[rows])

    def __repr__(self) -> str:
        return f"ContactTask(frames={self.frames!r})"
