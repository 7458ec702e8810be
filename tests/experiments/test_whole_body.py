"""Whole-body stacks on Talos: contacts, centre of mass, a hand, gravity torques, in that priority."""

from __future__ import annotations

import numpy as np
import pytest

import redik
from redik.experiments.whole_body import standing_reach, whole_body_view

# What each level must hold to, in m: the feet and the centre of mass to 1 mm, the hand to 5 mm.
TOLERANCES = (1e-3, 1e-3, 5e-3)
ONE_REACH = [(0.25, -0.1, 0.1)]


@pytest.fixture(scope="module")
def runs(talos: redik.Robot, half_sitting: np.ndarray) -> dict[tuple[str, bool], redik.TrackResult]:
    """One reach out and back in 2 s at 200 Hz, by each method, with and without the gravity torques."""
    return {
        (method, effort): standing_reach(
            talos, half_sitting, reaches=ONE_REACH, method=method, effort=effort, segment=1.0
        ).result
        for method in redik.METHODS
        for effort in (False, True)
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


def test_the_view_replays_a_run_with_its_waypoints_and_ghosts(
    talos: redik.Robot, half_sitting: np.ndarray
) -> None:
    reach = standing_reach(talos, half_sitting, reaches=ONE_REACH, segment=0.5)
    with redik.Viewer(talos) as viewer:
        scene = whole_body_view(viewer, reach)
        page = viewer.static_html()
    assert [shown.label for shown in scene.shown] == ["start", "lean", "end"]
    np.testing.assert_array_equal(scene.shown[0].q, half_sitting)
    np.testing.assert_array_equal(scene.shown[2].q, reach.result.q[-1])
    assert "feet" in scene.caption and len(page) > 1_000_000  # the meshes, inlined
    with redik.Viewer(redik.load("panda")) as viewer, pytest.raises(redik.InvalidInput, match="needs Talos"):
        whole_body_view(viewer, reach)
