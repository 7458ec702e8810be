"""What the settings build on the robot: its chain of joints, the limits, the secondary, the controller.

This module knows nothing of ROS either: it turns `redik.ros.settings.Settings`
into redik's objects (`redik.Stack`, `redik.Controller`,
`redik.VelocityLimit`, `redik.Collisions`...), and joint
names with positions into configurations. Targets and obstacles arrive in the
base frame; redik works in the model's world, which the base frame is fixed in
(the joints above it are locked).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal, TypeAlias

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import (
    ClearanceTask,
    Collisions,
    Controller,
    InvalidInput,
    JointCentringTask,
    Limit,
    Obstacle,
    PoseTask,
    PositionLimit,
    PositionTask,
    PostureTask,
    Robot,
    Stack,
    StaticTorqueTask,
    Task,
    VelocityLimit,
)
from ..trajectory import Sample, Waypoints
from .settings import ObstacleSpec, Settings

Kind: TypeAlias = Literal["pose", "point"]
"""A target is a placement of the tip (``pose``) or the position of its origin (``point``)."""
Goal: TypeAlias = "pin.SE3 | np.ndarray"
"""A pose target (SE3) or a point target (3,), in the world."""


class BadMessage(InvalidInput):
    """A message the node ignores, with the reason; ``kind`` says which sort of fault it is."""

    def __init__(self, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.kind = kind


class Chain:
    """The chain's joints, in the URDF's order: configurations from joint states, positions for commands.

    Every joint must have one coordinate (revolute or prismatic; a
    continuous joint has two, a cosine and a sine, and is refused) and
    none may mimic another.

    Raises:
        InvalidInput: a joint the node cannot drive.
    """

    def __init__(self, robot: Robot) -> None:
        if robot.mimic_joints:
            raise InvalidInput(
                f"redik ros does not drive mimic joints ({', '.join(robot.mimic_joints)}): "
                "end the chain (tip) before them"
            )
        for joint, name in zip(robot.model.joints[1:], robot.joint_names, strict=True):
            if joint.nq != 1 or joint.nv != 1:
                raise InvalidInput(
                    f"redik ros drives joints of one coordinate (revolute, prismatic); {name} is a "
                    f"{joint.shortname()} with {joint.nq} coordinates"
                )
        self.robot = robot
        self.names = tuple(robot.joint_names)
        """The chain's joint names, base to tip: the order of every command."""
        self.coordinates = np.array([joint.idx_q for joint in robot.model.joints[1:]], dtype=np.int64)
        """(n,) the q coordinate of each joint."""
        self._orders: dict[tuple[str, ...], np.ndarray] = {}

    def configuration(self, names: Sequence[str], positions: ArrayLike) -> np.ndarray:
        """The configuration (nq,) that joint states name: matched by name, in any order, extra names ignored.

        Raises:
            BadMessage: names and positions differ in number, a name repeats,
                a joint of the chain is missing, or a position is not finite.
        """
        values = np.asarray(positions, dtype=float)
        key = tuple(names)
        if values.shape != (len(key),):
            raise BadMessage(
                "lengths", f"it names {len(key)} joints but gives {values.size} positions: give one for each"
            )
        order = self._orders.get(key)
        if order is None:
            order = self._order(key)
        chosen = values[order]
        if not np.all(np.isfinite(chosen)):
            bad = int(np.flatnonzero(~np.isfinite(chosen))[0])
            raise BadMessage("not_finite", f"the position of {self.names[bad]} is {chosen[bad]}")
        q = np.zeros(self.robot.nq)
        q[self.coordinates] = chosen
        return q

    def _order(self, key: tuple[str, ...]) -> np.ndarray:
        if len(set(key)) != len(key):
            repeated = next(name for name in key if key.count(name) > 1)
            raise BadMessage("duplicate", f"it names {repeated} twice")
        missing = [name for name in self.names if name not in key]
        if missing:
            unknown = [name for name in key if name not in self.names]
            named = f"; it names {', '.join(unknown[:4])}, which the chain has not" if unknown else ""
            raise BadMessage(
                "unknown" if unknown else "missing",
                f"it lacks the chain's joints {', '.join(missing)}{named} "
                f"(the chain: {', '.join(self.names)})",
            )
        order = np.array([key.index(name) for name in self.names], dtype=np.int64)
        # A publisher sends one order of names for good; a bounded cache still guards against churn.
        if len(self._orders) < 64:
            self._orders[key] = order
        return order

    def positions(self, q: np.ndarray) -> np.ndarray:
        """(n,) each joint's position at q, in `names` order."""
        return q[self.coordinates]


