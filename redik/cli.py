"""The ``redik`` command line."""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Sequence

from . import __version__


def _info(arguments: argparse.Namespace) -> int:
    from .model.robot import load

    robot = load(arguments.robot, tip=arguments.tip, base=arguments.base)
    print(robot)
    print(f"  urdf: {robot.urdf_path}")
    for name, joint in zip(robot.joint_names, robot.model.joints[1:], strict=True):
        lower, upper = robot.lower[joint.idx_q], robot.upper[joint.idx_q]
        print(f"  joint {name:<28} {joint.shortname():<16} [{lower:>9.4f}, {upper:>9.4f}]")
    if arguments.frames:
        print("  frames: " + ", ".join(robot.frame_names))
    return 0


# Subcommands that live next to what they run. Each module offers
# ``add_parser(commands)`` that adds one subparser with ``set_defaults(run=...)``;
# it must import nothing heavy at module level, so that ``redik --help`` stays fast.
SUBCOMMAND_MODULES: tuple[str, ...] = (
    "redik.experiments.cli",
    "redik.viewer.command",
    "redik.benchmarks.command",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="redik",
        description="Inverse kinematics of redundant manipulators with best null-space projection.",
    )
    parser.add_argument("--version", action="version", version=f"redik {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    info = commands.add_parser("info", help="describe a robot: its chain, joints and limits")
    info.add_argument("robot", help="a URDF file or an example-robot-data name")
    info.add_argument("--tip", help="frame that ends the chain")
    info.add_argument("--base", help="frame that starts the chain")
    info.add_argument("--frames", action="store_true", help="also list every frame")
    info.set_defaults(run=_info)
    for module in SUBCOMMAND_MODULES:
        importlib.import_module(module).add_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    from .errors import RedikError

    parser = build_parser()
    arguments = parser.parse_args(argv)
    if arguments.command is None:
        parser.print_help()
        return 0
    try:
        return int(arguments.run(arguments))
    except RedikError as error:
        parser.exit(2, f"redik {arguments.command}: error: {error}\n")
