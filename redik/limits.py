"""Joint position limits seen from the tangent space, compiled with numba.

:attr:`Robot.lower <redik.robot.Robot.lower>` and ``upper`` bound the
configuration coordinates q (nq,), while a step dq lives in the tangent space
(nv,). For revolute and prismatic joints one q coordinate moves one-for-one
with one dq coordinate; :func:`limit_index` records that correspondence. The
other joints (continuous, spherical, free-flyer) have no position limit, and
their tangent coordinates are unbounded. A revolute joint whose range spans a
full turn (:func:`periodic_mask`) can instead be wrapped back into its range
by whole turns (:func:`wrap`), which moves no frame.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pinocchio as pin


def limit_index(model: pin.Model, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """For each tangent coordinate, the q coordinate whose limits bound it, or -1.

    Returns an integer array (nv,). Entry ``v`` is ``-1`` when the joint has no
    position limit on that coordinate (continuous and free-flyer joints, or an
    infinite limit), so the step along it is unbounded.
    """
    index = np.full(model.nv, -1, dtype=np.int64)
    for joint in model.joints[1:]:
        if joint.nq != joint.nv:
            continue
        for offset in range(joint.nv):
            coordinate = joint.idx_q + offset
            if np.isfinite(lower[coordinate]) or np.isfinite(upper[coordinate]):
                index[joint.idx_v + offset] = coordinate
    return index


@nb.njit(cache=True)
def tangent_bounds(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    index: np.ndarray,
    step_lower: np.ndarray,
    step_upper: np.ndarray,
) -> None:
    """Write the bounds on a step dq (nv,) that keep ``q (+) dq`` within the limits.

    ``step_lower[v] = lower[i] - q[i]`` and ``step_upper[v] = upper[i] - q[i]``
    with ``i = index[v]``; ``-inf`` and ``inf`` where ``index[v] < 0``.
    """
    for v in range(index.shape[0]):
        i = index[v]
        if i < 0:
            step_lower[v] = -np.inf
            step_upper[v] = np.inf
        else:
            step_lower[v] = lower[i] - q[i]
            step_upper[v] = upper[i] - q[i]


@nb.njit(cache=True)
def clamp(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """Clip q (nq,) into ``[lower, upper]`` in place.

    After a saturated step this only removes the last rounding error of
    ``q + (upper - q)``; the infinite bounds of unlimited coordinates never act.
    """
    for i in range(q.shape[0]):
        if q[i] < lower[i]:
            q[i] = lower[i]
        elif q[i] > upper[i]:
            q[i] = upper[i]


_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}


def periodic_mask(model: pin.Model, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Which q coordinates (nq,) are revolute joints whose range spans a full turn or more.

    Such a joint reaches every angle, and the forward kinematics does not
    change when it turns by 2 pi: its limits constrain the representation of
    the angle, not the arm's motion. :func:`wrap` exploits this.
    """
    mask = np.zeros(model.nq, dtype=np.bool_)
    for joint in model.joints[1:]:
        if joint.shortname() in _REVOLUTE:
            i = joint.idx_q
            mask[i] = bool(upper[i] - lower[i] >= 2.0 * np.pi)
    return mask


@nb.njit(cache=True)
def wrap(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> None:
    """Bring q (nq,) within ``[lower, upper]`` in place: by whole turns where ``periodic``, else by clipping.

    A full turn leaves every frame where it was, so a periodic joint pushed
    past one limit reappears inside the range from the other side instead of
    being stopped; the other coordinates are clipped as by :func:`clamp`.
    """
    turn = 2.0 * np.pi
    for i in range(q.shape[0]):
        if periodic[i]:
            if q[i] > upper[i]:
                q[i] -= turn * math.ceil((q[i] - upper[i]) / turn)
            elif q[i] < lower[i]:
                q[i] += turn * math.ceil((lower[i] - q[i]) / turn)
        if q[i] < lower[i]:
            q[i] = lower[i]
        elif q[i] > upper[i]:
            q[i] = upper[i]
