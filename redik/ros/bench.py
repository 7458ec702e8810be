"""``redik ros --bench``: the node's period jitter and latency, against fake hardware in another process.

The node runs here (the Panda, the joint-centring secondary, the URDF's limits,
the hand sent between two poses 20 cm apart every second), the fake hardware
(`redik.ros.hardware`) in a process of its own, both at the rate
measured, in a ROS domain of this process's own. The first half second of
each run is left out. The figures:

- *period*: how far each interval between two periods that published is from
  the nominal period, as the node's timer woke; *missed*: the intervals longer
  than 1.5 periods;
- *compute*: from the timer's wake to the command handed to the middleware
  (one update, its integration, the message);
- *state to command*: from the stamp of the joint state a step started from
  (the hardware's clock, which is this machine's) to the command's publication:
  the state's transport, its wait for the next period, and the compute;
- *arrival*: how far each interval between two commands as the hardware
  received them is from the nominal period.
"""

from __future__ import annotations

import contextlib
import datetime
import itertools
import json
import math
import os
import platform
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.signals import SignalHandlerOptions

from .. import Robot, load
from ..errors import RedikError
from .executors import executor
from .node import ControllerNode, PeriodTiming
from .plan import Plan, Reference
from .settings import Settings, defaults

TIP = "panda_hand_tcp"
Q0 = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
WARM_UP = 0.5
"""Seconds left out at the start of each run."""
HARDWARE_START = 60.0
"""Seconds the fake hardware process may take to start: generous, never a measure."""


@dataclass(frozen=True)
class Spread:
    """The median, 99th percentile and largest of a sample, in microseconds."""

    median: float
    p99: float
    largest: float

    @classmethod
    def of(cls, microseconds: np.ndarray) -> Spread:
        """The spread of a sample (at least one value)."""
        return cls(
            float(np.median(microseconds)), float(np.percentile(microseconds, 99)), float(microseconds.max())
        )

    def cell(self) -> str:
        """One table cell: median / p99 / max."""
        return f"{self.median:.0f} / {self.p99:.0f} / {self.largest:.0f}"


@dataclass(frozen=True)
class RateFigures:
    """One rate's figures."""

    rate: float
    executor: str
    periods: int
    """How many periods published in the measured window."""
    period: Spread
    """|interval - nominal period| between the timer's wakes, µs."""
    missed: int
    compute: Spread
    latency: Spread
    """State stamp to command publication, µs."""
    arrival: Spread
    """|interval - nominal period| between the commands' arrivals at the hardware, µs."""
    back_to_back: Spread
    """The same update measured in this process right after the run, one call after another, µs."""
    seconds: float
    """How long the measured window was."""
    load: float
    """The machine's load average over the last minute, at the end of the run."""


def bench(rates: list[float], seconds: float, executors: Sequence[str]) -> list[RateFigures]:
    """Run the node at each rate with each executor for ``seconds`` (after the warm-up) and measure it."""
    robot = load("panda", tip=TIP)
    assert robot.urdf_path is not None
    description = Path(robot.urdf_path).read_text()
    domain = 1 + (os.getpid() + 17) % 100
    environment = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    figures = []
    for rate in rates:
        with _hardware(robot, rate, environment) as arrivals:
            runs = [(kind, _run(robot, description, rate, seconds, kind, domain)) for kind in executors]
        hot = _back_to_back(robot, rate)
        figures += [_figures(rate, kind, seconds, timings, np.array(arrivals), hot) for kind, timings in runs]
    return figures


def _back_to_back(robot: Robot, rate: float, count: int = 400) -> Spread:
    """`redik.Controller.update` of the node's stack, call after call: a period's compute with warm caches."""
    settings = Settings.parse(defaults() | {"tip": TIP, "rate": rate})
    plan = Plan(robot, settings, Q0)
    start = robot.frame_placement(Q0, TIP)
    reference = Reference(start, 0.0)
    goal = pin.SE3(start.rotation, start.translation + np.array([0.0, 0.1, 0.0]))
    reference.move(start, goal, 0.0, 1.0)
    controller = plan.controller("pose", reference)
    q, times = Q0.copy(), np.empty(count)
    for index in range(count):
        began = time.perf_counter_ns()
        step = controller.update(q, index * settings.dt)
        times[index] = (time.perf_counter_ns() - began) / 1e3
        q = pin.integrate(robot.model, q, step.dq)
    return Spread.of(times)


