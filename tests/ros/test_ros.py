"""redik ros on real ROS 2 over loopback: fake hardware, the node in a process of its own, no mocks.

The node runs as ``python -m redik ros --params FILE`` with the parameters file
of docs/ros.md, and reads its robot from the /robot_description topic, which
this test publishes as robot_state_publisher does. The fake hardware
(:class:`redik.ros.FakeHardware`) runs here, in a ROS domain of this test
process's own. Every wait is for a condition, with a generous deadline; no
time is asserted.

These need the ``[ros]`` extra (``pip install "redik[ros]"``) and are skipped
without it, except where REDIK_REQUIRE_ROS=1 (CI sets it), where they fail.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import ROOT

pytestmark = pytest.mark.slow

if importlib.util.find_spec("rclpy") is None:
    _reason = "rclpy is not installed (pip install 'redik[ros]')"
    if os.environ.get("REDIK_REQUIRE_ROS") == "1":
        pytest.fail(f"{_reason}; REDIK_REQUIRE_ROS=1 requires these tests to run", pytrace=False)
    pytest.skip(_reason, allow_module_level=True)

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PointStamped, PoseStamped  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from redik.ros import FakeHardware, demo  # noqa: E402
from redik.ros.messages import status_values  # noqa: E402

DOCS = (ROOT / "docs" / "ros.md").read_text()
TIP = "panda_hand_tcp"
Q0 = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
"""Where the fake hardware starts: the elbow up, the hand in front of the base."""
FINGERS = {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}
RATE = 200.0
DEADLINE = 60.0
"""Seconds any condition may take to come true: generous, never a measure of speed."""
# A domain of this process's own, so that parallel runs never hear each other.
DOMAIN = 1 + os.getpid() % 100


def docs_parameters() -> str:
    """The parameters file that docs/ros.md gives."""
    (block,) = re.findall(r"```yaml\n(.*?)```", DOCS, flags=re.DOTALL)
    return block


def wait_until(
    condition: Callable[[], Any], what: str | Callable[[], str], deadline: float = DEADLINE
) -> Any:
    """Poll ``condition`` until it is true; after ``deadline`` s, fail saying ``what`` (or its value)."""
    end = time.monotonic() + deadline
    while time.monotonic() < end:
        if PROBES and PROBES[-1].failure is not None:
            raise AssertionError("the test's ROS executor stopped") from PROBES[-1].failure
        value = condition()
        if value:
            return value
        time.sleep(0.01)
    pytest.fail(f"gave up waiting until {what if isinstance(what, str) else what()}")


PROBES: list[Probe] = []
"""The probe of the module's tests, whose executor thread every wait watches."""


