"""``redik view``: a robot in the browser, live until Ctrl-C or written as one page."""

from __future__ import annotations

import argparse
import time
from typing import Any

from ..errors import InvalidInput
from ..resolve.methods import METHODS

DESCRIPTION = """\
Show a robot in the meshcat browser view.

With --paper (the planar 4R of robots/planar_4r.urdf): the configurations of
the paper's Fig. 5 as ghosts, while the arm replays approach (a), best
projection at kp=0.5, ks=0.25 from q0 = (2.43, -2.18, 0.70, -1.57) to the
target p0 = (1.2, 0.9) under the load f = (0, 1). q_M and q'' are drawn as
printed (both lie on p0); the printed q_m and q' do not lie on p0, so the
view draws where redik's runs end instead: q_m from approach (a), q' from
approach (b) at kp=0.005, ks=0.0025 (it matches the printed q' except q3),
and the end of (b) at kp=0.05, ks=0.025. The terminal lists them all.

Otherwise (needs --tip): a self-motion. A PoseTask holds the hand (--tip)
where it is at the start while a StaticTorqueTask lowers the joint torques of
a load at the hand, resolved by --method. The view shows the start as a
ghost, replays the motion, draws the load's arrow and, at the elbow in the
final configuration, the secondary manipulability ellipsoid of the elbow
position under the hand position, beside the full one of J_S. On the Panda
the elbow (panda_link4) stays on a sphere about the shoulder, so both
ellipsoids are flat discs tangent to it; --elbow panda_link5 (the wrist)
shows a full 3-D ellipsoid of J_S around a flat secondary one.

Without --html or --screenshot it prints the URL of the live view and serves
it until Ctrl-C.
"""


def add_parser(commands: Any) -> None:
    """Add ``redik view`` to the ``redik`` command line."""
    parser = commands.add_parser(
        "view",
        help="show a robot, a replayed optimisation, loads and ellipsoids in the browser",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("robot", help="a URDF file or an example-robot-data name")
    parser.add_argument(
        "--tip", help="the hand: the frame that ends the chain and that the self-motion holds"
    )
    parser.add_argument("--base", help="frame that starts the chain")
    parser.add_argument(
        "--paper", action="store_true", help="the paper's Fig. 5 and approach (a) on the planar 4R"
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
    parser.set_defaults(run=run)


def run(arguments: argparse.Namespace) -> int:
    """Build the view; write it out, or serve it until Ctrl-C."""
    from ..model.robot import load
    from . import scenes
    from .viewer import Viewer

    width, height = _size(arguments.size)
    if not arguments.paper and arguments.tip is None:
        raise InvalidInput(
            "redik view needs --tip FRAME, the hand that the self-motion holds still "
            "(for example: redik view panda --tip panda_hand_tcp), or --paper on the planar 4R"
        )
    robot = load(arguments.robot, tip=arguments.tip, base=arguments.base)
    serve = not (arguments.html or arguments.screenshot)
    with Viewer(robot, open=arguments.open and serve) as viewer:
        if arguments.paper:
            scene = scenes.paper_view(viewer)
        else:
            scene = scenes.self_motion_view(
                viewer, arguments.tip, start=arguments.start, load=arguments.load, elbow=arguments.elbow,
                method=arguments.method, weighting=None if arguments.weighting == "identity" else "inertia",
                ks=arguments.ks,
            )  # fmt: skip
        print(scene.title)
        print(scene.table())
        print(scene.caption)
        if arguments.html:
            print(f"wrote {viewer.save(arguments.html, scene.title, scene.caption)}")
        if arguments.screenshot:
            print(f"wrote {viewer.screenshot(arguments.screenshot, width, height, caption=scene.caption)}")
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
