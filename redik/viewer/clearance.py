"""Clearance in the view: the closest-point segments of the pairs within the influence distance.

Each segment joins a pair's two witness points (coal's, as
[`CollisionPairs.distances`][redik.model.collision.distances.CollisionPairs.distances]
reports them), with a small ball at each end; its colour goes from red at
the margin (and below) to green at the influence distance. The segments
follow the robot: a [`Clearance`][redik.viewer.clearance.Clearance] is a `Tracker`, so
[`Viewer.show`][redik.viewer.viewer.Viewer.show] and the animations of
[`Viewer.play`][redik.viewer.viewer.Viewer.play] measure the pairs again at every
configuration.

meshcat animates where a node is and whether it shows, not its colour, so a
segment's rod is [`BANDS`][redik.viewer.clearance.BANDS] copies of one cylinder, one per colour, of
which one shows at a time.
"""

from __future__ import annotations

import colorsys

import meshcat.geometry as mg
import numpy as np

from .. import _checks
from ..errors import InvalidInput
from ..model.collision import CollisionPairs
from . import shapes
from .canvas import Canvas, NodeState

BANDS = 9
"""Colours of a segment, from red at the margin to green at the influence distance."""
SEGMENT_RADIUS, POINT_RADIUS = 0.0035, 0.007
"""Radii of a segment and of its end balls, as fractions of the robot's size."""
POINT_COLOR = np.array([0.15, 0.15, 0.18])
# Drawn over the scene, after the robot and the obstacles: a segment's ends lie on their surfaces.
_ORDER = 4


def band_colors() -> np.ndarray:
    """(BANDS, 3) the segment colours: hues from red (0) to green (1/3), bright and saturated."""
    return np.array([colorsys.hsv_to_rgb(h / 3.0, 0.9, 0.9) for h in np.linspace(0.0, 1.0, BANDS)])


def band(distance: float, margin: float, influence: float) -> int:
    """A segment's colour at ``distance``: 0 (red) at the margin or below, BANDS - 1 (green) at d_i."""
    fraction = float(np.clip((distance - margin) / (influence - margin), 0.0, 1.0))
    return round(fraction * (BANDS - 1))


class Clearance:
    """The segments of ``pairs`` closer than ``influence`` at each configuration, at ``clearance/<pair>``.

    Args:
        canvas: the scene, whose robot the pairs belong to.
        pairs: the pairs to measure.
        margin: the distance drawn red (m).
        influence: the distance drawn green (m); pairs farther apart are not drawn.
    """

    def __init__(self, canvas: Canvas, pairs: CollisionPairs, margin: float, influence: float) -> None:
        self.canvas = canvas
        self.pairs = pairs
        self.margin = margin
        self.influence = influence
        self._drawn: set[int] = set()

    @classmethod
    def of(cls, canvas: Canvas, source: object, margin: float | None, influence: float | None) -> Clearance:
        """The segments of a Collisions, ClearanceTask or CollisionPairs (see [`Viewer.clearance`][])."""
        pairs = getattr(source, "pairs", source)
        if not isinstance(pairs, CollisionPairs):
            kind = type(source).__name__
            raise InvalidInput(
                f"pairs must be a redik.Collisions, ClearanceTask or CollisionPairs, got {kind}"
            )
        if pairs.robot is not canvas.robot:
            raise InvalidInput("these collision pairs belong to another Robot object than the viewer's")
        influence = getattr(source, "influence", None) if influence is None else influence
        if influence is None:
            raise InvalidInput("give influence= (m) with CollisionPairs: pairs farther apart are not drawn")
        influence = _checks.number(influence, "influence", positive=True)
        margin = getattr(source, "margin", 0.0) if margin is None else margin
        margin = _checks.number(margin, "margin", minimum=0.0)
        if not influence > margin:
            raise InvalidInput(f"influence must be greater than margin, got {influence} and {margin}")
        return cls(canvas, pairs, margin, influence)

    def states(self, configurations: np.ndarray) -> list[dict[str, NodeState]]:
        """Every drawn segment's nodes at each configuration (T, nq); draws the segments of new pairs."""
        robot = self.pairs.robot
        measured = [self.pairs.distances(robot.kinematics(q), self.influence) for q in configurations]
        for near in measured:
            for index in near.pair.tolist():
                if index not in self._drawn:
                    self.canvas.draw(f"clearance/{index}", self.parts())
                    self._drawn.add(index)
        frames = []
        for near in measured:
            states = {f"clearance/{index}": NodeState(visible=False) for index in self._drawn}
            for row, index in enumerate(near.pair.tolist()):
                ends = (near.point1[row], near.point2[row])
                states |= self.segment(f"clearance/{index}", ends, near.normal[row], near.distance[row])
            frames.append(states)
        return frames

    def segment(
        self, path: str, ends: tuple[np.ndarray, np.ndarray], normal: np.ndarray, distance: float
    ) -> dict[str, NodeState]:
        """The nodes of the segment between a pair's witness points ``ends`` (3,), ``distance`` apart."""
        start, end = ends
        span = end - start
        length = float(np.linalg.norm(span))
        # Touching or overlapping bodies: the segment is as long as the depth, along the normal.
        direction = span / length if length > 1e-9 else normal
        rotation = shapes.rotation_between(shapes.Y_AXIS, direction)
        rod = NodeState(
            shapes.homogeneous(rotation, 0.5 * (start + end)), np.array([1.0, max(length, 1e-9), 1.0])
        )
        shown = band(distance, self.margin, self.influence)
        states = {
            path: NodeState(visible=True),
            f"{path}/rod": rod,
            f"{path}/start": NodeState(shapes.homogeneous(np.eye(3), start)),
            f"{path}/end": NodeState(shapes.homogeneous(np.eye(3), end)),
        }
        for color in range(BANDS):
            states[f"{path}/rod/band_{color}"] = NodeState(visible=color == shown)
        return states

    def parts(self) -> list[shapes.Part]:
        """One segment's parts: a unit rod along y in every colour, and its two end balls."""
        size = self.canvas.size
        rod = mg.Cylinder(1.0, SEGMENT_RADIUS * size)
        parts = [
            shapes.Part(f"rod/band_{k}", rod, shapes.material(rgb, overlay=True), order=_ORDER)
            for k, rgb in enumerate(band_colors())
        ]
        ball = mg.Sphere(POINT_RADIUS * size)
        paint = shapes.material(POINT_COLOR, overlay=True)
        return [*parts, *(shapes.Part(end, ball, paint, order=_ORDER) for end in ("start", "end"))]