class Probe:
    """The test's ROS side: fake hardware, a listener of ~/status, publishers of targets, service clients."""

    def __init__(self, context: rclpy.Context, panda: redik.Robot) -> None:
        self.node = Node("probe", context=context)
        self.hardware = FakeHardware(
            panda.joint_names, Q0, extra=FINGERS, rate=RATE, record=True, context=context
        )
        self.hardware.publishing = False
        self.statuses: list[tuple[int, str, dict[str, str]]] = []
        self.printed: Callable[[], str] = str  # what the node printed, once it runs
        node = self.node
        node.create_subscription(DiagnosticArray, "/redik/status", self._on_status, 10)
        self.markers: list[MarkerArray] = []
        node.create_subscription(MarkerArray, "/redik/markers", self.markers.append, 10)
        latched = QoSProfile(
            depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE
        )
        self.description = node.create_publisher(String, "/robot_description", latched)
        self.pose = node.create_publisher(PoseStamped, "/redik/target_pose", 10)
        self.point = node.create_publisher(PointStamped, "/redik/target_point", 10)
        self.joint_states = node.create_publisher(JointState, "/joint_states", 10)
        # Made once: a client destroyed while the executor's thread waits on it breaks that thread.
        self.clients = {
            "hold": node.create_client(Trigger, "/redik/hold"),
            "resume": node.create_client(Trigger, "/redik/resume"),
            "set_parameters": node.create_client(SetParameters, "/redik/set_parameters"),
        }
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(node)
        self.executor.add_node(self.hardware)
        self.failure: BaseException | None = None
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            self.executor.spin()
        except BaseException as error:  # made a test failure by wait_until, in the test's thread
            self.failure = error
            raise

    def _on_status(self, message: DiagnosticArray) -> None:
        self.statuses.append(status_values(message))

    @property
    def state(self) -> str:
        return self.statuses[-1][2]["state"] if self.statuses else ""

    def commands(self) -> np.ndarray:
        return np.array(list(self.hardware.commands))

    def wait_state(self, *states: str) -> dict[str, str]:
        wait_until(
            lambda: self.state in states,
            lambda: (
                f"the status says {' or '.join(states)} "
                f"(it says {self.statuses[-1] if self.statuses else None}); "
                f"the node printed:\n{self.printed()}"
            ),
        )
        return self.statuses[-1][2]

    def statuses_after(self, count: int) -> None:
        """Wait until ``count`` more statuses have come: as many periods of the node's report."""
        seen = len(self.statuses)
        wait_until(lambda: len(self.statuses) >= seen + count, f"{count} more statuses")

    def call(self, service: str, request: Any) -> Any:
        client = self.clients[service]
        wait_until(client.service_is_ready, f"~/{service} is ready")
        future = client.call_async(request)
        wait_until(future.done, f"~/{service} answers")
        return future.result()

    def trigger(self, service: str) -> Trigger.Response:
        return self.call(service, Trigger.Request())

    def set(self, **values: Any) -> list[Any]:
        request = SetParameters.Request(
            parameters=[Parameter(name, value=value).to_parameter_msg() for name, value in values.items()]
        )
        return list(self.call("set_parameters", request).results)

    def send_pose(self, goal: pin.SE3, frame: str = "panda_link0") -> None:
        message = PoseStamped()
        message.header.frame_id = frame
        position, orientation = message.pose.position, message.pose.orientation
        position.x, position.y, position.z = goal.translation.tolist()
        quaternion = pin.Quaternion(goal.rotation)
        orientation.x, orientation.y, orientation.z, orientation.w = (
            quaternion.x,
            quaternion.y,
            quaternion.z,
            quaternion.w,
        )
        self.pose.publish(message)

    def send_point(self, point: np.ndarray, frame: str = "panda_link0") -> None:
        message = PointStamped()
        message.header.frame_id = frame
        message.point.x, message.point.y, message.point.z = np.asarray(point, dtype=float).tolist()
        self.point.publish(message)

    def close(self) -> None:
        self.executor.shutdown()
        self._thread.join(timeout=DEADLINE)


class NodeProcess:
    """``python -m redik ros --params FILE`` with its output collected line by line."""

    def __init__(self, arguments: list[str], env: dict[str, str]) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "redik", "ros", *arguments], env=env, cwd=ROOT, text=True,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            # From a script's background, a child inherits SIGINT ignored: give it a terminal's.
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )  # fmt: skip
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.lines.append(line)

    def output(self) -> str:
        return "".join(self.lines)

    def count(self, text: str) -> int:
        return sum(text in line for line in list(self.lines))

    def stop(self, sent: signal.Signals) -> tuple[int, str]:
        """Send ``sent``; the exit status and everything the process printed."""
        self.process.send_signal(sent)
        status = self.process.wait(timeout=DEADLINE)
        self._reader.join(timeout=DEADLINE)
        return status, self.output()


