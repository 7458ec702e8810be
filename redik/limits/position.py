"""Joint position limits: the box of joint increments that keeps a configuration within its range.

:attr:`Robot.lower <redik.model.robot.Robot.lower>` and ``upper`` bound the
configuration coordinates q (nq,), while a step dq lives in the tangent space
(nv,). For revolute and prismatic joints one q coordinate moves one-for-one
with one dq coordinate (:attr:`Robot.limit_index
<redik.model.robot.Robot.limit_index>` records that correspondence). The
other joints (continuous, spherical, free-flyer) have no position limit, and
their tangent coordinates are unbounded. A revolute joint whose range spans a
full turn (:attr:`Robot.periodic <redik.model.robot.Robot.periodic>`) can
instead be wrapped back into its range by whole turns (:func:`wrap`), which
moves no frame.
"""

from __future__ import annotations

import numpy as np

from .. import _native
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Limit


class PositionLimit(Limit):
    """``lower <= q (+) dq <= upper``: the robot's joint position limits, from its URDF.

    At q, each bounded joint may move by at most ``upper - q`` and at least
    ``lower - q``. The solvers saturate every step at these bounds
    (:func:`redik.resolve.saturation.saturate`), so that ``q (+) dq`` stays
    within ``robot.lower`` and ``robot.upper`` whenever q does, and clip the
    last rounding error off each new configuration (:meth:`project`).
    """

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)

    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray | None
    ) -> None:
        """Narrow ``lower <= dq <= upper`` (nv,) to ``robot.lower - q <= dq <= robot.upper - q``."""
        robot = self.robot
        tangent_bounds(kinematics.q, robot.lower, robot.upper, robot.limit_index, lower, upper)

    def project(self, q: np.ndarray) -> None:
        """Clip q (nq,) into the limits in place: after a saturated step, only rounding."""
        clamp(q, self.robot.lower, self.robot.upper)


def tangent_bounds(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    index: np.ndarray,
    step_lower: np.ndarray,
    step_upper: np.ndarray,
) -> None:
    """Narrow the bounds on a step dq (nv,) in place so that ``q (+) dq`` stays within the limits.

    ``step_lower[v]`` becomes at least ``lower[i] - q[i]`` and ``step_upper[v]``
    at most ``upper[i] - q[i]``, with ``i = index[v]``; coordinates with
    ``index[v] < 0`` are not bounded here.
    """
    _native.tangent_bounds(q, lower, upper, index, step_lower, step_upper)


def clamp(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """Clip q (nq,) into ``[lower, upper]`` in place.

    After a saturated step this only removes the last rounding error of
    ``q + (upper - q)``; the infinite bounds of unlimited coordinates never act.
    """
    _native.clamp(q, lower, upper)


def wrap(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> None:
    """Bring q (nq,) within ``[lower, upper]`` in place: by whole turns where ``periodic``, else by clipping.

    A full turn leaves every frame where it was, so a periodic joint pushed
    past one limit reappears inside the range from the other side instead of
    being stopped; the other coordinates are clipped as by :func:`clamp`.
    """
    _native.wrap(q, lower, upper, periodic)
