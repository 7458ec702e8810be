"""The interface every limit implements: a box on the joint increment of one step, rows, and a guard."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot


class Inequalities(NamedTuple):
    """Linear inequalities ``matrix @ dq >= lower`` on a step dq (nv,)."""

    matrix: np.ndarray
    """(r, nv) one row per constraint, G."""
    lower: np.ndarray
    """(r,) the least value of each row over the step, h."""
    names: list[tuple[str, str]]
    """(r,) what each row keeps apart: the names of its two bodies."""


Landing = Callable[[float], np.ndarray]
"""The configuration (nq,) that a fraction in [0, 1] of the step leads to, projected into the limits."""


class Limit(ABC):
    """A constraint on each step dq (nv,), resolved above every task.

    A limit narrows the box ``lower <= dq <= upper`` that the step must stay
    in; the solvers intersect the boxes of all their limits and saturate the
    step at the result (:func:`redik.resolve.saturation.saturate`): a joint
    that would leave the box is fixed at its bound and the other joints make
    up for it, level by level, so that the primary keeps its priority.

    A limit that is not a box gives linear :meth:`inequalities` instead,
    which the solvers resolve above every task by an active set
    (:mod:`redik.resolve.active_set`), and may :meth:`admit` only part of
    the resolved step.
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

    def inequalities(self, kinematics: Kinematics) -> Inequalities | None:
        """The rows ``G dq >= h`` this limit puts on the step at q, or ``None`` for a box alone."""
        return None

    def admit(self, kinematics: Kinematics, dq: np.ndarray, landing: Landing) -> float:
        """The fraction in [0, 1] of the resolved step dq (nv,) at q that this limit lets the solver take.

        Called after :meth:`inequalities` at the same q; ``landing(f)`` is
        where the fraction f of the step leads. Default 1: the whole step.
        """
        return 1.0

    def project(self, q: np.ndarray) -> None:  # noqa: B027 - most limits need no projection
        """Bring a new configuration q (nq,) back within the limit, in place, after rounding."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot.name!r})"
