r"""Saturation in the null space: the joint increment kept within box bounds, every task still exact.

SNS (Flacco, De Luca and Khatib, ICRA 2012), without its task scaling. The
bounds come from the limits (:mod:`redik.limits`): position limits turned into
bounds on dq at the current q, velocity limits, or both intersected.
"""

from __future__ import annotations

import numpy as np

from .. import _native


def most_critical(
    total: np.ndarray, saturated: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[int, float]:
    """The SNS choice: the free joint whose increment overshoots its bound the most.

    The overshoot is relative to the increment (one minus the scale that would
    bring the joint back to its bound), so a joint that cannot move at all
    comes first. Returns its index and the bound to fix it at, or ``(-1, 0.0)``
    when every free joint of ``total`` (n,) is within ``[lower, upper]``.
    """
    return _native.most_critical(total, saturated, lower, upper)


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
    r"""``resolve`` (:mod:`~redik.resolve.methods`) with the total increment kept in ``[lower, upper]`` (n,).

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
    joints. Returns what :func:`~redik.resolve.methods.resolve` returns. The
    solvers' kernel (:mod:`redik.resolve._kernel`) also reports which joints
    were saturated.
    """
    return _native.saturate(jacobians, wanted, dims, method, weighting, weighted, damping, rtol, lower, upper)
