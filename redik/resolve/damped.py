r"""The damped least-squares (Levenberg-Marquardt) step of a single task, saturated at box bounds."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .saturation import most_critical


@nb.njit(cache=True)
def damped_step(
    jacobian: np.ndarray,
    residual: np.ndarray,
    damping: float,
    lower: np.ndarray,
    upper: np.ndarray,
    dq: np.ndarray,
) -> None:
    r"""Levenberg-Marquardt step of a single task, saturated at the bounds of dq.

    Writes into ``dq`` (n,) the minimiser of ``|J dq + r|^2 + damping^2 |dq|^2``
    for ``J`` (m, n) and ``r`` (m,), with the joints that would leave
    ``[lower, upper]`` (n,) fixed at their bound one by one, as in :func:`saturate`.
    This is the primary-only step of :func:`redik.ik`, where it runs at every
    trial; it solves the normal equations of the free joints F,

    .. math:: (J_F^T J_F + \lambda^2 I)\, dq_F = -J_F^T (r + J_S dq_S),

    by Cholesky, from ``J^T J`` and ``J^T r`` formed once, so each saturation
    costs one small factorisation. ``lambda^2`` is kept above ``1e-12 |J|_F^2``:
    far above the rounding of ``J^T J``, so the system is positive definite
    even where J loses rank, and far below any damping that changes a step.
    """
    m, n = jacobian.shape
    gram = np.zeros((n, n))
    gradient = np.zeros(n)
    trace = 0.0
    for i in range(n):
        for j in range(i, n):
            acc = 0.0
            for a in range(m):
                acc += jacobian[a, i] * jacobian[a, j]
            gram[i, j] = acc
            gram[j, i] = acc
        trace += gram[i, i]
        acc = 0.0
        for a in range(m):
            acc += jacobian[a, i] * residual[a]
        gradient[i] = acc
    dq[:] = 0.0
    if trace == 0.0:
        return  # J = 0: no joint moves the task
    shift = max(damping * damping, 1e-12 * trace)
    saturated = np.zeros(n, dtype=np.bool_)
    free = np.arange(n)
    low = np.zeros((n, n))
    rhs = np.zeros(n)
    for _ in range(n + 1):
        count = 0
        for i in range(n):
            if not saturated[i]:
                free[count] = i
                count += 1
        # Cholesky of the free block, then the two triangular solves, in place.
        for p in range(count):
            i = free[p]
            acc = -gradient[i]
            for j in range(n):
                if saturated[j]:
                    acc -= gram[i, j] * dq[j]
            rhs[p] = acc
            for c in range(p + 1):
                value = gram[i, free[c]] + (shift if c == p else 0.0)
                for k in range(c):
                    value -= low[p, k] * low[c, k]
                low[p, c] = math.sqrt(value) if c == p else value / low[c, c]
        for p in range(count):
            acc = rhs[p]
            for k in range(p):
                acc -= low[p, k] * rhs[k]
            rhs[p] = acc / low[p, p]
        for p in range(count - 1, -1, -1):
            acc = rhs[p]
            for k in range(p + 1, count):
                acc -= low[k, p] * rhs[k]
            rhs[p] = acc / low[p, p]
        for p in range(count):
            dq[free[p]] = rhs[p]
        critical, bound = most_critical(dq, saturated, lower, upper)
        if critical < 0:
            return
        saturated[critical] = True
        dq[critical] = bound
