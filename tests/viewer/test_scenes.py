"""The views of ``redik view``: what they compute, what they claim, and the command line."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import redik
from redik import cli
from redik.experiments.paper import torque_maximum
from redik.experiments.view import paper_view
from redik.viewer import scenes
from tests.conftest import PAPER_FORCE, PAPER_TARGET, PLANAR_4R

PRINTED_Q_MIN = np.array([0.08, 1.142, 0.24, -3.15])
PRINTED_Q_PRIME = np.array([1.61, -2.06, 1.22, -3.84])


@pytest.fixture
def planar_view(planar: redik.Robot) -> Iterator[redik.Viewer]:
    with redik.Viewer(planar) as view:
        yield view


def distance_to_target(robot: redik.Robot, q: np.ndarray) -> float:
    return float(np.linalg.norm(robot.frame_placement(q, "ee").translation[:2] - PAPER_TARGET))


def test_paper_view_draws_configurations_on_the_target(
    planar_view: redik.Viewer, planar: redik.Robot
) -> None:
    scene = paper_view(planar_view)
    shown = {s.label: s for s in scene.shown}
    assert list(shown) == ["q_M", "q_m", "q′", "q″", "(b) kp=0.05"]
    for label in ("q_M", "q″"):  # printed to two decimals
        assert distance_to_target(planar, shown[label].q) < 1e-2, label
    for label in ("q_m", "q′", "(b) kp=0.05"):  # where redik's runs converged
        assert distance_to_target(planar, shown[label].q) < 1e-8, label
        assert "converged" in shown[label].source
    # The printed q_m and q' are not on p0: that is why the view shows the runs' ends instead.
    assert distance_to_target(planar, PRINTED_Q_MIN) > 0.1
    assert distance_to_target(planar, PRINTED_Q_PRIME) > 0.1
    # The slow run of approach (b) ends at the printed q' but for q3.
    reached = shown["q′"].q
    np.testing.assert_allclose(reached[[0, 1, 3]], PRINTED_Q_PRIME[[0, 1, 3]], atol=1e-2)
    assert abs(reached[2] - PRINTED_Q_PRIME[2]) > 1.0
    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    for entry in scene.shown:
        assert entry.torque == pytest.approx(np.linalg.norm(torque.residual(entry.q)))
    assert min(scene.shown, key=lambda s: s.torque).label == "q_m"
    assert max(scene.shown, key=lambda s: s.torque).label == "q_M"
    # The paper calls q_M the absolute maximum; the view says what the ground truth finds.
    maximum = torque_maximum()
    assert maximum.torque_norm > shown["q_M"].torque + 0.4
    assert "maximum" in shown["q_M"].source and f"{maximum.torque_norm:.3f}" in shown["q_M"].source
    assert scene.motion is not None and scene.motion.converged and scene.motion.method == "best"
    assert "q_m" in scene.table() and "not on p0" in scene.caption


def test_paper_view_needs_the_planar_arm(panda: redik.Robot) -> None:
    with redik.Viewer(panda) as view, pytest.raises(redik.InvalidInput, match="planar 4R"):
        paper_view(view)


def test_self_motion_holds_the_hand_lowers_the_torque_and_explains_its_ellipsoid(panda: redik.Robot) -> None:
    with redik.Viewer(panda) as view:
        scene = scenes.self_motion_view(view, "panda_hand_tcp")
    assert scene.motion is not None and scene.motion.converged
    history = scene.motion.history
    assert history.primary.max() < 2e-3  # the hand's pose error, all along the motion
    assert history.cost[-1] < 0.95 * history.cost[0]
    assert all(panda.within_limits(q) for q in history.q)
    # The elbow stays on a sphere about the shoulder: J_S has rank 2, both ellipsoids are flat and
    # tangent to that sphere, as the help text says.
    final = scene.motion.q
    ellipsoid = scenes.elbow_ellipsoid(panda, "panda_hand_tcp", "panda_link4", final)
    assert ellipsoid.full_lengths.size == 2 and ellipsoid.lengths.size == 2
    radial = (
        panda.frame_placement(final, "panda_link4").translation
        - panda.frame_placement(final, "panda_link2").translation
    )
    np.testing.assert_allclose(ellipsoid.full_axes.T @ radial, 0.0, atol=1e-9)
    np.testing.assert_allclose(ellipsoid.axes.T @ radial, 0.0, atol=1e-9)


def test_redik_view_writes_the_paper_page(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    page = tmp_path / "paper.html"
    assert cli.main(["view", str(PLANAR_4R), "--paper", "--html", str(page)]) == 0
    out = capsys.readouterr().out
    assert "q_m" in out and "q″" in out and f"wrote {page}" in out
    text = page.read_text(encoding="utf-8")
    assert "<title>redik: the paper&#x27;s planar 4R</title>" in text and "redik-caption" in text


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["view", "panda"], "needs --tip"),
        (["view", "panda", "--tip", "panda_hand_tcp", "--paper"], "planar 4R"),
        (["view", str(PLANAR_4R), "--paper", "--size", "big"], "--size"),
        (["view", "panda", "--tip", "panda_hand_tcp", "--start", "0.1", "0.2"], "start"),
        (["view", "panda", "--tip", "panda_hand_tcp", "--elbow", "knee", "--html", "x.html"], "knee"),
    ],
)
def test_redik_view_reports_bad_arguments(
    arguments: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        cli.main(arguments)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.html").exists()