def base_frame(robot: Robot, base: str) -> tuple[str, pin.SE3]:
    """The frame that targets and obstacles are given in, and where it is in the world.

    ``base`` names it; empty, it is the URDF's root link.

    Raises:
        FrameNotFound: ``base`` is not a frame of the robot.
    """
    if base:
        frame = robot.model.frames[robot.frame_id(base)].name
    else:
        frame = next(f.name for f in robot.model.frames if f.type == pin.FrameType.BODY)
    # The joints above the base are locked: the frame is where it is at any configuration.
    return frame, robot.frame_placement(robot.neutral(), frame)


class Plan:
    """The settings built on the robot: the limits, the secondary task and the options of every stack.

    Args:
        robot: the robot, its chain cut at the settings' base and tip.
        settings: the checked parameters.
        start: the configuration the node started at (nq,), the posture
            secondary's reference when ``posture`` is empty.

    Raises:
        RedikError: a setting that does not fit the robot (a frame it has
            not, limits of the wrong length, an obstacle mesh that cannot be
            read, no collision geometry...).
    """

    def __init__(self, robot: Robot, settings: Settings, start: np.ndarray) -> None:
        self.robot = robot
        self.settings = settings
        self.chain = Chain(robot)
        self.tip = robot.model.frames[robot.frame_id(settings.tip)].name
        self.frame, self.base_placement = base_frame(robot, settings.base)
        self.obstacles = [obstacle(spec, self.base_placement) for spec in settings.obstacles]
        self.limits: list[Limit] = []
        if settings.position_limits:
            self.limits.append(PositionLimit(robot))
        self.limits.append(
            VelocityLimit(
                robot,
                settings.dt,
                _per_joint(settings.velocity_limits, robot.nv, "velocity_limits"),
                _per_joint(settings.acceleration_limits, robot.nv, "acceleration_limits"),
            )
        )
        self.collisions: Collisions | None = None
        if self.obstacles or settings.self_collisions:
            # A rounding step may leave a pair a hair inside the margin: the damper pushes it out.
            self.collisions = Collisions(
                robot, self.obstacles, settings.margin, settings.influence,
                self_collisions=settings.self_collisions, allow_start_in_collision=True,
            )  # fmt: skip
            self.limits.append(self.collisions)
        self.secondary = self._secondary(start)

    def _secondary(self, start: np.ndarray) -> Task | None:
        settings, robot = self.settings, self.robot
        if settings.secondary == "posture":
            return PostureTask(robot, settings.posture or start)
        if settings.secondary == "joint_centring":
            return JointCentringTask(robot)
        if settings.secondary == "static_torque":
            force = self.base_placement.rotation @ np.array(settings.load)
            return StaticTorqueTask(robot, self.tip, force)
        if settings.secondary == "clearance":
            return ClearanceTask(
                robot, self.obstacles, settings.influence, self_collisions=settings.self_collisions
            )
        return None

    def controller(self, kind: Kind, reference: Reference) -> Controller:
        """A `redik.Controller` whose primary moves the tip to the reference's target."""
        settings, robot = self.settings, self.robot
        target = reference(reference.time).target
        primary: Task = (
            PoseTask(robot, self.tip, target) if kind == "pose" else PositionTask(robot, self.tip, target)
        )
        tasks = [primary] if self.secondary is None else [primary, self.secondary]
        stack = Stack(
            tasks, method=settings.method, kp=settings.kp * settings.dt, ks=settings.ks * settings.dt,
            damping=settings.damping, limits=self.limits,
        )  # fmt: skip
        return Controller(stack, settings.dt, reference)

    def hand(self, q: np.ndarray, kind: Kind) -> Goal:
        """Where the tip is at q: its placement, or its origin (3,)."""
        placement = self.robot.frame_placement(q, self.tip)
        return placement if kind == "pose" else placement.translation.copy()

    def to_world(self, placement: pin.SE3) -> pin.SE3:
        """A placement given in the base frame, in the world."""
        return self.base_placement * placement

    def duration(self, origin: Goal, goal: Goal) -> float:
        """How long the motion from ``origin`` to ``goal`` takes at the set speeds (a period at least)."""
        settings = self.settings
        if isinstance(goal, pin.SE3) and isinstance(origin, pin.SE3):
            distance = float(np.linalg.norm(goal.translation - origin.translation))
            angle = float(np.linalg.norm(pin.log3(origin.rotation.T @ goal.rotation)))
        else:
            distance, angle = float(np.linalg.norm(np.asarray(goal) - np.asarray(origin))), 0.0
        return max(distance / settings.linear_speed, angle / settings.angular_speed, settings.dt)

    def errors(self, q: np.ndarray, goal: Goal) -> tuple[float, float]:
        """The tip's distance (m) and angle (rad, 0 for a point) from the goal at q."""
        placement = self.robot.frame_placement(q, self.tip)
        if isinstance(goal, pin.SE3):
            angle = float(np.linalg.norm(pin.log3(placement.rotation.T @ goal.rotation)))
            return float(np.linalg.norm(placement.translation - goal.translation)), angle
        return float(np.linalg.norm(placement.translation - goal)), 0.0

    def at_position_limits(self, q: np.ndarray) -> list[str]:
        """The joints at (within 1e-4 of) one of their position limits at q."""
        robot, chain = self.robot, self.chain
        near = (q <= robot.lower + 1e-4) | (q >= robot.upper - 1e-4)
        return [name for name, on in zip(chain.names, near[chain.coordinates].tolist(), strict=True) if on]


