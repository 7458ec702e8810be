"""Trajectories that a controller tracks (redik.trajectory)."""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


class Trajectory:
    """A target and its velocity at each time of a span."""

    def sample(self, t: float) -> tuple[bool, Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]]:
        """
        (placed, target, velocity) at t: a placement (4, 4) or a point, and its velocity.
        """

    @property
    def span(self) -> tuple[float, float]: ...

    @property
    def name(self) -> str:
        """How errors call it."""

    @name.setter
    def name(self, arg: str, /) -> None: ...

class Waypoints(Trajectory):
    """Through points at times, at rest at each."""

    def __init__(self, points: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]], times: Sequence[float], linear: bool) -> None: ...

    @staticmethod
    def placements(placements: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]], times: Sequence[float], linear: bool) -> Waypoints:
        """Through placements, along constant-twist screw motions."""

class Circle(Trajectory):
    """A point going round a circle, or a placement of fixed orientation."""

    def __init__(self, center: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')], radius: float, period: float, axes: Annotated[NDArray[numpy.float64], dict(shape=(2, 3), order='F')], timing: tuple[float, float, float], orientation: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='F')] | None = None) -> None:
        """
        axes (2, 3): the circle's plane; timing: (phase, start, end); orientation: a placement's, else a point.
        """

class PythonTrajectory(Trajectory):
    """A callable t -> (target, velocity), called back."""

    def __init__(self, source: object, bridge: object, start: float, end: float) -> None:
        """bridge(source, t) returns (placed, target, velocity)."""