@contextlib.contextmanager
def _hardware(robot: Robot, rate: float, environment: dict[str, str]) -> Iterator[list[int]]:
    """The fake hardware in a process of its own (spinning events); the list gets its command arrivals."""
    process = subprocess.Popen(
        [sys.executable, "-m", "redik.ros.hardware", "--rate", str(rate), "--executor", "events",
         "--joints", *robot.joint_names, "--positions", *map(str, Q0.tolist())],
        env=environment, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    arrivals: list[int] = []
    try:
        assert process.stdout is not None
        if process.stdout.readline().strip() != "ready":
            raise RedikError("the fake hardware process did not start")
        yield arrivals
        process.send_signal(signal.SIGINT)
        output, _ = process.communicate(timeout=HARDWARE_START)
        arrivals += json.loads(output)["arrivals"]
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def _run(
    robot: Robot, description: str, rate: float, seconds: float, kind: str, domain: int
) -> list[PeriodTiming]:
    """The timings of the node at ``rate``, spun by the ``kind`` of executor, warm-up and ``seconds``."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = ControllerNode(
            {"robot_description": description, "tip": TIP, "rate": rate}, record_timings=True, context=context
        )
        spinner = executor(kind, context)
        spinner.add_node(node)
        targets = itertools.cycle(_targets(robot))
        publisher = node.create_publisher(PoseStamped, "/redik/target_pose", 10)
        node.create_timer(1.0, lambda: publisher.publish(next(targets)))
        assert node.timings is not None
        end = time.monotonic() + HARDWARE_START
        while not node.timings and time.monotonic() < end:
            spinner.spin_once(timeout_sec=0.1)
        if not node.timings:
            raise RedikError("the node never commanded the fake hardware")
        end = time.monotonic() + WARM_UP + seconds
        while time.monotonic() < end:
            spinner.spin_once(timeout_sec=0.1)
        spinner.shutdown()
        node.destroy_node()
        return list(node.timings)
    finally:
        rclpy.try_shutdown(context=context)


def _targets(robot: Robot) -> list[PoseStamped]:
    start = robot.frame_placement(Q0, TIP)
    messages = []
    for offset in ([0.0, 0.1, 0.0], [0.0, -0.1, 0.0]):
        message = PoseStamped()
        message.header.frame_id = "panda_link0"
        position, orientation = message.pose.position, message.pose.orientation
        position.x, position.y, position.z = (start.translation + offset).tolist()
        quaternion = pin.Quaternion(start.rotation)
        orientation.x, orientation.y, orientation.z, orientation.w = (
            quaternion.x,
            quaternion.y,
            quaternion.z,
            quaternion.w,
        )
        messages.append(message)
    return messages


def _figures(
    rate: float,
    kind: str,
    seconds: float,
    timings: Sequence[PeriodTiming],
    arrivals: np.ndarray,
    back_to_back: Spread,
) -> RateFigures:
    """The figures of one run, from its timings and the hardware's command arrivals in the same window."""
    period = 1e9 / rate
    rows = np.array(timings, dtype=np.int64)
    rows = rows[rows[:, 0] >= rows[0, 0] + WARM_UP * 1e9]
    intervals = np.diff(rows[:, 0])
    # perf_counter_ns is CLOCK_MONOTONIC on Linux, one clock for both processes.
    window = arrivals[(arrivals >= rows[0, 0]) & (arrivals <= rows[-1, 1] + period)]
    return RateFigures(
        rate=rate,
        executor=kind,
        periods=len(rows),
        period=Spread.of(np.abs(intervals - period) / 1e3),
        missed=int(np.sum(intervals > 1.5 * period)),
        compute=Spread.of((rows[:, 1] - rows[:, 0]) / 1e3),
        latency=Spread.of((rows[:, 4] - rows[:, 2]) / 1e3),
        arrival=Spread.of(np.abs(np.diff(window) - period) / 1e3),
        back_to_back=back_to_back,
        seconds=seconds,
        load=os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan,
    )


def table(figures: list[RateFigures]) -> str:
    """The figures as a Markdown table, under a line with the date and the machine."""
    from importlib.metadata import version

    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError, StopIteration):
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        cpu = next(line.split(":", 1)[1].strip() for line in lines if line.startswith("model name"))
    rows = [
        f"redik ros --bench on {datetime.date.today().isoformat()}: {cpu}, {os.cpu_count()} cores, "
        f"{platform.system()} {platform.release()}, Python {platform.python_version()}, "
        f"rclpy {version('ros-rclpy')}. "
        "Times in µs as median / 99th percentile / largest.",
        "",
        "| rate | executor | periods per s | period error | missed | compute | update back to back "
        "| state to command | arrival error | load |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for entry in figures:
        rows.append(
            f"| {entry.rate:g} Hz | {entry.executor} | {entry.periods / entry.seconds:.0f} "
            f"| {entry.period.cell()} | {entry.missed} | {entry.compute.cell()} "
            f"| {entry.back_to_back.cell()} | {entry.latency.cell()} | {entry.arrival.cell()} "
            f"| {entry.load:.1f} |"
        )
    return "\n".join(rows)
