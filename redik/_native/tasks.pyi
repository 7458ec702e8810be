"""The built-in tasks, compiled (redik.tasks)."""

from collections.abc import Sequence
from typing import Annotated, Final

import numpy
from numpy.typing import NDArray

import redik._native.collision
import redik._native.model


class Task:
    """A compiled task: r(q) and its Jacobian from one kinematics pass."""

    @property
    def dim(self) -> int: ...

    @property
    def name(self) -> str: ...

    @property
    def compiled(self) -> bool:
        """Whether it runs without the GIL (False: a Python task)."""

    def write(self, kinematics: redik._native.model.Kinematics, residual: NDArray[numpy.float64], jacobian: NDArray[numpy.float64]) -> None:
        """
        Write r(q) into residual (dim,) and dr/dq into jacobian (dim, nv), from kinematics at q.
        """

    def rate(self, kinematics: redik._native.model.Kinematics, velocity: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)]) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """
        How fast r changes (dim,) when the target moves at velocity and q stays.
        """

    def clone(self) -> Task:
        """A copy with its own target."""

class PointTask(Task):
    """r = p(q)[axes] - target for a frame's origin or the centre of mass."""

    def __init__(self, robot: redik._native.model.Robot, frame: int, axes: Sequence[int], target: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], name: str) -> None:
        """frame -1: the centre of mass."""

    @property
    def target(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @target.setter
    def target(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], /) -> None: ...

class PoseTask(Task):
    """r = log6(T^-1 M(q)), M a frame's placement or frame b's in frame a."""

    def __init__(self, robot: redik._native.model.Robot, frame: int, frame_a: int, target: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], name: str) -> None:
        """frame_a -1: placements in the world."""

    @property
    def target(self) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]: ...

    @target.setter
    def target(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], /) -> None: ...

    def placement(self, kinematics: redik._native.model.Kinematics) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]:
        """The placement compared with the target (4, 4)."""

class ContactTask(Task):
    """Several frames held at their placements, six rows each."""

    def __init__(self, robot: redik._native.model.Robot, frames: Sequence[int], targets: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]], name: str) -> None: ...

class StaticTorqueTask(Task):
    """s = J(q)^T w, the joint torques of a load at a frame."""

    def __init__(self, robot: redik._native.model.Robot, frame: int, wrench: Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')], name: str) -> None: ...

    @property
    def wrench(self) -> Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')]: ...

    @wrench.setter
    def wrench(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')], /) -> None: ...

class GravityTorqueTask(Task):
    """s = g(q) on the actuated tangent coordinates."""

    def __init__(self, robot: redik._native.model.Robot, rows: Sequence[int], name: str) -> None: ...

class PostureTask(Task):
    """s = q (-) q_ref."""

    def __init__(self, robot: redik._native.model.Robot, reference: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], name: str) -> None: ...

    @property
    def reference(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @reference.setter
    def reference(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], /) -> None: ...

class JointCentringTask(Task):
    """s_i = (q_i - a_i) / range_i on the bounded joints."""

    def __init__(self, robot: redik._native.model.Robot, coordinates: Sequence[int], tangent: Sequence[int], middle: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], inverse_range: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], name: str) -> None: ...

class ManipulabilityTask(Task):
    """s = 1 / (w + eps), w Yoshikawa's manipulability."""

    def __init__(self, robot: redik._native.model.Robot, frame: int, first: int, count: int, name: str) -> None: ...

    def manipulability(self, kinematics: redik._native.model.Kinematics) -> float: ...

    EPSILON: Final[float] = ...
    """(arg: object, /) -> float"""

class ClearanceTask(Task):
    """s = sum_k ((d_i - d_k) / d_i)^2 over the near pairs."""

    def __init__(self, world: redik._native.collision.World, influence: float, name: str) -> None: ...

class PythonTask(Task):
    """A task written in Python, called back with the GIL."""

    def __init__(self, robot: redik._native.model.Robot, dim: int, name: str, owner: object, bridge: object) -> None:
        """
        bridge.write(owner, kinematics, residual, jacobian) fills the buffers; bridge.rate(owner, kinematics, velocity) returns dr/dt.
        """
