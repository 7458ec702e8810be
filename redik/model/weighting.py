"""The weighting matrix A of the primary's weighted pseudoinverse, eq. (3).

``weighting=None`` is A = I; ``"inertia"`` is A = M(q), the joint-space
inertia from Pinocchio's CRBA at every configuration (the most common choice,
after Khatib); an (nv, nv) symmetric positive definite array is a constant A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from .kinematics import Kinematics
from .robot import Robot

WeightingLike = Literal["inertia"] | ArrayLike | None

_NONE = np.zeros((0, 0))


class Weighting:
    """A resolved weighting: :meth:`at` gives the matrix at a configuration."""

    __slots__ = ("_matrix", "kind")

    def __init__(self, weighting: WeightingLike, robot: Robot) -> None:
        if weighting is None:
            self.kind = "identity"
            self._matrix = _NONE
        elif isinstance(weighting, str):
            if weighting != "inertia":
                raise InvalidInput(
                    f"weighting must be None, 'inertia' or an ({robot.nv}, {robot.nv}) symmetric "
                    f"positive definite array, got {weighting!r}"
                )
            self.kind = "inertia"
            self._matrix = _NONE
            _check_masses(robot)
        else:
            self.kind = "matrix"
            self._matrix = _checks.spd_matrix(weighting, robot.nv, "weighting")

    def at(self, kinematics: Kinematics) -> tuple[np.ndarray, bool]:
        """The matrix A at this configuration and whether it differs from I."""
        if self.kind == "identity":
            return _NONE, False
        if self.kind == "inertia":
            return kinematics.mass_matrix(), True
        return self._matrix, True


def _check_masses(robot: Robot) -> None:
    """Refuse inertia weighting when M(q) is singular: links without mass, say."""
    import pinocchio as pin

    mass = np.triu(pin.crba(robot.model, robot.workspace.dynamics, robot.neutral()))
    mass = mass + np.triu(mass, 1).T
    try:
        np.linalg.cholesky(mass)
    except np.linalg.LinAlgError as exc:
        raise InvalidInput(
            "weighting='inertia' needs a positive definite inertia matrix M(q), but the robot's "
            "M(q) is singular: some joints move no mass (a URDF without <inertial> elements?)"
        ) from exc
