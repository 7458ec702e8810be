"""Markers drawn beside the robot: targets and load arrows.

Each kind of marker is one function: it checks its input (so that a refused
call leaves the view unchanged), builds its `Part` list in
its own frame, draws it at a meshcat path with `Canvas.draw` and, when
it moves with the robot, registers a follower with `Canvas.follow`.
"""

from __future__ import annotations

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from . import shapes
from .canvas import Canvas

TARGET_COLOR = np.array([0.85, 0.1, 0.1])
FORCE_COLOR = np.array([0.88, 0.07, 0.6])
TRIAD_COLORS = np.eye(3) * 0.85

ARROW_LENGTH, ARROW_RADIUS = 0.25, 0.006
"""Length (when no scale is given) and shaft radius of a force arrow, as fractions of the robot's size."""
TARGET_RADIUS = 0.02
"""Radius of a target ball when none is given, as a fraction of the robot's size."""


def target(canvas: Canvas, target: ArrayLike | pin.SE3, radius: float | None, name: str) -> None:
    """A ball at a point (3,), or a ball with an axis triad at a placement, at ``targets/<name>``."""
    radius = (
        TARGET_RADIUS * canvas.size if radius is None else _checks.number(radius, "radius", positive=True)
    )
    if isinstance(target, pin.SE3):
        placement = rigid(target, "target")
    else:
        placement = shapes.homogeneous(np.eye(3), _checks.vector(target, 3, "target"))
    parts = [shapes.Part("ball", mg.Sphere(radius), shapes.material(TARGET_COLOR, 0.85))]
    if isinstance(target, pin.SE3):
        for axis in range(3):
            paint = shapes.material(TRIAD_COLORS[axis])
            parts.append(
                shapes.rod(np.zeros(3), 4.0 * radius * np.eye(3)[axis], 0.2 * radius, paint, f"axis_{axis}")
            )
    canvas.draw(f"targets/{node_name(name)}", parts, placement)


def force(canvas: Canvas, frame: str | int, force: ArrayLike, scale: float | None) -> None:
    """An arrow for ``force`` (3,), world axes, N, its tail on a frame that it follows; zero removes it."""
    frame_id = canvas.robot.frame_id(frame)
    vector = _checks.vector(force, 3, "force")
    magnitude = float(np.linalg.norm(vector))
    length = (
        ARROW_LENGTH * canvas.size
        if scale is None
        else _checks.number(scale, "scale", positive=True) * magnitude
    )
    path = f"forces/{node_name(canvas.robot.model.frames[frame_id].name)}"
    if magnitude == 0.0:
        canvas.erase(path)
        return
    canvas.draw(path, shapes.arrow(length, ARROW_RADIUS * canvas.size, FORCE_COLOR))
    rotation = shapes.rotation_between(shapes.Y_AXIS, vector / magnitude)
    canvas.follow(path, lambda data: shapes.homogeneous(rotation, data.oMf[frame_id].translation))


def rigid(placement: pin.SE3, name: str) -> np.ndarray:
    """The (4, 4) matrix of a placement, refused unless finite with a proper rotation."""
    matrix = np.array(placement.homogeneous)
    _checks.finite(matrix, name)
    rotation = matrix[:3, :3]
    if not (np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) and np.linalg.det(rotation) > 0.0):
        raise InvalidInput(
            f"{name} must be a rigid placement: its rotation is not orthonormal with determinant +1 "
            f"(got {np.array2string(rotation, precision=3)}); build it with pin.SE3(rotation, translation) "
            "from a rotation matrix or pin.Quaternion(...).normalized()"
        )
    return matrix


def node_name(name: str) -> str:
    """A frame or marker name as one meshcat path element."""
    return str(name).replace("/", "_") or "_"
