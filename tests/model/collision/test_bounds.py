"""Bounding capsules and the cull they allow."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.model.collision import CollisionPairs, Obstacle
from redik.model.collision.bounds import bounding_capsule
from tests.conftest import workspace_obstacles


def _obstacles() -> list[Obstacle]:
    """The workspace obstacles of the collision tests, and a far box."""
    far = Obstacle.box(pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.0])), [0.2, 0.2, 0.2])
    return [*workspace_obstacles(), far]


def _segment_distances(points: np.ndarray, segment: np.ndarray) -> np.ndarray:
    axis = segment[1] - segment[0]
    along = ((points - segment[0]) @ axis) / (axis @ axis) if axis.any() else np.zeros(len(points))
    nearest = segment[0] + np.clip(along, 0.0, 1.0)[:, None] * axis
    return np.linalg.norm(points - nearest, axis=1)


def _surface(shape: coal.CollisionGeometry, rng: np.random.Generator) -> np.ndarray:
    """Points of the shape's surface (extreme ones included), in its frame."""
    directions = rng.normal(size=(4000, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    if isinstance(shape, coal.Ellipsoid):
        return directions * shape.radii
    if isinstance(shape, (coal.Cylinder, coal.Cone)):
        rim = directions[:, :2] / np.linalg.norm(directions[:, :2], axis=1)[:, None] * shape.radius
        ends = np.column_stack([rim, np.sign(directions[:, 2]) * shape.halfLength])
        if isinstance(shape, coal.Cone):
            ends[ends[:, 2] > 0.0] = [0.0, 0.0, shape.halfLength]  # the apex
        return ends
    raise TypeError(type(shape).__name__)


def test_every_shape_lies_within_its_bounding_capsule(panda: redik.Robot, ur5: redik.Robot) -> None:
    """Each vertex (or surface point) is within the radius of the segment, and some point reaches it."""
    rng = np.random.default_rng(0)
    shapes: list[tuple[coal.CollisionGeometry, np.ndarray]] = []
    for robot in (panda, ur5):
        for item in CollisionPairs(robot, self_collisions=True).model.geometryObjects:
            geometry = item.geometry
            if isinstance(geometry, coal.ConvexBase):
                shapes.append((geometry, np.asarray(geometry.points())))
            elif isinstance(geometry, coal.Box):
                corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                shapes.append((geometry, corners * geometry.halfSide))
    assert len(shapes) > 15
    for shape in (coal.Cylinder(0.05, 0.3), coal.Cone(0.1, 0.2), coal.Ellipsoid(0.1, 0.05, 0.2)):
        shapes.append((shape, _surface(shape, rng)))
    swept = coal.Box(0.1, 0.2, 0.3)
    swept.setSweptSphereRadius(0.02)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * swept.halfSide
    for shape, points in shapes:
        segment, radius = bounding_capsule(shape)
        reach = _segment_distances(points, segment)
        assert reach.max() <= radius * (1.0 + 1e-12), type(shape).__name__
        if not isinstance(shape, (coal.Cone, coal.Ellipsoid)):  # bounded loosely, by a cylinder or a ball
            assert reach.max() == pytest.approx(radius, abs=1e-9), type(shape).__name__
    segment, radius = bounding_capsule(swept)
    assert _segment_distances(corners, segment).max() + 0.02 == pytest.approx(radius, abs=1e-12)
    sphere, capsule = bounding_capsule(coal.Sphere(0.3)), bounding_capsule(coal.Capsule(0.1, 0.6))
    assert sphere[1] == 0.3 and not sphere[0].any()
    assert capsule[1] == 0.1 and np.array_equal(capsule[0], [[0.0, 0.0, -0.3], [0.0, 0.0, 0.3]])
    assert bounding_capsule(coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0))[1] == np.inf


@pytest.mark.parametrize("robot_name", ["panda", "ur5", "panda_capsules"])
def test_the_cull_keeps_every_pair_within_reach(robot_name: str, request: pytest.FixtureRequest) -> None:
    """On random configurations (overlaps included): a bound >= 0 never exceeds coal's distance, so
    the pairs whose bound is at least ``within`` (those the cull leaves out) are all that far apart."""
    robot = request.getfixturevalue(robot_name)
    pairs = CollisionPairs(robot, _obstacles())
    rng = np.random.default_rng(21)
    culled = overlaps = 0
    for _ in range(40):
        kinematics = robot.kinematics(robot.random_configuration(rng))
        lower = pairs.lower_bounds(kinematics)
        distance = pairs.signed_distances(kinematics)
        bounded = lower >= 0.0
        assert (distance[bounded] >= lower[bounded]).all()
        overlaps += int((distance < 0.0).sum())
        for within in (-0.01, 0.0, 0.02, 0.1, 0.3):
            selected = set(np.flatnonzero(lower < max(within, 0.0)).tolist())
            assert set(np.flatnonzero(distance < within).tolist()) <= selected
            culled += len(pairs) - len(selected)
    assert overlaps > 0
    assert culled > 0.3 * 40 * 5 * len(pairs)  # the cull spares coal most pairs


def test_the_bound_is_the_distance_between_capsules(panda_capsules: redik.Robot) -> None:
    """The capsule Panda's links are capsules and spheres: apart, the bound is coal's distance."""
    pairs = CollisionPairs(panda_capsules, _obstacles()[:1] + _obstacles()[2:3])
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(20):
        kinematics = panda_capsules.kinematics(panda_capsules.random_configuration(rng))
        lower = pairs.lower_bounds(kinematics)
        distance = pairs.signed_distances(kinematics)
        apart = distance > 1e-3
        np.testing.assert_allclose(lower[apart], distance[apart], atol=1e-8)
        checked += int(apart.sum())
    assert checked > 1000


def test_distances_within_match_the_full_pass(panda: redik.Robot) -> None:
    pairs = CollisionPairs(panda, _obstacles())
    rng = np.random.default_rng(6)
    reported = 0
    for _ in range(10):
        kinematics = panda.kinematics(panda.random_configuration(rng))
        every = pairs.distances(kinematics)
        near = pairs.distances(kinematics, 0.12)
        inside = every.distance < 0.12
        np.testing.assert_array_equal(near.pair, every.pair[inside])
        for field in ("distance", "point1", "point2", "normal", "gradient"):
            np.testing.assert_allclose(getattr(near, field), getattr(every, field)[inside], atol=1e-12)
        reported += near.pair.size
    assert reported > 20


def test_a_plate_is_bounded_by_its_faces(panda_capsules: redik.Robot) -> None:
    """Above the inside of a plate's top face, a link's bound is its height above it: coal's distance."""
    robot = panda_capsules
    rng = np.random.default_rng(8)
    checked = 0
    for _ in range(10):
        q = robot.random_configuration(rng)
        hand = robot.frame_placement(q, "panda_hand").translation
        plate = pin.SE3(pin.utils.rotate("z", rng.uniform(0, 1)), hand - np.array([0.0, 0.0, 0.3]))
        pairs = CollisionPairs(robot, Obstacle.box(plate, [1.5, 1.5, 0.02]), self_collisions=False)
        kinematics = robot.kinematics(q)
        lower = pairs.lower_bounds(kinematics)
        near = pairs.distances(kinematics)
        on_top = (near.point2 - plate.translation) @ plate.rotation  # in the plate's frame
        face = (np.abs(on_top[:, :2]) < 0.74).all(axis=1) & (near.distance > 1e-3)
        np.testing.assert_allclose(lower[near.pair[face]], near.distance[face], atol=1e-8)
        checked += int(face.sum())
    assert checked > 20
