"""Ghosts: several configurations of the robot drawn at once, see-through, with labels."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from .. import _checks
from ..errors import InvalidInput
from . import shapes
from .canvas import Canvas

GHOST_COLORS = ("#9467bd", "#8c564b", "#17becf", "#7f7f7f", "#bcbd22", "#aec7e8")
"""Ghost colours: distinct from one another and from the planar arm's own link colours."""


def draw(
    canvas: Canvas,
    configurations: np.ndarray,
    opacity: float,
    colors: Sequence[Any] | None,
    labels: Sequence[str] | None,
) -> None:
    """Replace the ghosts by one per configuration (T, nq), each of one colour, optionally labelled."""
    opacity = _checks.number(opacity, "opacity", positive=True)
    if opacity > 1.0:
        raise InvalidInput(f"opacity must be in (0, 1], got {opacity}")
    rgb = rgb_colors(colors, len(configurations))
    if labels is not None and len(labels) != len(configurations):
        raise InvalidInput(f"give one label per configuration: {len(configurations)}, got {len(labels)}")
    canvas.erase("ghosts")
    canvas.erase("labels")
    visual = canvas.view.visual_model
    for index, (q, color) in enumerate(zip(configurations, rgb, strict=True)):
        canvas.load(shapes.tinted(visual, np.append(color, opacity)), f"ghosts/{index}").display(q)
    if labels is None:
        return
    places = label_places(canvas, configurations)
    for index, (text, color, (anchor, where)) in enumerate(zip(labels, rgb, places, strict=True)):
        # A ball of the ghost's own colour on the ghost ties the (black) text to it.
        node = canvas.meshcat[f"labels/{index}"]
        node["ball"].set_object(mg.Sphere(0.012 * canvas.size), shapes.material(color))
        node["ball"].set_transform(shapes.homogeneous(np.eye(3), anchor))
        node["text"].set_object(shapes.TextSprite(str(text), 0.16 * canvas.size))
        node["text"].set_transform(shapes.homogeneous(np.eye(3), where))


def label_places(canvas: Canvas, configurations: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each ghost's anchor and its label's place beside it.

    The anchor is the ghost's joint farthest from the other ghosts and from
    the robot, if it is shown: the part of the ghost that a reader tells apart.
    """
    model = canvas.robot.model
    data = model.createData()

    def joints(q: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, q)
        return np.array([data.oMi[j].translation for j in range(1, model.njoints)])

    points = np.array([joints(q) for q in configurations])  # (ghosts, joints, 3)
    robot = [joints(canvas.q)] if canvas.q is not None and canvas.robot_shown else []
    center = points.reshape(-1, 3).mean(axis=0)
    places = []
    for index, own in enumerate(points):
        others = np.array([*np.delete(points, index, axis=0), *robot])
        spread = np.linalg.norm(others - own, axis=2).min(axis=0) if len(others) else np.ones(len(own))
        anchor = own[int(np.argmax(spread))]
        outward = anchor - center
        outward = outward / np.linalg.norm(outward) if np.linalg.norm(outward) > 0 else np.zeros(3)
        places.append((anchor, anchor + 0.06 * canvas.size * outward))
    return places


def rgb_colors(colors: Sequence[Any] | None, count: int) -> list[np.ndarray]:
    """``count`` RGB triples (3,) in [0, 1] from matplotlib colours, or from `GHOST_COLORS`."""
    from matplotlib.colors import to_rgb

    if colors is None:
        colors = [GHOST_COLORS[i % len(GHOST_COLORS)] for i in range(count)]
    elif len(colors) != count:
        raise InvalidInput(f"give one colour per configuration: {count}, got {len(colors)}")
    result = []
    for index, color in enumerate(colors):
        try:
            result.append(np.array(to_rgb(color)))
        except ValueError as exc:
            raise InvalidInput(f"colors[{index}] is not a colour: {color!r}") from exc
    return result
