"""``redik ros``: the controller node, its timing measurement, and a recorded demonstration run."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .executors import EXECUTORS, executor

DESCRIPTION = """\
Run redik's controller as a ROS 2 node (redik.ros.ControllerNode): joint
states on /joint_states and a target on ~/target_pose or ~/target_point in,
joint position commands out (or a trajectory), with ~/status diagnostics,
~/markers for RViz and the ~/hold and ~/resume services. The parameters come
from --params FILE (a ROS 2 parameters YAML file) and --ros-args; docs/ros.md
lists them. Needs the [ros] extra: pip install "redik[ros]".

--bench runs the node against fake hardware in another process and prints its
period jitter and latency at each --rates; --demo drives the Panda past a
sphere on fake hardware and replays the recorded joint states in the viewer.
SIGINT (Ctrl-C) or SIGTERM ends the node.
"""


def add_parser(commands: Any) -> None:
    """Add ``redik ros`` to the ``redik`` command line."""
    parser = commands.add_parser(
        "ros",
        help="run redik's controller as a ROS 2 node; --bench times it, --demo records a run",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--params", metavar="FILE", help="a ROS 2 parameters file (YAML, '/**:' or the node's name)"
    )
    parser.add_argument("--name", default="redik", help="the node's name (default: redik)")
    parser.add_argument(
        "--executor", choices=EXECUTORS, default="events",
        help="rclpy's executor: events (rclpy.experimental.EventsExecutor) or single (default: events)",
    )  # fmt: skip
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--bench", action="store_true", help="measure the period jitter and the latency")
    mode.add_argument("--demo", action="store_true", help="drive the Panda past a sphere on fake hardware")
    parser.add_argument(
        "--rates", nargs="+", type=float, metavar="HZ", help="--bench: the control rates (default: 200 1000)"
    )
    parser.add_argument("--seconds", type=float, help="--bench: how long each rate runs (default: 10)")
    parser.add_argument(
        "--screenshot", metavar="PNG", help="--demo: render the replayed run to a PNG (Chromium)"
    )
    parser.add_argument("--html", metavar="FILE", help="--demo: write the replayed run as one HTML page")
    parser.add_argument(
        "--ros-args", dest="ros_args", nargs=argparse.REMAINDER, default=[],
        help="everything after it goes to ROS (for example -p tip:=panda_hand_tcp)",
    )  # fmt: skip
    parser.set_defaults(run=run)


# Options that only one mode reads: --bench, --demo, or the node (None), which runs without either.
OPTIONS: dict[str, str | None] = {
    "--rates": "--bench",
    "--seconds": "--bench",
    "--screenshot": "--demo",
    "--html": "--demo",
    "--params": None,
    "--ros-args": None,
}


def run(arguments: argparse.Namespace) -> int:
    """Run the node until SIGINT or SIGTERM, or the bench, or the demonstration."""
    from ..errors import InvalidInput
    from . import require

    mode = "--bench" if arguments.bench else "--demo" if arguments.demo else None
    for option, owner in OPTIONS.items():
        if getattr(arguments, option[2:].replace("-", "_")) and owner != mode:
            raise InvalidInput(
                f"{option} goes with {owner}" if owner else f"{option} is for the node, not {mode}"
            )
    require()
    if arguments.bench:
        from .bench import bench, table

        rates, seconds = arguments.rates or [200.0, 1000.0], arguments.seconds or 10.0
        if any(not rate > 0.0 for rate in rates) or not seconds > 0.0:
            raise InvalidInput("--rates and --seconds must be positive")
        print(table(bench(rates, seconds, EXECUTORS)))
        return 0
    if arguments.demo:
        from .demo import demo

        print(demo(screenshot=arguments.screenshot, html=arguments.html))
        return 0
    return spin(arguments.params, arguments.ros_args, arguments.name, arguments.executor)


def spin(params: str | None, ros_args: list[str], name: str, kind: str) -> int:
    """Run one `redik.ros.ControllerNode` with the ``kind`` of executor until SIGINT or SIGTERM."""
    import rclpy
    from rclpy.exceptions import NameValidationException, ParameterException
    from rclpy.signals import SignalHandlerOptions

    from ..errors import InvalidInput
    from .node import ControllerNode

    args = []
    if params is not None:
        if not Path(params).is_file():
            raise InvalidInput(f"--params {params}: no such file")
        args += ["--ros-args", "--params-file", params]
    if ros_args:
        args += ["--ros-args", *ros_args]
    context = rclpy.Context()
    try:
        # SIGINT and SIGTERM raise KeyboardInterrupt (redik's command line), which ends the loop below.
        rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as error:
        where = f"--params {params}" if params is not None else "--ros-args"
        raise InvalidInput(
            f"{where}: ROS cannot read it ({' '.join(str(error).split())}); note that a list in a "
            "parameters file holds values of one type: 0.0, not 0, among floats"
        ) from error
    try:
        try:
            node = ControllerNode(node_name=name, context=context)
        except (NameValidationException, ParameterException) as error:
            raise InvalidInput(f"ROS refuses the node: {' '.join(str(error).split())}") from error
        spinner = executor(kind, context)
        spinner.add_node(node)
        try:
            while context.ok():
                spinner.spin_once(timeout_sec=0.1)
        except KeyboardInterrupt:
            node.get_logger().info("interrupted: stopping")
        finally:
            spinner.shutdown()
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return 0
