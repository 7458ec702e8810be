r"""Signed distances between pairs of bodies, with their analytic gradients.

For two convex bodies with witness points $p_1$ and $p_2$ (the
closest points, or the deepest ones when they overlap) and the unit normal
$n$ from the first body to the second, the signed distance is
$d = n^T (p_2 - p_1)$. Moving the bodies moves the witness points
along the surfaces, which changes d only to second order (they are optimal),
so to first order d changes with the velocities of the two points fixed to
the bodies where the witness points are:

$$
\frac{\partial d}{\partial q} = n^T \big(J_{p_2}(q) - J_{p_1}(q)\big),
\qquad J_p = J_v - [p]_\times J_\omega,
$$

with the linear Jacobians at the witness points, in world axes (this is
$\hat n^T (J_{p_1} - J_{p_2})$ with $\hat n = -n$ pointing from
the second body to the first). From the world-frame joint Jacobian
$J = (J_v; J_\omega)$ that the kinematics pass already holds, each
gradient is one row: $n^T J_{p} = (n;\ p \times n)^T J$ over the
joints that move the body. The formula holds wherever the witness points are
unique, which is everywhere for a strictly convex body (a sphere, a capsule)
and almost everywhere for polytopes (boxes, convex hulls): d has a kink
where two faces turn parallel.

coal measures the pairs through its C++ API, in the compiled core
(``native/collision/``): each body's coal shape is built there from what
[`shape_of`][] describes of the Python one, so that no memory of coal's is
read from Python.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Sequence
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from ... import _checks, _native
from ...errors import InvalidInput
from ..kinematics import Kinematics
from ..robot import Robot
from .bounds import bounding_shapes
from .obstacle import Obstacle, labels
from .pairs import LinkPairs, link_name, robot_geometry, self_pairs

#: GJK stops when the distance is known to this, relative to it. With
#: coal's default (1e-6) the witness points, hence the gradients, can be off by
#: tens of percent; at 1e-10 distances still jitter by ~1e-10 m from one
#: configuration to the next; at 1e-12 by ~1e-13 m, at no measurable cost.
#: Tighter is not safe: at 1e-14, GJK fails on about one pair in ten thousand
#: (Panda, UR5, Kinova at random configurations), returning 0 or -DBL_MAX for
#: bodies decimetres apart; at 1e-12 none did in 77,600.
TOLERANCE: float = _native.collision.TOLERANCE

#: EPA, which measures how deep two overlapping bodies go into each other,
#: stops at this. At `TOLERANCE` it failed on curved shapes: of 400
#: random pairs of overlapping ellipsoids, 53 came back as -DBL_MAX (a
#: [`NumericalError`][redik.NumericalError]) and 51 more with a depth off by more than
#: 0.1 mm (up to 0.27 m); at 1e-8 none failed, and the depths agree with a
#: tenfold iteration budget to 2e-5 m. Distances between bodies apart are GJK's
#: and do not depend on it.
EPA_TOLERANCE: float = _native.collision.EPA_TOLERANCE


class Distances(NamedTuple):
    """The signed distances of pairs of bodies at one configuration, with their gradients.

    ``r`` is the number of pairs reported: all of them, or those closer than
    the ``within`` of [`CollisionPairs.distances`][redik.model.collision.distances.CollisionPairs.distances].
    """

    pair: np.ndarray
    """(r,) the index of each pair in `CollisionPairs.names`."""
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
    another link (a self-collision pair, see [`pairs`][redik.model.collision.pairs]) or an obstacle.
    Every link that moves is paired with every obstacle; the links fixed to
    the world are not, since no motion changes their distance to it.

    Args:
        robot: the robot.
        obstacles: an [`Obstacle`][] or a list of them. They are read at
            every evaluation, so moving one moves it here.
        self_collisions: ``True`` for the robot's self-collision pairs
            (every pair of links minus the adjacent ones minus those its
            SRDF disables), ``False`` for none, or a list of link pairs.
        srdf: an SRDF file whose disabled pairs to drop (default: the one
            example-robot-data ships for the robot, if any).
        convex: replace the robot's meshes by their convex hulls (see
            [`robot_geometry`][redik.model.collision.pairs.robot_geometry]).
        geometry: the robot's collision geometry (default: ``robot.collision_model``).

    Attributes:
        names: (first, second) for each pair: link names, or an obstacle's
            name (followed by its index in ``obstacles`` when two share it).
        model: the Pinocchio ``GeometryModel`` of the bodies (the robot's
            objects, then one per obstacle).
        world: the compiled pairs (``redik._native.collision.World``), which
            the [`Collisions`][redik.Collisions] limit and the
            [`ClearanceTask`][redik.ClearanceTask] step with.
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
        robot_objects = model.ngeoms
        for label, obstacle in zip(labels(self.obstacles), self.obstacles, strict=True):
            index = model.addGeometryObject(pin.GeometryObject(label, 0, 0, obstacle.pose, obstacle.geometry))
            links.append(label)
            pairs.extend((link, index) for link in moving)
        for first, second in pairs:
            model.addCollisionPair(pin.CollisionPair(first, second))
        self.model = model
        self.names = [(links[first], links[second]) for first, second in pairs]
        supports = robot.native.supports
        self.motion_bounds = _motion_bounds(robot.model, model, pairs, supports)
        """(pairs, nv) Lipschitz bounds: over any step dq, no pair's distance changes by more than
        ``motion_bounds @ |dq|`` (see `_motion_bounds`)."""
        segments, radii, boxes = bounding_shapes(model)
        bodies = []
        for index, item in enumerate(model.geometryObjects):
            pose = None if index < robot_objects else self.obstacles[index - robot_objects].native_pose
            body = _native.collision.Body(
                shape_of(item.geometry, item.name), item.parentJoint, item.placement.homogeneous, pose
            )
            body.bound(segments[index, :3], segments[index, 3:], radii[index], boxes[index])
            bodies.append(body)
        self.world = _native.collision.World(robot.native, bodies, pairs, self.names, self.motion_bounds)
        # Python's own measurements (distances, signed_distances) use one state per thread.
        self._states = threading.local()

    def __len__(self) -> int:
        return len(self.names)

    def _state(self) -> _native.collision.State:
        state = getattr(self._states, "state", None)
        if state is None:
            state = self._states.state = self.world.state()
        return state

    def _check(self, kinematics: Kinematics) -> None:
        if kinematics.robot is not self.robot:
            raise InvalidInput("kinematics belongs to another Robot object than these collision pairs")

    def signed_distances(self, kinematics: Kinematics) -> np.ndarray:
        """(pairs,) the signed distance of every pair at the configuration of ``kinematics``, in metres.

        One coal pass over every pair (GJK, then EPA where bodies overlap),
        on the joint placements that ``kinematics`` already holds; no gradient.
        """
        self._check(kinematics)
        return self.world.distances(self._state(), kinematics.native)

    def signed_distances_of(self, kinematics: Kinematics, pairs: np.ndarray) -> np.ndarray:
        """(len(pairs),) the signed distances of the pairs indexed by ``pairs`` only; coal skips the rest."""
        self._check(kinematics)
        chosen = [int(p) for p in np.asarray(pairs, dtype=np.int64).reshape(-1)]
        if not chosen:
            return np.zeros(0)
        return self.world.distances(self._state(), kinematics.native, chosen)

    def lower_bounds(self, kinematics: Kinematics) -> np.ndarray:
        """(pairs,) each pair's distance bound from its bounding capsules ([`bounds`][]), no coal call."""
        self._check(kinematics)
        return self.world.lower_bounds(self._state(), kinematics.native)

    def distances(self, kinematics: Kinematics, within: float = np.inf) -> Distances:
        """The pairs closer than ``within`` (m) at the configuration of ``kinematics``, all by default.

        coal measures every pair or, for a finite ``within``, only those whose
        bounding capsules ([`bounds`][redik.model.collision.bounds]) could be closer than ``within``;
        then the witness points and gradients of those reported, from the
        Jacobians that ``kinematics`` already holds.
        """
        self._check(kinematics)
        limit = within if within == np.inf else _checks.number(within, "within")
        pair, distance, point1, point2, normal, gradient = self.world.near(
            self._state(), kinematics.native, limit
        )
        return Distances(
            np.asarray(pair, dtype=np.int64), np.asarray(distance), point1, point2, normal, gradient
        )

    def __getstate__(self) -> None:
        # coal's convex hulls and the compiled world do not pickle.
        raise InvalidInput(
            "collision pairs cannot be pickled (coal geometry does not serialise): "
            "build them in the process that uses them, e.g. solve_batch(..., workers=1)"
        )

    def __repr__(self) -> str:
        return f"CollisionPairs({self.robot.name!r}, pairs={len(self)}, obstacles={len(self.obstacles)})"