def ros_environment() -> dict[str, str]:
    """This process's environment with the test's ROS domain, kept to this machine."""
    return {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


@pytest.fixture(scope="module")
def panda() -> redik.Robot:
    return redik.load("panda", tip=TIP)


@pytest.fixture(scope="module")
def environment(panda: redik.Robot) -> Iterator[dict[str, str]]:
    """The environment of the test and its node: its ROS domain, and where the Panda's meshes are."""
    share = str(Path(panda.package_dirs[0]).parents[1])  # .../share, which holds example-robot-data/
    env = {**ros_environment(), "ROS_PACKAGE_PATH": share}
    with pytest.MonkeyPatch.context() as patch:
        for name, value in env.items():
            patch.setenv(name, value)
        yield env


@pytest.fixture(scope="module")
def context(environment: dict[str, str]) -> Iterator[rclpy.Context]:
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope="module")
def probe(context: rclpy.Context, panda: redik.Robot) -> Iterator[Probe]:
    probe = Probe(context, panda)
    PROBES.append(probe)
    yield probe
    PROBES.remove(probe)
    probe.close()


@pytest.fixture(scope="module")
def node(
    environment: dict[str, str], probe: Probe, panda: redik.Robot, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[NodeProcess]:
    """The node of docs/ros.md, its robot read from /robot_description."""
    parameters = tmp_path_factory.mktemp("ros") / "panda.yaml"
    parameters.write_text(docs_parameters())
    process = NodeProcess(["--params", str(parameters)], environment)
    probe.printed = process.output
    probe.description.publish(String(data=Path(panda.urdf_path).read_text()))
    yield process
    if process.process.poll() is None:
        process.process.kill()
        process.process.wait(timeout=DEADLINE)


@pytest.fixture
def running(node: NodeProcess, probe: Probe) -> Probe:
    """The node driving the fake hardware, with nothing left of an earlier test's motion."""
    probe.hardware.publishing = True
    wait_until(lambda: len(probe.hardware.commands) > 0, "the node commands the hardware")
    assert node.process.poll() is None, node.output()
    probe.wait_state("reached", "unreachable")
    return probe


def hand_error(panda: redik.Robot, q: np.ndarray, goal: pin.SE3) -> tuple[float, float]:
    placement = panda.frame_placement(q, TIP)
    angle = float(np.linalg.norm(pin.log3(placement.rotation.T @ goal.rotation)))
    return float(np.linalg.norm(placement.translation - goal.translation)), angle


def largest_speed_ratio(commands: np.ndarray, speeds: np.ndarray) -> float:
    """The largest ``|dq_i| / (v_i dt)`` between consecutive commands."""
    return float(np.max(np.abs(np.diff(commands, axis=0)) / (speeds / RATE)))


def test_no_command_is_sent_before_joint_states(node: NodeProcess, probe: Probe, panda: redik.Robot) -> None:
    probe.wait_state("waiting")  # the robot is loaded, the node runs, nothing has been measured
    probe.statuses_after(3)
    assert len(probe.hardware.commands) == 0
    probe.hardware.publishing = True
    wait_until(lambda: len(probe.hardware.commands) > 0, "the node commands the hardware")
    first = probe.commands()[0]
    # From the measured state: the first command is one bounded step away from it.
    assert np.all(np.abs(first - Q0) <= np.array(panda.model.velocityLimit) / RATE * (1 + 1e-9))


def clearance(panda: redik.Robot, configurations: Any) -> float:
    """The least distance between the arm and the sphere of docs/ros.md over some configurations."""
    sphere = redik.Obstacle.sphere(*demo.SPHERE, name="sphere")
    watch = redik.Collisions(panda, sphere, 0.02, 0.1, self_collisions=False, allow_start_in_collision=True)
    return min(float(watch.pairs.signed_distances(panda.kinematics(q)).min()) for q in configurations)


def test_the_docs_sphere_is_the_demonstrations() -> None:
    centre, radius = demo.SPHERE
    assert f"position: [{', '.join(f'{x:g}' for x in centre)}]" in docs_parameters()
    assert f"radius: {radius:g}" in docs_parameters()


def test_an_obstacle_between_start_and_target_is_passed_at_the_margin(
    running: Probe, panda: redik.Robot
) -> None:
    probe = running
    start = probe.hardware.positions.copy()
    goal = panda.frame_placement(start, TIP).translation + demo.SHIFT
    # Without avoidance, the same motion by redik alone takes the arm into the sphere.
    assert clearance(panda, demo.unobstructed(panda, start, goal)) < 0.0
    sent = probe.node.get_clock().now().nanoseconds * 1e-9
    probe.send_point(goal)
    probe.wait_state("moving")
    probe.wait_state("reached")
    passed = clearance(panda, [q for stamp, q in list(probe.hardware.states) if stamp >= sent])
    assert 0.02 - 1e-6 <= passed <= 0.02 + 1e-3  # held at the 2 cm margin as it passed
    reached = float(np.linalg.norm(panda.frame_placement(probe.hardware.positions, TIP).translation - goal))
    assert reached <= 1e-3
    # The hand ends beside the sphere: RViz gets the sphere and a segment from its surface to the arm.
    count = len(probe.markers)
    wait_until(lambda: len(probe.markers) > count, "the node publishes its markers")
    markers = {(marker.ns, marker.id): marker for marker in probe.markers[-1].markers}
    sphere, segments = markers["obstacles", 0], markers["clearance", 0]
    centre, radius = demo.SPHERE
    assert sphere.type == Marker.SPHERE and sphere.scale.x == pytest.approx(2 * radius)
    np.testing.assert_allclose(
        [sphere.pose.position.x, sphere.pose.position.y, sphere.pose.position.z], centre
    )
    assert (
        segments.type == Marker.LINE_LIST
        and segments.action == Marker.ADD
        and segments.header.frame_id == "panda_link0"
    )
    ends = np.array([[point.x, point.y, point.z] for point in segments.points])
    on_sphere = np.abs(np.linalg.norm(ends - centre, axis=1) - radius) < 1e-4
    assert on_sphere.any()


def test_the_hand_reaches_a_target_pose_within_a_millimetre_within_the_speed_limits(
    running: Probe, panda: redik.Robot
) -> None:
    probe = running
    start = panda.frame_placement(probe.hardware.positions, TIP)
    goal = pin.SE3(
        pin.rpy.rpyToMatrix(0.2, -0.1, 0.3) @ start.rotation, start.translation + np.array([-0.05, 0.15, 0.1])
    )
    before = len(probe.hardware.commands)
    probe.send_pose(goal)
    probe.wait_state("moving")
    probe.wait_state("reached")
    distance, angle = hand_error(panda, probe.hardware.positions, goal)
    assert distance <= 1e-3 and angle <= 0.01
    ratio = largest_speed_ratio(probe.commands()[before - 1 :], np.array(panda.model.velocityLimit))
    assert 0.1 < ratio <= 1.0 + 1e-9  # a joint moved at more than a tenth of its URDF speed, none faster


def test_a_parameter_change_takes_effect_and_bad_values_are_refused(
    running: Probe, panda: redik.Robot
) -> None:
    probe = running
    refused = probe.set(method="fastest")
    assert not refused[0].successful and "method must be one of priority, best, gradient" in refused[0].reason
    read_only = probe.set(rate=1000.0)
    assert not read_only[0].successful
    accepted = probe.set(velocity_limits=[0.3], linear_speed=1.0)
    assert all(result.successful for result in accepted)
    try:
        start = panda.frame_placement(probe.hardware.positions, TIP)
        goal = pin.SE3(start.rotation, start.translation + np.array([0.0, 0.2, 0.0]))  # away from the sphere
        before = len(probe.hardware.commands)
        probe.send_pose(goal)
        probe.wait_state("moving")
        probe.wait_state("reached")
        assert hand_error(panda, probe.hardware.positions, goal)[0] <= 1e-3
        ratio = largest_speed_ratio(probe.commands()[before - 1 :], np.full(panda.nv, 0.3))
        # At 1 m/s the motion asks for more than 0.3 rad/s: the new limit, not the URDF's, held it.
        assert 0.999 <= ratio <= 1.0 + 1e-9
    finally:
        assert all(result.successful for result in probe.set(velocity_limits=[], linear_speed=0.25))


def test_hold_stops_motion_and_resume_restarts_it(running: Probe, panda: redik.Robot) -> None:
    probe = running
    answer = probe.trigger("hold")
    assert answer.success
    probe.wait_state("held")
    held = len(probe.hardware.commands)
    start = panda.frame_placement(probe.hardware.positions, TIP)
    goal = pin.SE3(start.rotation, start.translation + np.array([0.0, 0.1, 0.0]))
    probe.send_pose(goal)
    probe.statuses_after(5)
    assert len(probe.hardware.commands) == held
    assert probe.trigger("resume").success
    probe.wait_state("reached")
    assert hand_error(panda, probe.hardware.positions, goal)[0] <= 1e-3


def test_stale_joint_states_hold_the_arm_and_say_so_once(
    running: Probe, node: NodeProcess, panda: redik.Robot
) -> None:
    probe = running
    start = panda.frame_placement(probe.hardware.positions, TIP)
    goal = pin.SE3(start.rotation, start.translation + np.array([0.0, 0.0, -0.15]))
    probe.send_pose(goal)
    probe.wait_state("moving")
    # A loaded machine may have let the states go stale before: count from here.
    said, fresh = node.count("s old (state_timeout"), node.count("fresh again")
    probe.hardware.publishing = False
    probe.wait_state("stale")
    stopped = len(probe.hardware.commands)
    wait_until(lambda: node.count("s old (state_timeout") > said, "the node says the states are stale")
    probe.statuses_after(5)  # half a second: a hundred periods
    assert len(probe.hardware.commands) == stopped
    assert node.count("s old (state_timeout") == said + 1, node.output()
    probe.hardware.publishing = True
    probe.wait_state("reached")
    assert hand_error(panda, probe.hardware.positions, goal)[0] <= 1e-3
    assert node.count("fresh again") > fresh


def ignored(probe: Probe) -> dict[str, int]:
    """The node's count of ignored messages per topic, as its last status gives it."""
    text = probe.statuses[-1][2]["ignored_messages"]
    return {source: int(count) for source, count in (item.split(": ") for item in text.split(", ") if item)}


def refuse(probe: Probe, topic: str, publish: Callable[[], None]) -> None:
    """Publish a bad message until the node has counted it (joint states travel best effort)."""
    before = ignored(probe).get(topic, 0)
    counted = lambda: ignored(probe).get(topic, 0) > before  # noqa: E731
    end = time.monotonic() + DEADLINE
    while time.monotonic() < end:
        publish()
        with contextlib.suppress(pytest.fail.Exception):
            wait_until(counted, "", deadline=1.0)
        if counted():
            return
    pytest.fail(f"the node never counted a bad {topic} message")


def test_malformed_messages_are_logged_once_and_ignored(running: Probe, node: NodeProcess) -> None:
    probe = running
    names = list(probe.hardware.joints)
    bad = {
        "is nan": JointState(name=names, position=[0.0, math.nan, 0.0, -1.8, 0.0, 2.0, 0.8]),
        "panda_joint7 (the chain": JointState(name=names[:6], position=[0.0] * 6),
        "elbow, which the chain has not": JointState(name=[*names[:6], "elbow"], position=[0.0] * 7),
        "names 7 joints but gives 6": JointState(name=names, position=[0.0] * 6),
    }
    for _ in range(2):
        for message in bad.values():
            refuse(probe, "joint_states", lambda message=message: probe.joint_states.publish(message))
        refuse(probe, "target_pose", lambda: probe.send_pose(pin.SE3.Identity(), frame="camera"))
        refuse(probe, "target_point", lambda: probe.send_point(np.array([0.4, math.inf, 0.4])))
    for reason in [*bad, "in frame 'camera'", "[0.4, inf, 0.4] is not finite"]:
        assert node.count(reason) == 1, f"{reason!r} logged {node.count(reason)} times:\n{node.output()}"
    commands = len(probe.hardware.commands)
    wait_until(lambda: len(probe.hardware.commands) > commands, "the node keeps commanding")
    assert node.process.poll() is None
    assert probe.state == "reached"  # no bad target moved it


def test_a_target_out_of_reach_is_reported(running: Probe, node: NodeProcess, panda: redik.Robot) -> None:
    probe = running
    before = panda.frame_placement(probe.hardware.positions, TIP).translation
    far = np.array([1.5, 0.0, 0.5])
    probe.send_point(far)
    status = probe.wait_state("unreachable")
    assert probe.statuses[-1][1].startswith("the target is out of reach")
    assert float(status["position_error"]) < np.linalg.norm(far - before) - 0.2  # it went as far as it could
    assert node.count("out of reach") == 1
    # A new target clears the state and starts a motion. From the stretched arm, at joint 4's limit, the way
    # back ends at the start pose, or (about one run in four here, with the timing of the periods) at a local
    # minimum of the error under the position limits, which a resolved-rate controller cannot leave: then
    # the status says so again, naming the joints at their limits (docs/ros.md).
    probe.send_pose(panda.frame_placement(Q0, TIP))
    probe.wait_state("moving", "converging")
    status = probe.wait_state("reached", "unreachable")
    if probe.state == "unreachable":
        assert "joints at their position limits" in probe.statuses[-1][1]
        assert float(status["position_error"]) < np.linalg.norm(far - before)


def test_the_markers_draw_every_kind_of_obstacle_in_the_base_frame(panda: redik.Robot) -> None:
    from builtin_interfaces.msg import Time

    from redik.ros.messages import markers
    from redik.ros.plan import Plan
    from redik.ros.settings import OBSTACLE_FIELDS, PARAMETERS, Settings, obstacle_parameter

    mesh = Path(panda.package_dirs[0]) / "panda_description" / "meshes" / "collision" / "hand.stl"
    turned = [0.0, math.sin(0.25 * math.pi), 0.0, math.cos(0.25 * math.pi)]  # 90 degrees about y
    obstacles = {
        "table": {"type": "box", "position": [0.5, 0.0, -0.05], "size": [1.0, 1.0, 0.1]},
        "post": {
            "type": "capsule",
            "position": [0.4, 0.3, 0.3],
            "orientation": turned,
            "radius": 0.05,
            "length": 0.4,
        },
        "hand": {"type": "mesh", "position": [0.3, -0.4, 0.2], "mesh": str(mesh), "scale": 2.0},
    }
    values = {item.name: item.default for item in PARAMETERS} | {
        "tip": TIP,
        "obstacle_names": list(obstacles),
    }
    for name, fields in obstacles.items():
        for field in OBSTACLE_FIELDS:
            values[obstacle_parameter(name, field.name)] = fields.get(field.name, field.default)
    plan = Plan(panda, Settings.parse(values), panda.neutral())
    drawn = {(marker.ns, marker.id): marker for marker in markers(plan, None, 0.02, 0.1, Time()).markers}
    assert drawn["obstacles", 0].type == Marker.CUBE and drawn["obstacles", 0].scale.x == 1.0
    assert drawn["obstacles", 4].type == Marker.CYLINDER and drawn["obstacles", 4].scale.z == pytest.approx(
        0.4
    )
    ends = sorted(drawn["obstacles", k].pose.position.x for k in (5, 6))  # the capsule's axis is along x now
    assert ends == pytest.approx([0.2, 0.6]) and drawn["obstacles", 5].type == Marker.SPHERE
    assert drawn["obstacles", 8].mesh_resource == f"file://{mesh}" and drawn["obstacles", 8].scale.y == 2.0
    assert drawn["clearance", 0].action == Marker.DELETE  # no pair measured, no segments
    assert {marker.header.frame_id for marker in drawn.values()} == {"panda_link0"}


class InProcess:
    """A node and fake hardware in this process, spun by the test itself, in a ROS domain of their own."""

    def __init__(self, panda: redik.Robot, domain: int, **parameters: Any) -> None:
        from rclpy.executors import SingleThreadedExecutor

        from redik.ros import ControllerNode

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        description = Path(panda.urdf_path).read_text()
        self.node = ControllerNode(
            {"robot_description": description, "tip": TIP, **parameters},
            node_name="inside",
            context=self.context,
        )
        self.hardware = FakeHardware(panda.joint_names, Q0, record=True, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.hardware)

    def spin_until(self, state: str) -> None:
        self.spin_while(lambda: self.node.status().values["state"] != state, f"the status says {state}")

    def spin_while(self, condition: Callable[[], bool], what: str) -> None:
        end = time.monotonic() + DEADLINE
        while condition():
            assert time.monotonic() < end, f"gave up waiting until {what}: {self.node.status()}"
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.hardware.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextlib.contextmanager
def in_process(panda: redik.Robot, domain: int, **parameters: Any) -> Iterator[InProcess]:
    run = InProcess(panda, domain, **parameters)
    try:
        yield run
    finally:
        run.close()


def test_a_trajectory_interface_node_moves_joints_that_take_joint_trajectories(panda: redik.Robot) -> None:
    with in_process(panda, 1 + (DOMAIN + 25) % 100, command_interface="trajectory") as run:
        run.spin_until("reached")
        goal = panda.frame_placement(Q0, TIP).translation + np.array([0.1, 0.1, -0.1])
        target = PointStamped()
        target.point.x, target.point.y, target.point.z = goal.tolist()  # no frame: the base frame
        run.node.create_publisher(PointStamped, "/inside/target_point", 10).publish(target)
        run.spin_until("moving")
        run.spin_until("reached")
        assert np.linalg.norm(panda.frame_placement(run.hardware.positions, TIP).translation - goal) <= 1e-3
        assert len(run.hardware.commands) > 10


def test_parameters_that_do_not_fit_the_robot_hold_it_until_a_change_fixes_them(panda: redik.Robot) -> None:
    # A posture of 3 values for 7 joints: only the robot can tell, at the first joint state.
    with in_process(panda, 1 + (DOMAIN + 75) % 100, secondary="posture", posture=[0.0, 0.0, 0.0]) as run:
        run.spin_until("fault")
        assert "q_ref" in run.node.status().message and not run.hardware.commands
        refused = run.node.set_parameters([Parameter("posture", value=[0.0, 0.0])])
        assert not refused[0].successful and "q_ref" in refused[0].reason
        assert run.node.set_parameters([Parameter("posture", value=[])])[0].successful
        run.spin_while(lambda: not run.hardware.commands, "the node commands the hardware")
        run.spin_until("reached")


def test_the_demonstration_replays_a_run_past_the_sphere_at_the_margin(tmp_path: Path) -> None:
    page = tmp_path / "demo.html"
    summary = demo.demo(html=str(page))
    closest = float(re.findall(r"closest pair of the run is ([0-9.]+) mm", summary)[0])
    inside = float(re.findall(r"without avoidance, is ([0-9.]+) mm inside", summary)[0])
    assert 19.99 <= closest <= 21.0 and inside > 0.0
    assert page.is_file() and "the Panda past a sphere" in page.read_text()


def test_the_docs_python_example_runs_and_prints_what_the_docs_show(monkeypatch: pytest.MonkeyPatch) -> None:
    ((code, shown),) = re.findall(r"```python\n(.*?)```\n\n```text\n(.*?)```", DOCS, flags=re.DOTALL)
    # Its own ROS domain: its fake hardware must not feed the node of the tests above.
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + (DOMAIN + 50) % 100))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, "docs/ros.md[python]", "exec"), {})
    assert printed.getvalue() == shown


