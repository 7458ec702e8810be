"""The step and the iterative solver, on the paper's arm and on general chains."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET


@pytest.fixture
def paper_tasks(planar: redik.Robot) -> tuple[redik.PositionTask, redik.StaticTorqueTask]:
    return (
        redik.PositionTask(planar, "ee", target=PAPER_TARGET, axes="xy"),
        redik.StaticTorqueTask(planar, "ee", force=PAPER_FORCE),
    )


def test_best_projection_converges_to_the_papers_minimum(paper_tasks) -> None:
    primary, secondary = paper_tasks
    result = redik.solve(primary, secondary, PAPER_Q0, method="best", kp=0.5, ks=0.25)
    assert result.converged
    assert result.iterations < 200
    np.testing.assert_allclose(primary.residual(result.q), 0.0, atol=1e-10)
    torque = np.linalg.norm(secondary.residual(result.q))
    assert abs(torque - 1.22) < 0.005  # the paper's absolute minimum |tau| = 1.22
    history = result.history
    assert history.q.shape == (result.iterations + 1, 4)
    assert history.primary.shape == history.cost.shape == (result.iterations + 1,)
    np.testing.assert_allclose(history.q[0], PAPER_Q0)
    np.testing.assert_allclose(history.q[-1], result.q)
    assert history.cost[-1] == pytest.approx(0.5 * torque**2)


@pytest.mark.parametrize("method", redik.METHODS)
def test_every_method_keeps_the_primary_and_lowers_the_cost(paper_tasks, method: str) -> None:
    primary, secondary = paper_tasks
    result = redik.solve(primary, secondary, PAPER_Q0, method=method, kp=0.05, ks=0.025, max_iter=4000)
    assert result.converged
    assert result.history.cost[-1] < result.history.cost[0]
    assert result.history.primary[-1] <= 1e-10


def test_step_splits_into_primary_and_null_space_parts(paper_tasks) -> None:
    primary, secondary = paper_tasks
    st = redik.step(primary, secondary, PAPER_Q0, kp=0.5, ks=0.25)
    np.testing.assert_allclose(st.dq, st.dq_primary + st.dq_secondary, atol=1e-15)
    np.testing.assert_allclose(primary.jacobian(PAPER_Q0) @ st.dq_secondary, 0.0, atol=1e-12)
    np.testing.assert_allclose(
        primary.jacobian(PAPER_Q0) @ st.dq_primary, -0.5 * primary.residual(PAPER_Q0), atol=1e-12
    )
    assert st.redundancy == 2
    assert st.ranks == (2, 2)


def test_ks_one_is_the_best_linear_step_of_best_projection(paper_tasks) -> None:
    """Section 6: with approach (a), ks = 1 gives the largest decrease of |tau + dtau|."""
    primary, secondary = paper_tasks
    torque = secondary.residual(PAPER_Q0)
    jacobian = secondary.jacobian(PAPER_Q0)
    gains = np.linspace(0.0, 2.0, 201)
    linear = [np.linalg.norm(torque + jacobian @ redik.step(primary, secondary, PAPER_Q0, kp=0.5, ks=k).dq)
              for k in gains]  # fmt: skip
    assert gains[int(np.argmin(linear))] == pytest.approx(1.0)


def test_unreachable_target_returns_a_finite_unconverged_result(planar: redik.Robot) -> None:
    primary = redik.PositionTask(planar, "ee", target=[5.0, 0.0], axes="xy")
    secondary = redik.StaticTorqueTask(planar, "ee", force=PAPER_FORCE)
    for method in redik.METHODS:
        result = redik.solve(primary, secondary, PAPER_Q0, method=method, max_iter=300)
        assert not result.converged
        assert np.all(np.isfinite(result.q))
        assert np.all(np.isfinite(result.history.q))
        # Damped least squares with a moderate gain settles at the closest
        # reachable point, 5.0 - 3.4 away; undamped steps jump about near it.
        damped = redik.solve(
            primary, secondary, PAPER_Q0, method=method, kp=0.1, ks=0.05, damping=0.3, max_iter=300
        )
        assert not damped.converged
        assert damped.history.primary[-1] == pytest.approx(5.0 - 3.4, abs=1e-3)


def test_pose_task_on_panda_converges_and_secondary_keeps_it(panda: redik.Robot) -> None:
    rng = np.random.default_rng(2)
    goal = panda.frame_placement(panda.random_configuration(rng), "panda_hand_tcp")
    pose = redik.PoseTask(panda, "panda_hand_tcp", goal)
    load = redik.StaticTorqueTask(panda, "panda_hand_tcp", force=[0.0, 0.0, -20.0])
    start = panda.random_configuration(rng)
    reached = redik.solve(pose, None, start, kp=1.0, max_iter=200, tol=1e-12)
    assert reached.converged
    result = redik.solve(pose, load, reached.q, method="best", kp=1.0, ks=0.2, max_iter=300, tol=1e-9)
    # Null-space steps only disturb the pose to second order, |dq_N|^2, and kp repairs it.
    steps = np.linalg.norm(np.diff(result.history.q, axis=0), axis=1)
    assert np.all(result.history.primary[1:] < 2.0 * steps**2 + 1e-9)
    assert result.history.primary[-1] < 1e-9
    # With one degree of redundancy the cost falls slowly, but at every step.
    assert np.all(np.diff(result.history.cost) < 0.0)


@pytest.mark.parametrize("weighting", [None, "inertia"])
def test_weighting_changes_the_primary_but_not_the_best_secondary_image(panda, weighting) -> None:
    rng = np.random.default_rng(5)
    q = panda.random_configuration(rng)
    goal = panda.frame_placement(panda.random_configuration(rng), "panda_link8")
    pose = redik.PositionTask(panda, "panda_hand_tcp", goal.translation)
    elbow = redik.PositionTask(panda, "panda_link4", [0.3, 0.3, 0.6])
    st = redik.step(pose, elbow, q, weighting=weighting)
    plain = redik.step(pose, elbow, q)
    ellipsoid = redik.secondary_ellipsoid(pose, elbow, q)
    image = ellipsoid.projector @ elbow.jacobian(q)
    np.testing.assert_allclose(image @ st.dq, image @ plain.dq, atol=1e-10)
    np.testing.assert_allclose(pose.jacobian(q) @ st.dq_secondary, 0.0, atol=1e-10)


def test_inertia_weighting_gives_the_kinetic_energy_minimal_primary_step(panda: redik.Robot) -> None:
    q = panda.random_configuration(8)
    primary = redik.PositionTask(panda, "panda_hand_tcp", [0.4, 0.2, 0.5])
    st = redik.step(primary, None, q, weighting="inertia")
    mass = pin.crba(panda.model, panda.model.createData(), q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    jacobian = primary.jacobian(q)
    inverse = np.linalg.inv(mass)
    expected = -inverse @ jacobian.T @ np.linalg.solve(jacobian @ inverse @ jacobian.T, primary.residual(q))
    np.testing.assert_allclose(st.dq_primary, expected, atol=1e-10)


def test_priority_stack_levels_do_not_disturb_higher_ones(panda: redik.Robot) -> None:
    q = panda.random_configuration(11)
    hand = redik.PositionTask(panda, "panda_hand_tcp", [0.4, 0.0, 0.5])
    elbow = redik.PositionTask(panda, "panda_link4", [0.2, 0.2], axes="xy")
    posture = redik.PostureTask(panda, panda.neutral())
    for method in redik.METHODS:
        st = redik.step([hand, elbow, posture], q, method=method)
        assert st.levels.shape == (3, 7)
        np.testing.assert_allclose(hand.jacobian(q) @ st.levels[1:].sum(axis=0), 0.0, atol=1e-10)
        np.testing.assert_allclose(elbow.jacobian(q) @ st.levels[2], 0.0, atol=1e-10)
    # Undamped, this start is nearly singular for the elbow: steps of hundreds of radians, a chaotic path
    # that converges or not with the last bit of rounding. Damped, the iteration is well posed.
    result = redik.solve([hand, elbow, posture], q, max_iter=400, tol=1e-9, damping=0.05)
    assert result.history.level_costs.shape == (result.iterations + 1, 2)
    assert result.history.primary[-1] < 1e-9


def test_continuous_joints_solve_on_the_manifold(kinova: redik.Robot) -> None:
    q0 = kinova.random_configuration(4)
    goal = kinova.frame_placement(kinova.random_configuration(5), "j2s6s200_end_effector")
    result = redik.solve(
        redik.PoseTask(kinova, "j2s6s200_end_effector", goal), None, q0, kp=1.0, max_iter=300
    )
    assert result.converged
    assert pin.isNormalized(kinova.model, result.q, 1e-12)


def test_stack_object_reuses_its_buffers(paper_tasks) -> None:
    primary, secondary = paper_tasks
    stack = redik.Stack([primary, secondary], kp=0.5, ks=0.25)
    first = stack.step(PAPER_Q0)
    second = stack.step(PAPER_Q0 + 0.1)
    assert not np.allclose(first.dq, second.dq)
    np.testing.assert_allclose(first.dq, redik.step(primary, secondary, PAPER_Q0, kp=0.5, ks=0.25).dq)
