"""Distance to a reference posture."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Task


class PostureTask(Task):
    """``s(q) = q (-) q_ref``: the tangent vector from a reference configuration.

    Uses Pinocchio's ``difference`` and its exact derivative, so continuous
    joints and free-flyers are handled on their manifolds.
    """

    def __init__(self, robot: Robot, q_ref: ArrayLike, weight: ArrayLike | None = None) -> None:
        super().__init__(robot, robot.nv, weight)
        self.q_ref = q_ref

    @property
    def q_ref(self) -> np.ndarray:
        """The reference configuration, shape (nq,)."""
        return self._q_ref

    @q_ref.setter
    def q_ref(self, value: ArrayLike) -> None:
        self._q_ref = self.robot.configuration(value, "q_ref")

    def write(self, kinematics: Kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        """r = q (-) q_ref; J = d(q (-) q_ref)/dq."""
        model = self.robot.model
        q = kinematics.q
        residual[:] = pin.difference(model, self._q_ref, q)
        jacobian[:] = pin.dDifference(model, self._q_ref, q, pin.ArgumentPosition.ARG1)
