"""Placement of one frame relative to another: a hand relative to the other hand, a tool to the head."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..lie import checked_placement
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import NativeTask


class RelativePoseTask(NativeTask):
    r"""``r(q) = log6(T^{-1} X(q))`` with ``X = M_a^{-1} M_b``: the pose of frame b in frame a.

    Like :class:`~redik.PoseTask` with frame a in place of the world: the
    target T is a placement in frame a, and the residual (linear, angular)
    is expressed in frame b. Its Jacobian is exact: ``dX = X [v_b - Ad_{X^{-1}} v_a]``
    with ``v_a``, ``v_b`` the body twists, which in frame a's axes reads

    .. math:: J_X = \mathrm{diag}(R_a^T, R_a^T) \left( J_b - \begin{bmatrix} I & -[p_b - p_a]_\times \\
              0 & I \end{bmatrix} J_a \right),

    from the world-aligned frame Jacobians ``J_a``, ``J_b``; the residual's
    Jacobian is then ``Jlog6(T^{-1} X) diag(R_X^T, R_X^T) J_X``, as for a pose.
    The compiled task is the pose task's (``native/tasks/pose.cpp``) with a frame a.
    """

    native: _native.tasks.PoseTask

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

    def _sync(self) -> None:
        self._target = self.target

    def _compile(self) -> _native.tasks.PoseTask:
        return _native.tasks.PoseTask(
            self.robot.native, self.frame_b_id, self.frame_a_id, self._target.homogeneous, repr(self)
        )

    @property
    def target(self) -> pin.SE3:
        """The target placement of frame b in frame a, where a :class:`~redik.Controller` last moved it.

        It is a copy: assign a new one to move the target.
        """
        return pin.SE3(self.native.target)

    @target.setter
    def target(self, value: pin.SE3) -> None:
        self._target, _ = checked_placement(value)
        self.native.target = self._target.homogeneous

    def relative_placement(self, kinematics: Kinematics) -> pin.SE3:
        """``X = M_a^{-1} M_b``, the placement of frame b in frame a."""
        return pin.SE3(self.native.placement(kinematics.native))

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        """How fast the residual changes (6,) when the target moves at ``velocity`` (6,).

        ``velocity`` is ``(dp/dt, w)`` of the target in frame a's axes: the
        velocity of its origin and its angular velocity relative to frame a.
        """
        return self.native.rate(kinematics.native, _checks.vector(velocity, 6, "velocity", copy=False))

    def __repr__(self) -> str:
        return f"RelativePoseTask(frame_a={self.frame_a!r}, frame_b={self.frame_b!r})"
