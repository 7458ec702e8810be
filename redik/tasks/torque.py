"""Joint torques as task coordinates: a static load at a frame, and gravity."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..model.robot import Robot
from .base import NativeTask, refuse_mimics


class StaticTorqueTask(NativeTask):
    r"""``s(q) = tau(q) = J(q)^T w``: joint torques of a load held at a frame.

    ``force`` is a 3-force ``f`` or a 6-wrench ``(f, m)``, fixed in the world
    frame and applied at the frame origin; ``J`` is the frame Jacobian with
    world-aligned axes. This is the paper's secondary task (s = J_P^T f,
    Section 6), and its Jacobian is eq. (32) for any chain:

    $$
    \frac{\partial \tau_i}{\partial q_k} = w^T \frac{\partial J_{:,i}}{\partial q_k},
    $$

    taken analytically from Pinocchio's kinematic Hessian (``native/tasks/dynamics.cpp``).
    """

    native: _native.tasks.StaticTorqueTask

    def __init__(
        self, robot: Robot, frame: str | int, force: ArrayLike, weight: ArrayLike | None = None
    ) -> None:
        refuse_mimics(robot, "StaticTorqueTask", "the kinematic Hessian (eq. (32))")
        self.frame_id = robot.frame_id(frame)
        self.frame = robot.model.frames[self.frame_id].name
        super().__init__(robot, robot.nv, weight)
        self._wrench = _wrench(force)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.StaticTorqueTask:
        return _native.tasks.StaticTorqueTask(self.robot.native, self.frame_id, self._wrench, repr(self))

    @property
    def force(self) -> np.ndarray:
        """The world wrench (f, m) at the frame origin, shape (6,)."""
        return self._wrench.copy()

    @force.setter
    def force(self, value: ArrayLike) -> None:
        self._wrench = _wrench(value)
        self.native.wrench = self._wrench

    def __repr__(self) -> str:
        return f"StaticTorqueTask(frame={self.frame!r}, force={self._wrench.tolist()})"


def _wrench(value: ArrayLike) -> np.ndarray:
    expected = "a 3-force (fx, fy, fz) or a 6-wrench (fx, fy, fz, mx, my, mz)"
    array = _checks.real_array(value, "force", expected)
    if array.shape not in ((3,), (6,)):
        raise InvalidInput(f"force must be {expected}, got {value!r}")
    _checks.finite(array, "force")
    wrench = np.zeros(6)
    wrench[: array.size] = array
    return wrench


class GravityTorqueTask(NativeTask):
    """``s(q) = g(q)``: the joint torques that hold the robot against gravity.

    On a floating base the six rows of the free-flyer are left out (``dim =
    nv - 6``): they are the net weight and moment on the base, which the
    contacts carry and no motor can change. What is left are the torques of
    the joints with the base held still, the usual proxy of a standing
    robot's effort. Pinocchio's gravity and its derivatives, compiled.
    """

    native: _native.tasks.GravityTorqueTask

    def __init__(self, robot: Robot, weight: ArrayLike | None = None) -> None:
        refuse_mimics(robot, "GravityTorqueTask", "the derivatives of gravity")
        self._rows = actuated_rows(robot).tolist()
        super().__init__(robot, len(self._rows), weight)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.GravityTorqueTask:
        return _native.tasks.GravityTorqueTask(self.robot.native, self._rows, repr(self))


def actuated_rows(robot: Robot) -> np.ndarray:
    """The tangent coordinates (nv,) that a motor drives: all but those of free-flyer joints."""
    floating = np.zeros(robot.nv, dtype=np.bool_)
    for joint in robot.model.joints[1:]:
        if joint.shortname() == "JointModelFreeFlyer":
            floating[joint.idx_v : joint.idx_v + joint.nv] = True
    return np.flatnonzero(~floating)
