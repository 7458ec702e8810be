"""Views that ``redik view`` draws: a self-motion of any arm, and the `Scene` they return.

A view function computes what it shows with redik, draws it on a
[`Viewer`][redik.viewer.Viewer], and returns a `Scene` whose caption and
table say what is drawn and where every configuration comes from. Studies
on top of redik that own a view of their own return the same `Scene`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..ellipsoid import Ellipsoid, secondary_ellipsoid
from ..errors import InvalidInput
from ..model.robot import Robot
from ..resolve.methods import Method
from ..solvers.solve import Result, solve
from ..solvers.weighting import WeightingLike
from ..tasks import PoseTask, PositionTask, StaticTorqueTask
from .camera import frame_positions
from .markers import ARROW_LENGTH
from .viewer import Viewer

# Starts that give a visible self-motion which stays within the joint limits.
SELF_MOTION_STARTS = {"panda": np.array([0.8, -0.3, -0.9, -2.2, 0.4, 1.9, 0.2])}
ELBOWS = {"panda": "panda_link4"}
SELF_MOTION_VIEW = (0.3, -1.0, 0.6)
"""Camera direction: from the front left and above, where the Panda's elbow swing and its load both show."""


@dataclass(frozen=True)
class Shown:
    """One configuration of a view and where it comes from."""

    label: str
    q: np.ndarray
    source: str
    torque: float
    """|tau(q)| of the view's load."""


@dataclass
class Scene:
    """What a view draws, in words: a caption for the page and a table for the terminal."""

    title: str
    caption: str
    shown: list[Shown] = field(default_factory=list)
    motion: Result | None = None
    still: float | None = None
    """The time (s) of the animation that a screenshot shows; ``None``: its end."""

    def table(self) -> str:
        """One line per configuration: label, q, |tau| and source."""
        width = max((len(s.label) for s in self.shown), default=0)
        return "\n".join(
            f"  {s.label:<{width}}  q = ({', '.join(f'{v:7.3f}' for v in s.q)})  "
            f"|tau| = {s.torque:.4f}  {s.source}"
            for s in self.shown
        )


def self_motion_view(
    viewer: Viewer,
    tip: str,
    *,
    start: ArrayLike | None = None,
    load: ArrayLike = (0.0, 0.0, -20.0),
    elbow: str | None = None,
    method: Method = "best",
    weighting: WeightingLike = None,
    ks: float = 0.1,
    max_iter: int = 2000,
) -> Scene:
    """The hand held still while the arm moves to lower the joint torques of a load.

    Primary: a [`PoseTask`][redik.PoseTask] holding the tip where it is at
    ``start``; secondary: the [`StaticTorqueTask`][redik.StaticTorqueTask] of ``load``
    (N, world axes) at the tip, resolved by ``method``. The view shows the
    start as a ghost, replays the self-motion, draws the load's arrow and,
    at the elbow in the final configuration, the secondary manipulability
    ellipsoid of the elbow position under the hand position (both
    [`PositionTask`][redik.PositionTask]), beside the full one of the elbow.
    """
    robot = viewer.robot
    tip_id = robot.frame_id(tip)
    tip = robot.model.frames[tip_id].name
    origin = "given"
    if start is None and robot.name in SELF_MOTION_STARTS:
        origin, start = "default start", SELF_MOTION_STARTS[robot.name]
    elif start is None:
        origin, start = "random start (seed 0)", robot.random_configuration(0)
    start = robot.configuration(start, "start")
    elbow = elbow or ELBOWS.get(robot.name) or _middle_frame(robot)
    robot.frame_id(elbow)
    force = _checks.vector(load, 3, "load")
    if not np.linalg.norm(force) > 0.0:
        raise InvalidInput("load must not be zero: the self-motion lowers the torques that it causes")
    hold = PoseTask(robot, tip, robot.frame_placement(start, tip))
    torque = StaticTorqueTask(robot, tip, force)
    result = solve(hold, torque, start, method=method, kp=1.0, ks=ks, weighting=weighting, max_iter=max_iter)
    final = result.q
    ellipsoid = elbow_ellipsoid(robot, tip, elbow, final)
    viewer.clear()
    viewer.target(hold.target)
    viewer.force(tip, force)
    viewer.play(result, fps=60)
    # After play: the label goes where the start stands out from the final pose (the elbow).
    viewer.ghosts([start], opacity=0.25, labels=["start"])
    scale = 0.3
    viewer.ellipsoid(ellipsoid, at=elbow, scale=scale)
    center = robot.frame_placement(final, elbow).translation
    reach = scale * ellipsoid.full_axes * ellipsoid.full_lengths
    direction = force / np.linalg.norm(force)
    arrow_tip = robot.frame_placement(final, tip).translation + ARROW_LENGTH * viewer.size * direction
    points = np.vstack(
        [
            frame_positions(robot, start),
            frame_positions(robot, final),
            center + reach.T,
            center - reach.T,
            arrow_tip,
        ]
    )
    viewer.fit(points, direction=SELF_MOTION_VIEW, margin=1.2)
    drift = float(np.max(result.history.primary))
    tau = [float(np.sqrt(2.0 * c)) for c in result.history.cost[[0, -1]]]
    newtons = float(np.linalg.norm(force))
    caption = (
        f"{robot.name}: the hand ({tip}) holds its pose while the arm lowers the joint torques of "
        f"a {newtons:g} N load (arrow): {method} projection, {result.iterations} iterations, "
        f"|τ| {tau[0]:.2f} → {tau[1]:.2f} N·m, largest pose error {drift:.1e} (m and rad: the norm "
        "of its SE(3) log). Purple ghost: the start; "
        "red ball and axes: the hand's target pose.\n"
        f"At {elbow}, {scale:g}× the manipulability ellipsoids of its position: orange, what it "
        f"can do while the hand keeps its position (rank {ellipsoid.lengths.size}); "
        f"blue, the full one of J_S (rank {ellipsoid.full_lengths.size})."
    )
    shown = [
        Shown("start", start, origin, tau[0]),
        Shown("final", final, f"redik {method}, ks={ks:g}", tau[1]),
    ]
    return Scene(f"redik: self-motion of {robot.name}", caption, shown, result)


def elbow_ellipsoid(robot: Robot, tip: str, elbow: str, q: np.ndarray) -> Ellipsoid:
    """The secondary ellipsoid of the elbow position while the tip position is the primary."""
    hand = PositionTask(robot, tip, robot.frame_placement(q, tip).translation)
    point = PositionTask(robot, elbow, robot.frame_placement(q, elbow).translation)
    return secondary_ellipsoid(hand, point, q)


def _middle_frame(robot: Robot) -> str:
    """The body frame of the middle joint of the chain: a stand-in for the elbow."""
    joint = max(1, robot.model.njoints // 2)
    for frame in robot.model.frames:
        if frame.parentJoint == joint and frame.type == pin.FrameType.BODY:
            return str(frame.name)
    return str(robot.model.names[joint])
