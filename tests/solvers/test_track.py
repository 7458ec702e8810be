"""Tracking: the feed-forward law, exact at each update, and the runs it gives."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.trajectory import Circle, Waypoints
from tests.conftest import WHOLE_BODY_FRAMES

TIP = "panda_hand_tcp"
Q0 = np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8])
DT = 1e-3


def _circle(robot: redik.Robot, duration: float = 1.0, radius: float = 0.1, period: float = 2.0) -> Circle:
    start = robot.frame_placement(Q0, TIP)
    center = start.translation - np.array([radius, 0.0, 0.0])
    return Circle(center, radius, period, duration=duration, orientation=start.rotation)


def _stack(robot: redik.Robot, method: str = "best", **options) -> tuple[redik.Stack, redik.PoseTask]:
    pose = redik.PoseTask(robot, TIP, robot.frame_placement(Q0, TIP))
    torque = redik.StaticTorqueTask(robot, TIP, [0.0, 0.0, -20.0])
    return redik.Stack([pose, torque], method=method, **options), pose


def test_each_update_resolves_the_feed_forward_law_exactly(panda: redik.Robot) -> None:
    """J dq = -kp r - dt dr/dt for the primary, the target placed where the trajectory is at t."""
    stack, pose = _stack(panda, kp=0.3)
    circle = _circle(panda)
    controller = redik.Controller(stack, DT, circle)
    q = panda.integrate(Q0, np.full(7, 0.02))
    step = controller.update(q, 0.4)
    sample = circle(0.4)
    assert pose.target.isApprox(sample.target, 1e-14)
    kinematics = panda.kinematics(q)
    residual, jacobian = pose.evaluate(kinematics)
    wanted = -0.3 * residual - DT * pose.residual_rate(kinematics, sample.velocity)
    np.testing.assert_allclose(jacobian @ step.dq, wanted, atol=1e-12)
    assert np.abs(DT * pose.residual_rate(kinematics, sample.velocity)).max() > 1e-4
    assert controller.errors[0] == pytest.approx(np.linalg.norm(residual), rel=1e-12)
    assert controller.costs[1] == pytest.approx(stack.tasks[1].cost(q), rel=1e-12)


def test_a_lower_level_follows_its_trajectory_with_its_feed_forward(panda: redik.Robot) -> None:
    """ds = -ks W s - dt ds/dt, met in full when the null space allows it (here by task priority)."""
    hand = redik.PositionTask(panda, TIP, panda.frame_placement(Q0, TIP).translation)
    elbow = redik.PositionTask(panda, "panda_link4", [0.0], axes="z", weight=2.0)
    height = panda.frame_placement(Q0, "panda_link4").translation[2]
    rising = Waypoints([[height], [height + 0.1]], [0.0, 1.0])
    stack = redik.Stack([hand, elbow], method="priority", ks=0.2)
    controller = redik.Controller(stack, DT, {elbow: rising})
    step = controller.update(Q0, 0.5)
    kinematics = panda.kinematics(Q0)
    residual, jacobian = elbow.evaluate(kinematics)
    wanted = -0.2 * 2.0 * residual - DT * elbow.residual_rate(kinematics, rising(0.5).velocity)
    np.testing.assert_allclose(jacobian @ step.dq, wanted, atol=1e-12)
    np.testing.assert_allclose(hand.jacobian(Q0) @ step.dq, 0.0, atol=1e-12)


def test_feed_forward_keeps_the_circle_within_a_fraction_of_one_period_of_lag(panda: redik.Robot) -> None:
    """Without it the error would be the target's travel in one period, |v| dt; with it, far less."""
    stack, _ = _stack(panda, ks=0.002)
    result = redik.track(stack, _circle(panda), Q0, DT)
    lag = 0.1 * 2 * np.pi / 2.0 * DT
    assert result.errors.shape == (1000, 2) and result.q.shape == (1001, 7)
    assert result.errors[:, 0].max() < 0.01 * lag
    assert np.all(np.isfinite(result.costs))
    np.testing.assert_allclose(result.time, np.arange(1000) * DT)
    # The secondary is served: the load's torque falls while the circle is drawn.
    assert result.costs[-1, 1] < 0.7 * result.costs[0, 1]


