"""The interface every limit implements: one protocol of four steps, each with a default.

At every step the solvers ask each limit, in order, to narrow the box of joint
increments ([`Limit.bound`][]), for rows ``G dq >= h`` ([`Limit.inequalities`][]),
then, once the step is resolved, for the fraction of it that may be taken
([`Limit.admit`][redik.limits.base.Limit.admit]); each new configuration is brought back within it
([`Limit.project`][redik.limits.base.Limit.project]). A limit overrides what it needs; the defaults do
nothing. The built-in limits are compiled (``native/limits/``); a limit written
in Python is called back from the compiled loop, and what it returns is checked.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .. import _checks, _native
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


class Limit:
    """A constraint on each step dq (nv,), resolved above every task.

    [`bound`][redik.limits.base.Limit.bound] narrows the box ``lower <= dq <= upper`` that the step must
    stay in; the solvers intersect the boxes of all their limits and saturate
    the step at the result ([`redik.resolve.saturation`][redik.resolve.saturation]): a joint that
    would leave the box is fixed at its bound and the other joints make up for
    it, level by level, so that the primary keeps its priority. A limit that
    is not a box gives linear [`inequalities`][] instead, which the solvers
    resolve above every task by an active set ([`redik.resolve.active_set`][redik.resolve.active_set]),
    and may [`admit`][redik.limits.base.Limit.admit] only part of the resolved step.

    A subclass written in Python is called back at each step, with the GIL;
    its answers are checked (a box left empty or NaN, rows of the wrong shape
    or not finite, a fraction outside [0, 1] raise [`InvalidInput`][redik.InvalidInput]
    naming the limit).
    """

    def __init__(self, robot: Robot) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        self.robot = robot

    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray
    ) -> None:
        """Narrow the box ``lower <= dq <= upper`` (nv,) in place to what this limit allows at q.

        ``previous`` (nv,) is the increment of the step before, zeros when
        there is none (a run starts at rest). Default: the box as it is.
        """

    def inequalities(self, kinematics: Kinematics) -> Inequalities | None:
        """The rows ``G dq >= h`` this limit puts on the step at q, or ``None`` (the default) for none."""
        return None

    def admit(self, kinematics: Kinematics, dq: np.ndarray, landing: Landing) -> float:
        """The fraction in [0, 1] of the resolved step dq (nv,) at q that this limit lets the solver take.

        Called after [`inequalities`][redik.limits.base.Limit.inequalities] at the same q; ``landing(f)`` is
        where the fraction f of the step leads. Default 1: the whole step.
        """
        return 1.0

    def project(self, q: np.ndarray) -> None:
        """Bring a new q (nq,) back within the limit, in place, after rounding. Default: nothing to do."""

    def compiled(self) -> _native.limits.Limit:
        """The limit as the compiled loop asks it: a callback to the four methods above."""
        return _native.limits.PythonLimit(self.robot.native, repr(self), self, _Bridge)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot.name!r})"


class NativeLimit(Limit):
    """A built-in limit: every step of the protocol is its compiled twin's, [`native`][]."""

    native: _native.limits.Limit
    """The compiled limit, set by each built-in limit's constructor."""

    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray | None
    ) -> None:
        """Narrow the box as the compiled limit does (``previous`` None: at rest)."""
        rest = (
            np.zeros(self.robot.nv)
            if previous is None
            else _checks.vector(previous, self.robot.nv, "previous")
        )
        self.native.bound(kinematics.native, lower, upper, rest)

    def inequalities(self, kinematics: Kinematics) -> Inequalities | None:
        """The compiled limit's rows at q, or ``None`` for none."""
        matrix, lower, names = self.native.rows(kinematics.native)
        return Inequalities(matrix, lower, names) if len(lower) else None

    def admit(self, kinematics: Kinematics, dq: np.ndarray, landing: Landing) -> float:
        """The fraction of dq that the compiled limit admits."""
        return float(self.native.admit(kinematics.native, _checks.vector(dq, self.robot.nv, "dq"), landing))

    def compiled(self) -> _native.limits.Limit:
        """The compiled limit itself."""
        return self.native


_SEQUENCES = (list, tuple, np.ndarray)


def _is_pair(names: object) -> bool:
    """Whether ``names`` names the two bodies of a row: two strings."""
    return isinstance(names, _SEQUENCES) and len(names) == 2 and all(isinstance(n, str) for n in names)


class _Bridge:
    """How the compiled loop asks a limit written in Python: on the kinematics pass it holds."""

    @staticmethod
    def bound(
        limit: Limit,
        native: _native.model.Kinematics,
        lower: np.ndarray,
        upper: np.ndarray,
        previous: np.ndarray,
    ) -> None:
        limit.bound(Kinematics.borrow(limit.robot, native), lower, upper, previous)

    @staticmethod
    def rows(limit: Limit, native: _native.model.Kinematics) -> tuple[np.ndarray, np.ndarray, list] | None:
        rows = limit.inequalities(Kinematics.borrow(limit.robot, native))
        if rows is None:
            return None
        if not isinstance(rows, tuple) or len(rows) != 3:
            raise InvalidInput(
                f"{limit!r}.inequalities must return None or Inequalities(matrix, lower, names), got {rows!r}"
            )
        matrix = _checks.real_array(rows[0], f"{limit!r}.inequalities matrix", "a (r, nv) array")
        lower = _checks.real_array(rows[1], f"{limit!r}.inequalities lower", "an (r,) array")
        if matrix.ndim > 2:
            raise InvalidInput(f"{limit!r}.inequalities matrix must be a (r, nv) array, not {matrix.shape}")
        names = rows[2]
        if not (isinstance(names, _SEQUENCES) and all(_is_pair(n) for n in names)):
            raise InvalidInput(
                f"{limit!r}.inequalities names must be a list of (body, body) pairs of strings, one per row; "
                f"got {names!r}"
            )
        return np.atleast_2d(matrix).astype(float), lower.reshape(-1).astype(float), [tuple(n) for n in names]

    @staticmethod
    def admit(limit: Limit, native: _native.model.Kinematics, dq: np.ndarray, landing: Landing) -> object:
        return limit.admit(Kinematics.borrow(limit.robot, native), dq, landing)

    @staticmethod
    def project(limit: Limit, q: np.ndarray) -> None:
        limit.project(q)
