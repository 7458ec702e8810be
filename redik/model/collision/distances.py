r"""Signed distances between pairs of bodies, with their analytic gradients.

For two convex bodies with witness points :math:`p_1` and :math:`p_2` (the
closest points, or the deepest ones when they overlap) and the unit normal
:math:`n` from the first body to the second, the signed distance is
:math:`d = n^T (p_2 - p_1)`. Moving the bodies moves the witness points
along the surfaces, which changes d only to second order (they are optimal),
so to first order d changes with the velocities of the two points fixed to
the bodies where the witness points are:

.. math:: \frac{\partial d}{\partial q} = n^T \big(J_{p_2}(q) - J_{p_1}(q)\big),
          \qquad J_p = J_v - [p]_\times J_\omega,

with the linear Jacobians at the witness points, in world axes (this is
:math:`\hat n^T (J_{p_1} - J_{p_2})` with :math:`\hat n = -n` pointing from
the second body to the first). From the world-frame joint Jacobian
:math:`J = (J_v; J_\omega)` that the kinematics pass already holds, each
gradient is one row: :math:`n^T J_{p} = (n;\ p \times n)^T J` over the
joints that move the body. The formula holds wherever the witness points are
unique, which is everywhere for a strictly convex body (a sphere, a capsule)
and almost everywhere for polytopes (boxes, convex hulls): d has a kink
where two faces turn parallel.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ... import _checks, _native
from ...errors import InvalidInput, NumericalError
from ..kinematics import Kinematics
from ..robot import Robot
from .bounds import SLACK, bounding_shapes
from .obstacle import Obstacle, labels
from .pairs import LinkPairs, link_name, robot_geometry, self_pairs
from .views import DISTANCE, geometry_views

#: GJK and EPA stop when the distance is known to this, relative to it. With
#: coal's default (1e-6) the witness points, hence the gradients, can be off by
#: tens of percent; at 1e-10 distances still jitter by ~1e-10 m from one
#: configuration to the next; at 1e-12 by ~1e-13 m, at no measurable cost.
#: Tighter is not safe: at 1e-14, GJK fails on about one pair in ten thousand
#: (Panda, UR5, Kinova at random configurations), returning 0 or -DBL_MAX for
#: bodies decimetres apart; at 1e-12 none did in 77,600.
TOLERANCE = 1e-12


class Distances(NamedTuple):
    """The signed distances of pairs of bodies at one configuration, with their gradients.

    ``r`` is the number of pairs reported: all of them, or those closer than
    the ``within`` of :meth:`CollisionPairs.distances`.
    """

    pair: np.ndarray
    """(r,) the index of each pair in :attr:`CollisionPairs.names`."""
    distance: np.ndarray
    """(r,) the signed distance d in metres; minus the penetration depth when the bodies overlap."""
    point1: np.ndarray
    """(r, 3) the witness point on the first body, in the world frame."""
    point2: np.ndarray
    """(r, 3) the witness point on the second body."""
    normal: np.ndarray
    """(r, 3) the unit normal from the first body to the second: ``d = normal . (point2 - point1)``."""
    gradient: np.ndarray
    """(r, nv) the gradient dd/dq, in the tangent space."""


class CollisionPairs:
    """The pairs of bodies whose distances redik watches: the robot's own, and the robot's with obstacles.

    The first body of a pair is always a link of the robot; the second is
    another link (a self-collision pair, see :mod:`.pairs`) or an obstacle.
    Every link that moves is paired with every obstacle; the links fixed to
    the world are not, since no motion changes their distance to it.

    Args:
        robot: the robot.
        obstacles: an :class:`Obstacle` or a list of them. They are read at
            every evaluation, so moving one moves it here.
        self_collisions: ``True`` for the robot's self-collision pairs
            (every pair of links minus the adjacent ones minus those its
            SRDF disables), ``False`` for none, or a list of link pairs.
        srdf: an SRDF file whose disabled pairs to drop (default: the one
            example-robot-data ships for the robot, if any).
        convex: replace the robot's meshes by their convex hulls (see
            :func:`~.pairs.robot_geometry`).
        geometry: the robot's collision geometry (default: ``robot.collision_model``).

    Attributes:
        names: (first, second) for each pair: link names, or an obstacle's
            name (followed by its index in ``obstacles`` when two share it).
        model, data: the Pinocchio ``GeometryModel`` (the robot's objects,
            then one per obstacle) and its ``GeometryData``.
    """

    def __init__(
        self,
        robot: Robot,
        obstacles: Obstacle | Sequence[Obstacle] = (),
        *,
        self_collisions: bool | LinkPairs = True,
        srdf: str | os.PathLike[str] | None = None,
        convex: bool = True,
        geometry: pin.GeometryModel | None = None,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        self.robot = robot
        self.obstacles = _obstacle_list(obstacles)
        if not self.obstacles and self_collisions is False:
            raise InvalidInput("there is nothing to keep apart: give obstacles, or self_collisions")
        if geometry is None and robot.collision_model is None:
            raise InvalidInput(
                f"{robot.name!r} has no collision geometry (its meshes could not be loaded, or it "
                "was stripped of it): pass a GeometryModel as geometry="
            )
        model = robot_geometry(robot, geometry, convex=convex)
        links = [link_name(robot, item) for item in model.geometryObjects]
        pairs = self_pairs(robot, model, self_collisions, srdf)
        moving = [index for index, item in enumerate(model.geometryObjects) if item.parentJoint != 0]
        if self.obstacles and not moving:
            raise InvalidInput(
                f"{robot.name!r} has no collision geometry on a moving link to keep away from the obstacles"
            )
        self._obstacle_ids = []
        for label, obstacle in zip(labels(self.obstacles), self.obstacles, strict=True):
            index = model.addGeometryObject(
                pin.GeometryObject(label, 0, 0, obstacle._pose, obstacle.geometry)
            )
            self._obstacle_ids.append(index)
            links.append(label)
            pairs.extend((link, index) for link in moving)
        for first, second in pairs:
            model.addCollisionPair(pin.CollisionPair(first, second))
        self.model = model
        self.data = model.createData()
        for request in self.data.distanceRequests:
            request.gjk_tolerance = TOLERANCE
            request.epa_tolerance = TOLERANCE
        self.names = [(links[first], links[second]) for first, second in pairs]
        geometries = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        joints = np.array(
            [[model.geometryObjects[g].parentJoint for g in pair] for pair in pairs], dtype=np.int64
        ).reshape(-1, 2)
        supports = _supports(robot.model)
        self.motion_bounds = _motion_bounds(robot.model, model, pairs, supports)
        """(pairs, nv) Lipschitz bounds: over any step dq, no pair's distance changes by more than
        ``motion_bounds @ |dq|`` (see :func:`_motion_bounds`)."""
        placements, results = geometry_views(model, self.data)
        # The kernel reads self.data's memory where these views point; self keeps both alive.
        self._views = (placements, results)
        self.kernel = _native.PairKernel(
            placements, results, *bounding_shapes(model), geometries, joints, supports,
            self.motion_bounds, SLACK,
        )  # fmt: skip
        """The compiled side (``native/pairs.hpp``): the capsules' bounds (:mod:`.bounds`), which pairs
        the next coal pass measures (its ``map``, Pinocchio's active pairs), and what the pass found."""
        self._every = np.arange(len(pairs))
        # Obstacles are placed by Pinocchio with the robot, from their geometry objects' placements,
        # which follow the obstacles' poses (each pose set is a new SE3: a changed one is a new object).
        self._obstacle_objects = [model.geometryObjects[index] for index in self._obstacle_ids]
        self._synced: list[pin.SE3 | None] = [None] * len(self.obstacles)
        # Joint placements for the configurations that no Kinematics holds (a step's landing).
        self._joint_data = robot.model.createData()
        self._placed: Kinematics | np.ndarray | None = None
        self.lock = threading.RLock()
        """Held while a thread measures these pairs: threads that share them take turns. A
        measurement derives what it keeps from the Kinematics it is given (``placed`` and the
        limit's last measured configuration are compared by identity), so turns may interleave
        between the calls of a step, and the results are those of one thread alone."""

    def __len__(self) -> int:
        return len(self.names)

    def place(self, kinematics: Kinematics) -> None:
        """Place every body in ``data``: the robot at the q of ``kinematics``, obstacles at their poses."""
        if kinematics.robot is not self.robot:
            raise InvalidInput("kinematics belongs to another Robot object than these collision pairs")
        self._follow_obstacles()
        kinematics.place_geometry(self.model, self.data)
        self._placed = kinematics

    def place_at(self, q: np.ndarray) -> None:
        """Place every body at a configuration q (nq,) that no :class:`Kinematics` holds (a step's landing).

        Runs the forward kinematics on a Pinocchio ``Data`` of these pairs'
        own, so that the robot's data, which the tasks read, stays where it is.
        """
        self._follow_obstacles()
        pin.updateGeometryPlacements(self.robot.model, self._joint_data, self.model, self.data, q)
        self._placed = q

    @property
    def placed(self) -> Kinematics | np.ndarray | None:
        """Where the bodies were placed last: the Kinematics of :meth:`place` or the q of :meth:`place_at`."""
        return self._placed

    def _follow_obstacles(self) -> None:
        for position, (obstacle, item) in enumerate(zip(self.obstacles, self._obstacle_objects, strict=True)):
            if obstacle._pose is not self._synced[position]:
                item.placement = obstacle._pose
                self._synced[position] = obstacle._pose

    def signed_distances(self, kinematics: Kinematics) -> np.ndarray:
        """(pairs,) the signed distance of every pair at the configuration of ``kinematics``, in metres.

        One coal pass over every pair (GJK, then EPA where bodies overlap),
        on the joint placements that ``kinematics`` already holds; no gradient.
        """
        with self.lock:
            self.place(kinematics)
            return self.measure(self._every)

    def signed_distances_of(self, kinematics: Kinematics, pairs: np.ndarray) -> np.ndarray:
        """(len(pairs),) the signed distances of the pairs indexed by ``pairs`` only; coal skips the rest."""
        with self.lock:
            self.place(kinematics)
            return self.measure(pairs)

    def measure(self, pairs: np.ndarray) -> np.ndarray:
        """(len(pairs),) the signed distances of the pairs indexed by ``pairs``, where the bodies are now."""
        self.kernel.select(pairs)
        self.run()
        return self.read()[1]

    def run(self) -> None:
        """One coal pass (``pinocchio.computeDistances``) over the pairs that the kernel selected.

        The others are made inactive for it and keep their last results; the
        results are read in place (:mod:`.views`).
        """
        self.data.setActiveCollisionPairs(self.model, self.kernel.map)
        pin.computeDistances(self.model, self.data)

    def read(self, within: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
        """The pairs of the last :meth:`run` that coal found closer than ``within``, and their distances.

        Raises:
            NumericalError: coal failed on one of them (it marks a failed
                GJK/EPA with -DBL_MAX).
        """
        pairs, distances, failed = self.kernel.read(within)
        self.check(failed)
        return pairs, distances

    def check(self, failed: int) -> None:
        """Raise the :class:`~redik.NumericalError` of the pair ``failed`` on which coal failed (if >= 0)."""
        if failed < 0:
            return
        placed = self._placed.q if isinstance(self._placed, Kinematics) else self._placed
        where = "" if placed is None else f" at q={np.asarray(placed).tolist()}"
        raise NumericalError(
            f"coal's GJK/EPA failed on the pair {self.names[failed]}{where} "
            f"(it returned the distance {self._views[1][failed, DISTANCE]})"
        )

    def select_within(self, kinematics: Kinematics, within: float) -> None:
        """Place the bodies at ``kinematics``; select the pairs that may be closer than ``within`` (m).

        Each pair's distance is bounded from below by the bodies' bounding
        capsules and box faces, without coal (:mod:`.bounds`; the bounds are
        ``kernel.lower``). The pairs whose bound is below ``max(within, 0)``
        are selected (``kernel.selected``); every other pair is at least
        ``within`` apart. The next :meth:`run` measures the selected pairs.
        """
        self.place(kinematics)
        self.kernel.cull(max(within, 0.0))

    def distances(self, kinematics: Kinematics, within: float = np.inf) -> Distances:
        """The pairs closer than ``within`` (m) at the configuration of ``kinematics``, all by default.

        coal measures every pair or, for a finite ``within``, only those that
        :meth:`select_within` selects; then the witness points and gradients of those
        reported, from the Jacobians that ``kinematics`` already holds.
        """
        with self.lock:
            if within == np.inf:
                self.place(kinematics)
                self.kernel.select(self._every)
            else:
                self.select_within(kinematics, _checks.number(within, "within"))
            self.run()
            pair, distance = self.read(within)
            point1, point2, normal, gradient = self.kernel.witness(kinematics.joint_jacobians(), pair)
            return Distances(pair, distance, point1, point2, normal, gradient)

    def __getstate__(self) -> None:
        # coal's convex hulls and Pinocchio's GeometryData do not pickle.
        raise InvalidInput(
            "collision pairs cannot be pickled (coal geometry does not serialise): "
            "build them in the process that uses them, e.g. solve_batch(..., workers=1)"
        )

    def __repr__(self) -> str:
        return f"CollisionPairs({self.robot.name!r}, pairs={len(self)}, obstacles={len(self.obstacles)})"


def _obstacle_list(obstacles: Obstacle | Sequence[Obstacle]) -> list[Obstacle]:
    if isinstance(obstacles, Obstacle):
        return [obstacles]
    if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Sequence):
        raise InvalidInput(f"obstacles must be an Obstacle or a list of them, got {obstacles!r}")
    for position, obstacle in enumerate(obstacles):
        if not isinstance(obstacle, Obstacle):
            raise InvalidInput(
                f"obstacles[{position}] must be a redik.Obstacle, got {type(obstacle).__name__}"
            )
    return list(obstacles)


def _supports(model: pin.Model) -> np.ndarray:
    """(njoints, nv) which tangent coordinates move each joint's body; none for the world (joint 0)."""
    supports = np.zeros((model.njoints, model.nv), dtype=np.bool_)
    for joint in range(1, model.njoints):
        for ancestor in model.supports[joint][1:]:
            start = model.joints[ancestor].idx_v
            supports[joint, start : start + model.joints[ancestor].nv] = True
    return supports


def _motion_bounds(
    model: pin.Model, geometry: pin.GeometryModel, pairs: list[tuple[int, int]], supports: np.ndarray
) -> np.ndarray:
    r"""(pairs, nv) bounds ``L``: no pair's distance changes by more than ``L @ |dq|`` over a step dq.

    A joint coordinate v that moves both bodies of a pair (a common ancestor)
    moves them rigidly together and leaves their distance alone. One that
    moves only one body moves each of its points at most at
    :math:`R_{v} |\dot q_v|`, where :math:`R_{v}` bounds the distance from
    the joint's origin to any point of the body in any configuration: the
    lengths of the joint offsets down to the body, plus the offset and the
    bounding radius of its shape (its local bounding box about the shape's
    frame). That holds for a revolute joint; for any other (prismatic,
    spherical, free-flyer) :math:`1 + R_v` bounds both its translations and
    its rotations. The distance between two sets changes no faster than the
    relative speed of their points, hence the bound, along any path of the
    step (pin.integrate moves each joint coordinate monotonically from q to
    q + dq, and clipping into the limits only shortens that).
    """
    offsets = [float(np.linalg.norm(placement.translation)) for placement in model.jointPlacements]
    radii = np.zeros((geometry.ngeoms, model.nv))
    for index, item in enumerate(geometry.geometryObjects):
        if item.parentJoint == 0:
            continue
        shape = item.geometry
        shape.computeLocalAABB()
        reach = float(np.linalg.norm(item.placement.translation)) + float(
            np.linalg.norm(shape.aabb_center) + shape.aabb_radius
        )
        joint = item.parentJoint
        while joint != 0:
            start, width = model.joints[joint].idx_v, model.joints[joint].nv
            revolute = model.joints[joint].shortname().startswith("JointModelR")
            radii[index, start : start + width] = reach if revolute else 1.0 + reach
            reach += offsets[joint]
            joint = model.parents[joint]
    bounds = np.zeros((len(pairs), model.nv))
    for row, (first, second) in enumerate(pairs):
        moves_first = supports[geometry.geometryObjects[first].parentJoint]
        moves_second = supports[geometry.geometryObjects[second].parentJoint]
        only_first, only_second = moves_first & ~moves_second, moves_second & ~moves_first
        bounds[row] = radii[first] * only_first + radii[second] * only_second
    return bounds
