"""The built-in limits, compiled (redik.limits)."""

from typing import Annotated, Final

import numpy
from numpy.typing import NDArray

import redik._native.collision
import redik._native.model


class Limit:
    """A compiled limit: a box, rows and a guard on each step."""

    @property
    def name(self) -> str: ...

    @property
    def compiled(self) -> bool: ...

    def bound(self, kinematics: redik._native.model.Kinematics, lower: NDArray[numpy.float64], upper: NDArray[numpy.float64], previous: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> list[str]:
        """
        Narrow the box lower <= dq <= upper (nv,) in place; returns what it could not hold.
        """

    def rows(self, kinematics: redik._native.model.Kinematics) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], list[tuple[str, str]]]:
        """
        The rows (G (r, nv), h (r,), names) that the limit puts on a step at the pass's q.
        """

    def admit(self, kinematics: redik._native.model.Kinematics, dq: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], landing: object) -> float:
        """
        The fraction of the step dq at the pass's q that the limit admits; landing(f) is where f of it leads.
        """

    def check_start(self, kinematics: redik._native.model.Kinematics) -> None:
        """Raise if a run may not start at the pass's q."""

class PositionLimit(Limit):
    """robot.lower <= q (+) dq <= robot.upper."""

    def __init__(self, robot: redik._native.model.Robot, wrap: bool = False) -> None:
        """wrap: full-turn revolute joints wrapped by whole turns, not bounded."""

def wrap(robot: redik._native.model.Robot, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
    """
    q brought within the limits: by whole turns where periodic, else by clipping.
    """

class VelocityLimit(Limit):
    """|dq| <= v dt, and |dq - previous| <= a dt^2."""

    def __init__(self, robot: redik._native.model.Robot, dt: float, velocity: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], acceleration: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> None:
        """acceleration (0,): none."""

    @property
    def dt(self) -> float: ...

    @property
    def velocity(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def acceleration(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

class Collisions(Limit):
    """The velocity damper on every pair of a collision World."""

    def __init__(self, world: redik._native.collision.World, margin: float, influence: float, xi: float, allow_start_in_collision: bool) -> None: ...

    HALVINGS: Final[int] = ...
    """(arg: object, /) -> int"""

class PythonLimit(Limit):
    """A limit written in Python, called back with the GIL."""

    def __init__(self, robot: redik._native.model.Robot, name: str, owner: object, bridge: object) -> None:
        """
        The bridge's methods take the owner first: bound(owner, kinematics, lower, upper, previous), rows(owner, kinematics) -> (matrix, lower, names) or None, admit(owner, kinematics, dq, landing) -> fraction, project(owner, q).
        """
