"""Notebook 03's scene (redik.experiments.obstacles): the Panda's hand on a line past a sphere."""

from __future__ import annotations

import numpy as np
import pytest

import redik
from redik.experiments.obstacles import (
    ELBOW,
    FPS,
    INFLUENCE,
    MARGIN,
    Passing,
    obstacles_view,
    passing_runs,
    targets,
)

STEPS = 60


@pytest.fixture(scope="module")
def best(panda_capsules: redik.Robot) -> Passing:
    return passing_runs(panda_capsules, "best", STEPS)


def test_without_avoidance_the_arm_enters_the_sphere_and_with_it_keeps_the_margin(
    panda_capsules: redik.Robot, best: Passing
) -> None:
    """The sphere is on the unobstructed elbow's path; every run is measured by coal after every step."""
    assert best.entered.elbow.min() < -0.05
    assert best.avoided.distance.min() >= MARGIN
    assert (best.avoided.active > 0).any()
    # The hand still reaches the end of its line.
    end = panda_capsules.frame_placement(best.avoided.q[-1], "panda_hand_tcp").translation
    np.testing.assert_allclose(end, targets(panda_capsules, STEPS)[-1], atol=1e-3)
    assert (
        np.linalg.norm(
            panda_capsules.frame_placement(best.entered.q[STEPS // 2], ELBOW).translation
            - best.sphere.pose.translation
        )
        < 0.15
    )


def test_the_view_replays_the_run_with_the_sphere_and_its_segments(
    panda_capsules: redik.Robot, best: Passing
) -> None:
    with redik.Viewer(panda_capsules) as viewer:
        scene = obstacles_view(viewer, best)
        page = viewer.static_html()
        closest = int(np.argmin(best.avoided.elbow))
        assert scene.still == pytest.approx(closest / FPS)
        assert [shown.label for shown in scene.shown] == ["start", "closest", "ghost"]
        np.testing.assert_array_equal(scene.shown[2].q, best.entered.q[closest])
        assert f"{1000 * best.avoided.elbow[closest]:.1f} mm apart" in scene.caption
        # The segments at the still are those of the pairs within the influence distance there.
        limit = redik.Collisions(
            panda_capsules, best.sphere, MARGIN, INFLUENCE, allow_start_in_collision=True
        )
        still = best.avoided.q[closest]
        near = limit.pairs.distances(panda_capsules.kinematics(still), INFLUENCE)
        states = viewer._canvas.states(still[None])[0]
        shown = {path for path, state in states.items() if path.count("/") == 1 and state.visible}
        assert shown == {f"clearance/{index}" for index in near.pair} and near.pair.size > 0
    assert len(page) > 1_000_000  # the Panda's meshes and the sphere, inlined
    with (
        redik.Viewer(redik.load("panda")) as viewer,
        pytest.raises(redik.InvalidInput, match="capsule Panda"),
    ):
        obstacles_view(viewer, best)
