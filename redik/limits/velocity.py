"""Joint velocity limits, and acceleration limits when the previous step is known."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..model.robot import Robot
from .base import NativeLimit


class VelocityLimit(NativeLimit):
    r"""``|dq_i| <= v_i dt``, and ``|dq_i - dq_i^{prev}| <= a_i dt^2`` with an acceleration limit.

    Args:
        robot: the robot.
        dt: the duration of one step, in seconds (the control period).
        velocity: the largest joint speeds (nv,) or one for all, in rad/s or
            m/s; default: the URDF's ``velocity`` attributes. Joints whose
            URDF gives no speed (0 or infinite) are not limited.
        acceleration: the largest joint accelerations (nv,) or one for all;
            default: none. It acts from the first step on: a run or a
            [`Controller`][redik.Controller] starts at rest (a previous increment of
            zero) unless the previous increment is given.

    An acceleration bound never empties the box that the limits before it
    leave (position, say): where the two do not meet, the joint is held at
    the nearest bound of that box, so position and speed limits come first,
    and the step reports the acceleration limit in [`redik.Step.relaxed`][redik.solvers.step.Step.relaxed].
    The settings are read-only: make a new limit to change them.
    """

    native: _native.limits.VelocityLimit

    def __init__(
        self,
        robot: Robot,
        dt: float,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
    ) -> None:
        super().__init__(robot)
        period = _checks.number(dt, "dt", positive=True)
        speeds = (
            robot.native.velocity_limit
            if velocity is None
            else _checks.weights(velocity, robot.nv, "velocity")
        )
        accelerations = (
            np.zeros(0) if acceleration is None else _checks.weights(acceleration, robot.nv, "acceleration")
        )
        self.native = _native.limits.VelocityLimit(robot.native, period, speeds, accelerations)

    @property
    def dt(self) -> float:
        """The duration of one step, in seconds."""
        return float(self.native.dt)

    @property
    def velocity(self) -> np.ndarray:
        """(nv,) the largest speed of each joint; ``inf`` where it is not limited."""
        return np.array(self.native.velocity)

    @property
    def acceleration(self) -> np.ndarray | None:
        """(nv,) the largest acceleration of each joint, or ``None``."""
        accelerations = np.array(self.native.acceleration)
        return accelerations if accelerations.size else None

    def __repr__(self) -> str:
        return f"VelocityLimit({self.robot.name!r}, dt={self.dt})"
