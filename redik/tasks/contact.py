"""Contacts: frames held where they are, the feet of a standing robot or a hand on a support."""

from __future__ import annotations

from collections.abc import Sequence

import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _native
from ..errors import InvalidInput
from ..model.robot import Robot
from .base import NativeTask
from .pose import PoseTask


class ContactTask(NativeTask):
    """Several frames held at their placements at q, as one level of dimension ``6 * len(frames)``.

    Each frame is a [`PoseTask`][redik.PoseTask] whose target is where the frame is
    at ``q``; their residuals are stacked. Put it at the top of a stack so that
    nothing below can slide or tilt a foot: the rest of the body then moves
    in the null space of the contacts.
    """

    native: _native.tasks.ContactTask

    def __init__(
        self, robot: Robot, frames: Sequence[str | int], q: ArrayLike, weight: ArrayLike | None = None
    ) -> None:
        if isinstance(frames, (str, int)) or not isinstance(frames, Sequence) or not frames:
            raise InvalidInput(f"frames must be a non-empty list of frame names, got {frames!r}")
        kinematics = robot.kinematics(q)
        self.poses = [PoseTask(robot, frame, kinematics.placement(robot.frame_id(frame))) for frame in frames]
        """The [`PoseTask`][redik.PoseTask] holding each frame."""
        names = [pose.frame for pose in self.poses]
        if len(set(names)) != len(names):
            raise InvalidInput(f"frames must be distinct, got {names}")
        self.frames = names
        super().__init__(robot, 6 * len(self.poses), weight)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.ContactTask:
        frames = [pose.frame_id for pose in self.poses]
        return _native.tasks.ContactTask(
            self.robot.native, frames, [p.homogeneous for p in self.placements], repr(self)
        )

    @property
    def placements(self) -> list[pin.SE3]:
        """Where each frame is held, in the world."""
        return [pose.target for pose in self.poses]

    def __repr__(self) -> str:
        return f"ContactTask(frames={self.frames!r})"
