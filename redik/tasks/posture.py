"""Distance to a reference posture."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _native
from ..model.robot import Robot
from .base import NativeTask


class PostureTask(NativeTask):
    """``s(q) = q (-) q_ref``: the tangent vector from a reference configuration.

    Uses Pinocchio's ``difference`` and its exact derivative, so continuous
    joints and free-flyers are handled on their manifolds.
    """

    native: _native.tasks.PostureTask

    def __init__(self, robot: Robot, q_ref: ArrayLike, weight: ArrayLike | None = None) -> None:
        super().__init__(robot, robot.nv, weight)
        self._q_ref = self.robot.configuration(q_ref, "q_ref")
        self.native = self._compile()

    def _compile(self) -> _native.tasks.PostureTask:
        return _native.tasks.PostureTask(self.robot.native, self._q_ref, repr(self))

    @property
    def q_ref(self) -> np.ndarray:
        """The reference configuration, shape (nq,)."""
        return self._q_ref.copy()

    @q_ref.setter
    def q_ref(self, value: ArrayLike) -> None:
        self._q_ref = self.robot.configuration(value, "q_ref")
        self.native.reference = self._q_ref
