"""The compiled reach phase: its kinematics against Pinocchio, its two kinematics sources, its seeds."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import zoo_arm

import redik
from redik import _native, zoo
from redik.solvers import reach as reach_module
from redik.solvers.ik import goal_of, restart_seed

TOL = 1e-6


@pytest.fixture(scope="module")
def floating_panda() -> redik.Robot:
    """The Panda on a free-flyer: a joint the compiled chain lacks, so Pinocchio through Python."""
    return redik.load("panda", tip="panda_hand_tcp", floating_base=True)


@pytest.mark.parametrize("name", list(zoo.ARMS))
def test_the_compiled_chain_is_pinocchio_on_every_zoo_arm(zoo_arms: dict, name: str) -> None:
    arm = zoo.ARMS[name]
    robot = zoo_arm(zoo_arms, name)
    frame_id = robot.frame_id(arm.tip)
    kinematics = reach_module.frame_kinematics(robot, frame_id)
    assert isinstance(kinematics, _native.Chain) and kinematics.threadsafe
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = robot.random_configuration(rng)
        placement, jacobian = _native.frame_kinematics(kinematics, q)
        expected = robot.kinematics(q)
        np.testing.assert_allclose(placement, expected.placement(frame_id).homogeneous, rtol=0, atol=1e-13)
        np.testing.assert_allclose(jacobian, expected.jacobian(frame_id), rtol=0, atol=1e-13)
        dq = rng.normal(size=robot.nv)
        moved = _native.integrate(kinematics, q, dq)
        np.testing.assert_allclose(moved, pin.integrate(robot.model, q, dq), rtol=0, atol=1e-13)
        assert pin.isNormalized(robot.model, moved, 1e-12)


def test_a_joint_the_chain_lacks_goes_through_pinocchio(floating_panda: redik.Robot) -> None:
    robot = floating_panda
    frame_id = robot.frame_id("panda_hand_tcp")
    kinematics = reach_module.frame_kinematics(robot, frame_id)
    assert isinstance(kinematics, _native.PythonKinematics) and not kinematics.threadsafe
    q = robot.random_configuration(3)
    placement, jacobian = _native.frame_kinematics(kinematics, q)
    np.testing.assert_array_equal(placement, robot.frame_placement(q, frame_id).homogeneous)
    np.testing.assert_array_equal(jacobian, robot.kinematics(q).jacobian(frame_id))
    rng = np.random.default_rng(4)
    for _ in range(3):
        goal = robot.frame_placement(robot.random_configuration(rng), "panda_hand_tcp")
        result = redik.ik(robot, "panda_hand_tcp", goal, rng=rng)
        assert result.success and result.position_error <= TOL and result.rotation_error <= TOL
        assert pin.isNormalized(robot.model, result.q, 1e-9)


def test_both_kinematics_sources_take_the_same_descent(panda: redik.Robot) -> None:
    """The chain and Pinocchio through Python differ by rounding only: one descent, one answer."""
    frame_id = panda.frame_id("panda_hand_tcp")
    compiled = reach_module.Reach(panda, frame_id, TOL)
    python = reach_module.Reach(panda, frame_id, TOL)
    python._native = _native.Reach(
        _native.PythonKinematics(*reach_module._callbacks(panda, frame_id), panda.neutral(), panda.nv),
        panda.lower,
        panda.upper,
        panda.limit_index,
        panda.periodic,
        TOL,
    )
    rng = np.random.default_rng(1)
    checked = 0
    while checked < 3:
        q = panda.random_configuration(rng)
        goal = goal_of(panda.frame_placement(q + rng.normal(scale=0.1, size=7), frame_id)).values
        first, second = compiled.descend(q, goal, 100), python.descend(q, goal, 100)
        if not first.converged:
            continue
        assert second.converged and first.steps == second.steps
        np.testing.assert_allclose(first.iterates, second.iterates, rtol=0, atol=1e-9)
        checked += 1


def test_every_attempt_starts_and_stays_within_the_limits(kinova: redik.Robot) -> None:
    """A target out of reach: every restart descends from a random configuration within the limits."""
    far = pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5]))
    reach = reach_module.cached_reach(kinova, "j2s6s200_end_effector", TOL)
    values = goal_of(far).values
    for seed in range(20):
        # One restart of one step: the kept attempt is the start's or the restart's, whichever ended lower.
        solved = reach.solve(kinova.neutral(), values, 1, 1, seed)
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


def test_reaches_are_kept_per_frame_and_tolerance(panda: redik.Robot) -> None:
    first = reach_module.cached_reach(panda, "panda_hand_tcp", TOL)
    assert reach_module.cached_reach(panda, "panda_hand_tcp", TOL) is first
    assert reach_module.cached_reach(panda, "panda_hand_tcp", 1e-8) is not first
    with pytest.raises(redik.InvalidInput, match="tol"):
        reach_module.cached_reach(panda, "panda_hand_tcp", True)  # type: ignore[arg-type]
