"""Fake hardware for the node: ideal position-controlled joints that publish their joint states.

``python -m redik.ros.hardware --joints J1 J2 ... --positions Q1 Q2 ...``
runs it alone (``redik ros --bench`` does, in a process of its own), and
prints when each command arrived, as JSON, when SIGINT or SIGTERM ends it.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import rclpy
from numpy.typing import ArrayLike
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from .executors import EXECUTORS, executor

COMMAND_QUEUE = 1000
"""How many commands the subscriptions keep while the hardware's executor is busy: a second at 1 kHz."""


class FakeHardware(Node):
    """Joints that are where they were last commanded: the next joint state carries each command.

    It takes position commands (std_msgs/Float64MultiArray, one value per
    joint of ``joints``, in that order, as ros2_control's forward command
    controller does) and trajectories (trajectory_msgs/JointTrajectory,
    matched by name: the joints go to the last point). At ``rate`` Hz it
    publishes sensor_msgs/JointState with the ``extra`` joints first and the
    commanded ones in reverse order, so that a reader must match by name.

    Args:
        joints: the commanded joints, in the order of the position commands.
        positions: where they start (len(joints),).
        extra: other joints and their positions, published too and never moved.
        rate: how often the joint states are published, Hz.
        record: keep every command and every state published, in
            `commands` and `states`.
        commands_topic, trajectory_topic, joint_states_topic: the topics.
        **options: passed on to ``rclpy.node.Node`` (``context``, ``namespace``...).

    Attributes:
        positions: (len(joints),) where the joints are.
        publishing: set it to ``False`` to stop publishing joint states, as a
            failed driver would, and back to ``True``.
        arrivals: ``time.perf_counter_ns()`` when each command arrived.
    """

    def __init__(
        self,
        joints: Sequence[str],
        positions: ArrayLike,
        *,
        extra: Mapping[str, float] | None = None,
        rate: float = 200.0,
        record: bool = False,
        commands_topic: str = "/forward_position_controller/commands",
        trajectory_topic: str = "/joint_trajectory_controller/joint_trajectory",
        joint_states_topic: str = "/joint_states",
        node_name: str = "fake_hardware",
        **options: Any,
    ) -> None:
        super().__init__(node_name, **options)
        self.joints = list(joints)
        self.positions = np.array(positions, dtype=float)
        if self.positions.shape != (len(self.joints),):
            raise ValueError(
                f"give one position per joint: {len(self.joints)} joints, {self.positions.size} positions"
            )
        self._extra = dict(extra or {})
        self._names = [*self._extra, *reversed(self.joints)]
        self._fixed = list(self._extra.values())
        self.publishing = True
        self.record = record
        self.commands: list[np.ndarray] = []
        """Every command received, as joint positions in `joints` order (with ``record``)."""
        self.states: list[tuple[float, np.ndarray]] = []
        """Every state published: its stamp (s) and the joint positions (with ``record``)."""
        self.arrivals: list[int] = []
        self._publisher = self.create_publisher(JointState, joint_states_topic, 10)
        # A deep queue: a command that waits for a busy executor is late, never lost.
        self.create_subscription(Float64MultiArray, commands_topic, self._on_positions, COMMAND_QUEUE)
        self.create_subscription(JointTrajectory, trajectory_topic, self._on_trajectory, COMMAND_QUEUE)
        self.create_timer(1.0 / rate, self._publish)

    def _on_positions(self, message: Float64MultiArray) -> None:
        values = np.asarray(message.data, dtype=float)
        if values.shape == self.positions.shape:
            self._move(values)

    def _on_trajectory(self, message: JointTrajectory) -> None:
        if not message.points:
            return
        values = self.positions.copy()
        last = message.points[-1].positions
        for name, value in zip(message.joint_names, last, strict=False):
            if name in self.joints:
                values[self.joints.index(name)] = value
        self._move(values)

    def _move(self, values: np.ndarray) -> None:
        self.arrivals.append(time.perf_counter_ns())
        self.positions = values
        if self.record:
            self.commands.append(values.copy())

    def _publish(self) -> None:
        if not self.publishing:
            return
        message = JointState(name=self._names, position=[*self._fixed, *self.positions[::-1].tolist()])
        now = self.get_clock().now()
        message.header.stamp = now.to_msg()
        self._publisher.publish(message)
        if self.record:
            self.states.append((now.nanoseconds * 1e-9, self.positions.copy()))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fake hardware until SIGINT or SIGTERM; then print the command arrival times as JSON."""
    parser = argparse.ArgumentParser(prog="python -m redik.ros.hardware", description=__doc__)
    parser.add_argument("--joints", nargs="+", required=True)
    parser.add_argument("--positions", nargs="+", type=float, required=True)
    parser.add_argument("--rate", type=float, default=200.0)
    parser.add_argument("--executor", choices=EXECUTORS, default="events")
    arguments = parser.parse_args(argv)
    stop = False

    def end(signum: int, frame: object) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, end)
    signal.signal(signal.SIGTERM, end)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    hardware = FakeHardware(arguments.joints, arguments.positions, rate=arguments.rate, context=context)
    spinner = executor(arguments.executor, context)
    spinner.add_node(hardware)
    print("ready", flush=True)
    while not stop:
        spinner.spin_once(timeout_sec=0.05)
    hardware.destroy_node()
    rclpy.try_shutdown(context=context)
    json.dump({"arrivals": hardware.arrivals}, sys.stdout)
    print(flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
