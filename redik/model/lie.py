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
Taylor series at small angles, where the closed forms lose digits.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pinocchio as pin

from ..errors import InvalidInput

# Below these angles the closed forms lose digits to cancellation: use series.
_SERIES_BELOW = 0.5
_SMALL = 0.1
# Within this of pi, the rotation axis comes from the symmetric part of R.
_NEAR_PI = 1e-3


@nb.njit(cache=True)
def _series(phi2: float, kind: int) -> float:
    """Taylor series of the small-angle coefficients in phi^2 (6 terms, exact to rounding below 0.5)."""
    total = 0.0
    power = 1.0
    for k in range(6):
        if kind == 0:  # (phi - sin phi) / phi^3 = sum (-1)^k phi^2k / (2k + 3)!
            term = 1.0 / math.gamma(2 * k + 4)
        elif kind == 1:  # (phi^2 + 2 cos phi - 2) / (2 phi^4) = sum (-1)^k phi^2k / (2k + 4)!
            term = 1.0 / math.gamma(2 * k + 5)
        else:  # (2 phi - 3 sin phi + phi cos phi) / (2 phi^5) = sum (-1)^k (k + 1) phi^2k / (2k + 5)!
            term = (k + 1) / math.gamma(2 * k + 6)
        total += term * power if k % 2 == 0 else -term * power
        power *= phi2
    return total


@nb.njit(cache=True)
def _inverse_coefficient(phi: float) -> float:
    """b(phi) = 1/phi^2 - (1 + cos phi) / (2 phi sin phi), of J_r^{-1} and J_l^{-1} of SO(3)."""
    if phi < _SMALL:
        phi2 = phi * phi
        return 1.0 / 12.0 + phi2 * (1.0 / 720.0 + phi2 * (1.0 / 30240.0 + phi2 / 1209600.0))
    return 1.0 / (phi * phi) - 1.0 / (2.0 * phi * math.tan(0.5 * phi))


