"""The paper's Fig. 5 in the browser view: ``redik view robots/planar_4r.urdf --paper``.

The study owns its view: this module draws on a [`Viewer`][redik.Viewer] with
the viewer's public API, so the viewer knows nothing of the paper.
"""

from __future__ import annotations

import numpy as np

import redik
from redik.viewer.camera import frame_positions
from redik.viewer.markers import ARROW_LENGTH
from redik.viewer.scenes import Scene, Shown

from .paper import FORCE, PRINTED, Q0, TARGET, torque_maximum

TOP_VIEW = (0.0, -0.001, 1.0)
"""Straight down on the arm's plane, x to the right and y up as in Fig. 5 (the camera keeps z up)."""


def paper_view(viewer: redik.Viewer) -> Scene:
    """Fig. 5 of the paper on the planar 4R, seen from above, with approach (a) replayed.

    Ghosts: q_M and q'' as printed (both lie on p0), and the ends of redik's
    runs: q_m from approach (a) (best projection, kp = 0.5, ks = 0.25) and
    the two runs of approach (b) (gradient projection) at the paper's gains.
    The printed q_m and q' do not lie on p0 (typos); the kp = 0.005 run of
    (b) ends at the printed q' but for q3. The paper calls q_M the absolute
    maximum of |tau|; the true maximum on p0 (from the ground truth) is
    larger, and the table says so.
    """
    robot = viewer.robot
    if robot.nq != 4 or "ee" not in robot.frame_names:
        raise redik.InvalidInput(
            f"--paper needs the paper's planar 4R (robots/planar_4r.urdf, tip frame 'ee'), got {robot!r}"
        )
    printed = {p.name: p.q for p in PRINTED}
    hand = redik.PositionTask(robot, "ee", TARGET, axes="xy")
    torque = redik.StaticTorqueTask(robot, "ee", FORCE)
    best = redik.solve(hand, torque, Q0, method="best", kp=0.5, ks=0.25)
    fast = redik.solve(hand, torque, Q0, method="gradient", kp=0.05, ks=0.025, max_iter=5000)
    slow = redik.solve(hand, torque, Q0, method="gradient", kp=0.005, ks=0.0025, max_iter=20000)
    maximum = torque_maximum()

    def shown(label: str, q: np.ndarray, source: str) -> Shown:
        return Shown(label, q, source, float(np.linalg.norm(torque.residual(q))))

    def run(result: redik.Result, name: str) -> str:
        state = "converged" if result.converged else "stopped"
        return f"redik {name}: {state} after {result.iterations} iterations"

    configurations = [
        shown(
            "q_M",
            printed["q_M"],
            'as printed (on p0), near q⁰; the paper\'s "absolute maximum", but the true maximum '
            f"on p0 is |tau| = {maximum.torque_norm:.3f}, elsewhere",
        ),
        shown("q_m", best.q, run(best, "(a) best, kp=0.5 ks=0.25")),
        shown("q′", slow.q, run(slow, "(b) gradient, kp=0.005 ks=0.0025") + "; printed q3 = 1.22"),
        shown("q″", printed["q''"], "as printed (on p0); neither (b) run ends here"),
        shown("(b) kp=0.05", fast.q, run(fast, "(b) gradient, kp=0.05 ks=0.025")),
    ]
    viewer.clear()
    viewer.ghosts([c.q for c in configurations], labels=[c.label for c in configurations])
    viewer.target([*TARGET, 0.0])
    viewer.force("ee", FORCE)
    viewer.play(best, fps=30)
    arrow_tip = robot.frame_placement(best.q, "ee").translation + ARROW_LENGTH * viewer.size * FORCE
    points = np.vstack(
        [arrow_tip, *(frame_positions(robot, q) for q in [Q0, *(c.q for c in configurations)])]
    )
    viewer.fit(points, direction=TOP_VIEW, margin=1.15)
    caption = (
        "Planar 4R (Lenarčič, Section 6, Fig. 5), from above. Ghosts: q_M and q″ as printed, both on p0; "
        "q_m, q′ and (b) kp=0.05 where redik's runs end (the printed q_m and q′ are not on p0).\n"
        f"The arm replays approach (a), best projection at kp=0.5, ks=0.25, from q⁰ to q_m "
        f"({best.iterations} iterations). Red ball: p0 = (1.2, 0.9). Arrow: f = (0, 1) at the tip."
    )
    return Scene("redik: the paper's planar 4R", caption, configurations, best)
