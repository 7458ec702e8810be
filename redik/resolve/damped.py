r"""The damped least-squares (Levenberg-Marquardt) step of a single task, saturated at box bounds.

[`damped_step`][redik.resolve.damped.damped_step] writes the minimiser of ``|J dq + r|^2 + lambda^2 |dq|^2``
for ``J`` (m, n) and ``r`` (m,), with the joints that would leave the box
fixed at their bound one by one, as in [`saturation`][redik.resolve.saturation]. With
S the saturated joints, F the free ones and ``e = r + J_S dq_S``, each round
solves the normal equations of F in the smaller of their two forms, which
give the same step:

$$
dq_F = -J_F^T (J_F J_F^T + \lambda^2 I)^{-1} e
     = -(J_F^T J_F + \lambda^2 I)^{-1} J_F^T e,
$$

the first, (m, m), while at least m joints are free, the second, (|F|, |F|),
once fewer are; both by Cholesky. The (m, m) system is formed once from every
joint, and each joint that saturates leaves it as a rank-one term, so a
saturation costs one small factorisation; for a point (m = 3) or a pose
(m = 6) its size is fixed at compile time and nothing is allocated.
``lambda^2`` is kept above ``1e-12 |J|_F^2``: far above the rounding of the
products, so either system is positive definite even where J loses rank, and
far below any damping that changes a step.
"""

from __future__ import annotations

from .._native.resolve import damped_step

__all__ = ["damped_step"]
