"""Obstacles in the view: each one's coal shape as meshcat geometry, where its pose puts it."""

from __future__ import annotations

from collections.abc import Sequence

import coal
import meshcat.geometry as mg
import numpy as np

from ..errors import InvalidInput
from ..model.collision import CollisionPairs, Obstacle
from ..model.collision.obstacle import labels
from . import shapes
from .canvas import Canvas, Follower
from .markers import node_name

OBSTACLE_COLOR = np.array([0.36, 0.42, 0.78])
"""A slate blue: apart from the robot's greys and from the red-to-green of the clearance segments."""
OBSTACLE_OPACITY = 0.8


def draw(canvas: Canvas, obstacles: Sequence[Obstacle]) -> None:
    """Replace the obstacles of the view by these, at ``obstacles/<name>``, each following its pose."""
    drawn = [shape_parts(obstacle) for obstacle in obstacles]  # a shape refused leaves the view as it was
    canvas.erase("obstacles")
    for label, parts, obstacle in zip(labels(obstacles), drawn, obstacles, strict=True):
        path = f"obstacles/{node_name(label)}"
        canvas.draw(path, parts)
        canvas.follow(path, _pose_of(obstacle))


def _pose_of(obstacle: Obstacle) -> Follower:
    """The obstacle's pose as a follower: one set later moves it at the next show or play."""
    return lambda _: obstacle.pose.homogeneous


def obstacle_list(obstacles: object) -> list[Obstacle]:
    """The obstacles of an [`Obstacle`][], a list of them, or an object with collision ``pairs``."""
    pairs = getattr(obstacles, "pairs", obstacles)
    if isinstance(pairs, CollisionPairs):
        return list(pairs.obstacles)
    if isinstance(obstacles, Obstacle):
        return [obstacles]
    if isinstance(obstacles, Sequence) and not isinstance(obstacles, str):
        for position, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Obstacle):
                raise InvalidInput(
                    f"obstacles[{position}] must be a redik.Obstacle, got {type(obstacle).__name__}"
                )
        return list(obstacles)
    raise InvalidInput(
        "obstacles must be a redik.Obstacle, a list of them, or a redik.Collisions, ClearanceTask or "
        f"CollisionPairs (whose obstacles are drawn), got {type(obstacles).__name__}"
    )


def shape_parts(obstacle: Obstacle) -> list[shapes.Part]:
    """The meshcat parts of an obstacle's shape, in the obstacle's frame.

    Spheres, boxes, capsules (a cylinder and two balls), cylinders, cones,
    ellipsoids, triangle meshes and convex hulls (their triangles). meshcat's
    cylinders stand on their y axis and coal's on their z axis.
    """
    geometry = obstacle.geometry
    paint = shapes.material(OBSTACLE_COLOR, OBSTACLE_OPACITY)
    upright = shapes.homogeneous(shapes.rotation_between(shapes.Y_AXIS, shapes.Z_AXIS), np.zeros(3))
    if isinstance(geometry, coal.Sphere):
        return [shapes.Part("sphere", mg.Sphere(geometry.radius), paint)]
    if isinstance(geometry, coal.Box):
        return [shapes.Part("box", mg.Box(2.0 * np.asarray(geometry.halfSide)), paint)]
    if isinstance(geometry, coal.Capsule):
        ends = [
            shapes.Part(
                f"end_{k}",
                mg.Sphere(geometry.radius),
                paint,
                shapes.homogeneous(np.eye(3), z * shapes.Z_AXIS),
            )
            for k, z in enumerate((-geometry.halfLength, geometry.halfLength))
        ]
        return [
            shapes.Part("body", mg.Cylinder(2.0 * geometry.halfLength, geometry.radius), paint, upright),
            *ends,
        ]
    if isinstance(geometry, coal.Cylinder):
        return [
            shapes.Part("cylinder", mg.Cylinder(2.0 * geometry.halfLength, geometry.radius), paint, upright)
        ]
    if isinstance(geometry, coal.Cone):
        cone = mg.Cylinder(2.0 * geometry.halfLength, radiusTop=0.0, radiusBottom=geometry.radius)
        return [shapes.Part("cone", cone, paint, upright)]
    if isinstance(geometry, coal.Ellipsoid):
        return [shapes.Part("ellipsoid", mg.Ellipsoid(np.asarray(geometry.radii)), paint)]
    if isinstance(geometry, coal.BVHModelBase):
        vertices = np.asarray(geometry.vertices())
        faces = np.array([[geometry.tri_indices(i)[k] for k in range(3)] for i in range(geometry.num_tris)])
        return [shapes.Part("mesh", mg.TriangularMeshGeometry(vertices, faces), paint)]
    if isinstance(geometry, coal.ConvexBase):
        points, faces = hull_triangles(geometry)
        return [shapes.Part("hull", mg.TriangularMeshGeometry(points, faces), paint)]
    raise InvalidInput(
        f"the viewer cannot draw {obstacle.name!r}: a coal {type(geometry).__name__} "
        "(it draws spheres, boxes, capsules, cylinders, cones, ellipsoids, meshes and convex hulls)"
    )


def hull_triangles(geometry: coal.ConvexBase) -> tuple[np.ndarray, np.ndarray]:
    """The vertices (n, 3) and triangles (m, 3) of a convex shape's hull, through coal's Qhull."""
    points = np.asarray(geometry.points())
    hull = geometry
    if not isinstance(geometry, coal.Convex):  # a ConvexBase keeps no faces: take its points' hull
        vertices = coal.StdVec_Vec3s()
        vertices.extend(points)
        hull = coal.ConvexBase.convexHull(vertices, True, "Qt")
        points = np.asarray(hull.points())
    faces = [hull.polygons(i) for i in range(hull.num_polygons)]
    return points, np.array([[face[k] for k in range(3)] for face in faces], dtype=np.int64)
