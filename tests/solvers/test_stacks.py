"""Strict priority stacks of k >= 2 levels: no lower level disturbs a higher one.

Random stacks of 2 to 4 tasks on several robots, every method, with and
without a weighting and joint-limit saturation. Two properties are checked:

* each level moves only in the null space of every level above it,
  ``J_i dq_j = 0`` for ``j > i`` (to first order nothing below changes a
  level above);
* the increments of the top levels do not depend on what lies below: the
  stack ``[T1 .. Tk]`` gives levels ``1 .. i`` the increments of ``[T1 .. Ti]``.
"""

from __future__ import annotations

import zlib

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE, PLANAR_4R

ROBOTS = {
    "planar": (lambda: redik.load(PLANAR_4R), "ee"),
    "panda": (lambda: redik.load("panda", tip="panda_hand_tcp"), "panda_hand_tcp"),
    "ur5": (lambda: redik.load("ur5", tip="tool0"), "tool0"),
    "kinova": (lambda: redik.load("kinova", tip="j2s6s200_end_effector"), "j2s6s200_end_effector"),
    "xarm7": (lambda: redik.load("xarm7", tip="link_eef"), "link_eef"),
}


@pytest.fixture(scope="module", params=list(ROBOTS))
def robot_and_tip(request: pytest.FixtureRequest) -> tuple[redik.Robot, str]:
    load, tip = ROBOTS[request.param]
    return load(), tip


