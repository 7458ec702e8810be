"""Kinematics computed once per configuration and shared by every task.

A :class:`Kinematics` runs Pinocchio's forward kinematics and joint Jacobians
when it is created, and everything else (frame placements, frame Jacobians,
kinematic Hessians, gravity, inertia, the centre of mass) the first time a
task asks for it. Tasks read from it; they never call Pinocchio's passes themselves, so two
tasks on one configuration cost one kinematics pass.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import RedikError

if TYPE_CHECKING:
    from .robot import Robot

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

# Every pass into a workspace gets a new number, so that a Kinematics knows whether its data is still there.
_STAMPS = itertools.count(1)


class Kinematics:
    """The kinematic state of one robot at one configuration ``q``.

    The passes run in the calling thread's Pinocchio data
    (:class:`~redik.model.robot.Workspace`), which holds one configuration
    at a time. Each pass stamps that data with a number of its own; if
    another configuration was computed in between, or the object is read
    from another thread, the stamps differ and the first access recomputes
    this one, so a stale object can be slow but never wrong.
    """

    __slots__ = (
        "_data_of_stamp",
        "_derivatives",
        "_dynamics",
        "_hessians",
        "_jacobians",
        "_placements",
        "_stamp",
        "q",
        "robot",
    )

    def __init__(self, robot: Robot, q: np.ndarray) -> None:
        self.robot = robot
        self.q = q
        self._placements: dict[int, pin.SE3] = {}
        self._jacobians: dict[tuple[int, pin.ReferenceFrame], np.ndarray] = {}
        self._derivatives: dict[int, np.ndarray] = {}
        self._hessians = False
        self._dynamics: dict[str, np.ndarray] = {}
        self._compute()

    def _compute(self) -> pin.Data:
        workspace = self.robot.workspace
        data = workspace.data
        pin.computeJointJacobians(self.robot.model, data, self.q)
        self._hessians = False
        self._stamp = workspace.stamp = next(_STAMPS)
        # Stamps are unique across threads: while this thread's stamp is ours, so is this data.
        self._data_of_stamp = data
        return data

    def _data(self) -> pin.Data:
        if self.robot.workspace.stamp != self._stamp:
            return self._compute()
        return self._data_of_stamp

    def placement(self, frame_id: int) -> pin.SE3:
        """World placement ``oMf`` of a frame."""
        placement = self._placements.get(frame_id)
        if placement is None:
            placement = pin.updateFramePlacement(self.robot.model, self._data(), frame_id)
            self._placements[frame_id] = placement
        return placement

    def jacobian(self, frame_id: int, reference: pin.ReferenceFrame = WORLD_ALIGNED) -> np.ndarray:
        """Frame Jacobian (6, nv), linear rows first.

        ``WORLD_ALIGNED`` (default) gives the velocity of the frame origin and
        the angular velocity, both in world axes; ``LOCAL`` the body twist.
        """
        key = (frame_id, reference)
        jacobian = self._jacobians.get(key)
        if jacobian is None:
            data = self._data()
            # Reshaped: for a single joint the binding hands the (6, 1) matrix over as a (6,) vector.
            jacobian = pin.getFrameJacobian(self.robot.model, data, frame_id, reference).reshape(6, -1)
            self._jacobians[key] = jacobian
        return jacobian

    def joint_jacobians(self) -> np.ndarray:
        """Every joint's Jacobian in the world frame, side by side, shape (6, nv): Pinocchio's ``data.J``.

        Column i is the twist of the body moved by joint coordinate i, seen
        at the world origin: the velocity of the point fixed to that body
        that passes through the origin, then the angular velocity, in world
        axes. It is a view into Pinocchio's data: use it before another
        configuration is computed.
        """
        return self._data().J

    def place_geometry(self, geometry_model: pin.GeometryModel, geometry_data: pin.GeometryData) -> None:
        """Place every object of a geometry model at q: ``geometry_data.oMg`` from this pass's joints."""
        pin.updateGeometryPlacements(self.robot.model, self._data(), geometry_model, geometry_data)

    def jacobian_derivative(self, frame_id: int) -> np.ndarray:
        """Derivative of the world-aligned frame Jacobian, shape (nv, nv, 6).

        Entry ``[k, i, :]`` is d J[:, i] / d q_k (tangent-space derivative),
        from Pinocchio's kinematic Hessian.
        """
        derivative = self._derivatives.get(frame_id)
        if derivative is None:
            data = self._data()
            model = self.robot.model
            if not self._hessians:
                pin.computeJointKinematicHessians(model, data)
                self._hessians = True
            hessian = pin.getFrameKinematicHessian(model, data, frame_id, WORLD_ALIGNED)
            derivative = (_LAYOUT or _hessian_layout())(hessian)
            self._derivatives[frame_id] = derivative
        return derivative

    def gravity(self) -> np.ndarray:
        """Generalized gravity torque g(q), shape (nv,)."""
        gravity = self._dynamics.get("gravity")
        if gravity is None:
            robot = self.robot
            gravity = pin.computeGeneralizedGravity(robot.model, robot.workspace.dynamics, self.q)
            self._dynamics["gravity"] = gravity
        return gravity

    def gravity_jacobian(self) -> np.ndarray:
        """D g / d q, shape (nv, nv)."""
        jacobian = self._dynamics.get("gravity_jacobian")
        if jacobian is None:
            robot = self.robot
            jacobian = pin.computeGeneralizedGravityDerivatives(robot.model, robot.workspace.dynamics, self.q)
            self._dynamics["gravity_jacobian"] = jacobian
        return jacobian

    def com(self) -> np.ndarray:
        """World position of the centre of mass of the whole robot, shape (3,)."""
        com = self._dynamics.get("com")
        if com is None:
            self._centre_of_mass()
            com = self._dynamics["com"]
        return com

    def com_jacobian(self) -> np.ndarray:
        """D com / d q in the tangent space, shape (3, nv), with world axes."""
        jacobian = self._dynamics.get("com_jacobian")
        if jacobian is None:
            self._centre_of_mass()
            jacobian = self._dynamics["com_jacobian"]
        return jacobian

    def _centre_of_mass(self) -> None:
        # One Pinocchio pass gives both; it runs on the dynamics data, like gravity,
        # so that it never touches the joint Jacobians the tasks read from ``data``.
        robot = self.robot
        data = robot.workspace.dynamics
        self._dynamics["com_jacobian"] = pin.jacobianCenterOfMass(robot.model, data, self.q, False)
        self._dynamics["com"] = np.array(data.com[0])

    def mass_matrix(self) -> np.ndarray:
        """Joint-space inertia M(q) from the CRBA, symmetric (nv, nv)."""
        mass = self._dynamics.get("mass")
        if mass is None:
            robot = self.robot
            upper = np.triu(pin.crba(robot.model, robot.workspace.dynamics, self.q))
            mass = upper + np.triu(upper, 1).T
            self._dynamics["mass"] = mass
        return mass


