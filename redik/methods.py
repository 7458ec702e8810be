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
    null = np.eye(n)
    start = 0
    for level in range(levels):
        stop = start + dims[level]
        jacobian = jacobians[start:stop].copy()
        target = wanted[start:stop].copy()
        start = stop
        tol = rtol * linalg.frobenius(jacobian)
        if level == 0:
            dq, null, rank = linalg.least_squares(jacobian, target, damping, tol)
            if weighted and null.shape[1] > 0:
                # The weighted pseudoinverse solution is the A-shortest vector
                # with the same image: remove its A-projection on the null space.
                dq = dq - linalg.matvec(null_projector(null, weighting, True), dq)
        elif method == _BEST:
            remaining = target - linalg.matvec(jacobian, total)
            dq, null, rank = best_projection(jacobian, null, remaining, damping, tol)
        else:
            projector = null_projector(null, weighting, weighted)
            if method == _GRADIENT:
                joint_wanted, _, _ = linalg.least_squares(jacobian, target, damping, tol)
                dq = linalg.matvec(projector, joint_wanted)
            else:
                remaining = target - linalg.matvec(jacobian, total)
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
    return increments, ranks, nullities, bool(np.all(np.isfinite(increments)))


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
    increments: np.ndarray,
    summary: np.ndarray,
) -> bool:
    """One iteration of the solver from task residuals, in a single compiled call.

    The wanted increments follow the paper's sign convention: the primary
    gets ``dp = -kp r_P`` and each lower level ``ds = -ks W s``, the negative
    gradient of its cost ``c = 1/2 s^T W s``.

    Writes the total increment into ``increments[0]`` and level ``i``'s into
    ``increments[i + 1]`` (``increments`` is (k + 1, n)); ``summary`` (4, k)
    receives each level's residual norm, cost, rank and the nullity left
    after it. Returns whether every increment is finite. Writing into the
    caller's buffers is what keeps a solver iteration free of allocations on
    the Python side.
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
    levels_dq, ranks, nullities, finite = resolve(
        jacobians, wanted, dims, method, weighting, weighted, damping, rtol
    )
    increments[0] = 0.0
    for level in range(levels):
        increments[level + 1] = levels_dq[level]
        increments[0] += levels_dq[level]
        summary[2, level] = ranks[level]
        summary[3, level] = nullities[level]
    return finite
