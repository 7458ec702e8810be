r"""The SE(3) logarithm and its Jacobian, compiled, for the pose task.

:class:`~redik.PoseTask` evaluates ``log6(T^{-1} M)`` and its derivative at
every step. Pinocchio has both (``log6``, ``Jlog6``), but reaching them from
Python costs a handful of binding calls and small numpy products per step, more
than the arithmetic. These are the same functions in Pinocchio's conventions,
tested against it:

* ``log6(M) = (v, w)`` with ``M = exp6(v, w)``, linear part first;
* ``Jlog6(M)`` is the derivative of ``log6(M exp6(d))`` at ``d = 0`` (local
  perturbation), the inverse of the right Jacobian of ``exp6``.

With ``phi = |w|`` and ``J_r^{-1}(w) = I + 1/2 [w] + b(phi) [w]^2`` the
inverse right Jacobian of SO(3), ``v = J_l^{-1}(w) t`` and

.. math:: J_{log6} = \begin{bmatrix} J_r^{-1} & -J_r^{-1} Q(-v, -w) J_r^{-1} \\
          0 & J_r^{-1} \end{bmatrix},

where ``Q`` is the off-diagonal block of the left Jacobian of SE(3) (Barfoot,
*State Estimation for Robotics*, eq. 7.86). Every coefficient switches to its
Taylor series at small angles, where the closed forms lose digits: ``b(phi)``
and ``phi / (2 sin phi)`` below 0.1 rad, the three coefficients of ``Q``
below 0.5 rad (six terms each, exact to rounding there); within 1e-3 of pi the
rotation axis comes from the symmetric part of R, where its skew part
vanishes. The arithmetic is in C++ (``native/lie.hpp``).

**Why fused.** ``python -m redik.benchmarks.lie`` times :func:`pose_error`
against Pinocchio's own calls for the same residual and Jacobian (an ``SE3``
product, ``log6``, ``Jlog6`` and ``getFrameJacobian(LOCAL)``), interleaved: on
2026-12-16, on the 2-core Xeon VM of the README's performance section, 1.11 us
against 2.99 us (2.7x; 3.1x to 3.9x in repeated runs), the results equal to
2.2e-16. The gain holds, so the fused call stays.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .. import _native
from ..errors import InvalidInput


def log3(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector w (3,) with ``rotation = exp3(w)``, |w| in [0, pi]."""
    return _native.log3(rotation)


def log6_and_jacobian(placement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``log6`` (6,) and ``Jlog6`` (6, 6) of a homogeneous transform (4, 4).

    Written with 3x3 scratch matrices rather than array expressions: at this
    size temporaries would cost more than the arithmetic.
    """
    return _native.log6_and_jacobian(placement)


def pose_error(
    target_inverse: np.ndarray,
    placement: np.ndarray,
    jacobian_world: np.ndarray,
    residual: np.ndarray,
    jacobian: np.ndarray,
) -> None:
    """Residual ``log6(T^{-1} M)`` and Jacobian ``Jlog6(T^{-1} M) J_local`` into the outputs.

    ``jacobian_world`` (6, n) is the frame Jacobian with world-aligned axes;
    the local one is its rows rotated by ``R^T``, done here so that a pose
    task and a torque task on one frame share a single Jacobian.
    """
    _native.pose_error(target_inverse, placement, jacobian_world, residual, jacobian)


def pose_residual_rate(
    target_inverse: np.ndarray, placement: np.ndarray, velocity: np.ndarray, rate: np.ndarray
) -> None:
    r"""How fast ``log6(T^{-1} M)`` changes (6,) when the target T moves and M stays, into ``rate``.

    ``velocity`` (6,) is the target's ``(dp_T/dt, w_T)``, both in the axes of
    the frame that T and M are expressed in. With ``E = T^{-1} M``, ``dE/dt =
    E [xi]`` where ``xi`` is minus the target's motion seen from M, so

    .. math:: \dot r = -J_{log6}(E) \begin{bmatrix} R_M^T (\dot p_T + w_T \times (p_M - p_T)) \\
              R_M^T w_T \end{bmatrix}.
    """
    _native.pose_residual_rate(target_inverse, placement, velocity, rate)


def rigid_inverse(placement: np.ndarray, inverse: np.ndarray) -> bool:
    """Write the inverse of a homogeneous transform (4, 4) into ``inverse``; whether it is a proper one.

    Proper means finite, with a rotation block R such that ``R^T R = I``
    (``np.allclose``'s default tolerances, atol 1e-9) and ``det R > 0``.
    """
    return bool(_native.rigid_inverse(placement, inverse))


def checked_placement(value: object, name: str = "target") -> tuple[pin.SE3, np.ndarray]:
    """A copy of a placement and its inverse (4, 4), checked to be a finite proper SE3.

    Raises:
        InvalidInput: ``value`` is not a ``pinocchio.SE3``, or not a finite one
            with a rotation matrix.
    """
    if not isinstance(value, pin.SE3):
        raise InvalidInput(f"{name} must be a pinocchio.SE3 placement, got {type(value).__name__}")
    inverse = np.empty((4, 4))
    if not rigid_inverse(value.homogeneous, inverse):
        raise InvalidInput(f"{name} must be a finite SE3 with a proper rotation matrix")
    return value.copy(), inverse
