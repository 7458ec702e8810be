"""Secondary manipulability ellipsoids in the world, beside the full one of J_S (Section 3, Fig. 1)."""

from __future__ import annotations

import meshcat.geometry as mg
import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..ellipsoid import Ellipsoid
from ..errors import InvalidInput
from . import shapes
from .canvas import Canvas
from .markers import node_name

SECONDARY_COLOR = np.array([0.98, 0.6, 0.05])
FULL_COLOR = np.array([0.2, 0.45, 0.95])
AXIS_COLOR = np.array([0.25, 0.15, 0.05])


def draw(canvas: Canvas, ellipsoid: Ellipsoid, at: str | int | ArrayLike, axes: str, scale: float) -> None:
    """Draw ``ellipsoid`` at a point (3,) or a frame, at ``ellipsoids/<frame or "point">``.

    ``axes`` names the world axes of the secondary coordinates, as a
    [`PositionTask`][redik.PositionTask] does; ``scale`` is metres per unit of length.
    """
    if not isinstance(ellipsoid, Ellipsoid):
        raise InvalidInput(f"ellipsoid must be a redik.Ellipsoid, got {type(ellipsoid).__name__}")
    rows = _checks.axis_indices(axes)
    dim = ellipsoid.axes.shape[0]
    if dim > 3:
        raise InvalidInput(
            f"the ellipsoid lives in a {dim}-dimensional secondary space (joint torques, say): only "
            "secondary tasks of world positions (a PositionTask, l <= 3) have a picture in the world"
        )
    if dim != rows.size:
        raise InvalidInput(
            f"the ellipsoid lives in a {dim}-dimensional secondary space but axes={axes!r} names "
            f"{rows.size} world axes: pass one letter per secondary coordinate, the axes of its "
            "PositionTask (axes='xy' for PositionTask(..., axes='xy'))"
        )
    scale = _checks.number(scale, "scale", positive=True)
    if isinstance(at, (str, int, np.integer)) and not isinstance(at, bool):
        frame_id = canvas.robot.frame_id(at if isinstance(at, str) else int(at))
        center = canvas.frame_position(frame_id)
        name = canvas.robot.model.frames[frame_id].name
    else:
        center, name = _checks.vector(at, 3, "at"), "point"
    canvas.draw(
        f"ellipsoids/{node_name(name)}",
        parts(ellipsoid, rows, scale, 0.002 * canvas.size),
        shapes.homogeneous(np.eye(3), center),
    )


def parts(ellipsoid: Ellipsoid, rows: np.ndarray, scale: float, rod_radius: float) -> list[shapes.Part]:
    """The full shell, the secondary body and its principal axes, centred at the origin.

    ``rows`` are the world axes of the secondary coordinates. An ellipsoid of
    rank k < 3 is flat, in the span of its axes. All three are overlays: an
    elbow's ellipsoids lie where the arm's own links would hide them.
    """
    secondary = np.zeros((3, ellipsoid.axes.shape[1]))
    secondary[rows] = ellipsoid.axes
    full = np.zeros((3, ellipsoid.full_axes.shape[1]))
    full[rows] = ellipsoid.full_axes
    largest = scale * max(np.max(ellipsoid.full_lengths, initial=0.0), np.max(ellipsoid.lengths, initial=0.0))
    thickness = max(0.015 * largest, 1e-4)
    drawn = []
    for name, axes, lengths, color, opacity, order in (
        ("full", full, ellipsoid.full_lengths, FULL_COLOR, 0.22, 1),
        ("secondary", secondary, ellipsoid.lengths, SECONDARY_COLOR, 0.6, 2),
    ):
        if lengths.size:
            body = mg.Ellipsoid(shapes.ellipsoid_radii(scale * lengths, thickness))
            paint = shapes.material(color, opacity, overlay=True)
            placement = shapes.homogeneous(shapes.principal_frame(axes), np.zeros(3))
            drawn.append(shapes.Part(name, body, paint, placement, order))
    paint = shapes.material(AXIS_COLOR, 0.9, overlay=True)
    for index, (axis, length) in enumerate(zip(secondary.T, ellipsoid.lengths, strict=True)):
        half = scale * length * axis
        drawn.append(shapes.rod(-half, half, 0.25 * thickness + rod_radius, paint, f"axis_{index}", order=3))
    return drawn
