"""Talos on both feet reaches with its right hand: ``redik view talos --whole-body`` and notebook 05.

Four levels, highest first: both soles held where they stand
([`ContactTask`][redik.ContactTask]), the centre of mass held over the support
([`ComTask`][redik.ComTask] along x and y), the right hand following waypoints
([`PositionTask`][redik.PositionTask] and [`redik.trajectory.Waypoints`][redik.trajectory.Waypoints]), and the
joint torques against gravity lowered with what is left
([`GravityTorqueTask`][redik.GravityTorqueTask]). The controller runs at 200 Hz within the
position limits and the URDF's joint speeds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

import redik
from redik.trajectory import Waypoints
from redik.viewer.camera import frame_positions
from redik.viewer.scenes import Scene, Shown

FEET = ("left_sole_link", "right_sole_link")
HAND = "gripper_right_base_link"
HEAD = "head_2_link"
PERIOD = 0.005
"""The control period, s (200 Hz)."""
SEGMENT = 2.0
"""Seconds from one waypoint to the next."""
REACHES = ((0.25, -0.1, 0.1), (0.3, 0.1, 0.3), (0.2, -0.3, -0.2))
"""The waypoints, as offsets from where the hand starts (m, world axes): out, up and in, down and out."""
EFFORT_GAIN = 0.01
"""ks of the gravity torques; the levels above it take their whole correction each period."""
VIEW_DIRECTION = (1.3, -1.1, 0.5)
"""Camera direction: from the front, on the side of the right hand."""


def half_sitting() -> np.ndarray:
    """Talos's reference posture in example-robot-data, knees bent, shape (39,)."""
    from example_robot_data.robots_loader import ROBOTS

    return np.array(ROBOTS["talos"]().robot.q0)


@dataclass(frozen=True)
class Reach:
    """One run of the scene."""

    result: redik.TrackResult
    """The time series; levels: contacts, centre of mass, hand, then the gravity torques if any."""
    points: list[np.ndarray]
    """The waypoints of the hand, the start and the end included (where it starts)."""
    trajectory: Waypoints
    """The hand's trajectory through them."""


def standing_reach(
    robot: redik.Robot,
    q0: ArrayLike,
    *,
    reaches: Sequence[ArrayLike] = REACHES,
    method: redik.Method = "best",
    effort: bool = True,
    segment: float = SEGMENT,
) -> Reach:
    """Track the hand through ``q0``'s hand position plus each of ``reaches``, and back.

    Args:
        robot: Talos (``redik.load("talos")``), or any robot with the frames
            `FEET` and `HAND` on a floating base.
        q0: the standing start, such as [`half_sitting`][redik.experiments.whole_body.half_sitting].
        reaches: offsets of the waypoints from the hand's start, m.
        method: the null-space method of every level below the contacts.
        effort: whether to add the gravity torques as the lowest level.
        segment: seconds from one waypoint to the next.
    """
    q0 = robot.configuration(q0, "q0")
    contacts = redik.ContactTask(robot, list(FEET), q0)
    balance = redik.ComTask(robot, robot.kinematics(q0).com()[:2], axes="xy")
    start = robot.frame_placement(q0, HAND).translation
    hand = redik.PositionTask(robot, HAND, start)
    points = [start, *(start + np.asarray(offset, dtype=float) for offset in reaches), start]
    trajectory = Waypoints(points, segment * np.arange(len(points)))
    levels: list[redik.Task] = [contacts, balance, hand]
    if effort:
        levels.append(redik.GravityTorqueTask(robot))
    limits = [redik.PositionLimit(robot), redik.VelocityLimit(robot, PERIOD)]
    stack = redik.Stack(levels, method=method, ks=[1.0, 1.0, EFFORT_GAIN][: len(levels) - 1], limits=limits)
    return Reach(redik.track(stack, {hand: trajectory}, q0, PERIOD), points, trajectory)


def farthest(reach: Reach, q0: np.ndarray) -> int:
    """The index of the configuration whose pelvis is farthest from where it starts."""
    return int(np.argmax(np.linalg.norm(reach.result.q[:, :3] - q0[:3], axis=1)))


def whole_body_view(viewer: redik.Viewer, reach: Reach | None = None) -> Scene:
    """A run replayed, with its waypoints and two ghosts: the start and the farthest lean.

    ``reach`` is a run of [`standing_reach`][] from [`half_sitting`][];
    by default, the best projection's through [`REACHES`][redik.experiments.whole_body.REACHES].

    Raises:
        InvalidInput: the viewer's robot is not Talos (it lacks the feet and hand frames).
    """
    robot = viewer.robot
    floating = robot.model.joints[1].shortname() == "JointModelFreeFlyer"
    if not ({*FEET, HAND, HEAD} <= set(robot.frame_names) and floating):
        raise redik.InvalidInput(
            f"--whole-body needs Talos on its free-flyer (redik view talos), got {robot!r}"
        )
    q0 = half_sitting()
    reach = standing_reach(robot, q0) if reach is None else reach
    result = reach.result
    lean = farthest(reach, q0)
    gravity = redik.GravityTorqueTask(robot)

    def shown(label: str, index: int, source: str) -> Shown:
        q = result.q[index]
        return Shown(label, q, source, float(np.linalg.norm(gravity.residual(q))))

    worst = 1000.0 * result.errors[:, :3].max(axis=0)
    configurations = [
        shown("start", 0, "half-sitting, example-robot-data's reference posture"),
        shown("lean", lean, f"t = {lean * PERIOD:.2f} s, the pelvis farthest from its start"),
        shown(
            "end", len(result.q) - 1, f"t = {(len(result.q) - 1) * PERIOD:.2f} s, the hand back at its start"
        ),
    ]
    viewer.clear()
    viewer.ghosts([q0, result.q[lean]])
    viewer.play(result.q[::5], fps=40)
    for index, point in enumerate(reach.points[1:-1]):
        viewer.target(point, radius=0.025, name=f"waypoint {index}")
    viewer.fit(
        np.vstack([frame_positions(robot, q) for q in result.q[::100]]), direction=VIEW_DIRECTION, margin=1.1
    )
    caption = (
        "Talos on both feet, its centre of mass over the support, its right hand through the waypoints "
        f"(red) at {1 / PERIOD:.0f} Hz; gravity torques lowered by {result.method} projection.\n"
        f"Ghosts: the start (purple) and t = {lean * PERIOD:.1f} s (brown). Worst errors: feet "
        f"{worst[0]:.3f} mm, centre of mass {worst[1]:.3f} mm, hand {worst[2]:.3f} mm."
    )
    return Scene("redik: Talos reaches", caption, configurations)
