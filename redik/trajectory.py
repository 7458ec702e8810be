r"""Trajectories: a target and its velocity at each time, for [`Controller`][redik.Controller] to track.

A trajectory is called with a time t and returns a [`Sample`][redik.trajectory.Sample], the
target at t and its velocity. A point target is a vector (d,) with its
velocity (d,); a placement target is a ``pinocchio.SE3`` with the velocity
``(dp/dt, w)`` (6,): the velocity of its origin and its angular velocity,
both in world axes (in frame a's axes for a [`RelativePoseTask`][redik.RelativePoseTask]).
Any callable ``t -> (target, velocity)`` does as well as these classes;
these also know the span of times they cover and refuse a time outside it.

Placements are interpolated on SE(3): from A to B along
``A exp6(s log6(A^{-1} B))``, the constant-twist screw motion, with ``s(t)``
the time scaling.
"""

from __future__ import annotations

import math
from abc import ABC
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple, TypeAlias

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from . import _checks, _native
from .errors import InvalidInput
from .lie import checked_placement

Target: TypeAlias = "np.ndarray | pin.SE3"
"""A point (d,) or a placement."""


class Sample(NamedTuple):
    """A trajectory at one time."""

    target: Target
    """The point (d,) or placement to be at."""
    velocity: np.ndarray
    """(d,) for a point; (6,) ``(dp/dt, w)`` in world axes for a placement."""


class Trajectory(ABC):
    """A target moving in time over the span ``[start, end]`` of [`span`][redik.trajectory.Trajectory.span].

    The trajectories of this module are compiled (``native/solvers/trajectory.cpp``):
    a [`Controller`][redik.Controller] samples them with no Python in its update. Any
    other callable ``t -> (target, velocity)`` works too, called back at each update.
    """

    native: _native.trajectory.Trajectory
    """The compiled trajectory."""

    def __init__(self, start: float, end: float) -> None:
        self._start = _checks.number(start, "start_time")
        self._end = end

    @property
    def span(self) -> tuple[float, float]:
        """The first and last times ``(start, end)`` it is defined at; ``end`` may be ``inf``."""
        return self._start, self._end

    def __call__(self, time: float) -> Sample:
        """The target and its velocity at ``time``.

        Raises:
            InvalidInput: ``time`` is not a finite number within [`span`][redik.trajectory.Trajectory.span].
        """
        # A float within the span (NaN never is) needs no further check: a controller's every call.
        if type(time) is float and self._start <= time <= self._end:
            return self.sample(time)
        time = _checks.number(time, "t")
        if not self._start <= time <= self._end:
            raise InvalidInput(
                f"t={time} is outside the span [{self._start}, {self._end}] of this {type(self).__name__}"
            )
        return self.sample(time)

    def sample(self, time: float) -> Sample:
        """The target and its velocity at a time within the span, from the compiled trajectory."""
        placed, target, velocity = self.native.sample(time)
        return Sample(pin.SE3(target) if placed else target.reshape(-1), velocity)


TrajectoryLike: TypeAlias = "Trajectory | Callable[[float], tuple[Any, ArrayLike]]"
"""A [`Trajectory`][redik.trajectory.Trajectory] or any callable ``t -> (target, velocity)``."""


def _point_or_placement(value: object, name: str) -> Target:
    if isinstance(value, pin.SE3):
        return checked_placement(value, name)[0]
    return _checks.point(value, name)  # type: ignore[arg-type]


