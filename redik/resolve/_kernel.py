"""The per-iteration kernel of every solver: task residuals in, joint increments and a summary out.

One compiled call per iteration (and one per batch of iterations), so that a
step crosses from Python into compiled code once. The summary (4, k) holds one
column per level; its rows are named by :data:`RESIDUAL_NORM`, :data:`COST`,
:data:`RANK` and :data:`NULLITY`.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from . import linalg
from .methods import resolve
from .saturation import saturate

RESIDUAL_NORM = 0
"""Summary row: the norm of each level's residual."""
COST = 1
"""Summary row: each level's cost 1/2 s^T W s."""
RANK = 2
"""Summary row: the rank of each level's Jacobian in the null space of the levels above."""
NULLITY = 3
"""Summary row: the redundancy left after each level (row 0 is D, eq. (13))."""
SUMMARY_ROWS = 4


@nb.njit(cache=True)
def iteration(
    jacobians: np.ndarray,
    residuals: np.ndarray,
    weights: np.ndarray,
    dims: np.ndarray,
    gains: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
    limited: bool,
    lower: np.ndarray,
    upper: np.ndarray,
    increments: np.ndarray,
    summary: np.ndarray,
) -> float:
    """One iteration of the solver from task residuals, in a single compiled call.

    The wanted increments follow the paper's sign convention: the primary
    gets ``dp = -kp r_P`` and each lower level ``ds = -ks W s``, the negative
    gradient of its cost ``c = 1/2 s^T W s``. When ``limited``, the total
    increment stays within ``lower <= dq <= upper`` (n,) by :func:`saturate`;
    otherwise the bounds are not read.

    Writes the total increment into ``increments[0]`` and level ``i``'s into
    ``increments[i + 1]`` (``increments`` is (k + 1, n)); ``summary`` (4, k)
    receives each level's residual norm, cost, rank and the nullity left
    after it. Returns the norm of the total increment, NaN if any increment
    is not finite. Writing into the caller's buffers is what keeps a solver
    iteration free of allocations on the Python side.
    """
    levels = dims.shape[0]
    wanted = np.empty(residuals.shape[0])
    start = 0
    for level in range(levels):
        norm2 = 0.0
        cost = 0.0
        for row in range(start, start + dims[level]):
            value = residuals[row]
            weighted_value = weights[row] * value
            norm2 += value * value
            cost += 0.5 * value * weighted_value
            wanted[row] = -gains[level] * (value if level == 0 else weighted_value)
        summary[RESIDUAL_NORM, level] = np.sqrt(norm2)
        summary[COST, level] = cost
        start += dims[level]
    if limited:
        levels_dq, ranks, nullities, finite = saturate(
            jacobians, wanted, dims, method, weighting, weighted, damping, rtol, lower, upper
        )
    else:
        levels_dq, ranks, nullities, finite = resolve(
            jacobians, wanted, dims, method, weighting, weighted, damping, rtol
        )
    increments[0] = 0.0
    for level in range(levels):
        increments[level + 1] = levels_dq[level]
        increments[0] += levels_dq[level]
        summary[RANK, level] = ranks[level]
        summary[NULLITY, level] = nullities[level]
    if not finite:
        return np.nan
    return linalg.norm(increments[0])


@nb.njit(cache=True, parallel=True)
def iteration_batch(
    jacobians: np.ndarray,
    residuals: np.ndarray,
    weights: np.ndarray,
    dims: np.ndarray,
    gains: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
    limited: bool,
    lower: np.ndarray,
    upper: np.ndarray,
    increments: np.ndarray,
    summary: np.ndarray,
    active: np.ndarray,
    step_norms: np.ndarray,
) -> None:
    """:func:`iteration` for every active problem of a batch, in parallel threads.

    Every array gains a leading batch axis (B, ...) except ``weights``,
    ``dims`` and ``gains``, shared by the batch; ``weighting`` is (B, n, n)
    or (B, 0, 0) unweighted. Each problem runs the very same compiled
    :func:`iteration`, so a batch gives bit for bit the results of the
    single path. ``step_norms`` (B,) receives what :func:`iteration` returns.
    """
    for problem in nb.prange(jacobians.shape[0]):
        if active[problem]:
            step_norms[problem] = iteration(
                jacobians[problem], residuals[problem], weights, dims, gains, method,
                weighting[problem], weighted, damping, rtol, limited, lower[problem],
                upper[problem], increments[problem], summary[problem],
            )  # fmt: skip
