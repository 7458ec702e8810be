r"""The damped least-squares (Levenberg-Marquardt) step of a single task, saturated at box bounds."""

from __future__ import annotations

import numpy as np

from .. import _native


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
    ``[lower, upper]`` (n,) fixed at their bound one by one, as in :func:`~redik.resolve.saturation.saturate`.
    This is the primary-only step of :func:`redik.ik`, where it runs at every
    trial; it solves the normal equations of the free joints F,

    .. math:: (J_F^T J_F + \lambda^2 I)\, dq_F = -J_F^T (r + J_S dq_S),

    by Cholesky, from ``J^T J`` and ``J^T r`` formed once, so each saturation
    costs one small factorisation. ``lambda^2`` is kept above ``1e-12 |J|_F^2``:
    far above the rounding of ``J^T J``, so the system is positive definite
    even where J loses rank, and far below any damping that changes a step.
    """
    _native.damped_step(jacobian, residual, damping, lower, upper, dq)
