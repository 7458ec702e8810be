"""The tracking figure: one line per run on each of its three panels."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import redik
from redik.trajectory import Linear


@pytest.fixture(scope="module")
def runs(panda: redik.Robot) -> dict[str, redik.TrackResult]:
    q0 = np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8])
    start = panda.frame_placement(q0, "panda_hand_tcp").translation
    hand = redik.PositionTask(panda, "panda_hand_tcp", start)
    torque = redik.StaticTorqueTask(panda, "panda_hand_tcp", [0.0, 0.0, -20.0])
    line = Linear(start, start + np.array([0.0, 0.1, 0.0]), 0.05)
    return {
        method: redik.track(redik.Stack([hand, torque], method=method, ks=0.01, limits=True), line, q0, 1e-3)
        for method in ("best", "gradient")
    }


def test_each_panel_has_a_line_per_run(runs, tmp_path) -> None:
    figure = redik.plot_tracking(runs, title="two methods")
    axes = figure.axes
    assert len(axes) == 3
    for panel in axes:
        assert len(panel.get_lines()) == 2
    torque = axes[1].get_lines()[0].get_ydata()
    np.testing.assert_allclose(torque, runs["best"].errors[:, 1])
    figure.savefig(tmp_path / "tracking.png")
    assert (tmp_path / "tracking.png").stat().st_size > 10_000
    assert len(redik.plot_tracking(runs["best"]).axes[0].get_lines()) == 1


def test_bad_arguments(runs) -> None:
    with pytest.raises(redik.InvalidInput, match="secondary must be a lower level, 1 to 1"):
        redik.plot_tracking(runs, secondary=2)
    with pytest.raises(redik.InvalidInput, match="mapping of labels to TrackResults"):
        redik.plot_tracking({"a": 1.0})  # type: ignore[dict-item]
