"""The thread model: one Robot used from many threads gives, bit for bit, the sequential results."""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pinocchio as pin
import pytest

import redik

THREADS = 8


@pytest.fixture
def frequent_switches() -> Iterator[None]:
    """Let the interpreter switch threads every few bytecodes, so that a race has every chance to show."""
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(interval)


def _jobs(robot: redik.Robot) -> list[Callable[[], list[np.ndarray]]]:
    """Calls of every solver on one robot, each returning the arrays it computed."""
    rng = np.random.default_rng(7)
    frame = "panda_hand_tcp"
    seeds = [robot.random_configuration(rng) for _ in range(4)]
    targets = [robot.frame_placement(robot.random_configuration(rng), frame) for _ in range(4)]
    torque = redik.StaticTorqueTask(robot, frame, [0.0, 0.0, -10.0])
    posture = redik.PostureTask(robot, robot.neutral())
    jobs: list[Callable[[], list[np.ndarray]]] = []
    for k, (seed, target) in enumerate(zip(seeds, targets, strict=True)):
        pose = redik.PoseTask(robot, frame, target)

        def solve(pose: redik.PoseTask = pose, seed: np.ndarray = seed) -> list[np.ndarray]:
            result = redik.solve(pose, torque, seed, max_iter=15, kp=0.5, ks=0.1, weighting="inertia")
            return [result.history.q, result.history.cost]

        def step(pose: redik.PoseTask = pose, seed: np.ndarray = seed) -> list[np.ndarray]:
            q, steps = seed, []
            for _ in range(15):
                dq = redik.step([pose, posture, torque], q, kp=0.5, ks=0.1, limits=True).dq
                q = pin.integrate(robot.model, q, dq)
                steps.append(dq)
            return steps

        def ik(target: pin.SE3 = target, k: int = k) -> list[np.ndarray]:
            result = redik.ik(robot, frame, target, secondary=posture, rng=k, max_iter=40, restarts=3)
            return [result.history.q]

        def batch(pose: redik.PoseTask = pose, seed: np.ndarray = seed) -> list[np.ndarray]:
            result = redik.solve_batch(pose, posture, [seed, robot.neutral()], max_iter=10, ks=0.1)
            return [result.q, result.iterations]

        jobs += [solve, step, ik, batch]
    return jobs


def test_every_solver_from_eight_threads_matches_the_sequential_results(
    panda: redik.Robot, frequent_switches: None
) -> None:
    jobs = _jobs(panda)
    expected = [job() for job in jobs]
    start = threading.Barrier(THREADS)

    def run(shift: int) -> list[list[np.ndarray]]:
        # Each thread runs every job, in an order of its own, so that different calls overlap.
        order = [(shift + i) % len(jobs) for i in range(len(jobs))]
        start.wait()
        results: list[list[np.ndarray]] = [[] for _ in jobs]
        for index in order:
            results[index] = jobs[index]()
        return results

    with ThreadPoolExecutor(THREADS) as pool:
        outcomes = list(pool.map(run, range(THREADS)))
    for thread, results in enumerate(outcomes):
        for index, (got, want) in enumerate(zip(results, expected, strict=True)):
            for got_array, want_array in zip(got, want, strict=True):
                assert np.array_equal(got_array, want_array), f"thread {thread}, job {index} differs"


def test_a_kinematics_read_from_another_thread_is_recomputed_there(planar: redik.Robot) -> None:
    """A Kinematics made in one thread and read in another computes into that thread's data."""
    q = np.array([0.3, -0.2, 0.5, 0.1])
    made_here = planar.kinematics(q)
    expected = made_here.jacobian(planar.frame_id("ee")).copy()
    other = np.array([1.0, 1.0, 1.0, 1.0])

    def elsewhere() -> np.ndarray:
        planar.kinematics(other)  # that thread's data now holds another configuration
        return made_here.jacobian(planar.frame_id("ee"), pin.ReferenceFrame.LOCAL)

    with ThreadPoolExecutor(1) as pool:
        local = pool.submit(elsewhere).result()
    np.testing.assert_array_equal(made_here.jacobian(planar.frame_id("ee")), expected)
    placement = planar.frame_placement(q, "ee")
    np.testing.assert_allclose(placement.rotation @ local[:3], expected[:3], atol=1e-12)


#: The capsule Panda's start of test_collision_guarantee.
COLLISION_Q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])


def _collision_scene(robot: redik.Robot) -> tuple[redik.PositionTask, redik.PostureTask, redik.Obstacle]:
    """The capsule Panda's hand moved 30 cm past a sphere beside its elbow (test_collision_guarantee)."""
    q = COLLISION_Q
    kinematics = robot.kinematics(q)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    hand = kinematics.placement(robot.frame_id("panda_hand_tcp")).translation
    sphere = redik.Obstacle.sphere(elbow + np.array([0.0, 0.22, 0.0]), 0.05, name="ball")
    primary = redik.PositionTask(robot, "panda_hand_tcp", hand + np.array([0.0, 0.3, 0.0]))
    return primary, redik.PostureTask(robot, q), sphere


def test_collision_objects_shared_by_eight_threads_match_the_sequential_runs(
    panda_capsules: redik.Robot, frequent_switches: None
) -> None:
    """One Collisions limit and one ClearanceTask used by 8 threads at once: every run as it is alone."""
    primary, posture, sphere = _collision_scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=0.02)
    clearance = redik.ClearanceTask(panda_capsules, sphere, influence=0.1)
    rng = np.random.default_rng(3)
    seeds = [COLLISION_Q + rng.uniform(-0.05, 0.05, panda_capsules.nq) for _ in range(THREADS)]

    def run(seed: np.ndarray) -> list[np.ndarray]:
        limited = redik.solve(primary, posture, seed, limits=[limit], max_iter=60)
        avoiding = redik.solve(primary, clearance, seed, max_iter=60)
        return [limited.history.q, limited.history.cost, avoiding.history.q, avoiding.history.cost]

    expected = [run(seed) for seed in seeds]
    start = threading.Barrier(THREADS)

    def in_thread(seed: np.ndarray) -> list[np.ndarray]:
        start.wait()
        return run(seed)

    with ThreadPoolExecutor(THREADS) as pool:
        outcomes = list(pool.map(in_thread, seeds))
    for thread, (got, want) in enumerate(zip(outcomes, expected, strict=True)):
        for got_array, want_array in zip(got, want, strict=True):
            assert got_array.shape == want_array.shape, f"thread {thread}: another number of iterates"
            assert np.array_equal(got_array, want_array), f"thread {thread} differs"
