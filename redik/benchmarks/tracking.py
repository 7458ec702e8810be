"""Controller timing: one update of a tracking controller on the Panda, against Pinocchio's floor.

The scene is the step benchmark's (`redik.benchmarks.step.panda_scene`):
a [`PoseTask`][redik.PoseTask] primary and a [`StaticTorqueTask`][redik.StaticTorqueTask]
secondary, here with the pose following a 10 cm circle at 1 kHz
([`redik.trajectory.Circle`][redik.trajectory.Circle]). An update
([`redik.Controller.update`][redik.solvers.track.Controller.update]) is a step plus the trajectory's
sample, the moved target and the feed-forward term; the issue's budget for
it is 30 µs, so that a 10 kHz loop leaves room for the user's code.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from ..resolve.methods import METHODS, Method
from ..solvers.stack import Stack
from ..solvers.track import Controller
from ..tasks import PoseTask
from ..trajectory import Circle
from .step import Scene, floor
from .timing import Timing, measure

BUDGET_US = 30.0
"""The issue's target for the median update."""
PERIOD = 1e-3
RADIUS = 0.1


def controller(scene: Scene, method: Method = "best") -> Controller:
    """A controller drawing a circle with the scene's frame, from where it is at ``scene.q``.

    Its pose task is its own (the controller moves its target), beside the scene's secondary.
    """
    start = scene.robot.frame_placement(scene.q, scene.frame)
    circle = Circle(start.translation - np.array([RADIUS, 0.0, 0.0]), RADIUS, 2.0, orientation=start.rotation)
    pose = PoseTask(scene.robot, scene.frame, start)
    return Controller(Stack([pose, scene.secondary], method=method), PERIOD, circle)


def _update(controller: Controller, q: np.ndarray) -> Callable[[], object]:
    # Each call is a later time, so the target moves as it does in a loop.
    ticks = itertools.count()
    return lambda: controller.update(q, PERIOD * (next(ticks) % 2000))


def controller_subjects(scene: Scene) -> dict[str, Callable[[], object]]:
    """The floor, ``Stack.step best`` and ``Controller.update`` of each method, at the scene's q."""
    stack = Stack([scene.primary, scene.secondary], method="best")
    subjects: dict[str, Callable[[], object]] = {
        "pinocchio floor": floor(scene),
        "Stack.step best": lambda: stack.step(scene.q),
    }
    for method in METHODS:
        subjects[f"Controller.update {method}"] = _update(controller(scene, method), scene.q)
    return subjects


def controller_times(scene: Scene, rounds: int = 15) -> dict[str, Timing]:
    """Interleaved timings of `controller_subjects`."""
    return measure(controller_subjects(scene), rounds=rounds)