def test_the_bench_of_the_docs_measures_every_period_it_runs(environment: dict[str, str]) -> None:
    (command,) = [
        block.strip()
        for block in re.findall(r"```bash\n(.*?)```", DOCS, flags=re.DOTALL)
        if "--bench" in block
    ]
    assert command == "redik ros --bench"
    # Its quick settings: one rate, half a second (the figures of the docs come from the defaults).
    arguments = [*command.split()[2:], "--rates", "200", "--seconds", "0.5"]
    finished = subprocess.run(
        [sys.executable, "-m", "redik", "ros", *arguments],
        capture_output=True, text=True, cwd=ROOT, env=environment,
        timeout=10 * DEADLINE,
    )  # fmt: skip
    assert finished.returncode == 0, finished.stderr
    rows = [line.split(" | ") for line in finished.stdout.splitlines() if line.startswith("| 200 Hz")]
    assert [row[1] for row in rows] == ["events", "single"]
    for row in rows:
        assert int(row[2]) > 0  # periods per second
        assert all(len(row[column].split(" / ")) == 3 for column in (3, 5, 6, 7, 8))


def test_the_docs_commands_are_the_ones_tested_and_ci_installs_the_extra() -> None:
    install, run = re.findall(r"```bash\n(.*?)```", DOCS, flags=re.DOTALL)[0].strip().splitlines()
    assert install == 'pip install "redik[ros]"'
    assert run == "redik ros --params panda.yaml"  # the node fixture runs it, with the docs' file
    ci = (ROOT / ".ci" / "run").read_text()
    assert re.search(r'pip install -e "\.\[[a-z,]*\bros\b', ci) and "export REDIK_REQUIRE_ROS=1" in ci


