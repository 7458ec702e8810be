"""Batched solving gives exactly what the single path gives."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE, PAPER_Q0


@pytest.fixture(scope="module")
def panda_problem():
    robot = redik.load("panda", tip="panda_hand_tcp")
    rng = np.random.default_rng(0)
    goal = robot.frame_placement(robot.random_configuration(rng), "panda_hand_tcp")
    primary = redik.PoseTask(robot, "panda_hand_tcp", goal)
    secondary = redik.StaticTorqueTask(robot, "panda_hand_tcp", force=[0.0, 0.0, -20.0])
    seeds = np.array([robot.random_configuration(rng) for _ in range(12)])
    return robot, primary, secondary, seeds


def _assert_same(batch: redik.BatchResult, singles: list[redik.Result]) -> None:
    assert len(batch) == len(singles)
    for index, single in enumerate(singles):
        np.testing.assert_array_equal(batch.q[index], single.q)
        assert batch.iterations[index] == single.iterations
        assert batch.converged[index] == single.converged
        assert batch.primary[index] == single.history.primary[-1]
        assert batch.cost[index] == single.history.cost[-1]


@pytest.mark.parametrize(
    ("method", "weighting", "limits"),
    [
        ("best", None, False),
        ("gradient", "inertia", False),
        ("priority", None, True),
        ("best", "inertia", True),
    ],
)
def test_batch_equals_single_solves_bit_for_bit(panda_problem, method, weighting, limits) -> None:
    _, primary, secondary, seeds = panda_problem
    options = dict(method=method, weighting=weighting, limits=limits, kp=1.0, ks=0.2, max_iter=40, tol=1e-9)
    batch = redik.solve_batch(primary, secondary, seeds, **options)
    _assert_same(batch, [redik.solve(primary, secondary, seed, **options) for seed in seeds])


def test_batch_stops_each_problem_by_the_rule_of_solve(panda_problem) -> None:
    """Without a secondary, seeds converge after 5 to 18 steps: a budget of 12 stops both ways."""
    _, primary, _, seeds = panda_problem
    batch = redik.solve_batch(primary, None, seeds, kp=1.0, max_iter=12, tol=1e-9)
    _assert_same(batch, [redik.solve(primary, None, seed, kp=1.0, max_iter=12, tol=1e-9) for seed in seeds])
    assert batch.converged.any() and not batch.converged.all()


def test_worker_processes_give_the_same_results(panda_problem) -> None:
    robot, primary, secondary, seeds = panda_problem
    options = dict(kp=1.0, ks=0.2, max_iter=30, tol=1e-9)
    in_process = redik.solve_batch(primary, secondary, seeds, **options)
    in_workers = redik.solve_batch(primary, secondary, seeds, workers=2, **options)
    for field in ("q", "converged", "iterations", "primary", "cost"):
        np.testing.assert_array_equal(getattr(in_workers, field), getattr(in_process, field))
    assert robot.visual_model is not None


def test_many_targets_from_one_seed(planar: redik.Robot) -> None:
    primary = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
    secondary = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    targets = [[1.2, 0.9], [0.5, 2.0], [-1.0, 1.5], [2.5, -0.5]]
    batch = redik.solve_batch(primary, secondary, PAPER_Q0, targets=targets, max_iter=400)
    singles = []
    for target in targets:
        task = redik.PositionTask(planar, "ee", target, axes="xy")
        singles.append(redik.solve(task, secondary, PAPER_Q0, max_iter=400))
    _assert_same(batch, singles)
    np.testing.assert_array_equal(primary.target, [1.2, 0.9])  # the task keeps its own target


def test_pose_targets_and_priority_stacks(panda_problem) -> None:
    robot, primary, _, seeds = panda_problem
    goals = [
        robot.frame_placement(seed, "panda_hand_tcp") * pin.exp6(pin.Motion(np.full(6, 0.05)))
        for seed in seeds
    ]
    elbow = redik.PositionTask(robot, "panda_link4", [0.1, 0.2], axes="xy")
    posture = redik.PostureTask(robot, robot.neutral())
    batch = redik.solve_batch([primary, elbow, posture], seeds, targets=goals, max_iter=30)
    assert np.all(np.isfinite(batch.q)) and len(batch) == len(seeds)
    for index in (0, 7):
        task = redik.PoseTask(robot, "panda_hand_tcp", goals[index])
        single = redik.solve([task, elbow, posture], seeds[index], max_iter=30)
        np.testing.assert_array_equal(batch.q[index], single.q)


def test_bad_batches(panda_problem, planar: redik.Robot) -> None:
    _, primary, secondary, seeds = panda_problem
    with pytest.raises(redik.InvalidInput, match=r"shape \(B, 7\)"):
        redik.solve_batch(primary, secondary, seeds[:, :5])
    with pytest.raises(redik.InvalidInput, match=r"q0\[3\]"):
        bad = seeds.copy()
        bad[3, 2] = np.nan
        redik.solve_batch(primary, secondary, bad)
    with pytest.raises(redik.InvalidInput, match="3 targets"):
        redik.solve_batch(primary, secondary, seeds, targets=[primary.target] * 3)
    with pytest.raises(redik.InvalidInput, match=r"pinocchio\.SE3"):
        redik.solve_batch(primary, secondary, seeds[0], targets=[np.zeros(3)])
    gravity = redik.GravityTorqueTask(planar)
    with pytest.raises(redik.InvalidInput, match="no target"):
        redik.solve_batch(gravity, None, PAPER_Q0, targets=[1, 2])
    with pytest.raises(redik.InvalidInput, match="workers"):
        redik.solve_batch(primary, secondary, seeds, workers=-1)


@pytest.mark.parametrize("method", ["best", "gradient"])
def test_batch_of_a_long_chain_through_lapack_equals_single_solves(method: str) -> None:
    """40 joints: the decompositions go through LAPACK, in parallel threads, still bit for bit."""
    from redik.benchmarks.chains import REACH, planar_chain

    robot = planar_chain(40)
    primary = redik.PositionTask(robot, "ee", [0.5 * REACH, 0.3 * REACH], axes="xy")
    secondary = redik.StaticTorqueTask(robot, "ee", force=[0.0, 1.0, 0.0])
    seeds = np.random.default_rng(3).uniform(-np.pi, np.pi, (4, 40))
    options = dict(method=method, kp=0.5, ks=0.1, max_iter=6, tol=1e-9)
    batch = redik.solve_batch(primary, secondary, seeds, **options)
    _assert_same(batch, [redik.solve(primary, secondary, seed, **options) for seed in seeds])


def test_a_task_class_defined_in_a_function_is_named_before_workers_start(planar: redik.Robot) -> None:
    """pickle raised "Can't pickle local object" (an AttributeError) from inside the pool."""

    class Hand(redik.PositionTask):
        pass

    hand = Hand(planar, "ee", [1.2, 0.9], axes="xy")
    seeds = np.random.default_rng(0).uniform(-1.0, 1.0, (8, 4))
    with pytest.raises(redik.InvalidInput, match=r"Hand.*cannot be sent to worker processes.*top level"):
        redik.solve_batch(hand, None, seeds, workers=2)


_GUARDED_CLASS = """
import numpy as np
import redik

if __name__ == "__main__":
    class Hand(redik.PositionTask):  # the workers import this file without running this block
        pass

    robot = redik.load("planar_4r")
    seeds = np.random.default_rng(0).uniform(-1.0, 1.0, (8, 4))
    try:
        redik.solve_batch(Hand(robot, "ee", [1.2, 0.9], axes="xy"), None, seeds, workers=2)
    except redik.InvalidInput as error:
        print("InvalidInput:", error)
"""


@pytest.mark.slow
def test_a_task_class_the_workers_cannot_import_is_named(tmp_path: Path) -> None:
    """The worker died unpickling it, and the caller read only that a worker process died."""
    script = tmp_path / "guarded.py"
    script.write_text(_GUARDED_CLASS)
    finished = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=600, check=False
    )
    assert finished.returncode == 0, finished.stderr[-3000:]
    assert "InvalidInput: a worker process cannot rebuild the tasks" in finished.stdout, finished.stdout
    assert "'Hand'" in finished.stdout and "top level" in finished.stdout
