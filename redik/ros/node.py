"""redik's controller as a ROS 2 node: joint states and targets in, joint commands and diagnostics out.

At each period (``rate`` Hz) the node runs one `redik.Controller.update`
from the configuration it last commanded, integrates the step and publishes
it: a reference that position-controlled joints track, seeded from the
measured joint states when the node starts and whenever it resumes. A new
target starts a minimum-jerk motion (`redik.trajectory.Waypoints`)
from where the hand is; the controller tracks it with its feed-forward
velocity, then holds the target while the secondary spends the redundancy.

Nothing is commanded before joint states arrive, nor while they are older
than ``state_timeout`` (the arm keeps its last command), nor while ``~/hold``
holds it. A message that cannot be used is logged once per kind of fault and
ignored; an error of the controller holds the arm and is reported in
``~/status`` until a new target, a parameter change or ``~/resume``.
"""

from __future__ import annotations

import collections
import math
import time
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseStamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from .. import Controller, RedikError, Robot, Step, load_string
from . import messages
from .plan import BadMessage, Chain, Goal, Kind, Plan, Reference
from .settings import OBSTACLE_FIELDS, PARAMETERS, Settings, obstacle_parameter

# How long the error to a target must stop falling before the node calls it unreachable, s.
STALL_WINDOW = 0.5
# ... and by how much it must fall over that window to count as progress.
PROGRESS = 0.01


class PeriodTiming(NamedTuple):
    """When one period that published a command ran (``record_timings=True``)."""

    wake: int
    """The timer callback's start, ``time.perf_counter_ns()``."""
    done: int
    """When the command was handed to the middleware, ``time.perf_counter_ns()``."""
    stamp: int
    """The header stamp of the joint state the step started from, ns of the node's clock."""
    received: int
    """When that joint state arrived, ns of the node's clock."""
    published: int
    """When the command was published, ns of the node's clock."""


