"""``redik ros --demo``: the node drives the Panda past a sphere on fake hardware; the viewer replays it.

The node and `redik.ros.hardware.FakeHardware` run in this process, in
a ROS domain of its own, with the parameters of docs/ros.md: the hand is sent
30 cm to the right (a ``~/target_point``) past a sphere set in its forearm's
way, every pair kept 2 cm apart. The joint states the hardware published are
then replayed by `redik.Viewer`, with the sphere and the segments between the
closest points of the pairs within the influence distance; the still is the
moment of closest approach.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import (
    Collisions,
    JointCentringTask,
    Obstacle,
    PositionLimit,
    PositionTask,
    Robot,
    Stack,
    VelocityLimit,
    load,
    track,
)
from .._paths import output_file
from ..errors import RedikError, ViewerError
from ..trajectory import Waypoints

TIP = "panda_hand_tcp"
Q0 = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
"""Where the fake hardware starts: the elbow up, the hand in front of the base."""
SHIFT = np.array([0.0, -0.3, 0.0])
"""The hand's target, from where it starts (m, base axes)."""
SPHERE = (np.array([0.55, -0.22, 0.55]), 0.05)
"""The sphere's centre (m, base frame) and radius: in the forearm's way (docs/ros.md's parameters file)."""
MARGIN, INFLUENCE = 0.02, 0.10
RATE = 200.0
FPS = 30.0
DEADLINE = 120.0
"""Seconds the run may take before the demonstration gives up: generous, never a measure of speed."""
VIEW_DIRECTION = (-0.3, -1.0, 0.5)
"""Camera direction: from the arm's right and a little above, where its wrist passes the sphere."""


def demo(screenshot: str | None = None, html: str | None = None) -> str:
    """Run the demonstration; write the replay's picture and page if asked; return what happened, in words.

    Raises:
        ViewerError: ``screenshot`` without Chromium.
        RedikError: the run did not reach its target within `DEADLINE`.
    """
    picture = None if screenshot is None else output_file(screenshot, "--screenshot")
    page = None if html is None else output_file(html, "--html")
    if picture is not None:
        from ..viewer.browser import find_chromium

        if find_chromium() is None:
            raise ViewerError(
                "--screenshot needs Chromium: install it (apt-get install chromium) or set REDIK_CHROMIUM"
            )
    robot = load("panda", tip=TIP)
    goal = robot.frame_placement(Q0, TIP).translation + SHIFT
    states = run(robot, goal)
    free = unobstructed(robot, states[0], goal)
    sphere = Obstacle.sphere(SPHERE[0], SPHERE[1], name="sphere")
    watch = Collisions(robot, sphere, MARGIN, INFLUENCE, self_collisions=False, allow_start_in_collision=True)
    clearance = _clearance(watch, states)
    # The moment the arm would be deepest in the sphere without avoidance; the run passes it then.
    deepest = min(int(np.argmin(_clearance(watch, free))), len(states) - 1)
    error = float(np.linalg.norm(robot.frame_placement(states[-1], TIP).translation - goal))
    inside = -1000.0 * _clearance(watch, free)[deepest]
    caption = (
        f"redik ros drives the Panda's hand 30 cm to its right past a {100 * SPHERE[1]:g} cm sphere, on "
        f"fake hardware at {RATE:g} Hz (best projection, joint centring, the URDF's limits, a "
        f"{1000 * MARGIN:g} mm margin). At {deepest / RATE:.2f} s the arm passes it "
        f"{1000 * clearance[deepest]:.1f} mm away; the grey ghost, the same motion without avoidance, is "
        f"{inside:.0f} mm inside it. The closest pair of the run is {1000 * clearance.min():.1f} mm apart; "
        f"at the end the hand is {1000 * error:.3f} mm from its target (red).\nReplayed from the "
        f"{len(states)} joint states the hardware published; segments: the pairs within 10 cm, red at the "
        "margin, green at the influence distance."
    )
    summary = [caption.replace("\n", " ")]
    if picture is not None or page is not None:
        summary += _replay(robot, states, free[deepest], sphere, watch, goal, deepest, caption, picture, page)
    return "\n".join(summary)


