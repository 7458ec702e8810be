"""ClearanceTask: the squared gaps within the influence distance, as a secondary task of every method."""

from __future__ import annotations

import numpy as np
import pytest

import redik

# An elbow-up Panda posture whose hand is held still while a sphere beside the elbow pushes it away.
Q = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
INFLUENCE = 0.10


def _scene(panda: redik.Robot) -> tuple[redik.PositionTask, redik.ClearanceTask]:
    kinematics = panda.kinematics(Q)
    elbow = kinematics.placement(panda.frame_id("panda_link4")).translation
    hand = kinematics.placement(panda.frame_id("panda_hand_tcp")).translation
    sphere = redik.Obstacle.sphere(elbow + np.array([0.0, 0.2, 0.0]), 0.05)
    return redik.PositionTask(panda, "panda_hand_tcp", hand), redik.ClearanceTask(panda, sphere, INFLUENCE)


def test_clearance_sums_the_squared_gaps_of_the_pairs_within_the_influence(panda: redik.Robot) -> None:
    _, task = _scene(panda)
    every = task.pairs.distances(panda.kinematics(Q))
    near = every.distance < INFLUENCE
    assert 0 < near.sum() < len(task.pairs) and every.distance.min() > 0.0
    gaps = (INFLUENCE - every.distance[near]) / INFLUENCE
    assert task.residual(Q)[0] == pytest.approx(gaps @ gaps, rel=1e-12)
    np.testing.assert_allclose(
        task.jacobian(Q)[0], -2.0 / INFLUENCE * gaps @ every.gradient[near], atol=1e-12
    )
    # Beyond the influence distance the task is exactly zero, and asks for nothing.
    task.pairs.obstacles[0].pose = [3.0, 0.0, 0.0]
    assert task.residual(Q)[0] == 0.0
    assert not task.jacobian(Q).any()


@pytest.mark.parametrize("method", redik.METHODS)
def test_clearance_pushes_the_elbow_away_while_the_hand_holds_with_every_method(
    panda: redik.Robot, method: redik.Method
) -> None:
    primary, task = _scene(panda)
    s = task.residual(Q)[0]
    step = redik.step(primary, task, Q, method=method)
    np.testing.assert_allclose(primary.jacobian(Q) @ step.dq, 0.0, atol=1e-12)
    change = float(task.jacobian(Q)[0] @ step.dq)
    if method == "gradient":
        # eq. (28) moves along the projected gradient by less than the request ds = -ks s.
        assert -s < change < 0.0
    else:
        # A scalar request within the null space's reach is met exactly to first order.
        assert change == pytest.approx(-s, rel=1e-9)
    result = redik.solve(primary, task, Q, method=method, max_iter=300)
    assert result.converged
    assert np.linalg.norm(primary.residual(result.q)) < 1e-9
    assert task.residual(result.q)[0] < 1e-12
    assert task.pairs.distances(panda.kinematics(result.q)).distance.min() > INFLUENCE - 1e-6


@pytest.mark.parametrize("method", redik.METHODS)
def test_a_clearance_with_nothing_near_leaves_the_primary_step_alone(
    panda: redik.Robot, method: redik.Method
) -> None:
    _, task = _scene(panda)
    task.pairs.obstacles[0].pose = [3.0, 0.0, 0.0]
    primary = redik.PositionTask(panda, "panda_hand_tcp", [0.5, 0.1, 0.4])
    alone = redik.step(primary, None, Q, method=method)
    beside = redik.step(primary, task, Q, method=method)
    np.testing.assert_allclose(beside.dq, alone.dq, atol=1e-12)


def test_clearance_refuses_bad_input(panda: redik.Robot, planar: redik.Robot) -> None:
    sphere = redik.Obstacle.sphere([0.5, 0.0, 0.5], 0.05)
    with pytest.raises(redik.InvalidInput, match="influence must be > 0"):
        redik.ClearanceTask(panda, sphere, influence=0.0)
    with pytest.raises(redik.InvalidInput, match="no collision geometry"):
        redik.ClearanceTask(planar, sphere)
    with pytest.raises(redik.InvalidInput, match="nothing to keep apart"):
        redik.ClearanceTask(panda)
