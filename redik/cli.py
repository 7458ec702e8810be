"""The ``redik`` command line."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import threading
from collections.abc import Iterator, Sequence

from . import __version__


def _info(arguments: argparse.Namespace) -> int:
    from .model.loading import load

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
    "redik.benchmarks.command",
    "redik.ros.command",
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
    # redik view knows no study; the studies that own a view hand it over here.
    from .experiments.cli import MUJOCO_VIEW, OBSTACLES_VIEW, PAPER_VIEW, WHOLE_BODY_VIEW
    from .viewer.command import add_parser as add_view

    add_view(commands, views=[PAPER_VIEW, WHOLE_BODY_VIEW, OBSTACLES_VIEW, MUJOCO_VIEW])
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    A [`RedikError`][redik.RedikError] or an ``OSError`` ends the command with one
    line on stderr and status 2; Ctrl-C and SIGTERM end it with status 130
    (after ``with`` blocks and ``finally`` clauses have run: worker pools and
    meshcat servers stop with it).
    """
    from .errors import RedikError

    parser = build_parser()
    arguments = parser.parse_args(argv)
    if arguments.command is None:
        parser.print_help()
        return 0
    with _sigterm_as_interrupt():
        try:
            return int(arguments.run(arguments))
        except (RedikError, OSError) as error:
            parser.exit(2, f"redik {arguments.command}: error: {_one_line(error)}\n")
        except KeyboardInterrupt:
            parser.exit(130, f"redik {arguments.command}: interrupted\n")


def _one_line(error: Exception) -> str:
    """The error's message on one line; a file name (which may be URDF text given as a path) abridged."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        name = " ".join(str(error.filename).split())
        name = name if len(name) <= 80 else f"{name[:60]}... ({len(name)} characters)"
        return f"{name}: {error.strerror}"
    return " ".join(str(error).split()) or type(error).__name__


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Let SIGTERM raise KeyboardInterrupt, as Ctrl-C does, so that the command cleans up."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
