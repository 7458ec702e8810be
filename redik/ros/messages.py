"""ROS messages in and out: targets from PoseStamped and PointStamped, commands, diagnostics, markers."""

from __future__ import annotations

import array
import colorsys
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PointStamped, PoseStamped
from std_msgs.msg import ColorRGBA, Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from .plan import BadMessage, Plan
from .settings import ObstacleSpec

if TYPE_CHECKING:
    from ..model.collision import Distances


def _frame(frame_id: str, expected: str) -> None:
    if frame_id not in ("", expected):
        raise BadMessage(
            "frame",
            f"it is in frame {frame_id!r}; targets must be in the base frame {expected!r} (or name none)",
        )


def _finite(values: Sequence[float], what: str) -> np.ndarray:
    array_ = np.array(values, dtype=float)
    if not np.all(np.isfinite(array_)):
        raise BadMessage("not_finite", f"its {what} {array_.tolist()} is not finite")
    return array_


def pose_target(message: PoseStamped, plan: Plan) -> pin.SE3:
    """The world placement that a PoseStamped in the base frame asks for; the quaternion is normalised.

    Raises:
        BadMessage: another frame, a value that is not finite, a zero quaternion.
    """
    _frame(message.header.frame_id, plan.frame)
    pose = message.pose
    position = _finite((pose.position.x, pose.position.y, pose.position.z), "position")
    quaternion = _finite(
        (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w), "orientation"
    )
    norm = float(np.linalg.norm(quaternion))
    if norm < 1e-6:
        raise BadMessage("quaternion", "its orientation is the zero quaternion, which is no rotation")
    x, y, z, w = quaternion / norm
    return plan.to_world(pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), position))


def point_target(message: PointStamped, plan: Plan) -> np.ndarray:
    """The world point (3,) that a PointStamped in the base frame asks for.

    Raises:
        BadMessage: another frame, a value that is not finite.
    """
    _frame(message.header.frame_id, plan.frame)
    point = _finite((message.point.x, message.point.y, message.point.z), "point")
    return plan.to_world(pin.SE3(np.eye(3), point)).translation.copy()


def position_command(positions: np.ndarray) -> Float64MultiArray:
    """Joint positions for ros2_control's forward command controller, in the chain's order."""
    return Float64MultiArray(data=array.array("d", positions.tolist()))


def trajectory_command(
    names: Sequence[str], positions: np.ndarray, velocities: np.ndarray, dt: float
) -> JointTrajectory:
    """One point, ``dt`` from now: the positions to be at then and the velocities to pass them with."""
    seconds = int(dt)
    point = JointTrajectoryPoint(
        positions=array.array("d", positions.tolist()),
        velocities=array.array("d", velocities.tolist()),
        time_from_start=Duration(sec=seconds, nanosec=round((dt - seconds) * 1e9)),
    )
    return JointTrajectory(joint_names=list(names), points=[point])


LEVELS = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}


@dataclass(frozen=True)
class Status:
    """What ``~/status`` says: a level, a one-line message, and named values."""

    level: str
    """``ok``, ``warn`` or ``error``."""
    message: str
    values: dict[str, str]


def status_message(status: Status, name: str, hardware: str, stamp: object) -> DiagnosticArray:
    """A diagnostic_msgs/DiagnosticArray of one DiagnosticStatus."""
    entry = DiagnosticStatus(
        level=LEVELS[status.level],
        name=name,
        message=status.message,
        hardware_id=hardware,
        values=[KeyValue(key=key, value=value) for key, value in status.values.items()],
    )
    message = DiagnosticArray(status=[entry])
    message.header.stamp = stamp
    return message


def status_values(message: DiagnosticArray) -> tuple[int, str, dict[str, str]]:
    """The level, message and values of the first status of a DiagnosticArray (for its readers)."""
    entry = message.status[0]
    return ord(entry.level), entry.message, {pair.key: pair.value for pair in entry.values}


OBSTACLE_COLOR = ColorRGBA(r=0.55, g=0.55, b=0.62, a=0.6)


def markers(
    plan: Plan, near: Distances | None, margin: float, influence: float, stamp: object
) -> MarkerArray:
    """The obstacles (namespace ``obstacles``) and segments between pairs' closest points (``clearance``).

    Everything is in the base frame. A segment is red at the margin, green
    at the influence distance; with no pair within it the segments are deleted.
    """
    items: list[Marker] = []
    for index, spec in enumerate(plan.settings.obstacles):
        items.extend(_obstacle_markers(spec, index))
    segments = Marker(ns="clearance", id=0, type=Marker.LINE_LIST, action=Marker.DELETE)
    if near is not None and len(near.pair):
        to_base = plan.base_placement.inverse()
        segments.action = Marker.ADD
        segments.scale.x = 0.004
        segments.pose.orientation.w = 1.0
        for first, second, distance in zip(near.point1, near.point2, near.distance.tolist(), strict=True):
            color = _clearance_color(distance, margin, influence)
            for point in (first, second):
                x, y, z = (to_base.act(point)).tolist()
                segments.points.append(Point(x=x, y=y, z=z))
                segments.colors.append(color)
    items.append(segments)
    for item in items:
        item.header.frame_id = plan.frame
        item.header.stamp = stamp
    return MarkerArray(markers=items)


def _clearance_color(distance: float, margin: float, influence: float) -> ColorRGBA:
    fraction = float(np.clip((distance - margin) / (influence - margin), 0.0, 1.0))
    red, green, blue = colorsys.hsv_to_rgb(fraction / 3.0, 0.9, 0.9)
    return ColorRGBA(r=red, g=green, b=blue, a=1.0)


def _obstacle_markers(spec: ObstacleSpec, index: int) -> list[Marker]:
    """An obstacle as RViz draws it: a capsule is a cylinder with a ball at each end."""
    base = Marker(ns="obstacles", id=4 * index, action=Marker.ADD, color=OBSTACLE_COLOR, text=spec.name)
    base.pose.position.x, base.pose.position.y, base.pose.position.z = spec.position
    orientation = base.pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = spec.orientation
    if spec.type == "sphere":
        base.type = Marker.SPHERE
        base.scale.x = base.scale.y = base.scale.z = 2.0 * spec.radius
        return [base]
    if spec.type == "box":
        base.type = Marker.CUBE
        base.scale.x, base.scale.y, base.scale.z = spec.size
        return [base]
    if spec.type == "mesh":
        base.type = Marker.MESH_RESOURCE
        base.mesh_resource = spec.mesh if "://" in spec.mesh else f"file://{os.path.abspath(spec.mesh)}"
        base.scale.x = base.scale.y = base.scale.z = spec.scale
        return [base]
    base.type = Marker.CYLINDER
    base.scale.x = base.scale.y = 2.0 * spec.radius
    base.scale.z = spec.length
    x, y, z, w = spec.orientation
    axis = pin.Quaternion(w, x, y, z).toRotationMatrix()[:, 2]
    ends = []
    for end, sign in ((1, 1.0), (2, -1.0)):
        ball = Marker(
            ns="obstacles", id=4 * index + end, type=Marker.SPHERE, action=Marker.ADD, color=OBSTACLE_COLOR
        )
        centre = np.array(spec.position) + sign * 0.5 * spec.length * axis
        ball.pose.position.x, ball.pose.position.y, ball.pose.position.z = centre.tolist()
        ball.pose.orientation.w = 1.0
        ball.scale.x = ball.scale.y = ball.scale.z = 2.0 * spec.radius
        ends.append(ball)
    return [base, *ends]
