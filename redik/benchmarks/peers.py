"""Peers on the same problems, when the ``[bench]`` extra is installed.

* Pink (``pin-pink``, with the daqp QP solver): one differential-IK step on
  the Panda scene, a frame task on the same target plus a posture task, timed
  interleaved with ``redik.step``. Pink solves a QP with joint limits; redik
  a pseudoinverse step with a secondary task, so the comparison is of what
  each library does per step, not of identical mathematics.
* Robotics Toolbox (``roboticstoolbox-python``): its C++ ``ik_LM`` with
  restarts on the very targets and seeds of redik's IK benchmark of the
  Panda (its Panda model ends at the same ``panda_hand_tcp`` pose), judged
  by the same independent check, and ``redik.ik`` timed in turn with it on
  each target, for a ratio of one run. Its tolerance is on ``E = 1/2 e^T e`` of
  the angle-axis error e, so ``tol`` = ``1/2 (1e-6)^2`` asks for |e| <= 1e-6.
"""

from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.zoo import ARMS
from ..solvers.calls import step
from ..solvers.ik import ik
from .ik import draw, pose_errors
from .step import Scene
from .timing import Timing, measure


def available() -> dict[str, bool]:
    """Which peers can be imported here."""
    return {
        "pink": all(importlib.util.find_spec(name) for name in ("pink", "daqp")),
        "roboticstoolbox": importlib.util.find_spec("roboticstoolbox") is not None,
    }


def pink_step(scene: Scene, rounds: int = 15) -> dict[str, Timing]:
    """Pink's step and redik's best-projection step on the same scene, interleaved."""
    import pink
    from pink.tasks import FrameTask, PostureTask

    robot = scene.robot
    configuration = pink.Configuration(robot.model, robot.model.createData(), scene.q)
    frame_task = FrameTask(scene.frame, position_cost=1.0, orientation_cost=1.0)
    frame_task.set_target(scene.primary.target)  # type: ignore[attr-defined]
    posture = PostureTask(cost=1e-3)
    posture.set_target(scene.q)
    tasks = [frame_task, posture]

    def pink_call() -> object:
        configuration.update(scene.q)
        return pink.solve_ik(configuration, tasks, dt=1e-2, solver="daqp")

    def redik_call() -> object:
        return step(scene.primary, scene.secondary, scene.q, method="best")

    return measure({"pink step (daqp)": pink_call, "redik.step best": redik_call}, rounds=rounds)


@dataclass(frozen=True)
class PeerIK:
    """A solver's IK on the targets of redik's benchmark."""

    name: str
    targets: int
    successes: int
    times: np.ndarray

    def summary(self) -> dict[str, float | int | str]:
        """JSON-ready figures."""
        return {
            "solver": self.name,
            "targets": self.targets,
            "success_rate": self.successes / self.targets,
            "median_ms": float(np.median(self.times) * 1e3),
            "p95_ms": float(np.percentile(self.times, 95) * 1e3),
        }


@dataclass(frozen=True)
class IKComparison:
    """Robotics Toolbox's ``ik_LM`` and ``redik.ik``, timed in turn on each target."""

    peer: PeerIK
    redik: PeerIK

    def summary(self) -> dict[str, object]:
        """JSON-ready figures: the peer's, redik's beside them, and the ratio of the medians."""
        peer, redik = self.peer.summary(), self.redik.summary()
        return {
            **peer,
            "redik": redik,
            "ratio_median_peer_over_redik": float(peer["median_ms"]) / float(redik["median_ms"]),
        }


def rtb_ik(targets: int = 1000, seed: int = 0, tol: float = 1e-6) -> IKComparison:
    """Robotics Toolbox's ``ik_LM`` and ``redik.ik`` on the Panda targets of `redik.benchmarks.ik`.

    Each target is solved by both from the same seed, one right after the
    other, the first of the two alternating from target to target, so that
    both see the same load; both are judged by the same independent check.
    """
    import roboticstoolbox

    arm = ARMS["panda"]
    robot = arm.load()
    rng = np.random.default_rng(seed)
    goals, seeds = draw(robot, arm.tip, targets, rng)
    peer = roboticstoolbox.models.Panda()

    def rtb_call(goal: pin.SE3, start: np.ndarray) -> tuple[np.ndarray, bool]:
        solution = peer.ik_LM(goal.homogeneous, q0=start, tol=0.5 * tol**2, joint_limits=True)
        return np.asarray(solution.q, dtype=float), bool(solution.success)

    def redik_call(goal: pin.SE3, start: np.ndarray) -> tuple[np.ndarray, bool]:
        result = ik(robot, arm.tip, goal, start, tol=tol, rng=rng)
        return result.q, result.success

    calls = {"rtb": rtb_call, "redik": redik_call}
    for call in calls.values():
        call(goals[0], seeds[0])  # warm-up
    successes = dict.fromkeys(calls, 0)
    times = {name: np.zeros(targets) for name in calls}
    for index, (goal, start) in enumerate(zip(goals, seeds, strict=True)):
        for name in list(calls)[:: 1 if index % 2 == 0 else -1]:
            begin = time.perf_counter()
            q, success = calls[name](goal, start)
            times[name][index] = time.perf_counter() - begin
            position, angle = pose_errors(robot, arm.tip, q, goal)
            successes[name] += int(success and robot.within_limits(q) and max(position, angle) <= tol)
    return IKComparison(
        PeerIK("roboticstoolbox ik_LM (C++)", targets, successes["rtb"], times["rtb"]),
        PeerIK("redik.ik", targets, successes["redik"], times["redik"]),
    )