class Waypoints(Trajectory):
    """Through ``points`` at ``times``, at rest at each, with a smooth velocity.

    Between two waypoints the motion follows the minimum-jerk time scaling
    ``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` of ``tau`` from 0 to 1: the velocity
    and the acceleration are continuous and zero at every waypoint. Points
    are vectors of one size or ``pinocchio.SE3`` placements (interpolated on
    SE(3), see the module documentation).

    Args:
        points: two or more points or placements; points may be the rows of an array (n, d).
        times: their times (same count), strictly increasing.
    """

    def __init__(self, points: Sequence[ArrayLike | pin.SE3] | np.ndarray, times: ArrayLike) -> None:
        if isinstance(points, np.ndarray) and points.ndim == 2:  # one point per row
            points = list(points)
        if isinstance(points, (str, pin.SE3)) or not isinstance(points, Sequence) or len(points) < 2:
            raise InvalidInput(f"points must be a list of two or more points or placements, got {points!r}")
        self.points: list[Any] = [_point_or_placement(p, f"points[{i}]") for i, p in enumerate(points)]
        """The waypoints: vectors (d,) or placements."""
        self._placements = isinstance(self.points[0], pin.SE3)
        for i, point in enumerate(self.points):
            if isinstance(point, pin.SE3) != self._placements or (
                not self._placements and point.shape != self.points[0].shape
            ):
                raise InvalidInput(
                    f"points[{i}] is not of the kind of points[0]: "
                    "give all placements, or all points of one size"
                )
        times = _checks.vector(times, len(self.points), "times")
        if np.any(np.diff(times) <= 0.0):
            raise InvalidInput(f"times must be strictly increasing, got {times.tolist()}")
        self.times = times.tolist()
        super().__init__(self.times[0], self.times[-1])
        self.native = self._compile(linear=False)

    def _compile(self, *, linear: bool) -> _native.trajectory.Trajectory:
        if self._placements:
            native = _native.trajectory.Waypoints.placements(
                [p.homogeneous for p in self.points], self.times, linear
            )
        else:
            native = _native.trajectory.Waypoints(self.points, self.times, linear)
        native.name = type(self).__name__
        return native

    @staticmethod
    def scaling(tau: float) -> tuple[float, float]:
        """Minimum-jerk ``s(tau)`` and ``ds/dtau`` on [0, 1]."""
        return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau)), 30.0 * tau**2 * (1.0 - tau) ** 2


class Linear(Waypoints):
    """From ``start`` to ``end`` at constant velocity over ``duration`` seconds from ``start_time``.

    Points move along the segment; placements along the SE(3) screw motion
    between them, at a constant twist. The velocity jumps from zero at
    ``start_time``; [`Waypoints`][redik.trajectory.Waypoints] starts and stops smoothly.
    """

    def __init__(
        self,
        start: ArrayLike | pin.SE3,
        end: ArrayLike | pin.SE3,
        duration: float,
        *,
        start_time: float = 0.0,
    ) -> None:
        duration = _checks.number(duration, "duration", positive=True)
        start_time = _checks.number(start_time, "start_time")
        super().__init__([start, end], [start_time, start_time + duration])
        self.native = self._compile(linear=True)

    @staticmethod
    def scaling(tau: float) -> tuple[float, float]:
        """``s = tau``, constant speed."""
        return tau, 1.0


class Circle(Trajectory):
    r"""A point going round a circle: ``c + r (cos theta u + sin theta v)``, theta = phase + 2 pi t / period.

    ``u`` and ``v`` span the plane normal to ``normal``, ``u`` along the
    world axis that is most nearly in it (x, else y), ``v = normal x u``, so
    that the point turns counter-clockwise about ``normal``. With
    ``orientation`` (a 3x3 rotation) the samples are placements of that
    fixed orientation, for a [`PoseTask`][redik.PoseTask].

    Args:
        center: the centre (3,).
        radius: in m, > 0.
        period: seconds per turn, > 0.
        normal: the axis of the circle (3,), default z.
        phase: theta at ``start_time``, in rad.
        duration: how long it runs; default forever.
        orientation: a rotation matrix (3, 3) for placement samples, or ``None``.
        start_time: the time theta = phase.
    """

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        period: float,
        *,
        normal: ArrayLike = (0.0, 0.0, 1.0),
        phase: float = 0.0,
        duration: float | None = None,
        orientation: ArrayLike | None = None,
        start_time: float = 0.0,
    ) -> None:
        self.center = _checks.vector(center, 3, "center")
        self.radius = _checks.number(radius, "radius", positive=True)
        self.period = _checks.number(period, "period", positive=True)
        axis = _checks.vector(normal, 3, "normal")
        length = float(np.linalg.norm(axis))
        if not length > 0.0:
            raise InvalidInput("normal must be a non-zero vector")
        axis /= length
        seed = np.eye(3)[0] if abs(axis[0]) < 0.9 else np.eye(3)[1]
        first = seed - (seed @ axis) * axis
        self.axes = np.stack([first / np.linalg.norm(first), np.cross(axis, first / np.linalg.norm(first))])
        """(2, 3) the in-plane directions u and v."""
        self.phase = _checks.number(phase, "phase")
        start_time = _checks.number(start_time, "start_time")
        end = (
            math.inf if duration is None else start_time + _checks.number(duration, "duration", positive=True)
        )
        super().__init__(start_time, end)
        self.orientation = None
        if orientation is not None:
            rotation = _checks.matrix(orientation, (3, 3), "orientation")
            self.orientation = checked_placement(pin.SE3(rotation, np.zeros(3)), "orientation")[0].rotation
        timing = (self.phase, start_time, end)
        self.native = _native.trajectory.Circle(
            self.center, self.radius, self.period, self.axes, timing, self.orientation
        )
        self.native.name = type(self).__name__
