"""Time one distance-and-gradient evaluation, and the share of it spent in coal.

The scene of the collision issue: the Panda (tip ``panda_hand_tcp``) with its
SRDF self-collision pairs and three primitive obstacles (a sphere beside the
elbow, a box under the hand, a capsule post), at the SRDF's reference
posture. One evaluation is :meth:`CollisionPairs.distances
<redik.model.collision.CollisionPairs.distances>` on kinematics already
computed: it places the geometry (Pinocchio), runs GJK/EPA on every pair
(coal, through ``pinocchio.computeDistances``), reads the results and builds
the gradients (redik). The forward kinematics pass that every task shares is
timed beside it, on its own data. Run ``python -m redik.benchmarks.collision``.
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

from ..model.collision import CollisionPairs, Obstacle
from ..model.loading import load
from ..model.robot import Robot
from .timing import measure

PANDA_TIP = "panda_hand_tcp"
#: The Panda's "default" group state in its SRDF.
REFERENCE = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
INFLUENCE = 0.10


def panda_scene() -> tuple[Robot, CollisionPairs, np.ndarray]:
    """The robot, its collision pairs with the three obstacles, and the configuration."""
    robot = load("panda", tip=PANDA_TIP)
    kinematics = robot.kinematics(REFERENCE)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    hand = kinematics.placement(robot.frame_id(PANDA_TIP)).translation
    obstacles = [
        Obstacle.sphere(elbow + np.array([0.0, 0.22, 0.0]), 0.05),
        Obstacle.box(pin.SE3(np.eye(3), hand - np.array([0.0, 0.0, 0.12])), [0.3, 0.3, 0.04]),
        Obstacle.capsule(pin.SE3(np.eye(3), hand + np.array([0.0, -0.2, 0.1])), 0.04, 0.6),
    ]
    return robot, CollisionPairs(robot, obstacles), REFERENCE.copy()


def run(rounds: int = 15) -> dict[str, float]:
    """Median times in microseconds, and the pair counts."""
    robot, pairs, q = panda_scene()
    kinematics = robot.kinematics(q)
    near = pairs.distances(kinematics, INFLUENCE)
    # The kinematics pass on its own data, so that ``kinematics`` above stays current.
    model, data = robot.model, robot.model.createData()
    timings = measure(
        {
            "kinematics": lambda: pin.computeJointJacobians(model, data, q),
            "near pairs": lambda: pairs.distances(kinematics, INFLUENCE),
            "all pairs": lambda: pairs.distances(kinematics),
            "placements": lambda: pairs.place(kinematics),
            "coal": lambda: pin.computeDistances(pairs.model, pairs.data),
        },
        rounds=rounds,
    )
    figures = {name: timing.median for name, timing in timings.items()}
    figures["pairs"] = len(pairs)
    figures["near"] = int(near.pair.size)
    figures["closest"] = float(near.distance.min()) if near.pair.size else float("nan")
    return figures


def main(argv: list[str] | None = None) -> None:
    """Print the figures of :func:`run`."""
    parser = argparse.ArgumentParser(prog="python -m redik.benchmarks.collision", description=__doc__)
    parser.add_argument("--rounds", type=int, default=15, help="interleaved timing rounds (default 15)")
    figures = run(parser.parse_args(argv).rounds)
    pairs, near = int(figures["pairs"]), int(figures["near"])
    print(f"Panda, SRDF self-pairs + 3 obstacles: {pairs} pairs, {near} within {INFLUENCE} m "
          f"(closest {figures['closest'] * 1e3:.1f} mm)")  # fmt: skip
    for label, total in (("near pairs", figures["near pairs"]), ("all pairs", figures["all pairs"])):
        coal, placing = figures["coal"], figures["placements"]
        python = total - coal - placing
        print(
            f"  evaluation, {label:>10}: {total:6.1f} us = coal {coal:5.1f} ({coal / total:4.0%}) "
            f"+ placements {placing:4.1f} ({placing / total:4.0%}) + redik/Python {python:5.1f} "
            f"({python / total:4.0%})"
        )
    print(f"  kinematics pass (shared by every task, not in the above): {figures['kinematics']:.1f} us")


if __name__ == "__main__":
    main()
