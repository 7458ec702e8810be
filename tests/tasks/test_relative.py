"""The relative pose task: Pinocchio's log of the relative placement, blind to the floating base."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik

HANDS = ("gripper_left_base_link", "gripper_right_base_link")


def test_residual_is_the_log_of_the_relative_placement(talos: redik.Robot) -> None:
    q = talos.random_configuration(0)
    target = pin.SE3.Random()
    task = redik.RelativePoseTask(talos, *HANDS, target)
    left, right = (talos.frame_placement(q, frame) for frame in HANDS)
    expected = pin.log6(target.actInv(left.actInv(right))).vector
    np.testing.assert_allclose(task.residual(q), expected, atol=1e-10)
    np.testing.assert_allclose(
        task.relative_placement(talos.kinematics(q)).homogeneous,
        (left.inverse() * right).homogeneous,
        atol=1e-12,
    )


def test_moving_the_floating_base_changes_nothing(talos: redik.Robot) -> None:
    """One hand relative to the other does not depend on where the body stands: zero base columns."""
    q = talos.random_configuration(1)
    task = redik.RelativePoseTask(talos, *HANDS, pin.SE3.Random())
    moved = pin.integrate(talos.model, q, np.concatenate([[0.4, -1.0, 0.3, 0.2, 1.1, -0.7], np.zeros(32)]))
    np.testing.assert_allclose(task.residual(moved), task.residual(q), atol=1e-10)
    jacobian = task.jacobian(q)
    assert np.abs(jacobian[:, :6]).max() < 1e-10
    assert np.abs(jacobian[:, 6:]).max() > 0.1


def test_a_relative_target_is_reached(panda: redik.Robot) -> None:
    start, goal = panda.random_configuration(2), panda.random_configuration(3)
    kinematics = panda.kinematics(goal)
    elbow, tip = panda.frame_id("panda_link4"), panda.frame_id("panda_hand_tcp")
    target = kinematics.placement(elbow).actInv(kinematics.placement(tip))
    task = redik.RelativePoseTask(panda, "panda_link4", "panda_hand_tcp", target)
    result = redik.solve(task, None, start, max_iter=300)
    assert result.converged
    assert np.abs(task.residual(result.q)).max() < 1e-9


def test_bad_frames_and_targets(panda: redik.Robot) -> None:
    with pytest.raises(redik.FrameNotFound, match="panda_hand_tcp"):
        redik.RelativePoseTask(panda, "panda_link4", "panda_hand_tc", pin.SE3.Identity())
    with pytest.raises(redik.InvalidInput, match=r"target must be a pinocchio\.SE3"):
        redik.RelativePoseTask(panda, "panda_link4", "panda_hand_tcp", np.eye(4))
    skewed = pin.SE3.Identity()
    skewed.rotation = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(redik.InvalidInput, match="proper rotation"):
        redik.RelativePoseTask(panda, "panda_link4", "panda_hand_tcp", skewed)
