"""Notebook 06's scene (redik.experiments.mujoco_circle) and its view, ``redik view panda --mujoco``.

These need the ``[mujoco]`` extra and are skipped without it, except where
REDIK_REQUIRE_MUJOCO=1 (CI sets it), where they fail.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import redik
from tests.conftest import ROOT, require_mujoco

require_mujoco()

from redik.experiments import mujoco_circle as scene  # noqa: E402  (after the check above)


@pytest.fixture(scope="module")
def robot() -> redik.Robot:
    return scene.load()


def test_the_sphere_stands_beside_the_elbow_s_path_and_clear_of_the_start(robot: redik.Robot) -> None:
    """Without a secondary, the elbow's path (kinematic) enters the sphere by 1 cm; the start is 6 cm off."""
    sphere = scene.sphere()
    watch = redik.Collisions(robot, sphere, allow_start_in_collision=True)
    on_sphere = [i for i, names in enumerate(watch.pairs.names) if names[1] == "sphere"]

    def clearance(q: np.ndarray) -> float:
        return float(watch.pairs.signed_distances(robot.kinematics(q))[on_sphere].min())

    assert clearance(scene.Q0) > 0.06
    path = redik.track(scene.stack(robot, None, None, kp=1.0), scene.circle(robot, 2.0), scene.Q0, scene.DT)
    deepest = min(clearance(q) for q in path.q[::20])
    assert -0.012 < deepest < -0.008


def test_the_view_replays_what_mujoco_measured(robot: redik.Robot) -> None:
    record = scene.closed_loop(robot, "best", 1.0, scene.sphere())
    with redik.Viewer(robot) as viewer:
        view = scene.mujoco_view(viewer, record=record)
        page = viewer.static_html()
    closest = int(np.argmin(record.clearance))
    assert [shown.label for shown in view.shown] == ["start", "closest", "end"]
    np.testing.assert_array_equal(view.shown[1].q, record.q[closest])
    every = round(1.0 / (scene.FPS * scene.DT))  # updates per frame of the animation
    assert view.still == pytest.approx((closest // every) / scene.FPS)
    assert f"{1000 * record.clearance[closest]:.1f} mm" in view.caption
    assert f"{record.rms_error():.1e}" in view.caption
    assert len(page) > 1_000_000
    with (
        redik.Viewer(redik.load("planar_4r")) as viewer,
        pytest.raises(redik.InvalidInput, match="needs the Panda"),
    ):
        scene.mujoco_view(viewer, record=record)


@pytest.mark.slow
def test_redik_view_mujoco_writes_the_page(tmp_path: Path) -> None:
    page = tmp_path / "mujoco.html"
    finished = subprocess.run(
        [sys.executable, "-m", "redik", "view", "panda", "--tip", "panda_hand_tcp", "--mujoco",
         "--html", str(page)],
        capture_output=True, text=True, timeout=1800, cwd=ROOT,
    )  # fmt: skip
    assert finished.returncode == 0, finished.stderr
    assert "redik: the Panda in MuJoCo" in finished.stdout and "0 contacts" in finished.stdout
    assert page.stat().st_size > 1_000_000