def _per_joint(values: tuple[float, ...], nv: int, name: str) -> np.ndarray | None:
    if not values:
        return None
    if len(values) == 1:
        return np.full(nv, values[0])
    if len(values) != nv:
        raise InvalidInput(
            f"{name} must have one value or {nv}, one per joint of the chain; got {len(values)}"
        )
    return np.array(values)


def obstacle(spec: ObstacleSpec, base_placement: pin.SE3) -> Obstacle:
    """The `redik.Obstacle` a spec describes, placed in the world."""
    x, y, z, w = spec.orientation
    pose = base_placement * pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), np.array(spec.position))
    if spec.type == "sphere":
        return Obstacle.sphere(pose.translation, spec.radius, name=spec.name)
    if spec.type == "box":
        return Obstacle.box(pose, spec.size, name=spec.name)
    if spec.type == "capsule":
        return Obstacle.capsule(pose, spec.radius, spec.length, name=spec.name)
    return Obstacle.mesh(spec.mesh, pose, scale=spec.scale, name=spec.name)


class Reference:
    """The target in time: a minimum-jerk motion from where the tip was to the goal, then the goal, at rest.

    A `redik.Controller` follows it (it is a trajectory callable
    ``t -> (target, velocity)``); `move` starts a new motion, so that
    one controller, and the previous step its acceleration limit reads,
    serves every target of one kind.

    Args:
        goal: where the target is, at rest.
        time: the controller's time now, s.
    """

    def __init__(self, goal: Goal, time: float) -> None:
        self.goal = goal
        self.time = time
        self.end = time
        self._motion: Waypoints | None = None
        self._rest = np.zeros(6 if isinstance(goal, pin.SE3) else 3)

    def move(self, origin: Goal, goal: Goal, time: float, duration: float) -> None:
        """Go from ``origin`` at ``time`` to ``goal``, ``duration`` seconds later."""
        self._motion = Waypoints([origin, goal], [time, time + duration])
        self.goal, self.time, self.end = goal, time, time + duration
        self._rest = np.zeros(6 if isinstance(goal, pin.SE3) else 3)

    def __call__(self, time: float) -> Sample:
        """The target and its velocity at ``time``: the motion's, or the goal at rest after it."""
        if self._motion is None or time >= self.end:
            return Sample(self.goal, self._rest)
        return self._motion(max(time, self.time))

    def finished(self, time: float) -> bool:
        """Whether the motion is over at ``time``."""
        return time >= self.end or math.isclose(time, self.end)
