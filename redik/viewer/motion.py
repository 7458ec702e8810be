"""Sequences of configurations, and their replay as a meshcat animation."""

from __future__ import annotations

import numpy as np
from meshcat.animation import Animation
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.robot import Robot
from ..solvers.solve import History, Result
from .canvas import Canvas

Motion = Result | History | ArrayLike
"""A sequence of configurations: a [`Result`][redik.Result], its [`History`][redik.History], or (T, nq)."""


def configurations(robot: Robot, motion: Motion, name: str) -> np.ndarray:
    """The configurations (T, nq) of a motion, each checked; T >= 1."""
    if isinstance(motion, Result):
        motion = motion.history
    if isinstance(motion, History):
        motion = motion.q
    if isinstance(motion, np.ndarray) and motion.ndim == 1:
        raise InvalidInput(f"{name} must be a sequence of configurations (T, {robot.nq}), got one")
    try:
        rows = list(motion)  # type: ignore[arg-type]
    except TypeError as exc:
        raise InvalidInput(
            f"{name} must be a redik Result, History or a sequence of configurations, "
            f"got {type(motion).__name__}"
        ) from exc
    if not rows:
        raise InvalidInput(f"{name} holds no configuration")
    return np.array([robot.configuration(q, f"{name}[{i}]") for i, q in enumerate(rows)])


def animation(canvas: Canvas, configurations: np.ndarray, fps: float) -> Animation:
    """One keyframe per configuration (T, nq) for the robot and every marker that follows it.

    Trackers' nodes get their pose, scale and visibility at every keyframe.
    The canvas is left placed at the last configuration.
    """
    clip = Animation(default_framerate=fps)
    tracked = canvas.states(configurations)
    for frame, (q, states) in enumerate(zip(configurations, tracked, strict=True)):
        with clip.at_frame(canvas.meshcat, frame) as keyframe:
            for path, pose in canvas.poses(q).items():
                keyframe[path].set_transform(pose)
            for path, state in states.items():
                node = keyframe[path]
                if state.pose is not None:
                    node.set_transform(state.pose)
                if state.scale is not None:
                    node.set_property("scale", "vector3", [float(v) for v in state.scale])
                if state.visible is not None:
                    node.set_property("visible", "boolean", bool(state.visible))
    canvas.place(configurations[-1])
    return clip
