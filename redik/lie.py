r"""The SE(3) logarithm and its Jacobian, from Pinocchio's C++, for the pose tasks and the trajectories.

The pose tasks evaluate ``log6(T^{-1} M)`` and its derivative at every step,
in the compiled core (``native/model/lie.cpp``, Pinocchio's ``log6`` and
``Jlog6``); these are their Python doors, for tests and analysis. Pinocchio's
conventions:

* ``log6(M) = (v, w)`` with ``M = exp6(v, w)``, linear part first;
* ``Jlog6(M)`` is the derivative of ``log6(M exp6(d))`` at ``d = 0`` (local
  perturbation), the inverse of the right Jacobian of ``exp6``.

[`pose_error`][redik.lie.pose_error] gives the residual and Jacobian of a pose task,
``log6(T^{-1} M)`` and ``Jlog6(T^{-1} M) J_local``, from the world-aligned frame
Jacobian; [`pose_residual_rate`][redik.lie.pose_residual_rate] what a tracking controller feeds forward,

$$
\dot r = -J_{log6}(E) \begin{bmatrix} R_M^T (\dot p_T + w_T \times (p_M - p_T)) \\
R_M^T w_T \end{bmatrix}, \qquad E = T^{-1} M,
$$

for a target T moving at ``(dp_T/dt, w_T)`` while M stays.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ._native.model import log3, log6_and_jacobian, pose_error, pose_residual_rate, rigid_inverse
from .errors import InvalidInput

__all__ = [
    "checked_placement",
    "log3",
    "log6_and_jacobian",
    "pose_error",
    "pose_residual_rate",
    "rigid_inverse",
]


def checked_placement(value: object, name: str = "target") -> tuple[pin.SE3, np.ndarray]:
    """A copy of a placement and its inverse (4, 4), checked to be a finite proper SE3.

    Proper means finite, with a rotation block R such that ``R^T R = I`` to
    1e-9 and ``det R > 0``.

    Raises:
        InvalidInput: ``value`` is not a ``pinocchio.SE3``, or not a finite one
            with a rotation matrix.
    """
    if not isinstance(value, pin.SE3):
        raise InvalidInput(f"{name} must be a pinocchio.SE3 placement, got {type(value).__name__}")
    inverse = rigid_inverse(value.homogeneous)
    if inverse is None:
        raise InvalidInput(f"{name} must be a finite SE3 with a proper rotation matrix")
    return value.copy(), inverse
