"""StaticTorqueTask and GravityTorqueTask: joint torques as task coordinates."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE


def test_static_torque_jacobian_is_eq_32_on_the_paper_arm(planar: redik.Robot) -> None:
    """Eq. (31)-(32) written out for the 4R: J_S = [dJ_P^T/dq_k f].

    Every dJ_P/dq_k carries a minus sign; eq. (31) prints the one of dJ_P/dq_2
    without it, a typo that this derivation (and finite differences) settle.
    """
    lengths = np.array([1.0, 0.9, 0.8, 0.7])
    force = PAPER_FORCE[:2]
    q = np.array([0.3, -0.8, 1.1, 0.4])
    theta = np.cumsum(q)
    # x_i, y_i: sums from link i to the tip, eq. (30).
    x = np.cumsum((lengths * np.cos(theta))[::-1])[::-1]
    y = np.cumsum((lengths * np.sin(theta))[::-1])[::-1]
    jacobian_p = np.vstack([-y, x])
    derivatives = []
    for k in range(4):
        # d x_i / d q_k = -y_max(i,k), d y_i / d q_k = x_max(i,k)
        index = np.maximum(np.arange(4), k)
        derivatives.append(np.vstack([-x[index], -y[index]]))
    expected = np.stack([d.T @ force for d in derivatives], axis=1)
    task = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    np.testing.assert_allclose(task.residual(q), jacobian_p.T @ force, atol=1e-12)
    np.testing.assert_allclose(task.jacobian(q), expected, atol=1e-12)


def test_the_paper_arm_torque_jacobian_is_singular_wherever_a_link_is_horizontal(planar: redik.Robot) -> None:
    """det J_S = prod_k d_k sin(theta_k), theta_k the absolute link angles (f = (0, 1))."""
    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    lengths = np.array([1.0, 0.9, 0.8, 0.7])
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 4)
        expected = np.prod(lengths * np.sin(np.cumsum(q)))
        assert np.linalg.det(torque.jacobian(q)) == pytest.approx(expected, rel=1e-10, abs=1e-14)
    # Link 2 horizontal, the last link not: singular all the same.
    q = np.array([0.3, -0.3, 0.8, 0.5])
    assert abs(np.linalg.det(torque.jacobian(q))) < 1e-14


def test_gravity_torques_are_the_inverse_dynamics_at_rest(panda: redik.Robot) -> None:
    """g(q) is what the joints must give to hold still: rnea with zero velocity and acceleration."""
    task = redik.GravityTorqueTask(panda)
    q = panda.random_configuration(4)
    zero = np.zeros(panda.nv)
    expected = pin.rnea(panda.model, panda.model.createData(), q, zero, zero)
    np.testing.assert_allclose(task.residual(q), expected, rtol=1e-12, atol=1e-12)


def test_a_static_load_at_a_frame_is_its_jacobian_transpose_times_the_wrench(panda: redik.Robot) -> None:
    wrench = np.array([1.0, -2.0, 0.5, 0.3, 0.0, -0.1])
    task = redik.StaticTorqueTask(panda, "panda_link5", wrench)
    q = panda.random_configuration(5)
    data = panda.model.createData()
    pin.computeJointJacobians(panda.model, data, q)
    pin.updateFramePlacements(panda.model, data)
    frame = panda.frame_id("panda_link5")
    jacobian = pin.getFrameJacobian(panda.model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(task.residual(q), jacobian.T @ wrench, atol=1e-12)


@pytest.mark.parametrize("force", [[1.0, 2.0], [0.0] * 4, [[0.0, 1.0, 0.0]], "up"])
def test_a_force_is_three_or_six_numbers(panda: redik.Robot, force: object) -> None:
    with pytest.raises(redik.InvalidInput, match="force"):
        redik.StaticTorqueTask(panda, "panda_hand_tcp", force)  # type: ignore[arg-type]
