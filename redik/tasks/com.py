"""Position of the robot's centre of mass, along chosen axes."""

from __future__ import annotations

import pinocchio as pin
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..model.robot import Robot
from .position import PointTask


class ComTask(PointTask):
    """``r(q) = c(q)[axes] - target``: the world position of the centre of mass.

    ``c(q)`` is the mass-weighted mean of the link centres of mass and its
    Jacobian the one of Pinocchio's ``jacobianCenterOfMass``, read from the
    shared [`Kinematics`][redik.Kinematics]. On a standing robot ``axes="xy"``
    keeps the centre of mass over the support and leaves its height free.

    Raises:
        InvalidInput: no joint moves any mass (the URDF gives no ``<inertial>``,
            or only to links fixed to the world), so no motion moves the centre of mass.
    """

    def __init__(
        self, robot: Robot, target: ArrayLike, axes: str = "xyz", weight: ArrayLike | None = None
    ) -> None:
        mass = pin.computeTotalMass(robot.model)
        # Pinocchio keeps the mass of the links fixed to the world (the root link's) on the universe.
        fixed = float(robot.model.inertias[0].mass)
        if not mass > 0.0 and fixed > 0.0:
            raise InvalidInput(
                f"a ComTask needs mass that its joints move, but all {fixed:g} kg of {robot.name!r} lie on "
                "links fixed to the world (its root link, and those fixed to it), which no joint moves: "
                "give its moving links <inertial> masses, or load it with floating_base=True so that "
                "its base moves"
            )
        if not mass > 0.0:
            raise InvalidInput(
                f"a ComTask needs a robot with mass, but {robot.name!r} weighs {mass} kg "
                "(its URDF gives its links no <inertial> mass)"
            )
        super().__init__(robot, -1, target, axes, weight)

    def __repr__(self) -> str:
        target = self.target if hasattr(self, "native") else self._target
        return f"ComTask(axes={self.axes!r}, target={target.tolist()})"
