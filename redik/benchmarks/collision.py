"""Time a collision-aware step on the Panda, Pink's beside it, and the share of it spent in coal.

The scene of the collision issue: the Panda (tip ``panda_hand_tcp``) with its
SRDF self-collision pairs and three primitive obstacles (a sphere beside the
elbow, a box under the hand, a capsule post), at the SRDF's reference
posture, the hand asked to move 5 cm towards the sphere. Two geometries of
the same arm: example-robot-data's ``panda_collision`` (capsules and
spheres, the fast one) and ``panda`` (the convex hulls of its meshes).

* **redik**: [`Stack.step`][redik.solvers.stack.Stack.step] of a
  [`PoseTask`][redik.PoseTask] primary and a [`PostureTask`][redik.PostureTask]
  secondary with [`Collisions`][redik.Collisions] (margin 2 cm, influence 10 cm):
  the tasks, the velocity damper's rows (coal measures the pairs that the
  bounding capsules cannot place beyond the influence distance), the
  active-set step, and the guarantee's coal check at the landing
  configuration ([`Collisions.admit`][redik.limits.base.NativeLimit.admit]).
* **Pink**: ``pink.solve_ik`` with a ``FrameTask`` and a ``PostureTask`` on
  the same targets and a ``SelfCollisionBarrier`` over the same pairs (the
  obstacles are objects of the same geometry model), with daqp; its
  ``Configuration.update`` runs Pinocchio's collision and distance passes.
  The barrier holds the pairs within the influence distance at this posture.
* **coal pass**: the signed distances of every pair at once
  ([`CollisionPairs.signed_distances`][redik.model.collision.distances.CollisionPairs.signed_distances]),
  for scale.

The share of the collision step spent in coal is measured apart, over
steps at the same configuration: the time inside its coal passes (counted by
the compiled collision room, ``redik._native.collision.coal_work``) over the
time of the steps, with the pairs those passes measured.

Timed interleaved (`redik.benchmarks.timing`). Run
``python -m redik.benchmarks.collision`` or ``redik bench``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .. import _native
from ..limits import Collisions
from ..model.collision import CollisionPairs, Obstacle
from ..model.loading import load
from ..model.robot import Robot
from ..solvers.stack import Stack
from ..tasks import PoseTask, PostureTask
from .timing import Timing, measure

PANDA_TIP = "panda_hand_tcp"
#: The Panda's "default" group state in its SRDF.
REFERENCE = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
MARGIN = 0.02
INFLUENCE = 0.10
#: The two collision geometries of the Panda in example-robot-data.
GEOMETRIES = {"capsules": "panda_collision", "convex hulls": "panda"}


@dataclass(frozen=True)
class Scene:
    """The robot, its collision limit with the three obstacles, the tasks and the configuration."""

    robot: Robot
    collisions: Collisions
    primary: PoseTask
    posture: PostureTask
    q: np.ndarray


def obstacles(robot: Robot, q: np.ndarray) -> list[Obstacle]:
    """A sphere beside the elbow, a box under the hand, a capsule post beside it."""
    kinematics = robot.kinematics(q)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    hand = kinematics.placement(robot.frame_id(PANDA_TIP)).translation
    return [
        Obstacle.sphere(elbow + np.array([0.0, 0.22, 0.0]), 0.05),
        Obstacle.box(pin.SE3(np.eye(3), hand - np.array([0.0, 0.0, 0.12])), [0.3, 0.3, 0.04]),
        Obstacle.capsule(pin.SE3(np.eye(3), hand + np.array([0.0, -0.2, 0.1])), 0.04, 0.6),
    ]


def panda_scene(geometry: str = "capsules") -> Scene:
    """The scene of the module documentation, with one of `GEOMETRIES`."""
    robot = load(GEOMETRIES[geometry], tip=PANDA_TIP)
    q = REFERENCE.copy()
    collisions = Collisions(robot, obstacles(robot, q), margin=MARGIN, influence=INFLUENCE)
    goal = robot.frame_placement(q, PANDA_TIP)
    goal = pin.SE3(goal.rotation, goal.translation + np.array([0.0, 0.05, 0.0]))
    return Scene(robot, collisions, PoseTask(robot, PANDA_TIP, goal), PostureTask(robot, q), q)


def pairs_only(robot: Robot) -> CollisionPairs:
    """The scene's pairs alone (for the coal figure), on a GeometryData of their own."""
    return CollisionPairs(robot, obstacles(robot, REFERENCE))