@nb.njit(cache=True)
def log3(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector w (3,) with ``rotation = exp3(w)``, |w| in [0, pi]."""
    vee = np.empty(3)
    vee[0] = rotation[2, 1] - rotation[1, 2]
    vee[1] = rotation[0, 2] - rotation[2, 0]
    vee[2] = rotation[1, 0] - rotation[0, 1]
    sine2 = math.sqrt(vee[0] * vee[0] + vee[1] * vee[1] + vee[2] * vee[2])  # 2 sin(phi)
    cosine = 0.5 * (rotation[0, 0] + rotation[1, 1] + rotation[2, 2] - 1.0)
    phi = math.atan2(0.5 * sine2, cosine)
    if phi < _SMALL:
        # phi / (2 sin phi) = 1/2 + phi^2/12 + 7 phi^4/720 + 31 phi^6/30240 + 127 phi^8/1209600
        phi2 = phi * phi
        factor = 0.5 + phi2 * (
            1.0 / 12.0 + phi2 * (7.0 / 720.0 + phi2 * (31.0 / 30240.0 + phi2 * 127.0 / 1209600.0))
        )
        return factor * vee
    if math.pi - phi > _NEAR_PI:
        return (phi / sine2) * vee
    # Near pi, vee ~ 0: R + R^T - 2 cos(phi) I = 2 (1 - cos(phi)) n n^T gives the axis,
    # from its largest diagonal entry, and vee its sign.
    axis = np.empty(3)
    scale = 1.0 - cosine
    pivot = 0
    for i in range(1, 3):
        if rotation[i, i] > rotation[pivot, pivot]:
            pivot = i
    axis[pivot] = math.sqrt(max(rotation[pivot, pivot] - cosine, 0.0) / scale)
    for i in range(3):
        if i != pivot:
            axis[i] = 0.5 * (rotation[i, pivot] + rotation[pivot, i]) / (scale * axis[pivot])
    if axis[0] * vee[0] + axis[1] * vee[1] + axis[2] * vee[2] < 0.0:
        axis = -axis
    return phi * axis


@nb.njit(cache=True)
def _hat(x: np.ndarray, out: np.ndarray) -> None:
    out[0, 0] = out[1, 1] = out[2, 2] = 0.0
    out[0, 1] = -x[2]
    out[0, 2] = x[1]
    out[1, 0] = x[2]
    out[1, 2] = -x[0]
    out[2, 0] = -x[1]
    out[2, 1] = x[0]


@nb.njit(cache=True)
def _mul3(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@nb.njit(cache=True)
def _mul4(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((4, 4))
    for i in range(4):
        for p in range(4):
            aip = a[i, p]
            if aip != 0.0:
                for j in range(4):
                    out[i, j] += aip * b[p, j]
    return out


@nb.njit(cache=True)
def _so3_inverse_jacobian(w: np.ndarray, b: float, sign: float, out: np.ndarray) -> None:
    """``I + sign/2 [w] + b [w]^2`` (right inverse for sign +1, left for -1), via [w]^2 = w w^T - |w|^2 I."""
    phi2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    for i in range(3):
        for j in range(3):
            out[i, j] = b * w[i] * w[j]
        out[i, i] += 1.0 - b * phi2
    half = 0.5 * sign
    out[0, 1] -= half * w[2]
    out[0, 2] += half * w[1]
    out[1, 0] += half * w[2]
    out[1, 2] -= half * w[0]
    out[2, 0] -= half * w[1]
    out[2, 1] += half * w[0]


@nb.njit(cache=True)
def log6_and_jacobian(placement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``log6`` (6,) and ``Jlog6`` (6, 6) of a homogeneous transform (4, 4).

    Written with 3x3 scratch matrices rather than array expressions: at this
    size the temporaries would cost more than the arithmetic.
    """
    w = log3(placement[:3, :3])
    phi2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    phi = math.sqrt(phi2)
    b = _inverse_coefficient(phi)
    scratch = np.empty((13, 3, 3))
    left_inverse, right_inverse, w_hat, v_hat, q = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    wv, vw, wvw, wwv = scratch[5], scratch[6], scratch[7], scratch[8]
    vww, wvww, wwvw, product = scratch[9], scratch[10], scratch[11], scratch[12]
    # t = J_l(w) v  =>  v = J_l^{-1}(w) t.
    _so3_inverse_jacobian(w, b, -1.0, left_inverse)
    _so3_inverse_jacobian(w, b, 1.0, right_inverse)
    twist = np.empty(6)
    for i in range(3):
        twist[i] = (
            left_inverse[i, 0] * placement[0, 3]
            + left_inverse[i, 1] * placement[1, 3]
            + left_inverse[i, 2] * placement[2, 3]
        )
        twist[3 + i] = w[i]
    if phi < _SERIES_BELOW:
        a1, a2, a3 = _series(phi2, 0), _series(phi2, 1), _series(phi2, 2)
    else:
        sine, cosine = math.sin(phi), math.cos(phi)
        a1 = (phi - sine) / (phi2 * phi)
        a2 = (phi2 + 2.0 * cosine - 2.0) / (2.0 * phi2 * phi2)
        a3 = (2.0 * phi - 3.0 * sine + phi * cosine) / (2.0 * phi2 * phi2 * phi)
    _hat(w, w_hat)
    _hat(twist[:3], v_hat)
    _mul3(w_hat, v_hat, wv)
    _mul3(v_hat, w_hat, vw)
    _mul3(wv, w_hat, wvw)
    _mul3(w_hat, wv, wwv)
    _mul3(vw, w_hat, vww)
    _mul3(wvw, w_hat, wvww)
    _mul3(w_hat, wvw, wwvw)
    # Q(-v, -w) of Barfoot's left Jacobian: its terms of odd degree in (v, w) change sign.
    for i in range(3):
        for j in range(3):
            q[i, j] = (
                -0.5 * v_hat[i, j]
                + a1 * (wv[i, j] + vw[i, j] - wvw[i, j])
                - a2 * (wwv[i, j] + vww[i, j] - 3.0 * wvw[i, j])
                + a3 * (wvww[i, j] + wwvw[i, j])
            )
    _mul3(right_inverse, q, product)
    _mul3(product, right_inverse, q)
    jacobian = np.zeros((6, 6))
    for i in range(3):
        for j in range(3):
            jacobian[i, j] = right_inverse[i, j]
            jacobian[3 + i, 3 + j] = right_inverse[i, j]
            jacobian[i, 3 + j] = -q[i, j]
    return twist, jacobian


@nb.njit(cache=True)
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
    twist, jlog = log6_and_jacobian(_mul4(target_inverse, placement))
    residual[:] = twist
    # (Jlog6 diag(R^T, R^T)) J_world, with Jlog6 block upper triangular.
    rotated = np.zeros((6, 6))
    for i in range(6):
        for block in range(3 if i >= 3 else 0, 6, 3):
            for j in range(3):
                acc = 0.0
                for k in range(3):
                    acc += jlog[i, block + k] * placement[j, k]
                rotated[i, block + j] = acc
    for i in range(6):
        for j in range(jacobian_world.shape[1]):
            acc = 0.0
            for k in range(3 if i >= 3 else 0, 6):
                acc += rotated[i, k] * jacobian_world[k, j]
            jacobian[i, j] = acc


@nb.njit(cache=True)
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
    _, jlog = log6_and_jacobian(_mul4(target_inverse, placement))
    # p_T = -R_T (R_T^T p_T), from the inverse's blocks.
    seen = np.empty(6)
    for i in range(3):
        target_translation = -(
            target_inverse[0, i] * target_inverse[0, 3]
            + target_inverse[1, i] * target_inverse[1, 3]
            + target_inverse[2, i] * target_inverse[2, 3]
        )
        seen[i] = placement[i, 3] - target_translation
    w = velocity[3:]
    point = np.empty(3)
    point[0] = velocity[0] + w[1] * seen[2] - w[2] * seen[1]
    point[1] = velocity[1] + w[2] * seen[0] - w[0] * seen[2]
    point[2] = velocity[2] + w[0] * seen[1] - w[1] * seen[0]
    for i in range(3):
        seen[i] = placement[0, i] * point[0] + placement[1, i] * point[1] + placement[2, i] * point[2]
        seen[3 + i] = placement[0, i] * w[0] + placement[1, i] * w[1] + placement[2, i] * w[2]
    for i in range(6):
        acc = 0.0
        for k in range(6):
            acc += jlog[i, k] * seen[k]
        rate[i] = -acc


@nb.njit(cache=True)
def rigid_inverse(placement: np.ndarray, inverse: np.ndarray) -> bool:
    """Write the inverse of a homogeneous transform (4, 4) into ``inverse``; whether it is a proper one.

    Proper means finite, with a rotation block R such that ``R^T R = I``
    (``np.allclose``'s default tolerances, atol 1e-9) and ``det R > 0``.
    """
    for i in range(4):
        for j in range(4):
            if not math.isfinite(placement[i, j]):
                return False
    for i in range(3):
        for j in range(3):
            dot = placement[0, i] * placement[0, j] + placement[1, i] * placement[1, j]
            dot += placement[2, i] * placement[2, j]
            expected = 1.0 if i == j else 0.0
            if abs(dot - expected) > 1e-9 + 1e-5 * expected:
                return False
    r = placement
    determinant = (
        r[0, 0] * (r[1, 1] * r[2, 2] - r[1, 2] * r[2, 1])
        - r[0, 1] * (r[1, 0] * r[2, 2] - r[1, 2] * r[2, 0])
        + r[0, 2] * (r[1, 0] * r[2, 1] - r[1, 1] * r[2, 0])
    )
    if not determinant > 0.0:
        return False
    for i in range(3):
        acc = 0.0
        for j in range(3):
            inverse[i, j] = placement[j, i]
            acc -= placement[j, i] * placement[j, 3]
        inverse[i, 3] = acc
        inverse[3, i] = 0.0
    inverse[3, 3] = 1.0
    return True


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
