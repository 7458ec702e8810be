"""The interface every limit implements: a box on the joint increment of one step."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot


class Limit(ABC):
    """A constraint on each step dq (nv,), resolved above every task.

    A limit narrows the box ``lower <= dq <= upper`` that the step must stay
    in; the solvers intersect the boxes of all their limits and saturate the
    step at the result (:func:`redik.resolve.saturation.saturate`): a joint
    that would leave the box is fixed at its bound and the other joints make
    up for it, level by level, so that the primary keeps its priority.
    """

    def __init__(self, robot: Robot) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        self.robot = robot

    @abstractmethod
    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray | None
    ) -> None:
        """Narrow the box ``lower <= dq <= upper`` (nv,) in place to what this limit allows at q.

        ``previous`` (nv,) is the increment of the step before, when the
        caller knows it (a rate limit on dq needs it), else ``None``.
        """

    def project(self, q: np.ndarray) -> None:  # noqa: B027 - most limits need no projection
        """Bring a new configuration q (nq,) back within the limit, in place, after rounding."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot.name!r})"
