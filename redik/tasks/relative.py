"""Placement of one frame relative to another: a hand relative to the other hand, a tool to the head."""

from __future__ import annotations

import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _native
from ..lie import checked_placement
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import PlacementTask


class RelativePoseTask(PlacementTask):
    r"""``r(q) = log6(T^{-1} X(q))`` with ``X = M_a^{-1} M_b``: the pose of frame b in frame a.

    Like [`PoseTask`][redik.PoseTask] with frame a in place of the world: the
    target T is a placement in frame a, and the residual (linear, angular)
    is expressed in frame b. Its Jacobian is exact: ``dX = X [v_b - Ad_{X^{-1}} v_a]``
    with ``v_a``, ``v_b`` the body twists, which in frame a's axes reads

    $$
    J_X = \mathrm{diag}(R_a^T, R_a^T) \left( J_b - \begin{bmatrix} I & -[p_b - p_a]_\times \\
    0 & I \end{bmatrix} J_a \right),
    $$

    from the world-aligned frame Jacobians ``J_a``, ``J_b``; the residual's
    Jacobian is then ``Jlog6(T^{-1} X) diag(R_X^T, R_X^T) J_X``, as for a pose.
    The compiled task is the pose task's (``native/tasks/pose.cpp``) with a frame a.
    """

    def __init__(
        self,
        robot: Robot,
        frame_a: str | int,
        frame_b: str | int,
        target: pin.SE3,
        weight: ArrayLike | None = None,
    ) -> None:
        self.frame_a_id = robot.frame_id(frame_a)
        self.frame_b_id = robot.frame_id(frame_b)
        self.frame_a = robot.model.frames[self.frame_a_id].name
        self.frame_b = robot.model.frames[self.frame_b_id].name
        super().__init__(robot, 6, weight)
        self._target, _ = checked_placement(target)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.PoseTask:
        return _native.tasks.PoseTask(
            self.robot.native, self.frame_b_id, self.frame_a_id, self._target.homogeneous, repr(self)
        )

    def relative_placement(self, kinematics: Kinematics) -> pin.SE3:
        """``X = M_a^{-1} M_b``, the placement of frame b in frame a."""
        return pin.SE3(self.native.placement(kinematics.native))

    def __repr__(self) -> str:
        return f"RelativePoseTask(frame_a={self.frame_a!r}, frame_b={self.frame_b!r})"
