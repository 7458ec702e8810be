"""The weighting matrix A of the primary's weighted pseudoinverse, eq. (3).

``weighting=None`` is A = I; ``"inertia"`` is A = M(q), the joint-space
inertia from Pinocchio's CRBA at every configuration (the most common choice,
after Khatib), which the compiled stack computes at each step; an (nv, nv)
symmetric positive definite array is a constant A.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot

WeightingLike = Literal["inertia"] | ArrayLike | None

_NONE = np.zeros((0, 0))
_KINDS = {
    "identity": _native.solvers.Weighting.IDENTITY,
    "inertia": _native.solvers.Weighting.INERTIA,
    "matrix": _native.solvers.Weighting.MATRIX,
}


class Weighting:
    """A resolved weighting: its kind, the matrix of a ``"matrix"`` one, and [`at`][] a configuration."""

    __slots__ = ("kind", "matrix")

    def __init__(self, weighting: WeightingLike, robot: Robot) -> None:
        self.matrix = _NONE
        """The constant A (nv, nv) of a ``"matrix"`` weighting, else (0, 0)."""
        if weighting is None:
            self.kind = "identity"
        elif isinstance(weighting, str):
            if weighting != "inertia":
                raise InvalidInput(
                    f"weighting must be None, 'inertia' or an ({robot.nv}, {robot.nv}) symmetric "
                    f"positive definite array, got {weighting!r}"
                )
            self.kind = "inertia"
            _check_masses(robot)
        else:
            self.kind = "matrix"
            self.matrix = _checks.spd_matrix(weighting, robot.nv, "weighting")

    @property
    def native(self) -> _native.solvers.Weighting:
        """The kind as the compiled stack knows it."""
        return _KINDS[self.kind]

    def at(self, kinematics: Kinematics) -> tuple[np.ndarray, bool]:
        """The matrix A at this configuration and whether it differs from I."""
        if self.kind == "identity":
            return _NONE, False
        if self.kind == "inertia":
            return kinematics.mass_matrix(), True
        return self.matrix, True


def _check_masses(robot: Robot) -> None:
    """Refuse inertia weighting when M(q) is singular: links without mass, say."""
    mass = robot.kinematics(robot.neutral()).mass_matrix()
    try:
        np.linalg.cholesky(mass)
    except np.linalg.LinAlgError as exc:
        raise InvalidInput(
            "weighting='inertia' needs a positive definite inertia matrix M(q), but the robot's "
            "M(q) is singular: some joints move no mass (a URDF without <inertial> elements?)"
        ) from exc
