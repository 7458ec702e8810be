"""PostureTask: the tangent vector from a reference configuration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import redik


def test_the_residual_is_the_difference_on_the_manifold(kinova: redik.Robot) -> None:
    """Continuous joints (cos, sin) are differenced on their circle, not coordinate by coordinate."""
    reference = kinova.random_configuration(1)
    q = kinova.random_configuration(2)
    task = redik.PostureTask(kinova, reference)
    np.testing.assert_allclose(task.residual(q), pin.difference(kinova.model, reference, q), atol=1e-14)
    assert task.dim == kinova.nv == 6 and kinova.nq == 9
    np.testing.assert_allclose(task.residual(reference), 0.0, atol=1e-14)


def test_on_revolute_joints_the_jacobian_is_the_identity(panda: redik.Robot) -> None:
    task = redik.PostureTask(panda, panda.neutral())
    np.testing.assert_allclose(task.jacobian(panda.random_configuration(3)), np.eye(panda.nv), atol=1e-14)


def test_a_reference_is_a_valid_configuration(kinova: redik.Robot) -> None:
    bad = kinova.neutral()
    bad[0] = 2.0  # breaks a (cos, sin) pair
    try:
        redik.PostureTask(kinova, bad)
    except redik.InvalidInput as error:
        assert "q_ref" in str(error)
    else:
        raise AssertionError("an off-manifold reference was accepted")
