r"""Collision avoidance as a hard constraint: the velocity damper of Faverjon and Tournassoud (1987).

Inside the influence distance :math:`d_i`, each pair's distance may fall no
faster than in proportion to what is left of it above the safety margin
:math:`d_s`:

.. math:: \dot d \ \ge\ -\xi\, \frac{d - d_s}{d_i - d_s} \qquad (d < d_i),

so a pair slows down as it approaches the margin and stops at it. Over one
step dq, with the analytic gradient of d
(:mod:`redik.model.collision.distances`), this is one linear inequality row

.. math:: \frac{\partial d}{\partial q}\, dq \ \ge\ -\xi\, \frac{d - d_s}{d_i - d_s},

per pair closer than :math:`d_i`. To first order the step then ends at
:math:`d' - d_s \ge (d - d_s)(1 - \xi / (d_i - d_s)) \ge 0` when
:math:`\xi \le d_i - d_s`: no pair crosses the margin. A pair already within
the margin gets a positive bound, which pushes it out.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .. import _checks
from ..errors import CollisionError, InvalidInput
from ..model.collision import CollisionPairs, Distances, Obstacle
from ..model.collision.pairs import LinkPairs
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Limit


class Inequalities(NamedTuple):
    """Linear inequalities ``matrix @ dq >= lower`` on a step dq (nv,)."""

    matrix: np.ndarray
    """(r, nv) one row per constrained pair: the gradient of its distance, G."""
    lower: np.ndarray
    """(r,) the least change of each distance over the step, h."""


def velocity_damper(distances: Distances, margin: float, influence: float, xi: float) -> Inequalities:
    """The rows ``G dq >= h`` of the velocity damper (module documentation) for the pairs closer than d_i.

    Args:
        distances: the pairs' distances and gradients.
        margin: the safety margin d_s, in metres.
        influence: the influence distance d_i > d_s.
        xi: the largest approach of a pair at the influence distance in one step, in metres.
    """
    near = distances.distance < influence
    lower = (-xi / (influence - margin)) * (distances.distance[near] - margin)
    return Inequalities(distances.gradient[near], lower)


class Collisions(Limit):
    r"""Keep every pair of bodies at least ``margin`` apart: the velocity damper, as rows on each step.

    The pairs are the robot's with the obstacles and, with
    ``self_collisions``, its own self-collision pairs
    (:class:`~redik.model.collision.CollisionPairs`). :meth:`inequalities`
    gives the linear rows ``G dq >= h`` of the velocity damper (module
    documentation) for the pairs within the influence distance. They are not
    a box on dq, so :meth:`bound` leaves the box as it is: the rows are for
    the solver to resolve above every task, which it does not do yet (the
    next step of collision support); until then this limit constrains nothing
    in :class:`~redik.Stack`, :func:`~redik.step` or :func:`~redik.solve`.

    Args:
        robot: the robot.
        obstacles: an :class:`~redik.Obstacle` or a list of them; moving one
            (setting its ``pose``) moves it for this limit.
        margin: the safety margin d_s in metres (>= 0): the clearance kept.
        influence: the influence distance d_i > d_s, in metres, inside which
            a pair is constrained.
        xi: the largest approach, in metres per step, of a pair at the
            influence distance; the allowed approach falls linearly to 0 at
            the margin. In ``(0, d_i - d_s]``, so that a linearised step
            never crosses the margin; default ``(d_i - d_s) / 2``, which at
            most halves the gap to the margin per step.
        self_collisions: ``True`` (default) for the robot's self-collision
            pairs, ``False`` for none, or a list of link pairs.
        allow_start_in_collision: let :meth:`check_start` accept a start
            with a pair closer than the margin (the damper then pushes it out).
        srdf: an SRDF whose disabled pairs to drop (default: the one
            example-robot-data ships for the robot, if any).
        convex: replace the robot's meshes by their convex hulls (see
            :class:`~redik.model.collision.CollisionPairs`).
        geometry: the robot's collision geometry (default: ``robot.collision_model``).
    """

    def __init__(
        self,
        robot: Robot,
        obstacles: Obstacle | Sequence[Obstacle] = (),
        margin: float = 0.02,
        influence: float = 0.10,
        xi: float | None = None,
        *,
        self_collisions: bool | LinkPairs = True,
        allow_start_in_collision: bool = False,
        srdf: str | os.PathLike[str] | None = None,
        convex: bool = True,
        geometry: pin.GeometryModel | None = None,
    ) -> None:
        super().__init__(robot)
        self.margin = _checks.number(margin, "margin", minimum=0.0)
        self.influence = _checks.number(influence, "influence", positive=True)
        if not self.influence > self.margin:
            raise InvalidInput(
                f"influence must be greater than margin: pairs are constrained from the influence "
                f"distance down to the margin; got influence={self.influence}, margin={self.margin}"
            )
        span = self.influence - self.margin
        self.xi = 0.5 * span if xi is None else _checks.number(xi, "xi", positive=True)
        if self.xi > span * (1.0 + 1e-12):
            raise InvalidInput(
                f"xi must be at most influence - margin = {span:g} m, or a linearised step may cross "
                f"the margin; got xi={self.xi}"
            )
        if not isinstance(allow_start_in_collision, bool):
            raise InvalidInput(
                f"allow_start_in_collision must be True or False, got {allow_start_in_collision!r}"
            )
        self.allow_start_in_collision = allow_start_in_collision
        self.pairs = CollisionPairs(
            robot, obstacles, self_collisions=self_collisions, srdf=srdf, convex=convex, geometry=geometry
        )
        """The pairs of bodies kept apart."""

    def bound(
        self, kinematics: Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray | None
    ) -> None:
        """Leave the box as it is: this limit's constraints are the rows of :meth:`inequalities`."""

    def inequalities(self, kinematics: Kinematics) -> Inequalities:
        """The velocity damper's rows ``G (r, nv) dq >= h (r,)``, one per pair closer than d_i.

        The rows follow the order of ``pairs.names``.
        """
        near = self.pairs.distances(kinematics, self.influence)
        return velocity_damper(near, self.margin, self.influence, self.xi)

    def check_start(self, kinematics: Kinematics) -> None:
        """Raise :class:`~redik.CollisionError` if a pair is closer than the margin at the start q.

        Unless ``allow_start_in_collision``: the margin is the clearance this
        limit guarantees from a start that has it.
        """
        if self.allow_start_in_collision:
            return
        near = self.pairs.distances(kinematics, self.margin)
        if near.pair.size == 0:
            return
        closest = int(np.argmin(near.distance))
        pair = self.pairs.names[near.pair[closest]]
        distance = float(near.distance[closest])
        millimetres = abs(distance) * 1e3
        state = f"overlap by {millimetres:.1f} mm" if distance < 0.0 else f"are {millimetres:.1f} mm apart"
        raise CollisionError(
            f"the start is in collision: {pair[0]!r} and {pair[1]!r} {state}, closer than the margin "
            f"of {self.margin * 1e3:.1f} mm ({near.pair.size} pair(s) are). Start elsewhere, lower "
            "margin=, or pass allow_start_in_collision=True to be pushed out",
            pair,
            distance,
        )

    def __repr__(self) -> str:
        return (
            f"Collisions({self.robot.name!r}, pairs={len(self.pairs)}, margin={self.margin}, "
            f"influence={self.influence}, xi={self.xi})"
        )
