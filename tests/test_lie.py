"""The compiled SE(3) logarithm and its Jacobian against Pinocchio and finite differences."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redik import lie

# Rotation angles where the formulas switch branch, and the ends of [0, pi].
ANGLES = [0.0, 1e-9, 1e-5, 0.0999, 0.1, 0.1001, 0.4999, 0.5, 0.5001, 1.0, 2.5, np.pi - 1.001e-3,
          np.pi - 0.999e-3, np.pi - 1e-7]  # fmt: skip


def _placement(angle: float, rng: np.random.Generator) -> pin.SE3:
    axis = rng.standard_normal(3)
    return pin.SE3(pin.exp3(angle * axis / np.linalg.norm(axis)), 2.0 * rng.standard_normal(3))


@pytest.mark.parametrize("angle", ANGLES)
def test_log6_matches_pinocchio(angle: float) -> None:
    rng = np.random.default_rng(int(angle * 1e6))
    for _ in range(20):
        placement = _placement(angle, rng)
        twist, _ = lie.log6_and_jacobian(placement.homogeneous)
        np.testing.assert_allclose(twist, pin.log6(placement).vector, atol=1e-11)
        np.testing.assert_allclose(pin.exp6(pin.Motion(twist)).homogeneous, placement.homogeneous, atol=1e-12)


@pytest.mark.parametrize("angle", [a for a in ANGLES if not 1e-4 < a < 1e-2])
def test_jlog6_matches_pinocchio(angle: float) -> None:
    """Away from Pinocchio's own small-angle switch (near 1e-3), where it is the less exact one."""
    rng = np.random.default_rng(int(angle * 1e6) + 1)
    for _ in range(20):
        placement = _placement(angle, rng)
        _, jacobian = lie.log6_and_jacobian(placement.homogeneous)
        expected = pin.Jlog6(placement)
        np.testing.assert_allclose(jacobian, expected, atol=1e-10 * max(1.0, np.abs(expected).max()))


# Between these angles (rad) Pinocchio's log6 and Jlog6 take their small-angle series, which match each
# other's central differences only to about 4e-5 (relative, measured over 1200 placements); Pinocchio's
# Python pair does the same. redik's pair there is Pinocchio's, to the bit (below).
_SERIES_BAND = (1e-4, 1e-2)


@settings(max_examples=100, deadline=None)
@given(
    st.floats(0.0, 3.1).filter(lambda angle: not _SERIES_BAND[0] < angle < _SERIES_BAND[1]),
    st.integers(0, 2**32 - 1),
)
def test_jlog6_is_the_derivative_of_log6_under_local_perturbation(angle: float, seed: int) -> None:
    placement = _placement(angle, np.random.default_rng(seed))
    _, jacobian = lie.log6_and_jacobian(placement.homogeneous)
    step = 1e-6
    numeric = np.empty((6, 6))
    for k, direction in enumerate(np.eye(6)):
        forward = placement * pin.exp6(pin.Motion(step * direction))
        backward = placement * pin.exp6(pin.Motion(-step * direction))
        numeric[:, k] = (
            lie.log6_and_jacobian(forward.homogeneous)[0] - lie.log6_and_jacobian(backward.homogeneous)[0]
        ) / (2 * step)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-7 * max(1.0, np.abs(numeric).max()))


@pytest.mark.parametrize("angle", [1.5e-4, 1e-3, 7e-3])
def test_near_the_small_angle_switch_the_pair_is_pinocchios_to_the_bit(angle: float) -> None:
    rng = np.random.default_rng(int(angle * 1e6))
    for _ in range(20):
        placement = _placement(angle, rng)
        twist, jacobian = lie.log6_and_jacobian(placement.homogeneous)
        np.testing.assert_array_equal(twist, pin.log6(placement).vector)
        np.testing.assert_array_equal(jacobian, pin.Jlog6(placement))
