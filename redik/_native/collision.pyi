"""The pairs of bodies that coal measures (redik.model.collision)."""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray

import redik._native.model


TOLERANCE: float = 1e-12

EPA_TOLERANCE: float = 1e-08

def coal_work() -> tuple[int, float]:
    """
    (pairs measured, seconds spent in coal) by every coal pass of this process since the last reset.
    """

def reset_coal_work() -> None:
    """Start counting coal's work afresh."""

SLACK: float = 1e-09

class Pose:
    """
    An obstacle's pose in the world, which the pairs read at every evaluation.
    """

    def __init__(self, pose: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]) -> None: ...

    def get(self) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]: ...

    def set(self, pose: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]) -> None: ...

class Shape:
    """
    A coal shape as redik describes it (see redik.model.collision.distances).
    """

    def __init__(self) -> None: ...

    @property
    def kind(self) -> str: ...

    @kind.setter
    def kind(self, arg: str, /) -> None: ...

    @property
    def parameters(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @parameters.setter
    def parameters(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], /) -> None: ...

    @property
    def vertices(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C')]: ...

    @vertices.setter
    def vertices(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C')], /) -> None: ...

    @property
    def triangles(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None, 3), order='C')]: ...

    @triangles.setter
    def triangles(self, arg: Annotated[NDArray[numpy.int32], dict(shape=(None, 3), order='C')], /) -> None: ...

    @property
    def swept(self) -> float: ...

    @swept.setter
    def swept(self, arg: float, /) -> None: ...

class Body:
    """A body of a pair: its shape, what moves it, and its bounding capsule."""

    def __init__(self, shape: Shape, joint: int, placement: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], pose: Pose | None = None) -> None:
        """
        A robot's body (joint >= 1, placement in the joint's frame) or an obstacle (joint 0 and its pose).
        """

    def bound(self, start: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')], end: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')], radius: float, box: Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')]) -> None:
        """
        Its bounding capsule [start, end] of radius in its own frame, and a box's half sides (else zeros).
        """

class State:
    """What one caller measures in: placements, distances, coal's results."""

class World:
    """
    The bodies and pairs that redik keeps apart; immutable, shared by threads.
    """

    def __init__(self, robot: redik._native.model.Robot, bodies: Sequence[Body], pairs: Sequence[tuple[int, int]], names: Sequence[tuple[str, str]], motion: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]) -> None: ...

    @property
    def pairs(self) -> int: ...

    def state(self) -> State:
        """A measurement state for one caller."""

    def distances(self, state: State, kinematics: redik._native.model.Kinematics, pairs: Sequence[int] = []) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """
        The signed distances of the listed pairs (all by default) at the pass's configuration, m.
        """

    def near(self, state: State, kinematics: redik._native.model.Kinematics, within: float) -> tuple[list[int], list[float], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
        """
        The pairs closer than within (m) at the pass's configuration: their indices, distances, witness points (r, 3) on each body, normals (r, 3) and gradients dd/dq (r, nv). Pairs whose capsule bound is beyond within are not measured.
        """

    def check(self, margin: float, distances: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> None:
        """Raise CollisionError for the closest pair below margin, if any."""

    def lower_bounds(self, state: State, kinematics: redik._native.model.Kinematics) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """Each pair's capsule bound on its distance at the pass's configuration."""
