"""Contacts: frames held where they are, one level of six rows per frame."""

from __future__ import annotations

import numpy as np
import pytest

import redik
from tests.conftest import WHOLE_BODY_FRAMES

FEET = list(WHOLE_BODY_FRAMES["talos"][:2])


def test_contacts_hold_the_frames_where_they_are(talos: redik.Robot) -> None:
    q = talos.random_configuration(0)
    contact = redik.ContactTask(talos, FEET, q)
    assert contact.dim == 12 and contact.frames == FEET
    assert np.abs(contact.residual(q)).max() < 1e-12
    for placement, foot in zip(contact.placements, FEET, strict=True):
        assert placement.isApprox(talos.frame_placement(q, foot), 1e-12)
    moved = talos.random_configuration(1)
    for index, pose in enumerate(contact.poses):
        np.testing.assert_allclose(contact.residual(moved)[6 * index : 6 * index + 6], pose.residual(moved))


def test_a_step_under_contacts_moves_no_foot(talos: redik.Robot) -> None:
    """The hand pulls the body along; the feet stay put to the first order, and to rounding once solved."""
    q = talos.random_configuration(2)
    contact = redik.ContactTask(talos, FEET, q)
    hand = "gripper_right_base_link"
    reach = redik.PositionTask(
        talos, hand, talos.frame_placement(q, hand).translation + np.array([0.1, -0.1, 0.05])
    )
    dq = redik.step([contact, reach], q).dq
    assert np.abs(contact.jacobian(q) @ dq).max() < 1e-10
    assert np.abs(reach.jacobian(q) @ dq).max() > 0.01
    result = redik.solve([contact, reach], q, max_iter=100)
    assert np.abs(contact.residual(result.q)).max() < 1e-9


@pytest.mark.parametrize(
    ("frames", "match"),
    [
        ("left_sole_link", "non-empty list of frame names"),
        ([], "non-empty list of frame names"),
        (["left_sole_link", "left_sole_link"], "frames must be distinct"),
    ],
)
def test_bad_frames(talos: redik.Robot, frames: object, match: str) -> None:
    with pytest.raises(redik.InvalidInput, match=match):
        redik.ContactTask(talos, frames, talos.neutral())  # type: ignore[arg-type]


def test_an_unknown_frame_names_the_closest(talos: redik.Robot) -> None:
    with pytest.raises(redik.FrameNotFound, match="left_sole_link"):
        redik.ContactTask(talos, ["left_sole_lnk"], talos.neutral())
