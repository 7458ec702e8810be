"""The collision guarantee: from a start that keeps the margin, nothing redik returns goes below it.

Every configuration is checked by coal, on every pair (the robot's SRDF
self-pairs and the obstacle), against the margin exactly.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik

# An elbow-up Panda; a sphere 22 cm beside the elbow, 5 cm from its capsule; the hand moves 30 cm
# towards it: without avoidance the elbow goes into the sphere.
Q = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
MARGIN = 0.02


def _scene(
    robot: redik.Robot, beside: float = 0.22, reach: float = 0.3
) -> tuple[redik.PositionTask, redik.PostureTask, redik.Obstacle]:
    kinematics = robot.kinematics(Q)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    hand = kinematics.placement(robot.frame_id("panda_hand_tcp")).translation
    sphere = redik.Obstacle.sphere(elbow + np.array([0.0, beside, 0.0]), 0.05, name="ball")
    primary = redik.PositionTask(robot, "panda_hand_tcp", hand + np.array([0.0, reach, 0.0]))
    return primary, redik.PostureTask(robot, Q), sphere


def _closest(limit: redik.Collisions, q: np.ndarray) -> float:
    return float(limit.pairs.signed_distances(limit.robot.kinematics(q)).min())


def test_without_avoidance_the_elbow_goes_into_the_sphere(panda_capsules: redik.Robot) -> None:
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    assert _closest(limit, Q) > MARGIN
    free = redik.solve(primary, posture, Q, limits=True, max_iter=300)
    assert free.converged
    assert min(_closest(limit, q) for q in free.history.q) < 0.0


@pytest.mark.parametrize("method", redik.METHODS)
def test_no_solve_iterate_goes_below_the_margin(panda_capsules: redik.Robot, method: redik.Method) -> None:
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    result = redik.solve(
        primary, posture, Q, method=method, limits=[limit, redik.PositionLimit(panda_capsules)], max_iter=300
    )
    assert result.converged
    assert np.linalg.norm(primary.residual(result.q)) < 1e-9
    closest = [_closest(limit, q) for q in result.history.q]
    assert min(closest) >= MARGIN
    # The margin is reached, not merely kept far away from: the rows did the work.
    assert min(closest) < MARGIN + 1e-3
    assert all(panda_capsules.within_limits(q) for q in result.history.q)


def test_the_active_pair_is_reported_and_the_primary_keeps_its_priority(panda_capsules: redik.Robot) -> None:
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    stack = redik.Stack([primary, posture], limits=[limit], kp=0.2)
    q, seen = Q.copy(), set()
    for _ in range(60):
        step = stack.step(q)
        seen.update(step.active)
        if step.active and step.scale == 1.0:
            rows = limit.inequalities(panda_capsules.kinematics(q))
            active = [rows.names.index(name) for name in step.active]
            # Active rows are met as equalities; every row holds.
            np.testing.assert_allclose(rows.matrix[active] @ step.dq, rows.lower[active], atol=1e-12)
            assert (rows.matrix @ step.dq >= rows.lower - 1e-12).all()
            # The primary is still met exactly: the null space of the active row had room for it.
            np.testing.assert_allclose(primary.jacobian(q) @ step.dq, -0.2 * primary.residual(q), atol=1e-12)
        q = pin.integrate(panda_capsules.model, q, step.dq)
        assert _closest(limit, q) >= MARGIN
    assert ("panda_link4", "ball") in seen or ("panda_link3", "ball") in seen


def test_a_long_step_does_not_carry_a_far_pair_past_the_margin(panda_capsules: redik.Robot) -> None:
    """The sphere starts beyond the influence distance, so no row: the step bound and coal stop the step."""
    primary, _, sphere = _scene(panda_capsules, beside=0.25, reach=0.6)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN, influence=0.04, xi=0.01)
    assert _closest(limit, Q) > limit.influence
    free = redik.step(primary, None, Q)
    assert _closest(limit, pin.integrate(panda_capsules.model, Q, free.dq)) < MARGIN
    guarded = redik.step(primary, None, Q, limits=[limit])
    assert guarded.active == () and 0.0 < guarded.scale < 1.0
    np.testing.assert_allclose(guarded.dq, guarded.scale * free.dq, rtol=1e-12, atol=1e-15)
    assert _closest(limit, pin.integrate(panda_capsules.model, Q, guarded.dq)) >= MARGIN


def test_no_ik_iterate_goes_below_the_margin(panda_capsules: redik.Robot) -> None:
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    result = redik.ik(
        panda_capsules, "panda_hand_tcp", primary.target, Q, secondary=posture, limits=[limit], rng=3
    )
    assert result.success
    assert min(_closest(limit, q) for q in result.history.q) >= MARGIN
    assert _closest(limit, result.q) >= MARGIN


def test_a_velocity_limited_motion_keeps_the_margin_and_the_speeds(panda_capsules: redik.Robot) -> None:
    """A tracking loop: the hand target moves 2 mm per step; every step within v dt and the margin."""
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    dt = 0.01
    speeds = redik.VelocityLimit(panda_capsules, dt, velocity=0.8, acceleration=40.0)
    stack = redik.Stack([primary, posture], limits=[limit, speeds, redik.PositionLimit(panda_capsules)])
    goal = primary.target.copy()
    start = goal - np.array([0.0, 0.3, 0.0])
    q, previous, saturated, active = Q.copy(), np.zeros(panda_capsules.nv), 0, 0
    for index in range(200):
        primary.target = start + min(1.0, index / 150) * (goal - start)
        step = stack.step(q, previous)
        assert (np.abs(step.dq) <= speeds.velocity * dt).all()
        assert (np.abs(step.dq - previous) <= speeds.acceleration * dt * dt * (1 + 1e-12)).all()
        saturated += int(step.saturated.any())
        active += int(bool(step.active))
        q = pin.integrate(panda_capsules.model, q, step.dq)
        previous = step.dq
        assert _closest(limit, q) >= MARGIN
    assert saturated > 0 and active > 0


def test_a_start_in_collision_is_refused_by_every_solver(panda_capsules: redik.Robot) -> None:
    primary, posture, sphere = _scene(panda_capsules, beside=0.18)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    start = _closest(limit, Q)
    assert start < MARGIN
    calls = [
        lambda: redik.Stack([primary, posture], limits=[limit]).step(Q),
        lambda: redik.step(primary, posture, Q, limits=[limit]),
        lambda: redik.solve(primary, posture, Q, limits=[limit]),
        lambda: redik.solve_batch(primary, posture, np.array([Q, Q]), limits=[limit]),
        lambda: redik.ik(panda_capsules, "panda_hand_tcp", primary.target, Q, limits=[limit]),
    ]
    for call in calls:
        with pytest.raises(redik.CollisionError, match="'panda_link4' and 'ball'") as info:
            call()
        assert info.value.pair == ("panda_link4", "ball")
        assert info.value.distance == pytest.approx(start, abs=1e-12)
    allowed = redik.Collisions(panda_capsules, sphere, margin=MARGIN, allow_start_in_collision=True)
    result = redik.solve(primary, posture, Q, limits=[allowed], max_iter=50)
    closest = [_closest(allowed, q) for q in result.history.q]
    # Pushed out: never deeper than at the start, and further out at the end.
    assert min(closest) >= start and closest[-1] > start


def test_solve_batch_matches_solve_with_collisions(panda_capsules: redik.Robot) -> None:
    primary, posture, sphere = _scene(panda_capsules)
    limit = redik.Collisions(panda_capsules, sphere, margin=MARGIN)
    seeds = np.array([Q, Q + 0.05])
    batch = redik.solve_batch(primary, posture, seeds, limits=[limit], max_iter=200)
    for b, seed in enumerate(seeds):
        single = redik.solve(primary, posture, seed, limits=[limit], max_iter=200)
        np.testing.assert_array_equal(batch.q[b], single.q)
        assert batch.converged[b] == single.converged and batch.iterations[b] == single.iterations
        assert _closest(limit, batch.q[b]) >= MARGIN
