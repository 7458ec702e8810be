"""Joint velocity limits, and acceleration limits when the previous step is known."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Limit


class VelocityLimit(Limit):
    r"""``|dq_i| <= v_i dt``, and ``|dq_i - dq_i^{prev}| <= a_i dt^2`` with an acceleration limit.

    Args:
        robot: the robot.
        dt: the duration of one step, in seconds (the control period).
        velocity: the largest joint speeds (nv,) or one for all, in rad/s or
            m/s; default: the URDF's ``velocity`` attributes. Joints whose
            URDF gives no speed (0 or infinite) are not limited.
        acceleration: the largest joint accelerations (nv,) or one for all;
            default: none. It only acts when the previous increment is known
            (:meth:`redik.Stack.step` with ``previous=``, the tracking loop).

    An acceleration bound never empties the box that the limits before it
    leave (position, say): where the two do not meet, the joint is held at
    the nearest bound of that box, so position and speed limits come first.
    """

    def __init__(
        self,
        robot: Robot,
        dt: float,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
    ) -> None:
        super().__init__(robot)
        self.dt = _checks.number(dt, "dt", positive=True)
        if velocity is None:
            speeds = np.array(robot.model.velocityLimit, dtype=float)
            speeds[~(speeds > 0.0) | ~np.isfinite(speeds)] = np.inf
        else:
            speeds = _checks.weights(velocity, robot.nv, "velocity")
        self.velocity = speeds
        """(nv,) the largest speed of each joint; ``inf`` where it is not limited."""
        self.acceleration = (
            None if acceleration is None else _checks.weights(acceleration, robot.nv, "acceleration")
        )
        """(nv,) the largest acceleration of each joint, or ``None``."""
        self._step = self.velocity * self.dt
        self._change = None if self.acceleration is None else self.acceleration * self.dt * self.dt

    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray | None
    ) -> None:
        """Narrow the box to ``|dq| <= v dt`` and, given ``previous``, ``|dq - previous| <= a dt^2``."""
        _narrow(lower, upper, -self._step, self._step)
        if self._change is not None and previous is not None:
            _narrow(lower, upper, previous - self._change, previous + self._change)

    def __repr__(self) -> str:
        return f"VelocityLimit({self.robot.name!r}, dt={self.dt})"


def _narrow(lower: np.ndarray, upper: np.ndarray, low: np.ndarray, high: np.ndarray) -> None:
    """Intersect ``[lower, upper]`` with ``[low, high]`` in place, never emptying the former.

    Where the two intervals do not meet, the result is the end of
    ``[lower, upper]`` nearest to ``[low, high]``.
    """
    _native.narrow(lower, upper, low, high)
