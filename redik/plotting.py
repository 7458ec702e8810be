"""Figures of tracking runs, with matplotlib (imported on first use: the core never needs it)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .errors import InvalidInput
from .solvers.track import TrackResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_tracking(
    results: TrackResult | Mapping[str, TrackResult],
    *,
    secondary: int = 1,
    secondary_label: str = "secondary residual norm",
    title: str | None = None,
) -> Figure:
    """Three panels over time: the primary's tracking error, a lower level, the saturated joints.

    Args:
        results: one [`TrackResult`][redik.TrackResult], or several by label (one per
            method, say), drawn on the same axes.
        secondary: the level whose residual norm ``|s|`` the middle panel shows
            (1, the secondary, by default): for a torque task, the norm of the
            joint torques.
        secondary_label: the middle panel's axis label.
        title: the figure's title.

    Returns:
        The matplotlib figure; ``figure.savefig(path)`` writes it.
    """
    import matplotlib.pyplot as plt

    runs = {"": results} if isinstance(results, TrackResult) else dict(results)
    if not runs or not all(isinstance(run, TrackResult) for run in runs.values()):
        raise InvalidInput("results must be a TrackResult or a mapping of labels to TrackResults")
    for label, run in runs.items():
        if not 0 < secondary < run.errors.shape[1]:
            raise InvalidInput(
                f"secondary must be a lower level, 1 to {run.errors.shape[1] - 1}; "
                f"run {label!r} has {run.errors.shape[1]} levels"
            )
    figure, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for label, run in runs.items():
        axes[0].semilogy(run.time, np.maximum(run.errors[:, 0], 1e-16), label=label or None)
        axes[1].plot(run.time, run.errors[:, secondary], label=label or None)
        axes[2].plot(run.time, run.saturated.sum(axis=1), label=label or None, drawstyle="steps-post")
    axes[0].set_ylabel("primary error |r_P|")
    axes[1].set_ylabel(secondary_label)
    axes[2].set_ylabel("saturated joints")
    axes[2].set_xlabel("time (s)")
    for panel in axes:
        panel.grid(True, alpha=0.3)
    if any(runs):
        axes[0].legend(loc="best")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    return figure
