"""Joint position limits: the box of joint increments that keeps a configuration within its range.

`Robot.lower` and ``upper`` bound the
configuration coordinates q (nq,), while a step dq lives in the tangent space
(nv,). For revolute and prismatic joints one q coordinate moves one-for-one
with one dq coordinate (`Robot.limit_index` records that correspondence). The
other joints (continuous, spherical, free-flyer) have no position limit, and
their tangent coordinates are unbounded. The compiled limit is
``native/limits/joints.cpp``.
"""

from __future__ import annotations

from .. import _native
from ..model.robot import Robot
from .base import NativeLimit


class PositionLimit(NativeLimit):
    """``lower <= q (+) dq <= upper``: the robot's joint position limits, from its URDF.

    At q, each bounded joint may move by at most ``upper - q`` and at least
    ``lower - q``. The solvers saturate every step at these bounds
    ([`redik.resolve.saturation`][redik.resolve.saturation]), so that ``q (+) dq`` stays within
    ``robot.lower`` and ``robot.upper`` whenever q does, and clip the last
    rounding error off each new configuration.

    A joint that starts outside its range is not thrown back into it in one
    step: it may stay or move back, at the pace the other limits allow, but
    never further out, and each such step reports the bound in
    [`redik.Step.relaxed`][redik.solvers.step.Step.relaxed] until the joint is back.
    """

    native: _native.limits.PositionLimit

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)
        self.native = _native.limits.PositionLimit(robot.native)
