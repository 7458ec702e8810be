"""Deleting a robot frees it, meshes included, whatever was computed with it."""

from __future__ import annotations

import gc
import weakref
from concurrent.futures import ThreadPoolExecutor

import redik

FRAME = "panda_hand_tcp"


def test_deleted_robots_are_collected_after_stepping_them() -> None:
    # A thread that outlives the robots: what it cached for them must not keep them alive.
    with ThreadPoolExecutor(1) as pool:
        robots = []
        for seed in range(4):
            robot = redik.load("panda", tip=FRAME)
            q = robot.random_configuration(seed)
            hand = redik.PoseTask(robot, FRAME, robot.frame_placement(robot.random_configuration(9), FRAME))
            torque = redik.StaticTorqueTask(robot, FRAME, [0.0, 0.0, -5.0])
            redik.step(hand, torque, q, weighting="inertia")
            pool.submit(redik.step, hand, torque, q).result()
            redik.solve(hand, torque, q, max_iter=3)
            redik.solve_batch(hand, None, [q, q], max_iter=3)
            redik.ik(robot, FRAME, hand.target, max_iter=5, restarts=0)
            robots.append(weakref.ref(robot))
        del robot, hand, torque
        gc.collect()
        assert [alive() for alive in robots] == [None] * 4
