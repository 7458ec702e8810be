"""Placement of one frame relative to another: a hand relative to the other hand, a tool to the head."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..model.kinematics import Kinematics
from ..model.lie import checked_placement, pose_error, pose_residual_rate
from ..model.robot import Robot
from .base import Task


class RelativePoseTask(Task):
    r"""``r(q) = log6(T^{-1} X(q))`` with ``X = M_a^{-1} M_b``: the pose of frame b in frame a.

    Like :class:`~redik.PoseTask` with frame a in place of the world: the
    target T is a placement in frame a, and the residual (linear, angular)
    is expressed in frame b. Its Jacobian is exact: ``dX = X [v_b - Ad_{X^{-1}} v_a]``
    with ``v_a``, ``v_b`` the body twists, which in frame a's axes reads

    .. math:: J_X = \mathrm{diag}(R_a^T, R_a^T) \left( J_b - \begin{bmatrix} I & -[p_b - p_a]_\times \\
              0 & I \end{bmatrix} J_a \right),

    from the world-aligned frame Jacobians ``J_a``, ``J_b``; the residual's
    Jacobian is then ``Jlog6(T^{-1} X) diag(R_X^T, R_X^T) J_X``, as for a pose.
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
        self.target = target
        self._relative_jacobian = np.empty((6, robot.nv))

    @property
    def target(self) -> pin.SE3:
        """The target placement of frame b in frame a."""
        return self._target

    @target.setter
    def target(self, value: pin.SE3) -> None:
        self._target, self._target_inverse = checked_placement(value)

    def relative_placement(self, kinematics: Kinematics) -> pin.SE3:
        """``X = M_a^{-1} M_b``, the placement of frame b in frame a."""
        return kinematics.placement(self.frame_a_id).actInv(kinematics.placement(self.frame_b_id))

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """r = log6(T^-1 X); J = Jlog6(T^-1 X) times the Jacobian of X in frame b's axes."""
        placement_a = kinematics.placement(self.frame_a_id)
        jacobian_a = kinematics.jacobian(self.frame_a_id)
        jacobian_b = kinematics.jacobian(self.frame_b_id)
        offset = kinematics.placement(self.frame_b_id).translation - placement_a.translation
        relative = self._relative_jacobian
        np.subtract(jacobian_b, jacobian_a, out=relative)
        # Frame a's velocity at frame b's origin: v_a + w_a x (p_b - p_a) = v_a - [p_b - p_a]x w_a.
        relative[:3] += np.cross(offset, jacobian_a[3:], axis=0)
        rotation_t = placement_a.rotation.T
        relative[:3] = rotation_t @ relative[:3]
        relative[3:] = rotation_t @ relative[3:]
        pose_error(
            self._target_inverse,
            self.relative_placement(kinematics).homogeneous,
            relative,
            residual,
            jacobian,
        )

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        """How fast the residual changes (6,) when the target moves at ``velocity`` (6,).

        ``velocity`` is ``(dp/dt, w)`` of the target in frame a's axes: the
        velocity of its origin and its angular velocity relative to frame a.
        """
        rate = np.empty(6)
        pose_residual_rate(
            self._target_inverse,
            self.relative_placement(kinematics).homogeneous,
            _checks.vector(velocity, 6, "velocity", copy=False),
            rate,
        )
        return rate

    def __repr__(self) -> str:
        return f"RelativePoseTask(frame_a={self.frame_a!r}, frame_b={self.frame_b!r})"
