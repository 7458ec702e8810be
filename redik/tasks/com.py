"""Position of the robot's centre of mass, along chosen axes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Task


class ComTask(Task):
    """``r(q) = c(q)[axes] - target``: the world position of the centre of mass.

    ``c(q)`` is the mass-weighted mean of the link centres of mass and its
    Jacobian the one of Pinocchio's ``jacobianCenterOfMass``, read from the
    shared :class:`~redik.Kinematics`. On a standing robot ``axes="xy"``
    keeps the centre of mass over the support and leaves its height free.

    Raises:
        InvalidInput: the robot has no mass (its URDF gives no ``<inertial>``),
            so it has no centre of mass.
    """

    def __init__(
        self, robot: Robot, target: ArrayLike, axes: str = "xyz", weight: ArrayLike | None = None
    ) -> None:
        mass = pin.computeTotalMass(robot.model)
        if not mass > 0.0:
            raise InvalidInput(
                f"a ComTask needs a robot with mass, but {robot.name!r} weighs {mass} kg "
                "(its URDF gives its links no <inertial> mass)"
            )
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
        """r = c[axes] - target; J = those rows of the centre-of-mass Jacobian."""
        np.subtract(kinematics.com()[self._rows], self._target, out=residual)
        jacobian[:] = kinematics.com_jacobian()[self._rows]

    def residual_rate(self, kinematics: Kinematics, velocity: ArrayLike) -> np.ndarray:
        """``-velocity`` (dim,), the target's velocity along ``axes``: r = c - target falls as it moves."""
        return -_checks.vector(velocity, self.dim, "velocity", copy=False)

    def __repr__(self) -> str:
        return f"ComTask(axes={self.axes!r}, target={self._target.tolist()})"
