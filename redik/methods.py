r"""Redundancy resolution: matrices in, joint increments out.

This module is pure linear algebra (no Pinocchio). A *level* is a task
Jacobian ``J`` (l, n) with a wanted task increment ``d`` (l,). Level 0 is the
primary task, met through the weighted pseudoinverse, eq. (3):

.. math:: dq_P = J_{PA}^+ dp, \qquad J_{PA}^+ = A^{-1} J_P^T (J_P A^{-1} J_P^T)^{-1}.

Every later level moves only in the null space of all the levels above it.
Three ways to do that are implemented side by side:

``"best"`` -- the paper's best projection, eqs. (24)/(25)/(29).
    The paper writes ``dq_N = J_S^+ U U^T (ds - ds_P)``, where the columns of
    ``U`` are the principal axes of the secondary manipulability ellipsoid.
    That vector lies in the null space of ``J_P`` only when ``J_S`` is square
    and invertible. redik uses the form that is exact for every shape and
    rank: with ``Z`` an orthonormal basis of the null space,

    .. math:: dq_N = Z (J_S Z)^+ (ds - J_S dq_P).

    Its image is ``J_S dq_N = U U^T (ds - ds_P)`` because ``(J_S Z)(J_S Z)^+``
    is the orthogonal projector onto the range of ``J_S Z``, which is the span
    of ``u_A1 .. u_AD``. It is the shortest such increment, it never depends
    on the weighting ``A`` (eq. (26)), and it reduces to the paper's formula
    when ``J_S`` is invertible. The projector needs *a* basis of that range,
    not its eigenvectors, so the eigenvector computation the paper calls its
    "major criticism" is replaced by one small QR.
``"gradient"`` -- standard gradient projection, eq. (28).
    ``dq_N = N_PA J_S^+ ds``: the wanted increment is mapped to joint space
    first and projected afterwards, which may distort it.
``"priority"`` -- task priority, eq. (16).
    ``dq_N = N_PA (J_S N_PA)^+ (ds - J_S dq_P)``, computed literally.

With ``A = I`` task priority and best projection are the same formula; for
any ``A`` they coincide whenever ``J_S Z`` has full column rank. They differ
only when ``A != I`` and the lower level cannot use all the redundancy (for
example a scalar cost, l = 1 < D): task priority then returns the
``A``-distorted increment, best projection the shortest one.

Typos of the printed paper, corrected here: eqs. (25) and (29) subtract
``J_PA^+ dp`` (a joint-space vector) from a secondary-space vector; the
dimensionally right term is ``ds_P = J_S dq_P``, eq. (15). Eq. (12) prints
``J_PA`` where ``J_P`` is meant: ``N_PA = I - J_PA^+ J_P``.

Rank decisions use the column-pivoted QR of each level's matrix: a pivot
``|R_ii| <= rtol * ||J||_F`` counts as zero, so the redundancy
``D = n - rank(J_P)`` (eq. (13)) follows the configuration through
singularities and no increment is ever infinite. ``damping`` (lambda) turns
every pseudoinverse into damped least squares,
``argmin |J x - d|^2 + lambda^2 |x|^2``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from . import linalg

#: Names accepted by ``method=``, in the order the paper introduces them.
METHODS: tuple[str, ...] = ("priority", "best", "gradient")
_BEST = 0
_GRADIENT = 1
_PRIORITY = 2
METHOD_CODES: dict[str, int] = {"best": _BEST, "gradient": _GRADIENT, "priority": _PRIORITY}

#: Relative rank tolerance: pivots at most ``RTOL * ||J||_F`` count as zero.
RTOL: float = 1e-10


@nb.njit(cache=True)
def null_projector(null: np.ndarray, weighting: np.ndarray, weighted: bool) -> np.ndarray:
    r"""The null-space projector ``N_PA`` of eq. (12), from a null-space basis.

    ``null`` (n, D) is an orthonormal basis of the null space of ``J_P``.
    Without weighting ``N = Z Z^T``. With ``A`` (n, n) it is the oblique
    projector ``N_PA = I - J_PA^+ J_P = Z (Z^T A Z)^{-1} Z^T A``: same range,
    kernel ``A^{-1} range(J_P^T)``.
    """
    if not weighted:
        return linalg.matmul(null, null.T.copy())
    a_null = linalg.matmul(weighting, null)
    gram = linalg.matmul(null.T.copy(), a_null)
    return linalg.matmul(null, linalg.cholesky_solve(gram, a_null.T.copy()))


@nb.njit(cache=True)
def best_projection(
    jacobian: np.ndarray, null: np.ndarray, wanted: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]:
    r"""Best projection of a wanted increment into the null space, eq. (24).

    ``jacobian`` (l, n) is ``J_S``, ``null`` (n, D) an orthonormal basis of the
    null space of the levels above, ``wanted`` (l,) is ``ds - ds_P``. Returns
    ``dq_N = Z (J_S Z)^+ wanted`` (n,), the basis ``Z'`` of what is left of
    the null space for the levels below, and ``rank(J_S Z)``.
    """
    reduced = linalg.matmul(jacobian, null)
    coordinates, reduced_null, rank = linalg.least_squares(reduced, wanted, damping, tol)
    return linalg.matvec(null, coordinates), linalg.matmul(null, reduced_null), rank


@nb.njit(cache=True)
def resolve(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Joint increment of each level of a priority stack.

    ``jacobians`` (L, n) stacks the level Jacobians, ``wanted`` (L,) their
    wanted increments (dp, ds, ...), ``dims`` (k,) the level sizes. Returns
    ``increments`` (k, n); ``ranks`` (k,), the rank of each level's Jacobian
    restricted to the null space of the levels above (the dimension of what
    that level can reach, whatever the method); ``nullities`` (k,), the
    redundancy left after each level, ``nullities[0]`` being D of eq. (13);
    and whether every increment is finite.
    """
    n = jacobians.shape[1]
    levels = dims.shape[0]
    increments = np.zeros((levels, n))
    ranks = np.zeros(levels, dtype=np.int64)
    nullities = np.zeros(levels, dtype=np.int64)
    total = np.zeros(n)
    null = np.empty((n, 0))  # replaced by the primary's null space at level 0
    start = 0
    for level in range(levels):
        stop = start + dims[level]
        jacobian = jacobians[start:stop]
        target = wanted[start:stop]
        start = stop
        tol = rtol * linalg.frobenius(jacobian)
        if level == 0:
            dq, null, rank = linalg.least_squares(jacobian, target, damping, tol)
            if weighted and null.shape[1] > 0:
                # The weighted pseudoinverse solution is the A-shortest vector
                # with the same image: remove its A-projection on the null space.
                dq = dq - linalg.matvec(null_projector(null, weighting, True), dq)
        elif method == _BEST:
            remaining = linalg.residual(target, jacobian, total)
            dq, null, rank = best_projection(jacobian, null, remaining, damping, tol)
        else:
            projector = null_projector(null, weighting, weighted)
            if method == _GRADIENT:
                joint_wanted, _, _ = linalg.least_squares(jacobian, target, damping, tol)
                dq = linalg.matvec(projector, joint_wanted)
            else:
                remaining = linalg.residual(target, jacobian, total)
                projected = linalg.matmul(jacobian, projector)
                coordinates, _, _ = linalg.least_squares(projected, remaining, damping, tol)
                dq = linalg.matvec(projector, coordinates)
            # The null space left for the levels below, and this level's rank
            # in the same sense as for best projection: rank(J Z).
            q_factor, _, _, rank = linalg.rank_revealing(linalg.matmul(jacobian, null), tol)
            null = linalg.matmul(null, q_factor[:, rank:].copy())
        increments[level] = dq
        total += dq
        ranks[level] = rank
        nullities[level] = null.shape[1]
    return increments, ranks, nullities, linalg.all_finite(increments)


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


@nb.njit(cache=True)
def primary_decomposition(
    jacobian: np.ndarray, weighting: np.ndarray, weighted: bool, damping: float, rtol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J_PA^+`` (n, m), an orthonormal null basis ``Z`` (n, D) and ``N_PA`` (n, n).

    The three matrices the paper builds on, from the same one decomposition of
    ``J_P`` that :func:`resolve` uses; for analysis and tests, not the step.
    """
    m, n = jacobian.shape
    q, r_factor, perm, rank = linalg.rank_revealing(jacobian, rtol * linalg.frobenius(jacobian))
    null = q[:, rank:].copy()
    projector = null_projector(null, weighting, weighted)
    pseudoinverse = np.zeros((n, m))
    for column in range(m):
        unit = np.zeros(m)
        unit[column] = 1.0
        x = linalg.min_norm_solve(q, r_factor, perm, rank, unit, damping)
        if weighted:
            x = x - linalg.matvec(projector, x)
        pseudoinverse[:, column] = x
    return pseudoinverse, null, projector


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
        summary[0, level] = np.sqrt(norm2)
        summary[1, level] = cost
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
        summary[2, level] = ranks[level]
        summary[3, level] = nullities[level]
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
