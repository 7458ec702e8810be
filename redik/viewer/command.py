"""``redik view``: a robot in the browser, live until Ctrl-C or written as one page."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .._paths import output_file
from ..errors import InvalidInput, ViewerError
from ..resolve.methods import METHODS

if TYPE_CHECKING:
    from .scenes import Scene
    from .viewer import Viewer

DESCRIPTION = """\
Show a robot in the meshcat browser view.

By default (needs --tip): a self-motion. A PoseTask holds the hand (--tip)
where it is at the start while a StaticTorqueTask lowers the joint torques of
a load at the hand, resolved by --method. The view shows the start as a
ghost, replays the motion, draws the load's arrow and, at the elbow in the
final configuration, the secondary manipulability ellipsoid of the elbow
position under the hand position, beside the full one of J_S. On the Panda
the elbow (panda_link4) stays on a sphere about the shoulder, so both
ellipsoids are flat discs tangent to it; --elbow panda_link5 (the wrist)
shows a full 3-D ellipsoid of J_S around a flat secondary one.
"""

EPILOG = """\
Without --html or --screenshot it prints the URL of the live view and serves
it until Ctrl-C. Output paths are checked, and Chromium looked for, before
anything is computed.
"""


@dataclass(frozen=True)
class NamedView:
    """A fixed view that ``redik view ROBOT --<flag>`` draws instead of the self-motion.

    Studies built on redik offer one (the paper's ``--paper``); the command
    line that assembles ``redik`` hands them to `add_parser`, so the
    viewer itself knows none of them.
    """

    flag: str
    """The option without its dashes, such as ``"paper"``."""
    help: str
    """One line for the option's help."""
    description: str
    """A paragraph for ``redik view --help``."""
    draw: Callable[[Viewer], Scene]
    """Draws the view on a viewer and says what it drew; imports what it needs when called."""


def add_parser(commands: Any, views: Sequence[NamedView] = ()) -> None:
    """Add ``redik view`` to the ``redik`` command line, with the named ``views``."""
    parser = commands.add_parser(
        "view",
        help="show a robot, a replayed optimisation, loads and ellipsoids in the browser",
        description="\n".join([DESCRIPTION, *(view.description for view in views)]),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("robot", help="a URDF file or an example-robot-data name")
    parser.add_argument(
        "--tip", help="the hand: the frame that ends the chain and that the self-motion holds"
    )
    parser.add_argument("--base", help="frame that starts the chain")
    # One view at a time: with two flags, argparse's last would win without a word.
    named = parser.add_mutually_exclusive_group()
    for view in views:
        named.add_argument(
            f"--{view.flag}", dest="named_view", action="store_const", const=view, help=view.help
        )
    parser.add_argument("--elbow", help="frame whose ellipsoid is drawn (default: panda_link4 on the Panda)")
    parser.add_argument(
        "--load", nargs=3, type=float, default=(0.0, 0.0, -20.0), metavar=("FX", "FY", "FZ"),
        help="force at the hand, N, world axes (default: 0 0 -20)",
    )  # fmt: skip
    parser.add_argument("--start", nargs="+", type=float, metavar="Q", help="start configuration (nq values)")
    parser.add_argument("--method", choices=METHODS, default="best", help="null-space method (default: best)")
    parser.add_argument(
        "--weighting",
        choices=("identity", "inertia"),
        default="identity",
        help="weighting A (default: identity)",
    )
    parser.add_argument(
        "--ks", type=float, default=0.1, help="secondary gain of the self-motion (default: 0.1)"
    )
    parser.add_argument(
        "--html", metavar="FILE", help="write the view as one self-contained HTML page and exit"
    )
    parser.add_argument(
        "--screenshot", metavar="PNG", help="render the view's last frame to a PNG (needs Chromium)"
    )
    parser.add_argument(
        "--size", default="1280x800", help="screenshot size, WIDTHxHEIGHT (default: 1280x800)"
    )
    parser.add_argument("--open", action="store_true", help="open the live view in the web browser")
    parser.set_defaults(run=run, named_view=None)


def run(arguments: argparse.Namespace) -> int:
    """Build the view; write it out, or serve it until Ctrl-C."""
    named: NamedView | None = arguments.named_view
    width, height = _size(arguments.size)
    if named is None and arguments.tip is None:
        raise InvalidInput(
            "redik view needs --tip FRAME, the hand that the self-motion holds still "
            "(for example: redik view panda --tip panda_hand_tcp), or a named view such as --paper"
        )
    html = None if arguments.html is None else output_file(arguments.html, "--html")
    screenshot = None if arguments.screenshot is None else output_file(arguments.screenshot, "--screenshot")
    if screenshot is not None:
        from .browser import find_chromium

        if find_chromium() is None:
            raise ViewerError(
                "--screenshot needs Chromium: install it (apt-get install chromium) or set REDIK_CHROMIUM"
            )

    from ..model.loading import load
    from . import scenes
    from .viewer import Viewer

    robot = load(arguments.robot, tip=arguments.tip, base=arguments.base)
    serve = html is None and screenshot is None
    with Viewer(robot, open=arguments.open and serve) as viewer:
        if named is not None:
            scene = named.draw(viewer)
        else:
            scene = scenes.self_motion_view(
                viewer, arguments.tip, start=arguments.start, load=arguments.load, elbow=arguments.elbow,
                method=arguments.method, weighting=None if arguments.weighting == "identity" else "inertia",
                ks=arguments.ks,
            )  # fmt: skip
        print(scene.title)
        print(scene.table())
        print(scene.caption)
        if html is not None:
            print(f"wrote {viewer.save(html, scene.title, scene.caption)}")
        if screenshot is not None:
            print(
                f"wrote {viewer.screenshot(screenshot, width, height, caption=scene.caption, at=scene.still)}"
            )
        if serve:
            print(f"live view: {viewer.url}  (Ctrl-C to stop)", flush=True)
            try:
                while True:
                    time.sleep(3600.0)
            except KeyboardInterrupt:
                print("stopped")
    return 0


def _size(text: str) -> tuple[int, int]:
    width, _, height = text.lower().partition("x")
    if not (width.isdigit() and height.isdigit() and int(width) > 0 and int(height) > 0):
        raise InvalidInput(f"--size must be WIDTHxHEIGHT in pixels, such as 1280x800, got {text!r}")
    return int(width), int(height)
