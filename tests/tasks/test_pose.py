"""PoseTask: the full placement of a frame, its residual the log of the error."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik


def test_the_residual_is_log6_of_the_error_and_vanishes_at_the_target(panda: redik.Robot) -> None:
    q = panda.random_configuration(2)
    target = panda.frame_placement(panda.random_configuration(3), "panda_hand_tcp")
    task = redik.PoseTask(panda, "panda_hand_tcp", target)
    error = target.inverse() * panda.frame_placement(q, "panda_hand_tcp")
    np.testing.assert_allclose(task.residual(q), pin.log6(error).vector, atol=1e-12)
    at_target = redik.PoseTask(panda, "panda_hand_tcp", panda.frame_placement(q, "panda_hand_tcp"))
    np.testing.assert_allclose(at_target.residual(q), 0.0, atol=1e-12)


def test_the_errors_are_the_distance_and_the_rotation_angle(panda: redik.Robot) -> None:
    q = panda.random_configuration(4)
    here = panda.frame_placement(q, "panda_hand_tcp")
    target = here * pin.SE3(pin.exp3(np.array([0.0, 0.0, 0.3])), np.array([0.1, 0.0, 0.0]))
    task = redik.PoseTask(panda, "panda_hand_tcp", target)
    position, rotation = task.errors(panda.kinematics(q))
    assert position == pytest.approx(0.1, abs=1e-12) and rotation == pytest.approx(0.3, abs=1e-12)


def test_a_target_must_be_a_rigid_transform(panda: redik.Robot) -> None:
    sheared = pin.SE3(np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))
    mirrored = pin.SE3(np.diag([1.0, 1.0, -1.0]), np.zeros(3))
    for bad in (sheared, mirrored, np.eye(4)):
        with pytest.raises(redik.InvalidInput, match="target"):
            redik.PoseTask(panda, "panda_hand_tcp", bad)  # type: ignore[arg-type]
