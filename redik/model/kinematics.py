"""Kinematics computed once per configuration and shared by every task.

A [`Kinematics`][redik.model.kinematics.Kinematics] runs the compiled core's forward kinematics and joint
Jacobians (Pinocchio's, ``native/model/kinematics.cpp``) when it is created,
and everything else (frame placements, frame Jacobians, kinematic Hessians,
gravity, inertia, the centre of mass) the first time a task asks for it. Tasks
read from it; they never run Pinocchio's passes themselves, so two tasks on one
configuration cost one kinematics pass. The compiled solvers step their tasks
in a pass of their own, and hand it to a task written in Python as a
Kinematics too ([`Kinematics.borrow`][redik.model.kinematics.Kinematics.borrow]): no second pass.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .. import _native

if TYPE_CHECKING:
    from .robot import Robot

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Kinematics:
    """The kinematic state of one robot at one configuration ``q``.

    The passes run in the calling thread's compiled pass
    ([`Workspace`][redik.model.robot.Workspace]), which holds one configuration at a
    time. Each pass has a stamp of its own; if another configuration was
    computed in between, or the object is read from another thread, the stamps
    differ and the first access recomputes this one, so a stale object can be
    slow but never wrong. Every array it returns is a copy.
    """

    __slots__ = ("_native", "_stamp", "q", "robot")

    def __init__(self, robot: Robot, q: np.ndarray) -> None:
        self.robot = robot
        self.q = q
        self._native = robot.workspace.kinematics
        self._native.compute(q)
        self._stamp = self._native.stamp

    @classmethod
    def borrow(cls, robot: Robot, native: _native.model.Kinematics) -> Kinematics:
        """A Kinematics reading a compiled pass that a solver holds, for the duration of a callback."""
        kinematics = cls.__new__(cls)
        kinematics.robot = robot
        kinematics.q = np.array(native.q)
        kinematics._native = native
        kinematics._stamp = native.stamp
        return kinematics

    @property
    def native(self) -> _native.model.Kinematics:
        """The compiled pass at q, recomputed if another configuration replaced it."""
        native = self._native
        if native.stamp != self._stamp:
            native = self._native = self.robot.workspace.kinematics
            native.compute(self.q)
            self._stamp = native.stamp
        return native

    def placement(self, frame_id: int) -> pin.SE3:
        """World placement ``oMf`` of a frame."""
        return pin.SE3(self.native.placement(frame_id))

    def jacobian(self, frame_id: int, reference: pin.ReferenceFrame = WORLD_ALIGNED) -> np.ndarray:
        """Frame Jacobian (6, nv), linear rows first.

        ``WORLD_ALIGNED`` (default) gives the velocity of the frame origin and
        the angular velocity, both in world axes; ``LOCAL`` the body twist.
        """
        return self.native.jacobian(frame_id, reference == LOCAL)

    def joint_jacobians(self) -> np.ndarray:
        """Every joint's Jacobian in the world frame, side by side, shape (6, nv): Pinocchio's ``data.J``.

        Column i is the twist of the body moved by joint coordinate i, seen
        at the world origin: the velocity of the point fixed to that body
        that passes through the origin, then the angular velocity, in world axes.
        """
        return self.native.joint_jacobians()

    def joint_placement(self, joint: int) -> pin.SE3:
        """World placement ``oMi`` of a joint's body."""
        return pin.SE3(self.native.joint_placement(joint))

    def place_geometry(self, geometry_model: pin.GeometryModel, geometry_data: pin.GeometryData) -> None:
        """Place every object of a geometry model at q: ``geometry_data.oMg`` from this pass's joints."""
        native = self.native
        for index, item in enumerate(geometry_model.geometryObjects):
            joint = pin.SE3(native.joint_placement(item.parentJoint))
            geometry_data.oMg[index] = joint * item.placement

    def jacobian_derivative(self, frame_id: int) -> np.ndarray:
        """Derivative of the world-aligned frame Jacobian, shape (nv, nv, 6).

        Entry ``[k, i, :]`` is d J[:, i] / d q_k (tangent-space derivative),
        from Pinocchio's kinematic Hessian.
        """
        return self.native.jacobian_derivative(frame_id)

    def gravity(self) -> np.ndarray:
        """Generalized gravity torque g(q), shape (nv,)."""
        return self.native.gravity()

    def gravity_jacobian(self) -> np.ndarray:
        """D g / d q, shape (nv, nv)."""
        return self.native.gravity_jacobian()

    def com(self) -> np.ndarray:
        """World position of the centre of mass of the whole robot, shape (3,)."""
        return self.native.com()

    def com_jacobian(self) -> np.ndarray:
        """D com / d q in the tangent space, shape (3, nv), with world axes."""
        return self.native.com_jacobian()

    def mass_matrix(self) -> np.ndarray:
        """Joint-space inertia M(q) from the CRBA, symmetric (nv, nv)."""
        return self.native.mass_matrix()
