"""PositionTask: the world position of a frame's origin along chosen axes."""

from __future__ import annotations

import numpy as np
import pytest

import redik


def test_the_residual_is_the_frame_position_minus_the_target(panda: redik.Robot) -> None:
    q = panda.random_configuration(1)
    position = panda.frame_placement(q, "panda_link4").translation
    task = redik.PositionTask(panda, "panda_link4", [0.1, 0.2], axes="zx")
    np.testing.assert_allclose(task.residual(q), position[[2, 0]] - [0.1, 0.2], atol=1e-15)
    assert task.dim == 2


@pytest.mark.parametrize("axes", ["", "xx", "w", "xyzx", 3])
def test_axes_are_distinct_letters_of_xyz(panda: redik.Robot, axes: object) -> None:
    with pytest.raises(redik.InvalidInput, match="axes"):
        redik.PositionTask(panda, "panda_hand_tcp", [0.0], axes=axes)  # type: ignore[arg-type]


def test_the_target_has_one_coordinate_per_axis_and_is_finite(panda: redik.Robot) -> None:
    task = redik.PositionTask(panda, "panda_hand_tcp", [0.3, 0.0, 0.5])
    for bad in ([0.3, 0.0], [0.3, np.nan, 0.5], [0.3, 0.0, 1j]):
        with pytest.raises(redik.InvalidInput, match="target"):
            task.target = bad
    np.testing.assert_array_equal(task.target, [0.3, 0.0, 0.5])