def test_the_velocity_limited_run_never_exceeds_its_limits(panda: redik.Robot) -> None:
    limit = redik.VelocityLimit(panda, DT)
    stack, _ = _stack(panda, ks=0.01, limits=[redik.PositionLimit(panda), limit])
    result = redik.track(stack, _circle(panda, duration=1.0, period=1.0), Q0, DT)
    ceiling = limit.velocity * DT
    for index, dq in enumerate(result.dq):
        assert np.all(np.abs(dq) <= ceiling * (1 + 1e-12)), f"step {index}: {np.abs(dq) / ceiling}"
    assert result.saturation_count > 0  # the limit did act
    at_bound = np.isclose(np.abs(result.dq), ceiling, rtol=1e-12)
    np.testing.assert_array_equal(result.saturated, at_bound)
    for q in result.q:
        assert panda.within_limits(q, tol=1e-12)
    # Saturated joints can leave the pose short of its target for a while; it stays within 1 mm.
    assert result.errors[:, 0].max() < 1e-3
    assert result.errors[-1, 0] < 1e-5


def test_an_acceleration_limit_reads_the_previous_step(panda: redik.Robot) -> None:
    limit = redik.VelocityLimit(panda, DT, acceleration=20.0)
    stack, _ = _stack(panda, ks=0.05, limits=[limit])
    result = redik.track(stack, _circle(panda, duration=0.3), Q0, DT)
    # The run starts at rest: the first step's change is from a previous increment of zero.
    changes = np.abs(np.diff(np.vstack([np.zeros(panda.nv), result.dq]), axis=0))
    assert changes.max() <= 20.0 * DT * DT * (1 + 1e-9)
    # Each step's saturated joints are those at a bound of its box, the previous step's included.
    speed, change = limit.velocity * DT, 20.0 * DT * DT
    previous = np.vstack([np.zeros(panda.nv), result.dq[:-1]])
    lower = np.maximum(-speed, previous - change)
    upper = np.minimum(speed, previous + change)
    at_bound = np.isclose(result.dq, lower, rtol=0, atol=1e-15) | np.isclose(
        result.dq, upper, rtol=0, atol=1e-15
    )
    np.testing.assert_array_equal(result.saturated, at_bound)
    assert result.saturated[0].any() and result.saturated[1:].any()


def test_a_callable_trajectory_and_a_controller_loop(panda: redik.Robot) -> None:
    stack, _ = _stack(panda, ks=0.002)
    start = panda.frame_placement(Q0, TIP)
    velocity = np.array([0.0, 0.05, 0.0, 0.0, 0.0, 0.2])

    def sliding(t: float) -> tuple[pin.SE3, np.ndarray]:
        return pin.SE3(
            pin.exp3(velocity[3:] * t) @ start.rotation, start.translation + velocity[:3] * t
        ), velocity

    with pytest.raises(redik.InvalidInput, match="give a duration"):
        redik.track(stack, sliding, Q0, DT)
    result = redik.track(stack, sliding, Q0, DT, duration=0.5)
    assert result.rms_error() < 1e-6
    final = panda.frame_placement(result.q[-1], TIP)
    assert final.isApprox(sliding(0.5)[0], 1e-5)
    controller = redik.Controller(stack, DT, sliding)
    assert np.all(np.isnan(controller.errors))
    q = Q0.copy()
    for k in range(100):
        step = controller.update(q, k * DT)
        q = panda.integrate(q, step.dq)
    assert controller.errors[0] < 1e-6 and not step.saturated.any()
    np.testing.assert_array_equal(controller.errors, step.residual_norms)


def test_the_free_flyer_stays_on_se3_and_the_feet_stay_put(
    talos: redik.Robot, half_sitting: np.ndarray
) -> None:
    """Whole-body tracking: pinocchio.integrate keeps the base quaternion unit, the contacts hold."""
    foot, other_foot, hand, _ = WHOLE_BODY_FRAMES["talos"]
    q0 = half_sitting
    contacts = redik.ContactTask(talos, [foot, other_foot], q0)
    com = redik.ComTask(talos, talos.kinematics(q0).com()[:2], axes="xy")
    reach = redik.PositionTask(talos, hand, talos.frame_placement(q0, hand).translation)
    goal = reach.target + np.array([0.15, -0.1, 0.2])
    stack = redik.Stack([contacts, com, reach], method="best")
    result = redik.track(stack, {reach: Waypoints([reach.target, goal], [0.0, 0.5])}, q0, 0.01)
    for q in result.q:
        assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12
        talos.configuration(q)  # a valid configuration, quaternion included
    # Each step is resolved to first order: the feet slip by its second-order remainder, < 0.1 mm.
    assert result.errors[:, 0].max() < 1e-4
    assert np.abs(contacts.residual(result.q[-1])).max() < 1e-8
    assert np.linalg.norm(talos.frame_placement(result.q[-1], hand).translation - goal) < 0.01
    assert np.abs(result.q[-1][:3] - q0[:3]).max() > 1e-3  # the base did move