def unobstructed(robot: Robot, q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The configurations (n, nq) of the node's motion from q to the point ``goal`` without the sphere.

    By redik alone, with the node's defaults: the same minimum-jerk motion of
    the hand at 0.25 m/s, kp = 50/s, joint centring at ks = 1/s, the URDF's
    position and velocity limits, at `RATE`.
    """
    dt = 1.0 / RATE
    start = robot.frame_placement(q, TIP).translation
    hand = PositionTask(robot, TIP, start)
    limits = [PositionLimit(robot), VelocityLimit(robot, dt)]
    stack = Stack([hand, JointCentringTask(robot)], kp=50.0 * dt, ks=1.0 * dt, limits=limits)
    duration = float(np.linalg.norm(goal - start)) / 0.25
    return track(stack, Waypoints([start, goal], [0.0, duration]), q, dt, duration).q


def _clearance(watch: Collisions, configurations: np.ndarray) -> np.ndarray:
    """The least distance (m) of any pair at each configuration."""
    robot = watch.robot
    return np.array([watch.pairs.signed_distances(robot.kinematics(q)).min() for q in configurations])


def run(robot: Robot, goal: np.ndarray) -> np.ndarray:
    """The node and the fake hardware over ROS 2: the joint states (n, 7) published from the target on."""
    import rclpy
    from geometry_msgs.msg import PointStamped
    from rclpy.signals import SignalHandlerOptions

    from .executors import executor
    from .hardware import FakeHardware
    from .node import ControllerNode

    assert robot.urdf_path is not None
    context = rclpy.Context()
    domain = 1 + (os.getpid() + 33) % 100
    rclpy.init(context=context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = ControllerNode(
            {
                "robot_description": Path(robot.urdf_path).read_text(),
                # The folder that holds example-robot-data/, which the URDF's package:// paths name.
                "package_dirs": [str(Path(robot.package_dirs[0]).parents[1])],
                "tip": TIP, "rate": RATE, "margin": MARGIN, "influence": INFLUENCE,
                "obstacle_names": ["sphere"],
                "obstacles.sphere.type": "sphere", "obstacles.sphere.position": SPHERE[0].tolist(),
                "obstacles.sphere.radius": SPHERE[1],
            },
            context=context,
        )  # fmt: skip
        hardware = FakeHardware(robot.joint_names, Q0, rate=RATE, record=True, context=context)
        spinner = executor("events", context)
        spinner.add_node(node)
        spinner.add_node(hardware)
        _spin_until(spinner, node, "reached")
        target = PointStamped()
        target.header.frame_id = "panda_link0"
        target.point.x, target.point.y, target.point.z = goal.tolist()
        sent = node.get_clock().now().nanoseconds * 1e-9
        node.create_publisher(PointStamped, "/redik/target_point", 10).publish(target)
        _spin_until(spinner, node, "moving")
        _spin_until(spinner, node, "reached")
        # A second more, held at the target, as the tracking error dies out.
        reached = len(hardware.states)
        end = time.monotonic() + DEADLINE
        while len(hardware.states) < reached + RATE and time.monotonic() < end:
            spinner.spin_once(timeout_sec=0.01)
        states = np.array([q for stamp, q in hardware.states if stamp >= sent])
        spinner.shutdown()
        node.destroy_node()
        hardware.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return states


def _spin_until(spinner: Any, node: Any, state: str) -> None:
    end = time.monotonic() + DEADLINE
    while node.status().values["state"] != state:
        if time.monotonic() > end:
            raise RedikError(f"the demonstration gave up waiting for the status {state!r}")
        spinner.spin_once(timeout_sec=0.01)


def _replay(
    robot: Robot,
    states: np.ndarray,
    ghost: np.ndarray,
    sphere: Obstacle,
    watch: Collisions,
    goal: np.ndarray,
    still: int,
    caption: str,
    picture: Path | None,
    page: Path | None,
) -> list[str]:
    from ..viewer import Viewer
    from ..viewer.camera import frame_positions

    # About FPS frames a second, in real time: the still at the frame of the state ``still``.
    step = max(1, round(RATE / FPS))
    frames, fps = states[::step], RATE / step
    with Viewer(robot) as viewer:
        viewer.obstacles(sphere)
        viewer.ghosts([ghost], opacity=0.3, colors=["#8c8c99"])
        viewer.target(goal, name="target")
        viewer.clearance(watch, frames[0])
        viewer.play(frames, fps=fps)
        corners = SPHERE[0] + SPHERE[1] * np.vstack([np.eye(3), -np.eye(3)])
        points = np.vstack([frame_positions(robot, q) for q in (states[0], states[still], states[-1], ghost)])
        # Room under the base for the caption, which covers the bottom of the page.
        below = points[0] - [0.0, 0.0, 0.3]
        viewer.fit(np.vstack([points, corners, below]), direction=VIEW_DIRECTION, margin=1.1)
        written = []
        if page is not None:
            written.append(f"wrote {viewer.save(page, 'redik ros: the Panda past a sphere', caption)}")
        if picture is not None:
            written.append(f"wrote {viewer.screenshot(picture, caption=caption, at=(still // step) / fps)}")
    return written
