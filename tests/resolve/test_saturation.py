"""Joint limits: their boxes, wrapping, and the saturation (SNS) and damped steps against references."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redik
from redik import _native
from redik.resolve import damped, methods
from redik.resolve.kernel import Box
from tests.conftest import resolved

NONE = np.zeros((0, 0))


@st.composite
def stacks(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A random stack (J, wanted, dims), an SPD weighting and bounds around 0 (some infinite)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(2, 9))
    dims = np.array([draw(st.integers(1, n)) for _ in range(draw(st.integers(1, 3)))])
    jacobians = rng.standard_normal((int(dims.sum()), n))
    wanted = 3.0 * rng.standard_normal(int(dims.sum()))
    basis = rng.standard_normal((n, n))
    weighting = basis @ basis.T + 0.1 * np.eye(n)
    lower = -rng.uniform(0.0, 1.0, n)
    upper = rng.uniform(0.0, 1.0, n)
    free = rng.random(n) < 0.3
    lower[free], upper[free] = -np.inf, np.inf
    return jacobians, wanted, dims, weighting, lower, upper


@settings(max_examples=200, deadline=None)
@given(stacks(), st.sampled_from(methods.METHODS), st.booleans())
def test_saturated_increments_stay_in_bounds_and_keep_the_priorities(case, method, weighted) -> None:
    jacobians, wanted, dims, weighting, lower, upper = case
    step = resolved(
        jacobians,
        wanted,
        dims,
        methods.METHOD_CODES[method],
        weighting if weighted else NONE,
        box=(lower, upper),
    )
    increments, nullities = step.increments[1:], step.nullities
    assert np.isfinite(step.step_norm)
    total = increments.sum(axis=0)
    assert np.all(total >= lower - 1e-12) and np.all(total <= upper + 1e-12)
    starts = np.concatenate(([0], np.cumsum(dims)))
    for i in range(len(dims)):
        jacobian = jacobians[starts[i] : starts[i + 1]]
        for j in range(i + 1, len(dims)):
            scale = max(1.0, np.abs(jacobian).max()) * max(1.0, np.abs(increments[j]).max())
            np.testing.assert_allclose(jacobian @ increments[j], 0.0, atol=1e-9 * scale)
    assert np.all(nullities >= 0) and np.all(np.diff(nullities) <= 0)


@settings(max_examples=100, deadline=None)
@given(stacks(), st.sampled_from(methods.METHODS))
def test_infinite_bounds_leave_resolve_unchanged(case, method) -> None:
    jacobians, wanted, dims, *_ = case
    infinite = np.full(jacobians.shape[1], np.inf)
    code = methods.METHOD_CODES[method]
    expected = resolved(jacobians, wanted, dims, code)
    got = resolved(jacobians, wanted, dims, code, box=(-infinite, infinite))
    for field in ("increments", "ranks", "nullities", "stationarity"):
        np.testing.assert_array_equal(getattr(expected, field), getattr(got, field))


def test_a_saturated_joint_is_fixed_at_its_bound_and_the_others_make_up_for_it() -> None:
    """Two joints share a 1-D task: when one saturates, the other does the rest (SNS)."""
    jacobian = np.array([[1.0, 1.0]])
    wanted = np.array([2.0])
    lower, upper = np.array([-0.5, -10.0]), np.array([0.5, 10.0])
    step = resolved(jacobian, wanted, np.array([1]), 0, box=(lower, upper))
    np.testing.assert_allclose(step.increments[1], [0.5, 1.5])
    assert list(step.nullities) == [0]  # the saturated joint is not redundancy


def _assert_levenberg_marquardt(jacobian: np.ndarray, residual: np.ndarray, damping: float, step) -> None:
    """``(J^T J + damping^2 I) step = -J^T r``, to a backward error of a few ulps of the system."""
    normal = jacobian.T @ jacobian + damping**2 * np.eye(jacobian.shape[1])
    gradient = jacobian.T @ residual
    scale = np.linalg.norm(normal) * np.linalg.norm(step) + np.linalg.norm(gradient)
    assert np.linalg.norm(normal @ step + gradient) <= 1e-12 * scale


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 8), st.integers(1, 8), st.floats(1e-3, 10.0))
def test_damped_step_is_levenberg_marquardt_and_saturates_like_sns(seed, m, n, damping) -> None:
    rng = np.random.default_rng(seed)
    jacobian = rng.standard_normal((m, n))
    residual = rng.standard_normal(m)
    infinite = np.full(n, np.inf)
    step = damped.damped_step(jacobian, residual, damping, Box(-infinite, infinite))
    _assert_levenberg_marquardt(jacobian, residual, damping, step)
    lower, upper = -rng.uniform(0.0, 0.3, n), rng.uniform(0.0, 0.3, n)
    step = damped.damped_step(jacobian, residual, damping, Box(lower, upper))
    assert np.all(step >= lower) and np.all(step <= upper)
    # The joints not at a bound solve the damped problem with the others fixed.
    saturated = (step == lower) | (step == upper)
    free = ~saturated
    if free.any():
        shifted = residual + jacobian[:, saturated] @ step[saturated]
        _assert_levenberg_marquardt(jacobian[:, free], shifted, damping, step[free])


def test_damped_step_of_a_task_no_joint_moves_is_zero() -> None:
    step = damped.damped_step(np.zeros((2, 3)), np.ones(2), 0.0, Box(-np.ones(3), np.ones(3)))
    np.testing.assert_array_equal(step, 0.0)


def test_limit_index_and_periodic_joints(panda: redik.Robot, ur5: redik.Robot, kinova: redik.Robot) -> None:
    np.testing.assert_array_equal(panda.limit_index, np.arange(7))
    assert not panda.periodic.any()  # 5.8 rad < 2 pi
    assert ur5.periodic.all()  # +-2 pi
    # kinova: joints 1, 4, 6 are continuous ((cos, sin) pairs, unbounded)
    np.testing.assert_array_equal(kinova.limit_index, [-1, 2, 3, -1, 6, -1])
    assert not kinova.periodic.any()
    q = kinova.random_configuration(0)
    lower, upper = np.full(6, -np.inf), np.full(6, np.inf)
    redik.PositionLimit(kinova).bound(kinova.kinematics(q), lower, upper, np.zeros(6))
    assert np.isinf(lower[[0, 3, 5]]).all() and np.isinf(upper[[0, 3, 5]]).all()
    np.testing.assert_allclose(lower[[1, 2, 4]], kinova.lower[[2, 3, 6]] - q[[2, 3, 6]])
    np.testing.assert_allclose(upper[[1, 2, 4]], kinova.upper[[2, 3, 6]] - q[[2, 3, 6]])


@pytest.mark.parametrize("turns", [-3, -1, 1, 2])
def test_wrap_moves_periodic_joints_by_whole_turns(ur5: redik.Robot, turns: int) -> None:
    q = ur5.random_configuration(turns + 10)
    moved = q + 2.0 * np.pi * turns * np.array([1, 0, 1, 0, 0, 1]) + np.array([0.0, 9.0, 0, 0, 0, 0])
    wrapped = _native.limits.wrap(ur5.native, moved)
    assert np.all(wrapped >= ur5.lower) and np.all(wrapped <= ur5.upper)
    np.testing.assert_allclose(np.cos(wrapped), np.cos(moved), atol=1e-12)
    np.testing.assert_allclose(np.sin(wrapped), np.sin(moved), atol=1e-12)


def test_a_step_lands_within_the_limits_and_clips_only_bounded_coordinates(kinova: redik.Robot) -> None:
    """Integrate a step past joint 2's upper limit: the saturated step stops at it; the continuous joints stay
    on their unit circles."""
    q = kinova.random_configuration(3)
    stack = redik.Stack([redik.PostureTask(kinova, kinova.neutral())], limits=True)
    dq = np.zeros(6)
    dq[1] = kinova.upper[2] - q[2] + 1.0
    landed = stack.integrate(q, dq)
    assert landed[2] == kinova.upper[2]
    assert pin.isNormalized(kinova.model, landed)
    np.testing.assert_array_equal(np.delete(landed, 2), np.delete(pin.integrate(kinova.model, q, dq), 2))


def test_solve_with_limits_keeps_every_iterate_inside(panda: redik.Robot) -> None:
    goal = panda.frame_placement(panda.random_configuration(1), "panda_hand_tcp")
    pose = redik.PoseTask(panda, "panda_hand_tcp", goal)
    q0 = panda.random_configuration(2)
    q0[3] = panda.upper[3] - 1e-4
    free = redik.solve(pose, None, q0, kp=1.0, max_iter=50)
    bounded = redik.solve(pose, None, q0, kp=1.0, max_iter=50, limits=True)
    inside = [(q >= panda.lower).all() and (q <= panda.upper).all() for q in bounded.history.q]
    assert all(inside)
    assert not all((q >= panda.lower).all() and (q <= panda.upper).all() for q in free.history.q)


def test_step_names_the_saturated_joints(panda: redik.Robot) -> None:
    """Only the joint whose speed limit the free step overshoots is fixed at its bound, and marked."""
    goal = panda.frame_placement(panda.random_configuration(1), "panda_hand_tcp")
    pose = redik.PoseTask(panda, "panda_hand_tcp", goal)
    q = panda.random_configuration(2)
    free = redik.step(pose, None, q)
    assert free.saturated.dtype == np.bool_ and free.saturated.shape == (panda.nv,)
    assert not free.saturated.any()
    joint = int(np.argmax(np.abs(free.dq)))
    speeds = np.full(panda.nv, 1e3)
    speeds[joint] = 0.5 * abs(free.dq[joint])
    limited = redik.step(pose, None, q, limits=[redik.VelocityLimit(panda, 1.0, velocity=speeds)])
    expected = np.zeros(panda.nv, dtype=bool)
    expected[joint] = True
    np.testing.assert_array_equal(limited.saturated, expected)
    assert limited.dq[joint] == np.copysign(speeds[joint], free.dq[joint])
    assert f"saturated=[{joint}]" in repr(limited)


@pytest.mark.parametrize("method", methods.METHODS)
def test_every_step_of_a_velocity_limited_solve_keeps_the_speeds_and_the_primary(
    panda: redik.Robot, method: str
) -> None:
    """|dq_i| <= v_i dt at every iterate; where joints saturate, the free ones still meet the primary."""
    dt = 0.01
    limit = redik.VelocityLimit(panda, dt, velocity=1.5)
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.6])
    target = panda.frame_placement(q0, "panda_hand_tcp").translation + np.array([0.2, 0.15, -0.1])
    primary = redik.PositionTask(panda, "panda_hand_tcp", target)
    posture = redik.PostureTask(panda, q0)
    stack = redik.Stack([primary, posture], method=method, kp=0.5, limits=[limit, redik.PositionLimit(panda)])
    q, saturated_steps = q0.copy(), 0
    for _ in range(200):
        step = stack.step(q)
        assert (np.abs(step.dq) <= limit.velocity * dt).all()
        if step.saturated.any() and step.saturated.sum() < panda.nv - primary.dim:
            saturated_steps += 1
            # The primary keeps its priority: what is saturated is made up by the other joints.
            np.testing.assert_allclose(primary.jacobian(q) @ step.dq, -0.5 * primary.residual(q), atol=1e-10)
        q = pin.integrate(panda.model, q, step.dq)
    assert saturated_steps > 0
    result = redik.solve(primary, posture, q0, method=method, kp=0.5, limits=[limit], max_iter=400)
    assert result.converged
    assert (np.abs(np.diff(result.history.q, axis=0)) <= limit.velocity * dt * (1 + 1e-12)).all()
