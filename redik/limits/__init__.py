"""Limits: constraints on every step, resolved above the tasks.

Each limit is an object with one interface (:class:`Limit`), passed as
``limits=[...]`` to :class:`~redik.Stack`, :func:`~redik.step`,
:func:`~redik.solve`, :func:`~redik.solve_batch` and :func:`~redik.ik`
(``limits=True`` is short for ``[PositionLimit(robot)]``).
"""

from .base import Limit
from .collision import Collisions
from .position import PositionLimit
from .velocity import VelocityLimit

__all__ = ["Collisions", "Limit", "PositionLimit", "VelocityLimit"]