class ControllerNode(Node):
    """A ROS 2 node that runs `redik.Controller` on joint states and publishes joint commands.

    Its parameters are `redik.ros.settings.PARAMETERS` and, for each
    name of ``obstacle_names``, ``obstacles.NAME.*``
    (`redik.ros.settings.OBSTACLE_FIELDS`); docs/ros.md describes
    them, its topics and its services.

    Args:
        parameters: parameter values by name, laid over those of the
            command line and parameter files (``--ros-args --params-file``).
        node_name: the node's name (``~/status`` is ``/<node_name>/status``).
        record_timings: keep a `PeriodTiming` of every period that
            publishes, in `timings` (for ``redik ros --bench``).
        **options: passed on to ``rclpy.node.Node`` (``context``, ``namespace``, ``cli_args``...).

    Raises:
        RedikError: a parameter has a bad value, or the robot_description
            parameter cannot be loaded.
    """

    def __init__(
        self,
        parameters: Mapping[str, Any] | None = None,
        *,
        node_name: str = "redik",
        record_timings: bool = False,
        **options: Any,
    ) -> None:
        overrides = [*options.pop("parameter_overrides", [])]
        overrides += [Parameter(name, value=value) for name, value in (parameters or {}).items()]
        super().__init__(node_name, parameter_overrides=overrides, **options)
        self.robot: Robot | None = None
        """The robot, once its description is loaded."""
        self._chain: Chain | None = None
        try:
            self._values = self._declare()
            self.settings = Settings.parse(self._values)
            """The parameters in force."""
            if self.settings.robot_description:
                self._load(self.settings.robot_description)
        except RedikError:
            self.destroy_node()
            raise
        self.timings: list[PeriodTiming] | None = [] if record_timings else None
        """The periods that published, with ``record_timings``; else ``None``."""
        self._plan: Plan | None = None
        self._pending: tuple[Settings, Plan | None] | None = None
        self._target: tuple[Kind, Goal] | None = None
        self._controller: Controller | None = None
        self._reference: Reference | None = None
        self._kind: Kind = "pose"
        self._step: Step | None = None
        self._start: np.ndarray | None = None
        self._q: np.ndarray | None = None
        self._measured: np.ndarray | None = None
        self._received = 0
        self._stamp = 0
        self._ticks = 0
        self._stale = False
        self._held = False
        self._reseed = False
        self._fault: str | None = None
        self._told: set[tuple[str, str]] = set()
        self._ignored: collections.Counter[str] = collections.Counter()
        # The scaled errors at the last reports after a motion, to tell a stalled arm.
        self._errors: collections.deque[float] = collections.deque(
            maxlen=max(2, round(STALL_WINDOW * self.settings.status_rate) + 1)
        )
        self._unreachable: str | None = None
        self._connect()
        self.add_on_set_parameters_callback(self._on_set)

    # -- set-up ---------------------------------------------------------------------------------

    def _declare(self) -> dict[str, Any]:
        def declare(name: str, default: Any, description: str, read_only: bool) -> Any:
            descriptor = ParameterDescriptor(
                description=description, read_only=read_only, dynamic_typing=True
            )
            return self.declare_parameter(name, default, descriptor).value

        values = {
            item.name: declare(item.name, item.default, item.description, item.read_only)
            for item in PARAMETERS
        }
        names = values["obstacle_names"]
        for name in names if isinstance(names, (list, tuple)) else ():
            for field in OBSTACLE_FIELDS:
                key = obstacle_parameter(str(name), field.name)
                values[key] = declare(key, field.default, field.description, False)
        return values

    def _connect(self) -> None:
        settings = self.settings
        self.create_subscription(
            JointState, settings.joint_states_topic, self._on_joint_state, qos_profile_sensor_data
        )
        self.create_subscription(PoseStamped, "~/target_pose", self._on_target_pose, 10)
        self.create_subscription(PointStamped, "~/target_point", self._on_target_point, 10)
        if not settings.robot_description:
            latched = QoSProfile(
                depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE
            )
            self.create_subscription(String, settings.robot_description_topic, self._on_description, latched)
        if settings.command_interface == "position":
            self._commands = self.create_publisher(Float64MultiArray, settings.commands_topic, 10)
        else:
            self._commands = self.create_publisher(JointTrajectory, settings.trajectory_topic, 10)
        self._status = self.create_publisher(DiagnosticArray, "~/status", 10)
        self._markers = self.create_publisher(MarkerArray, "~/markers", 10)
        self.create_service(Trigger, "~/hold", self._on_hold)
        self.create_service(Trigger, "~/resume", self._on_resume)
        self.create_timer(settings.dt, self._period)
        self.create_timer(1.0 / settings.status_rate, self._report)

    def _load(self, text: str) -> None:
        settings = self.settings
        robot = load_string(text, settings.tip, settings.base or None, package_dirs=settings.package_dirs)
        chain = Chain(robot)
        self.robot, self._chain = robot, chain
        self.get_logger().info(f"driving {robot!r}: joints {', '.join(chain.names)}")

    def _on_description(self, message: String) -> None:
        if self.robot is not None:
            if self.robot.source is None or message.data != self.robot.source.value:
                self._tell(
                    "robot_description",
                    "changed",
                    "warn",
                    "a new robot_description was ignored: restart the node to drive another robot",
                )
            return
        try:
            self._load(message.data)
        except RedikError as error:
            self._tell("robot_description", "load", "error", f"cannot load the robot_description: {error}")

    def _on_joint_state(self, message: JointState) -> None:
        if self._chain is None:
            return
        try:
            q = self._chain.configuration(message.name, message.position)
        except BadMessage as error:
            self._refuse("joint_states", error)
            return
        self._measured = q
        self._received = self.get_clock().now().nanoseconds
        self._stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec

    def _on_target_pose(self, message: PoseStamped) -> None:
        self._on_target("target_pose", "pose", messages.pose_target, message)

    def _on_target_point(self, message: PointStamped) -> None:
        self._on_target("target_point", "point", messages.point_target, message)

    def _on_target(self, source: str, kind: Kind, read: Any, message: Any) -> None:
        plan = self._plan
        if plan is None:
            self._tell(
                source,
                "early",
                "warn",
                f"a {source} arrived before the node started (no robot or no joint states yet): ignored",
            )
            return
        try:
            self._target = (kind, read(message, plan))
        except BadMessage as error:
            self._refuse(source, error)

    def _on_set(self, parameters: list[Parameter]) -> SetParametersResult:
        values = dict(self._values)
        values.update({parameter.name: parameter.value for parameter in parameters})
        try:
            settings = Settings.parse(values)
            plan = None
            if self.robot is not None:
                plan = Plan(
                    self.robot, settings, self._start if self._start is not None else self.robot.neutral()
                )
        except RedikError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._values = values
        self._pending = (settings, plan if self._start is not None else None)
        return SetParametersResult(successful=True)

    def _on_hold(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = True
        response.message = "already held" if self._held else "holding at the last command"
        if not self._held:
            self.get_logger().info("~/hold: holding at the last command")
        self._held = True
        return response

    def _on_resume(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = True
        response.message = (
            "resuming from the measured joint states" if self._held or self._fault else "not held"
        )
        if self._held or self._fault:
            self.get_logger().info("~/resume: resuming from the measured joint states")
            self._reseed = True
        self._held = False
        return response

    def _period(self) -> None:
        wake = time.perf_counter_ns()
        if self._pending is not None:
            self._adopt(*self._pending)
        if self._measured is None or self.robot is None:
            return
        now = self.get_clock().now().nanoseconds
        age = (now - self._received) * 1e-9
        if age > self.settings.state_timeout:
            if not self._stale:
                self._stale = True
                self.get_logger().warning(
                    f"joint states are {age:.3f} s old (state_timeout {self.settings.state_timeout:g} s): "
                    "holding the last command until they are fresh"
                )
            return
        if self._stale:
            self._stale = False
            self._reseed = True
            self.get_logger().info("joint states are fresh again: resuming from them")
        if self._start is None:
            self._begin(self._measured)
        if self._held or self._plan is None:
            return
        if self._reseed or (self._fault is not None and self._target is not None):
            self._restart()
        if self._fault is not None:
            return
        if self._target is not None:
            self._aim(*self._target)
            self._target = None
        self._command(wake)

    def _begin(self, q: np.ndarray) -> None:
        """The first fresh joint state: build the plan there, the hand held where it is."""
        assert self.robot is not None
        self._start = q.copy()
        try:
            self._plan = Plan(self.robot, self.settings, q)
        except RedikError as error:
            self._fail(f"the parameters do not fit the robot: {error}")
            return
        self._q = q.copy()
        self._aim("pose", self._plan.hand(q, "pose"))

    def _adopt(self, settings: Settings, plan: Plan | None) -> None:
        """Put new parameters in force at the start of a period; the motion starts at the last command."""
        self._pending = None
        self.settings = settings
        if plan is None:
            return
        self._plan = plan
        self._controller = None
        self._fault = None
        if self._q is None:  # the parameters the node started with did not fit the robot
            assert self._start is not None
            self._q = self._start.copy()
        goal = self._reference.goal if self._reference is not None else plan.hand(self._q, "pose")
        self._aim(self._kind, goal)

    def _restart(self) -> None:
        """Start again from the measured joint states (after a hold, stale states or a fault)."""
        assert self._plan is not None and self._measured is not None
        self._reseed = False
        self._fault = None
        self._q = self._measured.copy()
        if self._controller is not None:
            self._controller.reset()
        goal = self._reference.goal if self._reference is not None else self._plan.hand(self._q, "pose")
        self._aim(self._kind, goal)

    def _aim(self, kind: Kind, goal: Goal) -> None:
        """Start a motion from where the hand is at the last command to ``goal``."""
        plan, q = self._plan, self._q
        assert plan is not None and q is not None
        origin = plan.hand(q, kind)
        now = self._ticks * self.settings.dt
        duration = plan.duration(origin, goal)
        if self._controller is None or self._reference is None or kind != self._kind:
            self._kind = kind
            self._reference = Reference(origin, now)
            self._reference.move(origin, goal, now, duration)
            try:
                self._controller = plan.controller(kind, self._reference)
            except RedikError as error:
                self._fail(f"cannot build the controller: {error}")
                return
        else:
            self._reference.move(origin, goal, now, duration)
        self._fault = None
        self._errors.clear()
        self._unreachable = None

    def _command(self, wake: int) -> None:
        controller, q, chain = self._controller, self._q, self._chain
        assert controller is not None and q is not None and chain is not None and self.robot is not None
        try:
            step = controller.update(q, self._ticks * self.settings.dt)
        except RedikError as error:
            self._fail(f"the controller stopped: {error}")
            return
        self._ticks += 1
        q = controller.stack.integrate(q, step.dq)
        self._q, self._step = q, step
        positions = chain.positions(q)
        if self.settings.command_interface == "position":
            self._commands.publish(messages.position_command(positions))
        else:
            # One-coordinate joints: a joint's tangent index is its q index.
            velocities = step.dq[chain.coordinates] / self.settings.dt
            self._commands.publish(
                messages.trajectory_command(chain.names, positions, velocities, self.settings.dt)
            )
        if self.timings is not None:
            published = self.get_clock().now().nanoseconds
            self.timings.append(
                PeriodTiming(wake, time.perf_counter_ns(), self._stamp, self._received, published)
            )

    def _fail(self, reason: str) -> None:
        self._fault = reason
        self.get_logger().error(
            f"{reason}; holding the last command until a new target, a parameter change or ~/resume"
        )

    def _report(self) -> None:
        self._watch()
        status = self.status()
        stamp = self.get_clock().now().to_msg()
        hardware = self.robot.name if self.robot is not None else ""
        self._status.publish(messages.status_message(status, self.get_name(), hardware, stamp))
        plan = self._plan
        if plan is not None and self._measured is not None:
            pairs = plan.collisions.pairs if plan.collisions is not None else None
            near = (
                None
                if pairs is None
                else pairs.distances(plan.robot.kinematics(self._measured), plan.settings.influence)
            )
            self._markers.publish(
                messages.markers(plan, near, plan.settings.margin, plan.settings.influence, stamp)
            )

    def status(self) -> messages.Status:
        """What ``~/status`` says now."""
        settings = self.settings
        values = {"method": settings.method, "secondary": settings.secondary, "rate": f"{settings.rate:g}"}
        values["ignored_messages"] = ", ".join(
            f"{source}: {count}" for source, count in sorted(self._ignored.items())
        )
        if self.robot is None:
            return messages.Status(
                "warn",
                f"waiting for the robot on {settings.robot_description_topic}",
                {"state": "no_robot", **values},
            )
        if self._fault is not None:
            return messages.Status("error", f"holding: {self._fault}", {"state": "fault", **values})
        if self._measured is None or self._plan is None or self._q is None:
            return messages.Status(
                "warn",
                f"waiting for joint states on {settings.joint_states_topic}",
                {"state": "waiting", **values},
            )
        values |= self._measurements()
        if self._stale:
            return messages.Status(
                "warn", "holding: the joint states are stale", {"state": "stale", **values}
            )
        if self._held:
            return messages.Status(
                "warn", "holding: ~/hold (call ~/resume to move again)", {"state": "held", **values}
            )
        state, message = self._progress()
        level = "warn" if state == "unreachable" else "ok"
        return messages.Status(level, message, {"state": state, **values})

    def _measurements(self) -> dict[str, str]:
        plan, q, step, reference = self._plan, self._measured, self._step, self._reference
        assert plan is not None and q is not None and reference is not None
        # The arm's errors as measured: where the joints are, not where they were sent.
        distance, angle = plan.errors(q, self._goal())
        controller = self._controller
        names = plan.chain.names
        return {
            "target": self._kind if self._target is None else self._target[0],
            "position_error": f"{distance:.6g}",
            "orientation_error": f"{angle:.6g}",
            "tracking_error": "" if controller is None else f"{controller.errors[0]:.6g}",
            "secondary_cost": ""
            if controller is None or len(controller.costs) < 2
            else f"{controller.costs[1]:.6g}",
            "saturated_joints": ""
            if step is None
            else ", ".join(n for n, on in zip(names, step.saturated.tolist(), strict=True) if on),
            "active_pairs": "" if step is None else ", ".join(f"{a}|{b}" for a, b in step.active),
        }

    def _goal(self) -> Goal:
        """The target the node heads for: the one that arrived last, which the next period takes up."""
        assert self._reference is not None
        return self._target[1] if self._target is not None else self._reference.goal

    def _progress(self) -> tuple[str, str]:
        """The state of the motion to the target, and the status message that says it."""
        settings, reference, plan, q = self.settings, self._reference, self._plan, self._measured
        assert reference is not None and plan is not None and q is not None
        distance, angle = plan.errors(q, self._goal())
        if distance <= settings.position_tolerance and angle <= settings.orientation_tolerance:
            return "reached", "at the target"
        if self._target is not None or not reference.finished(self._ticks * settings.dt):
            return "moving", "moving to the target"
        if self._unreachable is not None:
            return "unreachable", self._unreachable
        return "converging", "converging on the target"

    def _watch(self) -> None:
        """At each report, after the motion: call the target out of reach when the error stops falling."""
        if self._unreachable is not None or self._held or self._stale or self._fault is not None:
            return
        plan, q = self._plan, self._measured
        if plan is None or q is None or self._reference is None or self._progress()[0] != "converging":
            self._errors.clear()
            return
        settings = self.settings
        distance, angle = plan.errors(q, self._goal())
        self._errors.append(distance / settings.position_tolerance + angle / settings.orientation_tolerance)
        window = self._errors
        if len(window) < (window.maxlen or 0) or window[-1] < (1.0 - PROGRESS) * window[0]:
            return
        limits = plan.at_position_limits(q)
        pairs = [] if self._step is None else [f"{a}|{b}" for a, b in self._step.active]
        self._unreachable = (
            f"the target is out of reach: the hand stops {1e3 * distance:.1f} mm and "
            f"{math.degrees(angle):.1f} deg from it"
            + (f"; joints at their position limits: {', '.join(limits)}" if limits else "")
            + (f"; pairs at the margin: {', '.join(pairs)}" if pairs else "")
        )
        self.get_logger().warning(self._unreachable)

    def _refuse(self, source: str, error: BadMessage) -> None:
        self._ignored[source] += 1
        self._tell(
            source,
            error.kind,
            "warn",
            f"ignored a {source} message: {error}; the next ones like it are ignored without a word",
        )

    def _tell(self, source: str, kind: str, level: str, text: str) -> None:
        """Log ``text`` the first time only for this source and kind of fault."""
        if (source, kind) in self._told:
            return
        self._told.add((source, kind))
        logger = self.get_logger()
        (logger.error if level == "error" else logger.warning)(text)
