r"""Saturation in the null space: the joint increment kept within box bounds, every task still exact.

SNS (Flacco, De Luca and Khatib, ICRA 2012), without its task scaling. The
bounds come from the limits (:mod:`redik.limits`): position limits turned into
bounds on dq at the current q, velocity limits, or both intersected.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .methods import resolve


@nb.njit(cache=True)
def most_critical(
    total: np.ndarray, saturated: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[int, float]:
    """The SNS choice: the free joint whose increment overshoots its bound the most.

    The overshoot is relative to the increment (one minus the scale that would
    bring the joint back to its bound), so a joint that cannot move at all
    comes first. Returns its index and the bound to fix it at, or ``(-1, 0.0)``
    when every free joint of ``total`` (n,) is within ``[lower, upper]``.
    """
    critical = -1
    worst = 0.0
    bound = 0.0
    for i in range(total.shape[0]):
        if saturated[i]:
            continue
        value = total[i]
        if value > upper[i]:
            excess, limit = value - upper[i], upper[i]
        elif value < lower[i]:
            excess, limit = lower[i] - value, lower[i]
        else:
            continue
        relative = excess / max(abs(value), excess)
        if relative > worst:
            critical, worst, bound = i, relative, limit
    return critical, bound


@nb.njit(cache=True)
def saturate(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    r""":func:`resolve` with the total increment kept within ``lower <= dq <= upper`` (n,).

    Saturation in the null space (SNS; Flacco, De Luca and Khatib, ICRA 2012),
    without its task scaling: resolve the whole stack; while the total
    increment takes a joint out of its bounds, fix the most critical joint
    (the largest excess relative to its increment) at its bound, remove its
    column from every level and move its fixed motion into the wanted
    increments, ``d <- d - J[:, i] dq_i``, then resolve again with the joints
    left. At most n rounds; infinite bounds never saturate.

    Every method then only moves the free joints: best projection, gradient
    and task priority all return minimum-norm solutions, which vanish on the
    zeroed columns. With a weighting A, the saturated joint's row and column
    of A are replaced by those of I, so the A-projections do not couple it
    back. The fixed motion is counted in the primary's increment (it is part
    of the particular solution), so every lower level still moves only in the
    null space of the levels above; ``nullities`` do not count the saturated
    joints. Returns what :func:`resolve` returns.
    """
    n = jacobians.shape[1]
    levels = dims.shape[0]
    work = jacobians
    target = wanted
    matrix = weighting
    fixed = np.zeros(n)
    saturated = np.zeros(n, dtype=np.bool_)
    count = 0
    while True:
        increments, ranks, nullities, finite = resolve(
            work, target, dims, method, matrix, weighted, damping, rtol
        )
        if not finite or count == n:
            break
        total = np.zeros(n)
        for level in range(levels):
            total += increments[level]
        critical, bound = most_critical(total, saturated, lower, upper)
        if critical < 0:
            break
        if count == 0:
            work = jacobians.copy()
            target = wanted.copy()
            if weighted:
                matrix = weighting.copy()
        for row in range(work.shape[0]):
            target[row] -= work[row, critical] * bound
            work[row, critical] = 0.0
        if weighted:
            matrix[critical, :] = 0.0
            matrix[:, critical] = 0.0
            matrix[critical, critical] = 1.0
        fixed[critical] = bound
        saturated[critical] = True
        count += 1
    if count:
        for i in range(n):
            if saturated[i]:
                # Minimum-norm solutions leave only rounding on the zeroed columns.
                for level in range(levels):
                    increments[level, i] = 0.0
                increments[0, i] = fixed[i]
        for level in range(levels):
            nullities[level] -= count
    return increments, ranks, nullities, finite