def shape_of(geometry: coal.CollisionGeometry, name: str) -> _native.collision.Shape:
    """What the compiled core needs to build a coal shape like ``geometry``: kind, parameters, vertices.

    Raises:
        InvalidInput: a kind of coal geometry that redik's pairs do not measure (octrees, height fields).
    """
    shape = _native.collision.Shape()
    if isinstance(geometry, coal.ShapeBase):
        shape.swept = float(geometry.getSweptSphereRadius())
    if isinstance(geometry, coal.Sphere):
        shape.kind, shape.parameters = "sphere", np.array([geometry.radius])
    elif isinstance(geometry, coal.Box):
        shape.kind, shape.parameters = "box", 2.0 * np.asarray(geometry.halfSide, dtype=float)
    elif isinstance(geometry, (coal.Capsule, coal.Cylinder, coal.Cone)):
        shape.kind = type(geometry).__name__.lower()
        shape.parameters = np.array([geometry.radius, 2.0 * geometry.halfLength])
    elif isinstance(geometry, coal.Ellipsoid):
        shape.kind, shape.parameters = "ellipsoid", np.asarray(geometry.radii, dtype=float)
    elif isinstance(geometry, (coal.Halfspace, coal.Plane)):
        shape.kind = type(geometry).__name__.lower()
        shape.parameters = np.array([*np.asarray(geometry.n, dtype=float), geometry.d])
    elif isinstance(geometry, coal.ConvexBase):
        shape.kind, shape.vertices = "convex", np.asarray(geometry.points(), dtype=float)
    elif isinstance(geometry, coal.BVHModelBase):
        shape.kind, shape.vertices = "mesh", np.asarray(geometry.vertices(), dtype=float)
        shape.triangles = np.array(
            [[t[0], t[1], t[2]] for t in map(geometry.tri_indices, range(geometry.num_tris))], dtype=np.int32
        ).reshape(-1, 3)
    else:
        raise InvalidInput(
            f"{name!r} is a coal {type(geometry).__name__}, which redik's collision pairs do not measure "
            "(spheres, boxes, capsules, cylinders, cones, ellipsoids, half-spaces, planes, convex hulls "
            "and triangle meshes)"
        )
    return shape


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


def _motion_bounds(
    model: pin.Model, geometry: pin.GeometryModel, pairs: list[tuple[int, int]], supports: np.ndarray
) -> np.ndarray:
    r"""(pairs, nv) bounds ``L``: no pair's distance changes by more than ``L @ |dq|`` over a step dq.

    A joint coordinate v that moves both bodies of a pair (a common ancestor)
    moves them rigidly together and leaves their distance alone. One that
    moves only one body moves each of its points at most at
    $R_{v} |\dot q_v|$, where $R_{v}$ bounds the distance from
    the joint's origin to any point of the body in any configuration: the
    lengths of the joint offsets down to the body, plus the offset and the
    bounding radius of its shape (its local bounding box about the shape's
    frame). That holds for a revolute joint; for any other (prismatic,
    spherical, free-flyer) $1 + R_v$ bounds both its translations and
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