def _pool(robot: redik.Robot, tip: str, rng: np.random.Generator) -> list[redik.Task]:
    """Tasks of every kind and size: points, poses, torques, postures, limits, scalars."""
    names = robot.model.names
    elbow = robot.model.frames[robot.frame_id(names[max(1, robot.model.njoints // 2)])].name
    pairs = ["xy", "yz", "zx"]
    if robot.name == "planar_4r":
        tasks: list[redik.Task] = [
            redik.PositionTask(robot, "ee", rng.standard_normal(2), axes="xy"),
            redik.PositionTask(robot, elbow, rng.standard_normal(1), axes="y"),
            redik.StaticTorqueTask(robot, "ee", PAPER_FORCE),
            redik.PostureTask(robot, robot.random_configuration(rng)),
            redik.JointCentringTask(robot),
        ]
        return tasks
    return [
        redik.PositionTask(robot, tip, rng.standard_normal(3)),
        redik.PoseTask(robot, tip, robot.frame_placement(robot.random_configuration(rng), tip)),
        redik.PositionTask(robot, elbow, rng.standard_normal(2), axes=pairs[rng.integers(3)]),
        redik.PositionTask(robot, elbow, rng.standard_normal(1), axes="z"),
        redik.StaticTorqueTask(robot, tip, rng.standard_normal(6)),
        redik.PostureTask(robot, robot.random_configuration(rng)),
        redik.JointCentringTask(robot),
        redik.ManipulabilityTask(robot, tip, rows="linear"),
    ]


def _seed(*parts: object) -> int:
    return zlib.crc32(repr(parts).encode())


def _random_stack(robot: redik.Robot, tip: str, rng: np.random.Generator) -> list[redik.Task]:
    pool = _pool(robot, tip, rng)
    depth = int(rng.integers(2, 5))
    return [pool[i] for i in rng.choice(len(pool), size=depth, replace=False)]


def _jacobians(tasks: list[redik.Task], q: np.ndarray) -> list[np.ndarray]:
    kinematics = tasks[0].robot.kinematics(q)
    return [task.evaluate(kinematics).jacobian for task in tasks]


def _scale(matrix: np.ndarray) -> float:
    return max(1.0, float(np.abs(matrix).max()))


@pytest.mark.parametrize("method", redik.METHODS)
@pytest.mark.parametrize("weighting", [None, "inertia"])
def test_lower_levels_move_in_the_null_space_of_every_level_above(robot_and_tip, method, weighting) -> None:
    robot, tip = robot_and_tip
    rng = np.random.default_rng(_seed(robot.name, method, weighting))
    for _ in range(15):
        tasks = _random_stack(robot, tip, rng)
        q = robot.random_configuration(rng)
        st = redik.step(tasks, q, method=method, weighting=weighting)
        assert st.levels.shape == (len(tasks), robot.nv)
        jacobians = _jacobians(tasks, q)
        for i, jacobian in enumerate(jacobians):
            for j in range(i + 1, len(tasks)):
                disturbance = jacobian @ st.levels[j]
                tol = 1e-9 * _scale(jacobian) * _scale(st.levels[j])
                assert np.abs(disturbance).max() <= tol, (tasks, i, j, disturbance)


@pytest.mark.parametrize("method", redik.METHODS)
def test_upper_levels_do_not_depend_on_the_levels_below(robot_and_tip, method) -> None:
    robot, tip = robot_and_tip
    rng = np.random.default_rng(_seed(robot.name, method))
    for _ in range(15):
        tasks = _random_stack(robot, tip, rng)
        q = robot.random_configuration(rng)
        full = redik.step(tasks, q, method=method, ks=[0.3, 0.5, 0.7][: len(tasks) - 1])
        for depth in range(1, len(tasks)):
            truncated = redik.step(tasks[:depth], q, method=method, ks=[0.3, 0.5, 0.7][: depth - 1])
            np.testing.assert_allclose(
                full.levels[:depth], truncated.levels, atol=1e-10 * _scale(full.levels), rtol=0
            )
        assert (
            full.ranks[: len(tasks) - 1] == redik.step(tasks[:-1], q, method=method).ranks[: len(tasks) - 1]
        )


@pytest.mark.parametrize("method", redik.METHODS)
def test_saturated_stacks_stay_in_the_limits_and_keep_the_priorities(robot_and_tip, method) -> None:
    """With limits=True, near the limits: bounds hold and lower levels still leave the upper ones be."""
    robot, tip = robot_and_tip
    rng = np.random.default_rng(_seed(robot.name, method, "limits"))
    saturated = 0
    for _ in range(15):
        tasks = _random_stack(robot, tip, rng)
        q = robot.random_configuration(rng)
        bounded = np.isfinite(robot.lower)
        # Pull some joints right next to a limit so that the step must saturate.
        near = bounded & (rng.random(robot.nq) < 0.5)
        q[near] = np.where(rng.random(near.sum()) < 0.5, robot.lower[near] + 1e-3, robot.upper[near] - 1e-3)
        free = redik.step(tasks, q, method=method, ks=2.0)
        st = redik.step(tasks, q, method=method, ks=2.0, limits=True)
        after = pin.integrate(robot.model, q, st.dq)
        assert np.all(after >= robot.lower - 1e-12) and np.all(after <= robot.upper + 1e-12)
        saturated += not np.allclose(free.dq, st.dq)
        jacobians = _jacobians(tasks, q)
        for i, jacobian in enumerate(jacobians):
            for j in range(i + 1, len(tasks)):
                tol = 1e-9 * _scale(jacobian) * _scale(st.levels[j])
                assert np.abs(jacobian @ st.levels[j]).max() <= tol
    assert saturated >= 5


@pytest.mark.parametrize("method", redik.METHODS)
def test_a_three_level_solve_meets_the_top_levels_in_order(method: str) -> None:
    """On the paper's arm: the hand (2), then the elbow height (1), then the torques in what is left."""
    planar = redik.load(PLANAR_4R)
    hand = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
    elbow = redik.PositionTask(planar, "link2", [0.4], axes="y")
    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    start = np.array([2.43, -2.18, 0.70, -1.57])
    # Null-space steps disturb the levels above to second order: small gains keep the iteration stable.
    result = redik.solve([hand, elbow, torque], start, method=method, kp=0.5, ks=0.05, max_iter=3000)
    assert result.converged
    np.testing.assert_allclose(hand.residual(result.q), 0.0, atol=1e-10)
    np.testing.assert_allclose(elbow.residual(result.q), 0.0, atol=1e-8)
    st = redik.step([hand, elbow, torque], result.q, method=method)
    assert st.redundancy == 2 and st.ranks == (2, 1, 1)
    # The torques are stationary along the one self-motion the two levels above leave.
    assert np.linalg.norm(st.levels[2]) < 1e-7


def test_a_step_is_a_read_only_record_that_later_steps_leave_alone() -> None:
    robot = redik.load(PLANAR_4R)
    hand = redik.PositionTask(robot, "ee", [0.5, 1.5], axes="xy")
    stack = redik.Stack([hand, redik.StaticTorqueTask(robot, "ee", force=PAPER_FORCE)])
    first = stack.step(np.array([0.3, 0.5, 0.4, 0.2]))
    kept = {name: np.array(getattr(first, name)) for name in ("dq", "levels", "costs", "saturated")}
    stack.step(np.array([1.0, -0.5, 0.9, -1.2]))
    for name, values in kept.items():
        array = getattr(first, name)
        np.testing.assert_array_equal(array, values, err_msg=name)
        assert not array.flags.writeable, name
    with pytest.raises(ValueError, match="read-only"):
        first.dq[0] = 1.0
