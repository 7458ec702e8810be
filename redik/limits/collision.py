r"""Collision avoidance as a hard constraint: the velocity damper of Faverjon and Tournassoud (1987).

Inside the influence distance $d_i$, each pair's distance may fall no
faster than in proportion to what is left of it above the safety margin
$d_s$:

$$
\dot d \ \ge\ -\xi\, \frac{d - d_s}{d_i - d_s} \qquad (d < d_i),
$$

so a pair slows down as it approaches the margin and stops at it. Over one
step dq, with the analytic gradient of d
([`redik.model.collision.distances`][redik.model.collision.distances]), this is one linear inequality row

$$
\frac{\partial d}{\partial q}\, dq \ \ge\ -\xi\, \frac{d - d_s}{d_i - d_s},
$$

per pair closer than $d_i$. To first order the step then ends at
$d' - d_s \ge (d - d_s)(1 - \xi / (d_i - d_s)) \ge 0$ when
$\xi \le d_i - d_s$: no pair crosses the margin. A pair already within
the margin gets a positive bound, which pushes it out. The solvers resolve
the rows above every task ([`redik.resolve.active_set`][redik.resolve.active_set]).

**The guarantee.** The rows are first order, and only for the pairs within
$d_i$; a step can still take a pair below the margin, by the
curvature of d, or by carrying a pair from beyond $d_i$ past the
margin in one long step. So [`Collisions.admit`][redik.limits.base.NativeLimit.admit] shortens the resolved
step (every level by the same factor, so the step keeps its direction and
its priorities) in two ways:

1. *Far pairs, by a bound.* No pair's distance changes by more than
   ``L @ |dq|`` over a step (the joints' lever arms,
   [`CollisionPairs.motion_bounds`][redik.model.collision.distances.CollisionPairs.motion_bounds]).
   The step is shortened until no pair without a row can cover its
   distance to the margin: a pair beyond $d_i$ can approach by at most
   its gap. This costs a matrix product, no coal call.
2. *The other pairs, by coal.* coal then measures, at the configuration
   the step leads to, every pair that the bound does not certify (those
   that could cover their gap: the pairs within $d_i$, mostly); while
   one there is closer than the margin (than its distance at q, for a pair
   that was already inside), the step is halved, at most ``HALVINGS``
   times, then not taken at all.

So from a configuration with every pair at least $d_s$ apart, every
configuration that a solver reaches is too, as coal measures it.

**What coal measures.** At q, coal measures only the pairs whose bounds
could be within $d_i$ (bounding capsules and box faces,
[`redik.model.collision.bounds`][redik.model.collision.bounds]); every other pair is beyond
$d_i$, so it has no row, and its lower bound $\ell \le d$
stands in for d. Where that could change a
decision of the guarantee (a pair whose $\ell - d_s$ the motion bound
``L @ |dq|`` reaches), coal measures the pair at q too. Elsewhere the bound
decides as d would: the pair is certified, since ``L @ |dq| < ℓ - d_s <= d - d_s``.
So the rows, the errors and every step are those of a full coal pass.

**coal's tolerance.** GJK stops when the distance is known to
`TOLERANCE` (1e-12) relative to it, and
the guarantee holds for the distances coal returns. They are the true ones to
that tolerance for strictly convex shapes and polytopes alike, with one
exception measured: near-parallel capsules, where coal's distance can be
larger than the true one by up to 7.2e-7 m. The margin is therefore certain
to a micron; choose it a micron larger than the clearance that must hold.
The depth of two overlapping bodies (a start allowed in collision) is EPA's,
to `EPA_TOLERANCE` (1e-8): at 1e-12 EPA failed on overlapping ellipsoids, a
spurious [`NumericalError`][redik.NumericalError].

The limit is compiled (``native/limits/collisions.cpp``), on the compiled
pairs of [`CollisionPairs`][redik.model.collision.CollisionPairs]; each run measures in
a state of its own, so a limit may be shared by threads.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .. import _checks, _native
from ..errors import InvalidInput
from ..model.collision import CollisionPairs, Obstacle
from ..model.collision.pairs import LinkPairs
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import Inequalities, NativeLimit

#: How many times [`Collisions.admit`][] halves a step that coal finds too close, before taking none.
HALVINGS: int = _native.limits.Collisions.HALVINGS


class Collisions(NativeLimit):
    r"""Keep every pair of bodies at least ``margin`` apart: the velocity damper, as rows on each step.

    The pairs are the robot's with the obstacles and, with
    ``self_collisions``, its own self-collision pairs
    ([`CollisionPairs`][redik.model.collision.CollisionPairs]). At each step the limit
    gives the linear rows ``G dq >= h`` of the velocity damper (module
    documentation) for the pairs within the influence distance, which the
    solvers resolve above every task ([`redik.resolve.active_set`][redik.resolve.active_set]), then
    shortens the step where the guarantee needs it. A step from a
    configuration with a pair closer than the margin raises
    [`CollisionError`][redik.CollisionError], unless ``allow_start_in_collision``.

    Args:
        robot: the robot.
        obstacles: an [`Obstacle`][redik.Obstacle] or a list of them; moving one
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
        allow_start_in_collision: accept a start with a pair closer than the
            margin (the damper then pushes it out).
        srdf: an SRDF whose disabled pairs to drop (default: the one
            example-robot-data ships for the robot, if any).
        convex: replace the robot's meshes by their convex hulls (see
            [`CollisionPairs`][redik.model.collision.CollisionPairs]).
        geometry: the robot's collision geometry (default: ``robot.collision_model``).

    The settings are read-only: make a new limit to change them.
    """

    native: _native.limits.Collisions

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
        self._margin = _checks.number(margin, "margin", minimum=0.0)
        self._influence = _checks.number(influence, "influence", positive=True)
        if not self.influence > self.margin:
            raise InvalidInput(
                f"influence must be greater than margin: pairs are constrained from the influence "
                f"distance down to the margin; got influence={self.influence}, margin={self.margin}"
            )
        span = self.influence - self.margin
        self._xi = 0.5 * span if xi is None else _checks.number(xi, "xi", positive=True)
        if self.xi > span * (1.0 + 1e-12):
            raise InvalidInput(
                f"xi must be at most influence - margin = {span:g} m, or a linearised step may cross "
                f"the margin; got xi={self.xi}"
            )
        if not isinstance(allow_start_in_collision, bool):
            raise InvalidInput(
                f"allow_start_in_collision must be True or False, got {allow_start_in_collision!r}"
            )
        self._allow_start_in_collision = allow_start_in_collision
        self._pairs = CollisionPairs(
            robot, obstacles, self_collisions=self_collisions, srdf=srdf, convex=convex, geometry=geometry
        )
        self.native = _native.limits.Collisions(
            self.pairs.world, self.margin, self.influence, self.xi, allow_start_in_collision
        )

    # The settings are read-only: the compiled limit holds them, and a change here would not reach it.
    @property
    def margin(self) -> float:
        """The safety margin d_s, in metres."""
        return self._margin

    @property
    def influence(self) -> float:
        """The influence distance d_i, in metres."""
        return self._influence

    @property
    def xi(self) -> float:
        """The largest approach of a pair at the influence distance, in metres per step."""
        return self._xi

    @property
    def allow_start_in_collision(self) -> bool:
        """Whether a start with a pair closer than the margin is accepted."""
        return self._allow_start_in_collision

    @property
    def pairs(self) -> CollisionPairs:
        """The pairs of bodies kept apart."""
        return self._pairs

    def inequalities(self, kinematics: Kinematics) -> Inequalities:
        r"""The velocity damper's rows ``G (r, nv) dq >= h (r,)``, one per pair closer than d_i.

        $G_k = \partial d_k / \partial q$ and
        $h_k = -\xi (d_k - d_s) / (d_i - d_s)$ (module documentation),
        in the order of ``pairs.names``. Raises [`CollisionError`][redik.CollisionError]
        if a pair is closer than the margin, unless ``allow_start_in_collision``.
        """
        matrix, lower, names = self.native.rows(kinematics.native)
        return Inequalities(matrix, lower, names)

    def check_start(self, kinematics: Kinematics) -> None:
        """Raise [`CollisionError`][redik.CollisionError] if a pair is closer than the margin at the start q.

        Unless ``allow_start_in_collision``: the margin is the clearance this
        limit guarantees from a start that has it. The solvers check every
        configuration they step from, so a start that does not have it is
        refused, and so is one that a moving obstacle came too close to.
        """
        self.check_distances(self.pairs.signed_distances(kinematics))

    def check_distances(self, distance: np.ndarray) -> None:
        """[`check_start`][] on the distances (pairs,) that the collision pairs gave.

        The distances are those of
        [`CollisionPairs.signed_distances`][redik.model.collision.distances.CollisionPairs.signed_distances].
        """
        if self.allow_start_in_collision:
            return
        self.pairs.world.check(self.margin, np.asarray(distance, dtype=float))

    def __repr__(self) -> str:
        return (
            f"Collisions({self.robot.name!r}, pairs={len(self.pairs)}, margin={self.margin}, "
            f"influence={self.influence}, xi={self.xi})"
        )
