"""Obstacles: rigid bodies of the world that the robot keeps away from."""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ... import _checks, _native
from ...errors import InvalidInput
from .meshes import checked_mesh, convex_hull, finite_vertices


class Obstacle:
    """A rigid body of the world, described by coal geometry at a pose.

    Build one with [`sphere`][], [`box`][], [`capsule`][] or
    [`mesh`][], or from any coal ``CollisionGeometry``. An obstacle is read
    afresh at every evaluation by the collision pairs, tasks and limits that
    hold it, so setting [`pose`][] between two steps moves it for all of
    them.

    Args:
        geometry: the shape, in its own frame.
        pose: where that frame is in the world: a ``pinocchio.SE3`` or a
            (4, 4) homogeneous matrix; for a sphere, also its centre (3,).
        name: how errors and reports call it (default: the kind of shape).
    """

    __slots__ = ("_pose", "geometry", "name", "native_pose")

    def __init__(
        self, geometry: coal.CollisionGeometry, pose: pin.SE3 | ArrayLike, name: str | None = None
    ) -> None:
        if not isinstance(geometry, coal.CollisionGeometry):
            raise InvalidInput(f"geometry must be a coal CollisionGeometry, got {type(geometry).__name__}")
        if name is not None and not isinstance(name, str):
            raise InvalidInput(f"name must be a string, got {name!r}")
        self.name = name or _KINDS.get(type(geometry), type(geometry).__name__.lower())
        """The obstacle's name in errors and reports."""
        # A mesh of the user's own passes the checks of a mesh file (see .meshes).
        if isinstance(geometry, coal.BVHModelBase):
            geometry = checked_mesh(geometry, f"obstacle {self.name!r}")
        elif isinstance(geometry, coal.ConvexBase):
            finite_vertices(np.asarray(geometry.points()), f"obstacle {self.name!r}")
        self.geometry = geometry
        """The coal shape, in the obstacle's frame (a mesh without its triangles of no area)."""
        self._pose = pin.SE3.Identity()
        self.native_pose = _native.collision.Pose(np.eye(4))
        """The pose as the compiled collision pairs read it, at every evaluation."""
        self.pose = pose

    @classmethod
    def sphere(cls, center: ArrayLike, radius: float, name: str | None = None) -> Obstacle:
        """A ball of ``radius`` (m) around ``center`` (3,), in world coordinates."""
        return cls(coal.Sphere(_checks.number(radius, "radius", positive=True)), center, name)

    @classmethod
    def box(cls, pose: pin.SE3 | ArrayLike, size: ArrayLike, name: str | None = None) -> Obstacle:
        """A box centred on ``pose``, with side lengths ``size`` (3,) along its x, y, z axes (one: a cube)."""
        return cls(coal.Box(*_checks.weights(size, 3, "size")), pose, name)

    @classmethod
    def capsule(
        cls, pose: pin.SE3 | ArrayLike, radius: float, length: float, name: str | None = None
    ) -> Obstacle:
        """The points within ``radius`` of a segment of ``length`` centred on ``pose``, along its z axis."""
        radius = _checks.number(radius, "radius", positive=True)
        length = _checks.number(length, "length", positive=True)
        return cls(coal.Capsule(radius, length), pose, name)

    @classmethod
    def mesh(
        cls,
        path: str | os.PathLike[str],
        pose: pin.SE3 | ArrayLike | None = None,
        *,
        scale: float | ArrayLike = 1.0,
        convex: bool = False,
        name: str | None = None,
    ) -> Obstacle:
        """A triangle mesh read from a file (STL, OBJ, DAE, ... anything assimp reads).

        Args:
            path: the mesh file.
            pose: where the mesh's frame is (default: the world frame).
            scale: a factor for the vertex coordinates, one or one per axis (3,).
            convex: replace the mesh by its convex hull. Distances to a
                hull are smooth and signed (a penetration depth inside), but
                the hull fills the mesh's concavities: a shelf becomes a block.
                Without it, distances are to the nearest triangle, which are
                exact outside the mesh but not smooth across its edges. A flat
                mesh has no hull and keeps its triangles (see `meshes`).
            name: its name in errors and reports (default: the file's stem).

        Raises:
            InvalidInput: the file is missing or unreadable, or its mesh has
                a vertex that is not finite or no triangle with an area.
        """
        if not isinstance(path, (str, os.PathLike)):
            raise InvalidInput(f"path must be a mesh file path, got {path!r}")
        where = Path(path)
        if not where.is_file():
            raise InvalidInput(
                f"mesh file {os.fspath(where)!r} does not exist"
                if not where.exists()
                else f"mesh path {os.fspath(where)!r} is not a file"
            )
        factors = _checks.weights(scale, 3, "scale")
        try:
            geometry = coal.MeshLoader().load(os.fspath(where), factors)
        except Exception as exc:  # Boost.Python: assimp cannot read the file.
            raise InvalidInput(f"coal cannot read the mesh file {os.fspath(where)!r}: {exc}") from exc
        if geometry.num_tris == 0:
            raise InvalidInput(f"mesh file {os.fspath(where)!r} holds no triangle")
        label = f"mesh file {os.fspath(where)!r}"
        geometry = convex_hull(geometry, label) if convex else checked_mesh(geometry, label)
        return cls(geometry, pin.SE3.Identity() if pose is None else pose, name or where.stem)

    @property
    def pose(self) -> pin.SE3:
        """The placement of the obstacle's frame in the world (a copy: assign a new pose to move it)."""
        return self._pose.copy()

    @pose.setter
    def pose(self, pose: pin.SE3 | ArrayLike) -> None:
        self._pose = rigid_pose(pose, f"{self.name}'s pose", point=isinstance(self.geometry, coal.Sphere))
        self.native_pose.set(self._pose.homogeneous)

    def __repr__(self) -> str:
        return f"Obstacle({self.name!r}, position={self._pose.translation.tolist()})"


_KINDS = {coal.Sphere: "sphere", coal.Box: "box", coal.Capsule: "capsule"}


def labels(obstacles: Sequence[Obstacle]) -> list[str]:
    """Each obstacle's name, followed by its index when another obstacle has the same one."""
    counts = Counter(obstacle.name for obstacle in obstacles)
    return [
        obstacle.name if counts[obstacle.name] == 1 else f"{obstacle.name}[{index}]"
        for index, obstacle in enumerate(obstacles)
    ]


def rigid_pose(pose: object, name: str, *, point: bool = False) -> pin.SE3:
    """A rigid placement from a ``pinocchio.SE3``, a (4, 4) homogeneous matrix or (``point``) a point (3,)."""
    if isinstance(pose, pin.SE3):
        rotation, translation = np.array(pose.rotation), np.array(pose.translation)
    else:
        expected = "a pinocchio.SE3 or a (4, 4) homogeneous matrix" + (", or a point (3,)" if point else "")
        # Bools, complex numbers and numeric strings are refused, not converted by accident.
        array = _checks.real_array(pose, name, expected)
        if point and array.shape == (3,):
            rotation, translation = np.eye(3), array
        elif array.shape == (4, 4):
            _checks.finite(array, name)
            if not np.array_equal(array[3], [0.0, 0.0, 0.0, 1.0]):
                raise InvalidInput(f"{name} must be a homogeneous matrix, whose last row is [0, 0, 0, 1]")
            rotation, translation = array[:3, :3], array[:3, 3]
        else:
            raise InvalidInput(f"{name} must be {expected}, got shape {array.shape}")
    _checks.finite(translation, f"{name} (translation)")
    _checks.rotation(rotation, name)
    return pin.SE3(rotation, translation)
