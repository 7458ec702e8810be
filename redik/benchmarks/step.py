"""Step timings: redik's step against Pinocchio's floor, per method, and against the number of joints.

The scene is the one of the performance issue: a Panda (tip ``panda_hand_tcp``)
with a [`PoseTask`][redik.PoseTask] primary and a [`StaticTorqueTask`][redik.StaticTorqueTask]
secondary (a 20 N load), at a random configuration within the limits.

Pinocchio's floor is the Pinocchio work such a step cannot avoid, called
directly from Python: forward kinematics with the joint Jacobians, the frame
placement, the frame Jacobian, and the kinematic Hessian with its frame
extraction. Everything else a redik step does (the log map of the pose error,
the torque Jacobian, the decompositions, the validation) is counted as
redik's overhead.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.loading import load
from ..model.robot import Robot
from ..resolve.methods import METHODS, Method
from ..solvers.calls import step
from ..solvers.stack import Stack
from ..tasks import PoseTask, PositionTask, StaticTorqueTask, Task
from .chains import REACH, planar_chain
from .timing import Timing, measure

PANDA_TIP = "panda_hand_tcp"
SCALING_JOINTS = (4, 8, 16, 32, 64)


@dataclass(frozen=True)
class Scene:
    """A robot, its two tasks and a configuration to step from."""

    robot: Robot
    frame: str
    primary: Task
    secondary: Task
    q: np.ndarray


def panda_scene(seed: int = 0) -> Scene:
    """The Panda scene of the module documentation."""
    robot = load("panda", tip=PANDA_TIP)
    rng = np.random.default_rng(seed)
    goal = robot.frame_placement(robot.random_configuration(rng), PANDA_TIP)
    primary = PoseTask(robot, PANDA_TIP, goal)
    secondary = StaticTorqueTask(robot, PANDA_TIP, force=[0.0, 0.0, -20.0])
    return Scene(robot, PANDA_TIP, primary, secondary, robot.random_configuration(rng))


def chain_scene(joints: int, seed: int = 0) -> Scene:
    """A planar chain holding its tip at a point while lowering the torques of a load."""
    robot = planar_chain(joints)
    primary = PositionTask(robot, "ee", [0.5 * REACH, 0.3 * REACH], axes="xy")
    secondary = StaticTorqueTask(robot, "ee", force=[0.0, 1.0, 0.0])
    rng = np.random.default_rng(seed)
    return Scene(robot, "ee", primary, secondary, rng.uniform(-np.pi, np.pi, joints))


def floor(scene: Scene) -> Callable[[], object]:
    """The Pinocchio calls a step of the scene needs, and nothing else."""
    model, data = scene.robot.model, scene.robot.model.createData()
    frame_id = scene.robot.frame_id(scene.frame)
    q = scene.q
    world_aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def calls() -> object:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, frame_id)
        pin.getFrameJacobian(model, data, frame_id, world_aligned)
        pin.computeJointKinematicHessians(model, data)
        return pin.getFrameKinematicHessian(model, data, frame_id, world_aligned)

    return calls


def step_subjects(scene: Scene, methods: Sequence[Method] = METHODS) -> dict[str, Callable[[], object]]:
    """What the step benchmark times: the floor, then ``redik.step`` and ``Stack.step`` per method."""
    subjects: dict[str, Callable[[], object]] = {"pinocchio floor": floor(scene)}
    primary, secondary, q = scene.primary, scene.secondary, scene.q
    for method in methods:
        subjects[f"redik.step {method}"] = _public_step(primary, secondary, q, method)
        stack = Stack([primary, secondary], method=method)
        subjects[f"Stack.step {method}"] = _stack_step(stack, q)
    return subjects


def _public_step(primary: Task, secondary: Task, q: np.ndarray, method: Method) -> Callable[[], object]:
    return lambda: step(primary, secondary, q, method=method)


def _stack_step(stack: Stack, q: np.ndarray) -> Callable[[], object]:
    return lambda: stack.step(q)


def step_times(scene: Scene, rounds: int = 15) -> dict[str, Timing]:
    """Interleaved timings of `step_subjects`."""
    return measure(step_subjects(scene), rounds=rounds)


def scaling(joints: Sequence[int] = SCALING_JOINTS, rounds: int = 9) -> dict[int, dict[str, Timing]]:
    """Step time against the number of joints, on generated planar chains."""
    results = {}
    for count in joints:
        scene = chain_scene(count)
        subjects = {
            "pinocchio floor": floor(scene),
            "Stack.step best": _stack_step(Stack([scene.primary, scene.secondary], method="best"), scene.q),
            "Stack.step gradient": _stack_step(
                Stack([scene.primary, scene.secondary], method="gradient"), scene.q
            ),
        }
        results[count] = measure(subjects, rounds=rounds)
    return results


def slope(joints: Sequence[int], times: Sequence[float]) -> float:
    """The exponent p of a least-squares fit time ~ joints^p, in log-log."""
    return float(np.polyfit(np.log(joints), np.log(times), 1)[0])