def step_times(scene: Scene, rounds: int = 15, peers: bool = True) -> dict[str, Timing | float]:
    """Median times (µs) of the subjects of the module documentation, interleaved; and the pair counts.

    The same step without collisions is timed beside them; ``peers=False`` leaves Pink out.
    """
    robot, q = scene.robot, scene.q
    stack = Stack([scene.primary, scene.posture], limits=[scene.collisions])
    plain = Stack([scene.primary, scene.posture])
    pairs = pairs_only(robot)
    kinematics = robot.kinematics(q)
    subjects = {
        "redik collision step": lambda: stack.step(q),
        "redik step without collisions": lambda: plain.step(q),
        "coal pass": lambda: pairs.signed_distances(kinematics),
    }
    near = int((scene.collisions.pairs.signed_distances(robot.kinematics(q)) < INFLUENCE).sum())
    if peers:
        subjects["pink step + SelfCollisionBarrier (daqp)"] = pink_step(scene, near)
    figures: dict[str, Timing | float] = dict(measure(subjects, rounds=rounds))
    step = stack.step(q)
    figures["pairs"] = len(scene.collisions.pairs)
    figures["near"] = near
    figures["active"] = len(step.active)
    figures["scale"] = step.scale
    figures["coal_share"], figures["coal_pairs"] = coal_share(stack, scene.collisions, q)
    return figures


def coal_share(stack: Stack, collisions: Collisions, q: np.ndarray, steps: int = 300) -> tuple[float, float]:
    """The share of ``steps`` collision steps at q spent in coal, and the pairs it measured per step.

    The compiled collision room counts the pairs and the time of every coal pass of the process
    (``_native.collision.coal_work``); nothing else runs coal meanwhile.
    """
    stack.step(q)
    _native.collision.reset_coal_work()
    start = time.perf_counter()
    for _ in range(steps):
        stack.step(q)
    total = time.perf_counter() - start
    measured, spent = _native.collision.coal_work()
    return spent / total, measured / steps


def pink_step(scene: Scene, barrier_pairs: int) -> Callable[[], object]:
    """Pink's step on the scene: frame and posture tasks, a self-collision barrier over the pairs."""
    import pink
    from pink.barriers import SelfCollisionBarrier
    from pink.tasks import FrameTask
    from pink.tasks import PostureTask as PinkPosture

    robot, q = scene.robot, scene.q
    geometry = scene.collisions.pairs.model
    data = robot.model.createData()
    configuration = pink.Configuration(
        robot.model, data, q, collision_model=geometry, collision_data=geometry.createData()
    )
    frame = FrameTask(PANDA_TIP, position_cost=1.0, orientation_cost=1.0)
    frame.set_target(scene.primary.target)
    posture = PinkPosture(cost=1e-3)
    posture.set_target(q)
    barrier = SelfCollisionBarrier(n_collision_pairs=barrier_pairs, d_min=MARGIN)

    def call() -> object:
        configuration.update(q)
        return pink.solve_ik(configuration, [frame, posture], dt=1e-2, solver="daqp", barriers=[barrier])

    return call


def summary(figures: dict[str, Timing | float]) -> dict[str, object]:
    """JSON-ready figures, with the ratio to Pink."""
    out: dict[str, object] = {
        name: value.summary() if isinstance(value, Timing) else value for name, value in figures.items()
    }
    step = figures["redik collision step"]
    pink = figures.get("pink step + SelfCollisionBarrier (daqp)")
    if isinstance(pink, Timing) and isinstance(step, Timing):
        out["ratio_pink_over_redik"] = pink.median / step.median
    return out


def main(argv: list[str] | None = None) -> None:
    """Print the figures of `step_times` for both geometries."""
    parser = argparse.ArgumentParser(prog="python -m redik.benchmarks.collision", description=__doc__)
    parser.add_argument("--rounds", type=int, default=15, help="interleaved timing rounds (default 15)")
    parser.add_argument("--no-peers", action="store_true", help="skip Pink")
    arguments = parser.parse_args(argv)
    for geometry in GEOMETRIES:
        figures = summary(step_times(panda_scene(geometry), arguments.rounds, not arguments.no_peers))
        print(markdown(geometry, figures))


def markdown(geometry: str, figures: dict[str, object]) -> str:
    """One geometry's figures as a few lines of Markdown."""
    lines = [
        f"Panda ({geometry}), SRDF self-pairs + 3 obstacles: {figures['pairs']} pairs, {figures['near']} "
        f"within {INFLUENCE} m, {figures['active']} active, step scale {figures['scale']:.3g}",
        "",
        "| subject | median (µs) |",
        "| --- | --- |",
    ]
    for name, value in figures.items():
        if isinstance(value, dict):
            lines.append(f"| {name} | {value['median_us']:.1f} |")
    lines.append("")
    lines.append(
        f"coal's share of the collision step: {figures['coal_share']:.0%} (its passes measure "
        f"{figures['coal_pairs']:.0f} of the {figures['pairs']} pairs per step)"
    )
    if "ratio_pink_over_redik" in figures:
        lines.append(f"Pink / redik: {figures['ratio_pink_over_redik']:.1f}")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
