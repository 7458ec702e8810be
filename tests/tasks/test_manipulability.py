"""ManipulabilityTask: Yoshikawa's manipulability as a criterion to maximise."""

from __future__ import annotations

import numpy as np
import pytest

import redik


def test_manipulability_is_the_product_of_singular_values_and_its_gradient_is_finite_at_a_singularity(
    panda: redik.Robot,
) -> None:
    task = redik.ManipulabilityTask(panda, "panda_hand_tcp")
    q = panda.random_configuration(3)
    jacobian = panda.kinematics(q).jacobian(panda.frame_id("panda_hand_tcp"))
    w = np.sqrt(np.linalg.det(jacobian @ jacobian.T))
    assert task.manipulability(panda.kinematics(q)) == pytest.approx(w, rel=1e-10)
    assert task.residual(q)[0] == pytest.approx(1.0 / (w + 1e-12), rel=1e-10)
    # q = 0 aligns joints 1, 3, 5 and 7 of the Panda: J loses rank, w = 0, s and ds/dq stay finite.
    singular = np.zeros(7)
    assert task.manipulability(panda.kinematics(singular)) < 1e-12
    assert np.all(np.isfinite(task.jacobian(singular)))


def test_the_rows_choose_the_linear_or_angular_manipulability(panda: redik.Robot) -> None:
    q = panda.random_configuration(6)
    jacobian = panda.kinematics(q).jacobian(panda.frame_id("panda_hand_tcp"))
    for rows, block in (("linear", jacobian[:3]), ("angular", jacobian[3:])):
        task = redik.ManipulabilityTask(panda, "panda_hand_tcp", rows=rows)
        w = np.sqrt(np.linalg.det(block @ block.T))
        assert task.manipulability(panda.kinematics(q)) == pytest.approx(w, rel=1e-10)
    with pytest.raises(redik.InvalidInput, match="rows"):
        redik.ManipulabilityTask(panda, "panda_hand_tcp", rows="twist")


def test_one_step_asks_for_a_relative_gain_of_ks(panda: redik.Robot) -> None:
    """ds = -ks s with s = 1/w is, to first order, dw = ks w: a relative gain whatever the units of w."""
    task = redik.ManipulabilityTask(panda, "panda_hand_tcp")
    q = panda.random_configuration(8)
    kinematics = panda.kinematics(q)
    s, jacobian = task.evaluate(kinematics)
    w = task.manipulability(kinematics)
    dq = -0.01 * np.linalg.pinv(jacobian) @ s  # the unconstrained step of ks = 0.01
    moved = task.manipulability(panda.kinematics(q + dq))
    assert (moved - w) / w == pytest.approx(0.01, rel=0.05)
