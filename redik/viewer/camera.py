"""Where a view's camera stands: looking at a target, or fitted around points."""

from __future__ import annotations

import meshcat
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from ..model.robot import Robot
from . import shapes

CAMERA_FOV = 75.0
"""Vertical field of view of meshcat's camera, in degrees."""

# three.js cameras are y-up; meshcat turns its scene so that z is up. A
# vector (x, y, z) of the world is (x, z, -y) in the camera's parent frame.
_WORLD_TO_CAMERA = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def look(scene: meshcat.Visualizer, target: ArrayLike, position: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Point the camera of ``scene`` at ``target`` (3,) from ``position`` (3,); returns both, checked.

    meshcat's camera always orbits the origin of its scene, so the scene is
    shifted by ``-target``: the mouse then orbits about ``target``.
    """
    target = _checks.vector(target, 3, "target")
    offset = _checks.vector(position, 3, "position") - target
    if not np.linalg.norm(offset) > 0.0:
        raise InvalidInput("the camera position must differ from its target")
    shift = shapes.homogeneous(np.eye(3), -target)
    for path in ("/meshcat", "/Grid", "/Axes"):
        scene[path].set_transform(shift)
    scene["/Cameras/default"].set_transform(np.eye(4))
    scene["/Cameras/default/rotated/<object>"].set_property("position", (_WORLD_TO_CAMERA @ offset).tolist())
    return target, target + offset


def fitted(
    points: ArrayLike, direction: ArrayLike, aspect: float, margin: float, pad: float, floor: float
) -> tuple[np.ndarray, np.ndarray]:
    r"""Camera target and position (3,) looking along ``direction`` at ``points`` (N, 3), filling the view.

    Each point is padded by ``pad`` (m) along every axis; ``aspect`` is the
    width/height of the page, ``margin`` the room left around the points
    (1 = none), ``floor`` (m) the smallest radius a view frames.

    With the camera's axes fixed (forward f, right r, up u) and the camera at
    $c = X r + Y u + Z f$, a point p is within the view's horizontal
    half-angle, $|(p - c) \cdot r| \le s_x (p - c) \cdot f$, when
    $X - s_x Z \ge \max_p p \cdot (r - s_x f)$ and
    $-X - s_x Z \ge \max_p p \cdot (-r - s_x f)$: their sum bounds Z
    alone, and the same holds with u and $s_y$. The nearest camera
    that sees every point takes the smaller of the two bounds, in closed
    form; then X and Y centre the points on the page (their extreme
    projections opposite), which only moves them further in. The target is
    on the view's axis, as deep as the points' centre.
    """
    cloud = (_points(points, "points")[:, None, :] + pad * np.vstack([np.eye(3), -np.eye(3)])).reshape(-1, 3)
    heading = _checks.vector(direction, 3, "direction")
    aspect = _checks.number(aspect, "aspect", positive=True)
    margin = _checks.number(margin, "margin", minimum=1.0)
    if not np.linalg.norm(heading) > 0.0:
        raise InvalidInput("direction must not be zero")
    forward = -heading / np.linalg.norm(heading)
    right = np.cross(forward, shapes.Z_AXIS)
    if not np.linalg.norm(right) > 1e-6:
        raise InvalidInput(
            "direction must not be vertical: the camera keeps z up (tilt it a little, "
            "such as (0, -0.001, 1) for a top view with y up)"
        )
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    center = 0.5 * (cloud.min(axis=0) + cloud.max(axis=0))
    cloud = np.vstack([cloud, center + floor * np.vstack([np.eye(3), -np.eye(3)])])
    slopes = np.tan(np.radians(0.5 * CAMERA_FOV)) * np.array([aspect, 1.0]) / margin
    axes = (right, up)
    depth = min(
        -((cloud @ (axis - slope * forward)).max() + (cloud @ (-axis - slope * forward)).max()) / (2 * slope)
        for axis, slope in zip(axes, slopes, strict=True)
    )
    ahead = cloud @ forward - depth  # > 0: every point is in front
    position = depth * forward + sum(_centred(cloud @ axis, ahead) * axis for axis in axes)
    return position + float((center - position) @ forward) * forward, position


def _centred(across: np.ndarray, ahead: np.ndarray) -> float:
    """The camera's offset X along one axis that centres the points: max (a - X) / d = -min (a - X) / d.

    ``across`` (N,) are the points' coordinates a along the axis and
    ``ahead`` (N,) their depths d in front of the camera; the imbalance falls
    as X grows, so bisection finds where it vanishes.
    """
    low, high = float(across.min()), float(across.max())
    for _ in range(80):
        middle = 0.5 * (low + high)
        projections = (across - middle) / ahead
        if projections.max() + projections.min() > 0.0:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def frame_positions(robot: Robot, q: ArrayLike) -> np.ndarray:
    """World positions (nframes, 3) of every frame at q: points to [`Viewer.fit`][] a view to."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.configuration(q))
    return np.array([placement.translation for placement in data.oMf])


def _points(value: ArrayLike, name: str) -> np.ndarray:
    try:
        cloud = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name} must be an (N, 3) array of points, got {value!r}") from exc
    if cloud.ndim != 2 or cloud.shape[1] != 3 or not len(cloud):
        raise InvalidInput(f"{name} must be an (N, 3) array of points, got shape {cloud.shape}")
    _checks.finite(cloud, name)
    return cloud
