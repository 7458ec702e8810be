"""Small dense linear algebra, compiled with numba.

Every redundancy-resolution step decomposes a few matrices whose sides are
the number of joints (4 to 64). At that size a ``numpy.linalg`` call costs
20-70 us of overhead, far more than the arithmetic, so redik carries its own
Householder QR with column pivoting and calls it from inside compiled kernels.

The one decomposition used everywhere is the rank-revealing QR of a matrix's
transpose, ``M^T P = Q R``. It gives at once

* the numerical rank (the diagonal of ``R`` decreases in magnitude),
* an orthonormal basis of the null space of ``M`` (the trailing columns of Q),
* the minimum-norm, optionally damped, least-squares solution of ``M x = b``.

That is exactly what a pseudoinverse-based step needs; no singular vectors
are required (see :mod:`redik.methods` for why eigenvectors are not needed
even by the best projection).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True)
def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return ``a @ b`` for ``a`` of shape (r, k) and ``b`` of shape (k, c)."""
    r, k = a.shape
    c = b.shape[1]
    out = np.zeros((r, c))
    for i in range(r):
        for p in range(k):
            aip = a[i, p]
            if aip != 0.0:
                for j in range(c):
                    out[i, j] += aip * b[p, j]
    return out


@nb.njit(cache=True)
def matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Return ``a @ x`` for ``a`` of shape (r, c) and ``x`` of shape (c,)."""
    r, c = a.shape
    out = np.zeros(r)
    for i in range(r):
        acc = 0.0
        for j in range(c):
            acc += a[i, j] * x[j]
        out[i] = acc
    return out


@nb.njit(cache=True)
def residual(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Return ``b - a @ x`` for ``a`` (r, c), in one pass."""
    r, c = a.shape
    out = np.empty(r)
    for i in range(r):
        acc = b[i]
        for j in range(c):
            acc -= a[i, j] * x[j]
        out[i] = acc
    return out


@nb.njit(cache=True)
def norm(x: np.ndarray) -> float:
    """Euclidean norm of a vector."""
    acc = 0.0
    for value in x:
        acc += value * value
    return math.sqrt(acc)


@nb.njit(cache=True)
def all_finite(a: np.ndarray) -> bool:
    """Whether a matrix holds neither NaN nor infinity."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            if not math.isfinite(a[i, j]):
                return False
    return True


@nb.njit(cache=True)
def frobenius(a: np.ndarray) -> float:
    """Frobenius norm of a matrix, an upper bound of its spectral norm."""
    acc = 0.0
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            acc += a[i, j] * a[i, j]
    return math.sqrt(acc)


@nb.njit(cache=True)
def _reflector(work: np.ndarray, j: int, v: np.ndarray) -> float:
    """Householder vector zeroing ``work[j+1:, j]``; returns 2 / (v^T v), or 0."""
    rows = work.shape[0]
    norm2 = 0.0
    for i in range(j, rows):
        norm2 += work[i, j] * work[i, j]
    if norm2 == 0.0:
        return 0.0
    norm = math.sqrt(norm2)
    # Reflect onto -sign(a_jj) e_j so that forming v never cancels.
    alpha = -norm if work[j, j] >= 0.0 else norm
    for i in range(j, rows):
        v[i] = work[i, j]
    v[j] -= alpha
    vnorm2 = 0.0
    for i in range(j, rows):
        vnorm2 += v[i] * v[i]
    return 2.0 / vnorm2


@nb.njit(cache=True)
def _reflect(matrix: np.ndarray, j: int, v: np.ndarray, scale: float, first_col: int) -> None:
    """Apply the reflector ``I - scale v v^T`` (acting on rows j:) to ``matrix[:, first_col:]``."""
    for col in range(first_col, matrix.shape[1]):
        dot = 0.0
        for i in range(j, matrix.shape[0]):
            dot += v[i] * matrix[i, col]
        dot *= scale
        for i in range(j, matrix.shape[0]):
            matrix[i, col] -= dot * v[i]


@nb.njit(cache=True)
def qr_pivoted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Householder QR with column pivoting, ``a[:, perm] = Q R``.

    ``a`` has shape (r, c). Returns ``Q`` (r, r) orthogonal, ``R`` (r, c)
    upper trapezoidal with ``|R[0, 0]| >= |R[1, 1]| >= ...``, and ``perm``
    (c,). The greedy pivot (largest remaining column first) is what makes the
    diagonal of ``R`` reveal the numerical rank.
    """
    work = a.copy()
    q, perm = _qr_pivoted_in_place(work)
    return q, work, perm


