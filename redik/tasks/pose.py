"""Full placement (position and orientation) of a frame."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.lie import pose_error
from ..model.robot import Robot
from .base import Task

_IDENTITY = np.eye(3)
# np.allclose(R^T R, I, atol=1e-9) written out: a fifth of its cost, and redik.ik builds a task per call.
_ORTHONORMAL = 1e-9 + 1e-5 * _IDENTITY


class PoseTask(Task):
    r"""``r(q) = log6(T^{-1} M(q))``: the twist from the target T to the frame M.

    The residual (linear, angular) is expressed in the frame itself. Its
    Jacobian is ``Jlog6(T^{-1} M) J_local(q)``, exact, since
    d(T^{-1} M) = T^{-1} M [v_local]. It vanishes exactly when M = T.
    """

    def __init__(
        self, robot: Robot, frame: str | int, target: pin.SE3, weight: ArrayLike | None = None
    ) -> None:
        self.frame_id = robot.frame_id(frame)
        self.frame = robot.model.frames[self.frame_id].name
        super().__init__(robot, 6, weight)
        self.target = target

    @property
    def target(self) -> pin.SE3:
        """The target placement in the world."""
        return self._target

    @target.setter
    def target(self, value: pin.SE3) -> None:
        if not isinstance(value, pin.SE3):
            raise InvalidInput(f"target must be a pinocchio.SE3 placement, got {type(value).__name__}")
        homogeneous = value.homogeneous
        rotation = homogeneous[:3, :3]
        if not (
            math.isfinite(homogeneous.sum())
            and bool((np.abs(rotation.T @ rotation - _IDENTITY) <= _ORTHONORMAL).all())
            and _determinant(rotation) > 0.0
        ):
            raise InvalidInput("target must be a finite SE3 with a proper rotation matrix")
        self._target = value.copy()
        self._target_inverse = value.inverse().homogeneous

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """r = log6(T^-1 M); J = Jlog6(T^-1 M) J_local (compiled, :mod:`redik.lie`)."""
        pose_error(
            self._target_inverse,
            kinematics.placement(self.frame_id).homogeneous,
            kinematics.jacobian(self.frame_id),
            residual,
            jacobian,
        )

    def errors(self, kinematics: Kinematics) -> tuple[float, float]:
        """Position error |p - p_target| and rotation angle error, in m and rad."""
        placement = kinematics.placement(self.frame_id)
        offset = placement.translation - self._target.translation
        rotation = pin.log3(self._target.rotation.T @ placement.rotation)
        return math.sqrt(offset @ offset), math.sqrt(rotation @ rotation)

    def __repr__(self) -> str:
        return f"PoseTask(frame={self.frame!r})"


def _determinant(matrix: np.ndarray) -> float:
    """Determinant of a 3x3 matrix, written out: a tenth of ``np.linalg.det``'s cost."""
    (a, b, c), (d, e, f), (g, h, i) = matrix.tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
