"""``redik paper``: Section 6 and the workspace study; the named views of ``redik view``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from ..viewer.command import NamedView

if TYPE_CHECKING:
    from ..viewer import Viewer
    from ..viewer.scenes import Scene


def add_parser(commands: Any) -> None:
    """Add the ``paper`` subcommand to the ``redik`` command line."""
    parser = commands.add_parser(
        "paper",
        help="reproduce the paper's 4R study (Figs. 3-6) and the workspace study",
        description=(
            "Run the paper's Section 6 on the planar 4R arm and the study over its workspace; "
            "write fig3.png, fig4.png, fig5.png, fig6.png, workspace.png, workspace_line_search.png "
            "and summary.json. "
            "Ctrl-C (or SIGTERM) stops it and its worker processes."
        ),
    )
    parser.add_argument("--out", default="paper", help="output directory (default: %(default)s)")
    parser.add_argument("--quick", action="store_true", help="a small workspace study, for tests")
    parser.add_argument(
        "--workers", type=int, default=None, help="processes of the workspace study (default: all cores)"
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.set_defaults(run=_run)


def _run(arguments: argparse.Namespace) -> int:
    from .._paths import output_folder
    from ..errors import InvalidInput
    from .report import OUTPUTS, write_report
    from .workspace import worker_pool

    if arguments.workers is not None and arguments.workers < 1:
        raise InvalidInput(f"--workers must be at least 1, got {arguments.workers}")
    out = output_folder(arguments.out, "--out")
    with worker_pool(arguments.workers) as pool:
        summary = write_report(out, quick=arguments.quick, executor=pool, progress=not arguments.no_progress)
    print(f"wrote {', '.join(str(out / name) for name in OUTPUTS)}")
    width = max(
        len(label) for name in ("workspace", "workspace_line_search") for label in summary[name]["all_gains"]
    )
    for name in ("workspace", "workspace_line_search"):
        workspace = summary[name]
        print(f"{name}: {workspace['targets']} targets x {workspace['starts_per_target']} starts")
        for label, stats in workspace["all_gains"].items():
            print(
                f"  {label:<{width}} global {stats['global_rate']:6.1%}  "
                f"converged {stats['converged_rate']:6.1%}  "
                f"median iterations {stats['median_iterations']:7.0f}  "
                f"evaluations {stats['median_evaluations']:7.0f}  "
                f"median cost ratio {stats['median_cost_ratio']:.4f}"
            )
    return 0


def _paper_view(viewer: Viewer) -> Scene:
    from .view import paper_view

    return paper_view(viewer)


PAPER_VIEW = NamedView(
    flag="paper",
    help="the paper's Fig. 5 and approach (a) on the planar 4R",
    description="""\
With --paper (the planar 4R of robots/planar_4r.urdf): the configurations of
the paper's Fig. 5 as ghosts, seen from above, while the arm replays
approach (a), best projection at kp=0.5, ks=0.25 from q0 = (2.43, -2.18,
0.70, -1.57) to the target p0 = (1.2, 0.9) under the load f = (0, 1). q_M
and q'' are drawn as printed (both lie on p0; the paper calls q_M the
absolute maximum of |tau|, but the true maximum on p0 is 2.988, elsewhere);
the printed q_m and q' do not lie on p0, so the view draws where redik's
runs end instead: q_m from approach (a), q' from approach (b) at kp=0.005,
ks=0.0025 (it matches the printed q' except q3), and the end of (b) at
kp=0.05, ks=0.025. The terminal lists them all.
""",
    draw=_paper_view,
)
"""``redik view robots/planar_4r.urdf --paper``: the paper study's own view."""


def _whole_body_view(viewer: Viewer) -> Scene:
    from .whole_body import whole_body_view

    return whole_body_view(viewer)


WHOLE_BODY_VIEW = NamedView(
    flag="whole-body",
    help="Talos on both feet keeps its balance and reaches with its right hand (notebook 05)",
    description="""\
With --whole-body (redik view talos): Talos stands on both feet in its
half-sitting posture; its soles are held (the top level), its centre of mass
stays over the support, its right hand goes through three waypoints and back,
and the gravity torques are lowered with what is left, by best projection at
200 Hz within the position limits and joint speeds. The view replays the run
with the waypoints and the start and farthest lean as ghosts.
""",
    draw=_whole_body_view,
)


def _obstacles_view(viewer: Viewer) -> Scene:
    from .obstacles import obstacles_view

    return obstacles_view(viewer)


OBSTACLES_VIEW = NamedView(
    flag="obstacles",
    help="the capsule Panda's hand on a line past a sphere on its elbow's path (notebook 03)",
    description="""\
With --obstacles (redik view panda_collision --tip panda_hand_tcp): the
hand follows a 30 cm line past a 5 cm sphere set on the elbow's path, by best
projection with Collisions (2 cm margin, 10 cm influence) while the rest of
the redundancy lowers the torques of a 20 N load. The view replays the run
with the sphere and, between coal's closest points, the segments of the pairs
within the influence distance, red at the margin and green at the influence
distance; a ghost shows the arm in the sphere without avoidance.
""",
    draw=_obstacles_view,
)
"""``redik view panda_collision --tip panda_hand_tcp --obstacles``: notebook 03's scene."""


def _mujoco_view(viewer: Viewer) -> Scene:
    import importlib.util

    from ..errors import InvalidInput

    if importlib.util.find_spec("mujoco") is None:
        raise InvalidInput("--mujoco needs MuJoCo, which is not installed: pip install 'redik[mujoco]'")
    from .mujoco_circle import mujoco_view

    return mujoco_view(viewer)


MUJOCO_VIEW = NamedView(
    flag="mujoco",
    help="the Panda in MuJoCo: redik's controller in closed loop with physics (notebook 06)",
    description="""\
With --mujoco (redik view panda --tip panda_hand_tcp; needs the [mujoco]
extra): MuJoCo simulates the Panda with a 20 N payload in its hand for 3 s,
while redik's controller drives its position servos in closed loop: the hand
on a 10 cm circle, the load's torques lowered by best projection, a 5 cm
sphere beside the elbow's path kept 2 cm away by Collisions. The view replays
the configurations MuJoCo measured, with the sphere; the still is where the
arm comes closest to it.
""",
    draw=_mujoco_view,
)
"""``redik view panda --tip panda_hand_tcp --mujoco``: notebook 06's closed loop, replayed."""
