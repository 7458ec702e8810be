r"""Clearance: a scalar cost that grows as bodies come within an influence distance of each other."""

from __future__ import annotations

import os
from collections.abc import Sequence

import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..model.collision import CollisionPairs, Obstacle
from ..model.collision.pairs import LinkPairs
from ..model.robot import Robot
from .base import NativeTask


class ClearanceTask(NativeTask):
    r"""``s(q) = sum_k ((d_i - d_k) / d_i)^2`` over the pairs closer than the influence distance d_i.

    The sum runs over the robot's pairs with the obstacles (and its
    self-collision pairs with ``self_collisions``) whose signed distance
    $d_k$ is below $d_i$; s is 0 when every pair is at least
    $d_i$ apart, 1 for one pair in contact, and keeps growing if the
    bodies overlap. It is dimensionless, and C\ :sup:`1`: its gradient

    $$
    \frac{\partial s}{\partial q}
    = -\frac{2}{d_i} \sum_k \frac{d_i - d_k}{d_i}\, \frac{\partial d_k}{\partial q}
    $$

    from the analytic distance gradients ([`redik.model.collision.distances`][])
    is continuous, and vanishes as a pair leaves the influence distance.

    As a secondary task (the paper's obstacle avoidance) its cost
    ``c = 1/2 w s^2`` falls as the pairs move apart, and a step asks for
    ``ds = -ks s``. Where no pair is within $d_i$ the task's residual
    and Jacobian are zero, and it asks for nothing. With every method this
    scalar level moves along the projected gradient of s in the null space
    of the levels above it.

    Args:
        robot: the robot.
        obstacles: an [`Obstacle`][redik.Obstacle] or a list of them; moving one
            (setting its ``pose``) moves it for this task.
        influence: the influence distance d_i in metres.
        self_collisions: also keep the robot's links apart: ``True`` for its
            self-collision pairs (see [`redik.model.collision.pairs`][redik.model.collision.pairs]),
            or a list of link pairs.
        srdf: an SRDF whose disabled pairs to drop (default: the one
            example-robot-data ships for the robot, if any).
        convex: replace the robot's meshes by their convex hulls (see
            [`CollisionPairs`][redik.model.collision.CollisionPairs]).
        geometry: the robot's collision geometry (default: ``robot.collision_model``).
        weight: the positive weight w.
    """

    native: _native.tasks.ClearanceTask

    def __init__(
        self,
        robot: Robot,
        obstacles: Obstacle | Sequence[Obstacle] = (),
        influence: float = 0.10,
        *,
        self_collisions: bool | LinkPairs = False,
        srdf: str | os.PathLike[str] | None = None,
        convex: bool = True,
        geometry: pin.GeometryModel | None = None,
        weight: ArrayLike | None = None,
    ) -> None:
        self.influence = _checks.number(influence, "influence", positive=True)
        """The influence distance d_i, in metres."""
        self.pairs = CollisionPairs(
            robot, obstacles, self_collisions=self_collisions, srdf=srdf, convex=convex, geometry=geometry
        )
        """The pairs of bodies whose distances enter s."""
        super().__init__(robot, 1, weight)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.ClearanceTask:
        return _native.tasks.ClearanceTask(self.pairs.world, self.influence, repr(self))

    def __repr__(self) -> str:
        return f"ClearanceTask(pairs={len(self.pairs)}, influence={self.influence})"