_LAYOUT: Callable[[np.ndarray], np.ndarray] | None = None


def _hessian_layout() -> Callable[[np.ndarray], np.ndarray]:
    """How the kinematic Hessian's memory maps to ``[k, i, a] = dJ[a, i]/dq_k``.

    Pinocchio 4.1 hands over the column-major (6, nv, nv) tensor with
    row-major strides, so the array it returns is scrambled. Rather than trust
    either layout, this checks both once against finite differences on a
    two-joint arm and keeps the one that matches.
    """
    model = pin.Model()
    first = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "first")
    offset = pin.SE3(pin.utils.rotate("x", 0.4), np.array([0.3, 0.1, 0.2]))
    second = model.addJoint(first, pin.JointModelRY(), offset, "second")
    data = model.createData()
    q = np.array([0.7, -0.4])

    def jacobian(at: np.ndarray) -> np.ndarray:
        pin.computeJointJacobians(model, data, at)
        return pin.getJointJacobian(model, data, second, WORLD_ALIGNED)

    step = 1e-6
    expected = np.stack(
        [(jacobian(q + step * e) - jacobian(q - step * e)) / (2 * step) for e in np.eye(2)]
    ).transpose(0, 2, 1)
    pin.computeJointJacobians(model, data, q)
    pin.computeJointKinematicHessians(model, data)
    hessian = pin.getJointKinematicHessian(model, data, second, WORLD_ALIGNED)
    global _LAYOUT
    for layout in (_column_major, _row_major):
        if np.allclose(layout(hessian), expected, atol=1e-7):
            _LAYOUT = layout
            return layout
    raise RedikError(
        f"Pinocchio {pin.__version__} returns kinematic Hessians in a layout redik does not know"
    )


def _column_major(hessian: np.ndarray) -> np.ndarray:
    nv = hessian.shape[1]
    return np.asarray(hessian).reshape(nv, nv, 6)


def _row_major(hessian: np.ndarray) -> np.ndarray:
    return np.asarray(hessian).transpose(2, 1, 0)
