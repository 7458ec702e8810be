"""The compiled reach phase: one pipeline with the solvers' step, on every zoo arm and a free-flyer."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from redik import zoo
from redik.solvers import reach as reach_module
from redik.solvers.ik import restart_seed
from tests.conftest import zoo_arm

TOL = 1e-6


@pytest.fixture(scope="module")
def floating_panda() -> redik.Robot:
    """The Panda on a free-flyer: its quaternion is on a manifold of its own."""
    return redik.load("panda", tip="panda_hand_tcp", floating_base=True)


@pytest.mark.parametrize("name", list(zoo.ARMS))
def test_the_reach_measures_its_errors_as_pinocchio_does_on_every_zoo_arm(zoo_arms: dict, name: str) -> None:
    arm = zoo.ARMS[name]
    robot = zoo_arm(zoo_arms, name)
    reach = reach_module.cached_reach(robot, arm.tip, TOL, True)
    rng = np.random.default_rng(5)
    for _ in range(5):
        target = robot.frame_placement(robot.random_configuration(rng), arm.tip)
        reach.aim(target)
        q = robot.random_configuration(rng)
        placement = robot.frame_placement(q, arm.tip)
        position, rotation = reach.errors(q)
        assert position == pytest.approx(
            np.linalg.norm(placement.translation - target.translation), abs=1e-12
        )
        angle = np.linalg.norm(pin.log3(target.rotation.T @ placement.rotation))
        assert rotation == pytest.approx(angle, abs=1e-9)


def test_a_trial_step_is_the_solvers_step_at_the_trials_damping(panda: redik.Robot) -> None:
    """One pipeline: the reach's first trial from q is the limited step of Stack([pose]) at its damping.

    The same tasks, limits and box, and the same damped least-squares problem, whose solution is
    unique: the trial solves it by its normal equations (DampedStep, for speed), the stack by the
    rank-revealing QR, so the two agree to rounding, not to the bit.
    """
    rng = np.random.default_rng(1)
    checked = 0
    while checked < 5:
        q = panda.random_configuration(rng)
        goal = panda.frame_placement(q + rng.normal(scale=0.1, size=7), "panda_hand_tcp")
        reach = reach_module.cached_reach(panda, "panda_hand_tcp", TOL, True)
        reach.aim(goal)
        attempt = reach.descend(q, 1)
        if len(attempt.iterates) < 2:  # the first trial was rejected: nothing to compare
            continue
        pose = redik.PoseTask(panda, "panda_hand_tcp", goal)
        energy = 0.5 * float(np.sum(pose.residual(q) ** 2))
        stack = redik.Stack([pose], kp=1.0, damping=np.sqrt(1e-2 * energy), limits=True)
        expected = stack.integrate(q, stack.step(q).dq)
        np.testing.assert_allclose(attempt.iterates[1], expected, rtol=0, atol=1e-12)
        checked += 1


def test_a_free_flyer_reaches_on_its_manifold(floating_panda: redik.Robot) -> None:
    robot = floating_panda
    rng = np.random.default_rng(4)
    for _ in range(3):
        goal = robot.frame_placement(robot.random_configuration(rng), "panda_hand_tcp")
        result = redik.ik(robot, "panda_hand_tcp", goal, rng=rng)
        assert result.success and result.position_error <= TOL and result.rotation_error <= TOL
        assert pin.isNormalized(robot.model, result.q, 1e-9)


def test_every_attempt_starts_and_stays_within_the_limits(kinova: redik.Robot) -> None:
    """A target out of reach: every restart descends from a random configuration within the limits."""
    reach = reach_module.cached_reach(kinova, "j2s6s200_end_effector", TOL, True)
    reach.aim(pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5])))
    for seed in range(20):
        # One restart of one step: the kept attempt is the start's or the restart's, whichever ended lower.
        solved = reach.solve(kinova.neutral(), 1, 1, seed)
        assert not solved.converged and solved.restarts == 1
        for q in solved.iterates:
            assert kinova.within_limits(q) and pin.isNormalized(kinova.model, q, 1e-9)


def test_restart_seeds_are_the_integer_or_one_draw_of_the_generator() -> None:
    assert restart_seed(7) == 7 and restart_seed(2**64 + 7) == 7
    draws = np.random.default_rng(3).integers(0, 2**64, size=3, dtype=np.uint64)
    generator = np.random.default_rng(3)
    assert [restart_seed(generator) for _ in range(3)] == [int(d) for d in draws]
    assert restart_seed(np.random.SeedSequence(3)) == restart_seed(np.random.SeedSequence(3))
    assert restart_seed(None) != restart_seed(None)


def test_a_generator_gives_the_result_of_its_draw(panda: redik.Robot) -> None:
    goal = panda.frame_placement(panda.random_configuration(2), "panda_hand_tcp")
    seed = panda.random_configuration(3)
    drawn = int(np.random.default_rng(9).integers(0, 2**64, dtype=np.uint64))
    by_generator = redik.ik(panda, "panda_hand_tcp", goal, seed, rng=np.random.default_rng(9))
    by_seed = redik.ik(panda, "panda_hand_tcp", goal, seed, rng=drawn)
    np.testing.assert_array_equal(by_generator.q, by_seed.q)
    assert (by_generator.iterations, by_generator.restarts) == (by_seed.iterations, by_seed.restarts)


def test_reaches_are_kept_per_frame_tolerance_target_kind_and_limits(panda: redik.Robot) -> None:
    first = reach_module.cached_reach(panda, "panda_hand_tcp", TOL, True)
    assert reach_module.cached_reach(panda, "panda_hand_tcp", TOL, True) is first
    assert reach_module.cached_reach(panda, "panda_hand_tcp", 1e-8, True) is not first
    assert reach_module.cached_reach(panda, "panda_hand_tcp", TOL, False) is not first
    limit = redik.VelocityLimit(panda, 0.01)
    assert reach_module.cached_reach(panda, "panda_hand_tcp", TOL, True, (limit,)) is not first
    goal = panda.frame_placement(panda.random_configuration(2), "panda_hand_tcp")
    with pytest.raises(redik.InvalidInput, match="tol"):
        redik.ik(panda, "panda_hand_tcp", goal, tol=True)  # type: ignore[arg-type]
