r"""The damped least-squares (Levenberg-Marquardt) step of a single task, saturated at box bounds.

[`damped_step`][redik.resolve.damped.damped_step] writes the minimiser of ``|J dq + r|^2 + lambda^2 |dq|^2``
for ``J`` (m, n) and ``r`` (m,), with the joints that would leave the box
fixed at their bound one by one, as in [`saturation`][redik.resolve.saturation]. It
solves the normal equations of the free joints F,

$$
(J_F^T J_F + \lambda^2 I)\, dq_F = -J_F^T (r + J_S dq_S),
$$

by Cholesky, from ``J^T J`` and ``J^T r`` formed once, so each saturation
costs one small factorisation. ``lambda^2`` is kept above ``1e-12 |J|_F^2``:
far above the rounding of ``J^T J``, so the system is positive definite even
where J loses rank, and far below any damping that changes a step.
"""

from __future__ import annotations

from .._native.resolve import damped_step

__all__ = ["damped_step"]