@pytest.mark.parametrize(
    ("arguments", "parameters", "message"),
    [
        (
            ["--params", "FILE"],
            "tip: panda_hand_tcp\n    rate: fast",
            "rate must be a finite number, got 'fast'",
        ),
        (
            ["--params", "FILE"],
            "velocity_limits: [1.0, 2]",
            "a list in a parameters file holds values of one type",
        ),
        (["--params", "missing.yaml"], None, "--params missing.yaml: no such file"),
        (["--ros-args", "-p", "rate:=200.0"], None, "tip is empty"),
        (["--rates", "200"], None, "--rates goes with --bench"),
    ],
    ids=["bad-value", "mixed-list", "no-file", "no-tip", "bench-option"],
)
def test_a_bad_command_line_ends_with_one_line_that_says_why(
    arguments: list[str],
    parameters: str | None,
    message: str,
    tmp_path: Path,
    environment: dict[str, str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from redik.cli import main

    monkeypatch.chdir(tmp_path)
    file = tmp_path / "bad.yaml"
    file.write_text(f"/**:\n  ros__parameters:\n    {parameters}\n")
    with pytest.raises(SystemExit) as ended:
        main(["ros", *(str(file) if item == "FILE" else item for item in arguments)])
    assert ended.value.code == 2
    printed = capsys.readouterr().err
    assert printed.startswith("redik ros: error: ") and message in printed and printed.count("\n") == 1, (
        printed
    )


@pytest.mark.parametrize("sent", [signal.SIGINT, signal.SIGTERM], ids=["sigint", "sigterm"])
def test_a_signal_ends_the_node_cleanly(
    sent: signal.Signals, node: NodeProcess, probe: Probe, environment: dict[str, str]
) -> None:
    if sent == signal.SIGINT:
        process = node  # the module's node, after every test above
    else:
        arguments = ["--executor", "single", "--ros-args", "-p", f"tip:={TIP}", "-r", "__node:=other"]
        process = NodeProcess(arguments, environment)
        wait_until(
            lambda: process.count("driving") == 1 or process.process.poll() is not None,
            "the node loads the robot",
        )
    status, output = process.stop(sent)
    assert status == 0, output
    assert "Traceback" not in output and "interrupted: stopping" in output
