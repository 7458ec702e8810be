"""Limits: constraints on every step, resolved above the tasks.

Each limit is an object with one interface ([`Limit`][redik.limits.base.Limit]), passed as
``limits=[...]`` to [`Stack`][redik.Stack], [`step`][redik.solvers.calls.step],
[`solve`][redik.solvers.solve.solve], [`solve_batch`][redik.solve_batch] and [`ik`][redik.solvers.ik.ik]
(``limits=True`` is short for ``[PositionLimit(robot)]``).
"""

from .base import Limit
from .collision import Collisions
from .position import PositionLimit
from .velocity import VelocityLimit

__all__ = ["Collisions", "Limit", "PositionLimit", "VelocityLimit"]
