"""Joint centring: the distance of every bounded joint from the middle of its range."""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike

from .. import _native
from ..errors import InvalidInput
from ..model.robot import Robot
from .base import NativeTask


class JointCentringTask(NativeTask):
    r"""``s_i(q) = (q_i - a_i) / (q_i^max - q_i^min)``: each bounded joint's offset from mid-range.

    One coordinate per joint with two finite limits (continuous joints have
    none and are left out, and so is a joint whose limits are equal, which
    has no range to divide by), ``a_i`` the middle of its range, so that
    ``s_i`` is 0 there and ``+-1/2`` at the limits. As a secondary task its cost is

    $$
    c = \tfrac12 s^T W s = \tfrac12 \sum_i w_i
    \Big(\frac{q_i - a_i}{q_i^{max} - q_i^{min}}\Big)^2,
    $$

    which for W = I is ``n/2`` times the classic criterion of Liégeois (1977),
    ``H(q) = (1/n) sum_i ((q_i - a_i)/(q_i^max - q_i^min))^2``: minimising it
    keeps every joint away from both of its limits, weighted by its range. It
    is a criterion, not a limit: [`PositionLimit`][redik.PositionLimit] is what keeps
    the joints within their ranges. The Jacobian is constant:
    ``1 / (q_i^max - q_i^min)`` at the joint's tangent coordinate.
    """

    native: _native.tasks.JointCentringTask

    def __init__(self, robot: Robot, weight: ArrayLike | None = None) -> None:
        index = robot.limit_index
        lower, upper = robot.lower[index], robot.upper[index]
        tangent = np.flatnonzero((index >= 0) & np.isfinite(lower) & np.isfinite(upper) & (upper > lower))
        if tangent.size == 0:
            raise InvalidInput(
                f"{robot.name!r} has no joint with two finite, distinct position limits to stay away from"
            )
        super().__init__(robot, int(tangent.size), weight)
        self._coordinates, self._tangent = index[tangent], tangent
        lower, upper = robot.lower[self._coordinates], robot.upper[self._coordinates]
        self.middle = 0.5 * (lower + upper)
        """(dim,) the middle a_i of each bounded joint's range."""
        self._inverse_range = 1.0 / (upper - lower)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.JointCentringTask:
        return _native.tasks.JointCentringTask(
            self.robot.native,
            self._coordinates.tolist(),
            self._tangent.tolist(),
            self.middle,
            self._inverse_range,
            repr(self),
        )


class JointLimitTask(JointCentringTask):
    """The former name of [`JointCentringTask`][], kept for the programs that use it.

    !!! warning "Deprecated since 0.2"
        It named a criterion after the limits it keeps away from; use
        [`JointCentringTask`][redik.tasks.joint_centring.JointCentringTask].
    """

    def __init__(self, robot: Robot, weight: ArrayLike | None = None) -> None:
        warnings.warn(
            "JointLimitTask is now JointCentringTask (it centres the joints; PositionLimit limits them)",
            DeprecationWarning,
            stacklevel=2,
        )
        super().__init__(robot, weight)
