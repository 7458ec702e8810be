"""Trajectories: their velocities are the time derivatives of their targets, on SE(3) too."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.trajectory import Circle, Linear, Sample, Waypoints

STEP = 1e-6


def _derivative(trajectory, time: float) -> np.ndarray:
    """Central differences of the target: (dp/dt, w) in world axes for a placement."""
    after, before = trajectory(time + STEP).target, trajectory(time - STEP).target
    if isinstance(after, pin.SE3):
        linear = (after.translation - before.translation) / (2 * STEP)
        angular = pin.log3(after.rotation @ before.rotation.T) / (2 * STEP)
        return np.concatenate([linear, angular])
    return (after - before) / (2 * STEP)


def _placement(rng: np.random.Generator) -> pin.SE3:
    return pin.SE3(pin.exp3(rng.standard_normal(3)), rng.standard_normal(3))


def _trajectories():
    rng = np.random.default_rng(3)
    return {
        "linear points": Linear([0.0, 1.0, 2.0], [1.0, -1.0, 0.5], 2.0, start_time=0.5),
        "linear placements": Linear(_placement(rng), _placement(rng), 1.5),
        "waypoint points": Waypoints([[0.0, 0.0], [1.0, 0.5], [0.2, 2.0], [0.0, 0.0]], [0.0, 1.0, 1.5, 3.0]),
        "waypoint placements": Waypoints([_placement(rng) for _ in range(3)], [0.0, 1.0, 3.0]),
        "circle": Circle([0.3, 0.0, 0.5], 0.2, 1.3, normal=[1.0, 1.0, 0.5], phase=0.4, duration=3.0),
        "circle placements": Circle(
            [0.3, 0.0, 0.5], 0.2, 1.3, orientation=pin.exp3(np.array([0.1, 0.2, 0.3])), duration=3.0
        ),
    }


@pytest.mark.parametrize("name", list(_trajectories()))
def test_velocity_is_the_derivative_of_the_target(name: str) -> None:
    trajectory = _trajectories()[name]
    start, end = trajectory.span
    for time in np.linspace(start + 0.01, end - 0.01, 23):
        sample = trajectory(time)
        assert isinstance(sample, Sample)
        np.testing.assert_allclose(
            sample.velocity, _derivative(trajectory, time), atol=1e-6, err_msg=f"t={time}"
        )
    assert max(np.abs(trajectory(t).velocity).max() for t in np.linspace(start, end, 7)) > 0.1


def test_linear_goes_from_start_to_end_at_constant_velocity() -> None:
    rng = np.random.default_rng(0)
    a, b = _placement(rng), _placement(rng)
    linear = Linear(a, b, 2.0, start_time=1.0)
    assert linear.span == (1.0, 3.0)
    assert linear(1.0).target.isApprox(a, 1e-12) and linear(3.0).target.isApprox(b, 1e-10)
    # A constant twist: the body velocity is the same all along.
    body = [
        np.concatenate([s.target.rotation.T @ s.velocity[:3], s.target.rotation.T @ s.velocity[3:]])
        for s in (linear(1.2), linear(2.7))
    ]
    np.testing.assert_allclose(body[0], body[1], atol=1e-12)
    np.testing.assert_allclose(body[0], pin.log6(a.actInv(b)).vector / 2.0, atol=1e-12)


def test_waypoints_stop_at_each_point_and_move_smoothly_between() -> None:
    points = [np.array([0.0, 0.0]), np.array([1.0, 0.5]), np.array([0.2, 2.0])]
    path = Waypoints(points, [0.0, 1.0, 2.5])
    for point, time in zip(points, [0.0, 1.0, 2.5], strict=True):
        np.testing.assert_allclose(path(time).target, point, atol=1e-12)
        np.testing.assert_allclose(path(time).velocity, 0.0, atol=1e-12)
    # Continuous velocity through the middle waypoint, from both sides.
    assert np.abs(path(1.0 - 1e-4).velocity).max() < 1e-6 and np.abs(path(1.0 + 1e-4).velocity).max() < 1e-6
    assert np.abs(path(0.5).velocity).max() > 1.0


def test_circle_stays_on_its_circle_in_its_plane() -> None:
    normal = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
    circle = Circle([1.0, 2.0, 3.0], 0.25, 2.0, normal=normal, duration=2.0)
    samples = [circle(t) for t in np.linspace(0.0, 2.0, 17)]
    for sample in samples:
        offset = sample.target - circle.center
        assert np.linalg.norm(offset) == pytest.approx(0.25, abs=1e-12)
        assert offset @ normal == pytest.approx(0.0, abs=1e-12)
        assert np.linalg.norm(sample.velocity) == pytest.approx(0.25 * np.pi, abs=1e-12)
    np.testing.assert_allclose(samples[0].target, samples[-1].target, atol=1e-12)  # one period
    # Counter-clockwise about the normal.
    assert np.cross(samples[0].target - circle.center, samples[0].velocity) @ normal > 0.0
    assert circle.span == (0.0, 2.0)
    assert Circle([0.0, 0.0, 0.0], 1.0, 1.0).span == (0.0, np.inf)


@pytest.mark.parametrize("time", [-0.1, 2.0 + 1e-9, np.nan, "1"])
def test_a_time_outside_the_span_is_refused(time: object) -> None:
    with pytest.raises(redik.InvalidInput, match=r"outside the span \[0.0, 2.0\] of this Linear|t must be"):
        Linear([0.0], [1.0], 2.0)(time)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: Waypoints([[0.0, 1.0]], [0.0]), "two or more points"),
        (lambda: Waypoints([[0.0, 1.0], [1.0, 2.0]], [1.0, 1.0]), "strictly increasing"),
        (
            lambda: Waypoints([[0.0, 1.0], [1.0, 2.0]], [0.0, 1.0, 2.0]),
            r"times must be a finite vector of shape \(2,\)",
        ),
        (lambda: Waypoints([[0.0, 1.0], [1.0, 2.0, 3.0]], [0.0, 1.0]), "not of the kind of points"),
        (lambda: Waypoints([[0.0, 1.0], pin.SE3.Identity()], [0.0, 1.0]), "not of the kind of points"),
        (lambda: Waypoints([[0.0, np.nan], [1.0, 2.0]], [0.0, 1.0]), r"points\[0\]\[1\] is nan"),
        (lambda: Linear([0.0], [1.0], 0.0), "duration must be > 0"),
        (lambda: Circle([0.0, 0.0, 0.0], -1.0, 1.0), "radius must be > 0"),
        (
            lambda: Circle([0.0, 0.0, 0.0], 1.0, 1.0, normal=[0.0, 0.0, 0.0]),
            "normal must be a non-zero vector",
        ),
        (lambda: Circle([0.0, 0.0, 0.0], 1.0, 1.0, orientation=2.0 * np.eye(3)), "proper rotation"),
        (lambda: Circle([0.0, 0.0], 1.0, 1.0), r"center must be a finite vector of shape \(3,\)"),
    ],
)
def test_bad_trajectories_are_refused(build, match: str) -> None:
    with pytest.raises(redik.InvalidInput, match=match):
        build()


def test_waypoints_take_an_array_of_points() -> None:
    """Waypoints(np.array(...)) was refused as "not a list of two or more points"."""
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [1.0, 1.0, 1.0]])
    from_array = Waypoints(points, [0.0, 1.0, 3.0])
    from_list = Waypoints(list(points), [0.0, 1.0, 3.0])
    for time in (0.0, 0.4, 1.0, 2.2, 3.0):
        expected, sampled = from_list.sample(time), from_array.sample(time)
        np.testing.assert_array_equal(sampled.target, expected.target)
        np.testing.assert_array_equal(sampled.velocity, expected.velocity)
    with pytest.raises(redik.InvalidInput, match="two or more"):
        Waypoints(np.zeros((1, 3)), [0.0])
    with pytest.raises(redik.InvalidInput, match="points"):
        Waypoints(np.zeros(3), [0.0, 1.0, 2.0])