@nb.njit(cache=True)
def _qr_pivoted_in_place(work: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`qr_pivoted` overwriting ``work`` with R; returns ``Q`` and ``perm``."""
    rows, cols = work.shape
    q = np.eye(rows)
    perm = np.arange(cols)
    v = np.empty(rows)
    for j in range(min(rows, cols)):
        best = -1.0
        best_col = j
        for col in range(j, cols):
            acc = 0.0
            for i in range(j, rows):
                acc += work[i, col] * work[i, col]
            if acc > best:
                best = acc
                best_col = col
        if best_col != j:
            for i in range(rows):
                tmp = work[i, j]
                work[i, j] = work[i, best_col]
                work[i, best_col] = tmp
            tmp_index = perm[j]
            perm[j] = perm[best_col]
            perm[best_col] = tmp_index
        scale = _reflector(work, j, v)
        if scale != 0.0:
            _reflect(work, j, v, scale, j)
            # Q = H_0 H_1 ... accumulates by reflecting its rows from the right.
            for row in range(rows):
                dot = 0.0
                for i in range(j, rows):
                    dot += q[row, i] * v[i]
                dot *= scale
                for i in range(j, rows):
                    q[row, i] -= dot * v[i]
    for j in range(cols):
        for i in range(j + 1, rows):
            work[i, j] = 0.0
    return q, perm


@nb.njit(cache=True)
def _tall_lstsq(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least-squares solution of ``a y = b`` for ``a`` (r, k) of full column rank."""
    rows, k = a.shape
    # Carrying b as an extra column lets the same reflections reduce it.
    work = np.empty((rows, k + 1))
    work[:, :k] = a
    work[:, k] = b
    v = np.empty(rows)
    for j in range(k):
        scale = _reflector(work, j, v)
        if scale != 0.0:
            _reflect(work, j, v, scale, j)
    y = np.zeros(k)
    for i in range(k - 1, -1, -1):
        acc = work[i, k]
        for p in range(i + 1, k):
            acc -= work[i, p] * y[p]
        y[i] = acc / work[i, i]
    return y


@nb.njit(cache=True)
def rank_revealing(m: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Rank-revealing QR of ``m.T`` (c, r): ``m.T[:, perm] = Q R``.

    Returns ``Q`` (c, c), ``R`` (c, r), ``perm`` (r,) and the numerical rank:
    the number of leading pivots with ``|R_ii| > tol``. ``Q[:, rank:]`` is an
    orthonormal basis of the null space of ``m``.
    """
    r_factor = m.T.copy()
    q, perm = _qr_pivoted_in_place(r_factor)
    rank = 0
    for i in range(min(m.shape[0], m.shape[1])):
        if abs(r_factor[i, i]) > tol:
            rank += 1
        else:
            break
    return q, r_factor, perm, rank


@nb.njit(cache=True)
def min_norm_solve(
    q: np.ndarray, r_factor: np.ndarray, perm: np.ndarray, rank: int, b: np.ndarray, damping: float
) -> np.ndarray:
    """Minimum-norm damped least squares from a :func:`rank_revealing` factorisation.

    Returns the ``x`` (c,) that minimises ``|m x - b|^2 + damping^2 |x|^2``
    over the numerical row space of ``m``; with ``damping = 0`` it is
    ``pinv(m) @ b`` with the null pivots dropped. Dropping them, rather than
    dividing by them, is what keeps the result finite at a singularity.
    """
    rows = r_factor.shape[1]
    cols = q.shape[0]
    x = np.zeros(cols)
    if rank == 0:
        return x
    # Row perm[j] of m is sum_i R[i, j] Q[:, i] over i < rank, so in the
    # basis Q[:, :rank] the system reads sum_i R[i, j] y_i = b[perm[j]].
    if rank == rows and damping == 0.0:
        y = np.zeros(rank)
        for i in range(rank):
            acc = b[perm[i]]
            for p in range(i):
                acc -= r_factor[p, i] * y[p]
            y[i] = acc / r_factor[i, i]
    else:
        augmented = np.zeros((rows + rank, rank))
        rhs = np.zeros(rows + rank)
        for j in range(rows):
            for i in range(rank):
                augmented[j, i] = r_factor[i, j]
            rhs[j] = b[perm[j]]
        for i in range(rank):
            augmented[rows + i, i] = damping
        y = _tall_lstsq(augmented, rhs)
    for i in range(cols):
        acc = 0.0
        for p in range(rank):
            acc += q[i, p] * y[p]
        x[i] = acc
    return x


@nb.njit(cache=True)
def least_squares(
    m: np.ndarray, b: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """Minimum-norm damped least squares of ``m x = b``, with the null space of ``m``.

    For ``m`` (r, c) and ``b`` (r,), returns ``x`` (c,) (see
    :func:`min_norm_solve`), an orthonormal basis (c, c - rank) of the null
    space of ``m``, and the rank, all from one :func:`rank_revealing` QR.
    """
    q, r_factor, perm, rank = rank_revealing(m, tol)
    x = min_norm_solve(q, r_factor, perm, rank, b, damping)
    return x, q[:, rank:].copy(), rank


@nb.njit(cache=True)
def cholesky_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``a x = b`` for ``a`` (k, k) symmetric positive definite, ``b`` (k, c).

    Called on ``Z^T A Z`` with ``Z`` orthonormal. If ``a`` is not numerically
    positive definite (an inertia matrix of massless links, say), the result
    is NaN, which the callers' finiteness checks turn into a redik error.
    """
    k = a.shape[0]
    low = np.zeros((k, k))
    for j in range(k):
        acc = a[j, j]
        for p in range(j):
            acc -= low[j, p] * low[j, p]
        if not acc > 0.0:
            return np.full(b.shape, np.nan)
        low[j, j] = math.sqrt(acc)
        for i in range(j + 1, k):
            acc = a[i, j]
            for p in range(j):
                acc -= low[i, p] * low[j, p]
            low[i, j] = acc / low[j, j]
    x = b.copy()
    for col in range(b.shape[1]):
        for i in range(k):
            acc = x[i, col]
            for p in range(i):
                acc -= low[i, p] * x[p, col]
            x[i, col] = acc / low[i, i]
        for i in range(k - 1, -1, -1):
            acc = x[i, col]
            for p in range(i + 1, k):
                acc -= low[p, i] * x[p, col]
            x[i, col] = acc / low[i, i]
    return x
