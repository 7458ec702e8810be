"""Whole-body stacks on Talos: contacts, centre of mass, a hand, gravity torques, in that priority."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import WHOLE_BODY_FRAMES

import redik
from redik.trajectory import Waypoints

DT = 0.005
# What each level must hold to, in m: the feet and the centre of mass to 1 mm, the hand to 5 mm.
TOLERANCES = (1e-3, 1e-3, 5e-3)


def _run(talos: redik.Robot, q0: np.ndarray, method: str, gravity: bool) -> redik.TrackResult:
    foot, other_foot, hand_frame, _ = WHOLE_BODY_FRAMES["talos"]
    contacts = redik.ContactTask(talos, [foot, other_foot], q0)
    com = redik.ComTask(talos, talos.kinematics(q0).com()[:2], axes="xy")
    start = talos.frame_placement(q0, hand_frame).translation
    hand = redik.PositionTask(talos, hand_frame, start)
    reach = Waypoints([start, start + np.array([0.25, -0.1, 0.1]), start], [0.0, 1.0, 2.0])
    levels = [contacts, com, hand, *([redik.GravityTorqueTask(talos)] if gravity else [])]
    limits = [redik.PositionLimit(talos), redik.VelocityLimit(talos, DT)]
    stack = redik.Stack(levels, method=method, ks=[1.0, 1.0, 0.01][: len(levels) - 1], limits=limits)
    return redik.track(stack, {hand: reach}, q0, DT)


@pytest.fixture(scope="module")
def runs(talos: redik.Robot, half_sitting: np.ndarray) -> dict[tuple[str, bool], redik.TrackResult]:
    return {
        (method, gravity): _run(talos, half_sitting, method, gravity)
        for method in redik.METHODS
        for gravity in (False, True)
    }


def _mean_torque(talos: redik.Robot, result: redik.TrackResult) -> float:
    """The mean norm of the gravity torques of the actuated joints over a run, in N m."""
    gravity = redik.GravityTorqueTask(talos)
    return float(np.mean([np.linalg.norm(gravity.residual(q)) for q in result.q[:-1]]))


@pytest.mark.parametrize("method", ["best", "priority"])
def test_four_levels_keep_each_higher_level_at_its_tolerance(talos: redik.Robot, runs, method: str) -> None:
    result = runs[method, True]
    worst = result.errors[:, :3].max(axis=0)
    served, unserved = _mean_torque(talos, result), _mean_torque(talos, runs[method, False])
    print(
        f"{method}: worst errors {worst} m, mean torque {served:.2f} N m ({unserved:.2f} without the level)"
    )
    assert np.all(worst < TOLERANCES), worst
    # The gravity level is served: the torques fall below those of the same motion without it.
    assert served < 0.9 * unserved
    np.testing.assert_allclose(
        result.costs[:, 3], [redik.GravityTorqueTask(talos).cost(q) for q in result.q[:-1]]
    )


def test_the_primary_holds_whatever_the_method(runs) -> None:
    """Gradient projection distorts every lower level (the centre of mass, the hand); never the contacts."""
    for method in redik.METHODS:
        assert runs[method, True].errors[:, 0].max() < TOLERANCES[0], method
    assert runs["gradient", True].errors[:, 1:3].max() > runs["best", True].errors[:, 1:3].max()
