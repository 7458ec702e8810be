"""Small dense linear algebra, compiled (C++ in ``native/linalg.hpp``).

Every redundancy-resolution step decomposes a few matrices whose sides are
the number of joints (4 to 64). At that size a ``numpy.linalg`` call costs
20-70 us of overhead, far more than the arithmetic, so redik carries its own
Householder QR with column pivoting and calls it from inside its compiled
kernels. The functions here are their Python entry points, for tests and
analysis; the products, norms and reflections under them live in C++ only.

The one decomposition used everywhere is the rank-revealing QR of a matrix's
transpose, ``M^T P = Q R``. It gives at once

* the numerical rank (the diagonal of ``R`` decreases in magnitude),
* an orthonormal basis of the null space of ``M`` (the trailing columns of Q),
* the minimum-norm, optionally damped, least-squares solution of ``M x = b``.

That is exactly what a pseudoinverse-based step needs; no singular vectors
are required (see :mod:`redik.resolve.methods` for why eigenvectors are not needed
even by the best projection).

**LAPACK for the larger matrices.** A matrix whose both sides reach
:data:`LAPACK_FROM` (32) goes through LAPACK's blocked pivoted QR instead
(``dgeqp3`` and ``dorgqr``, with ``dgeqrf``, ``dormqr`` and ``dtrtrs`` for the
damped system of :func:`min_norm_solve`), called from the compiled code through
the function pointers that ``scipy.linalg.cython_lapack`` exports; SciPy is
imported on the first such matrix. Measured on 2026-12-16 (2 shared cores,
interleaved medians), the least squares of an (n, n) matrix of rank n - 2 took
through LAPACK 1.45x the hand-written time at n = 16, 1.10x at 20, 0.89x at
24, 0.65x at 32, 0.56x at 48 and 0.40x at 64; a whole step of the 24-joint
chain was still faster by hand, of the 32-joint chain 14 % faster through
LAPACK and of the 64-joint one 39 % faster. Below the threshold, which covers
every arm of the zoo and the paper's 4R, the hand-written QR is the one used,
so those results are bit for bit those of the numba kernels redik had before.
:func:`qr_pivoted` is always the hand-written one.
"""

from __future__ import annotations

import numpy as np

from .. import _native

LAPACK_FROM: int = _native.LAPACK_FROM
"""Matrices with at least this many rows and columns are decomposed by LAPACK."""


def qr_pivoted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Householder QR with column pivoting, ``a[:, perm] = Q R``.

    ``a`` has shape (r, c). Returns ``Q`` (r, r) orthogonal, ``R`` (r, c)
    upper trapezoidal with ``|R[0, 0]| >= |R[1, 1]| >= ...``, and ``perm``
    (c,). The greedy pivot (largest remaining column first) is what makes the
    diagonal of ``R`` reveal the numerical rank.
    """
    return _native.qr_pivoted(a)


def rank_revealing(m: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Rank-revealing QR of ``m.T`` (c, r): ``m.T[:, perm] = Q R``.

    Returns ``Q`` (c, c), ``R`` (c, r), ``perm`` (r,) and the numerical rank:
    the number of leading pivots with ``|R_ii| > tol``. ``Q[:, rank:]`` is an
    orthonormal basis of the null space of ``m``.
    """
    return _native.rank_revealing(m, tol)


def min_norm_solve(
    q: np.ndarray, r_factor: np.ndarray, perm: np.ndarray, rank: int, b: np.ndarray, damping: float
) -> np.ndarray:
    """Minimum-norm damped least squares from a :func:`rank_revealing` factorisation.

    Returns the ``x`` (c,) that minimises ``|m x - b|^2 + damping^2 |x|^2``
    over the numerical row space of ``m``; with ``damping = 0`` it is
    ``pinv(m) @ b`` with the null pivots dropped. Dropping them, rather than
    dividing by them, is what keeps the result finite at a singularity.
    Without damping and at full row rank it is one triangular solve; else the
    damped system ``[R^T; damping I] y = [b; 0]`` goes through a second QR.
    """
    return _native.min_norm_solve(q, r_factor, perm, rank, b, damping)


def least_squares(
    m: np.ndarray, b: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """Minimum-norm damped least squares of ``m x = b``, with the null space of ``m``.

    For ``m`` (r, c) and ``b`` (r,), returns ``x`` (c,) (see
    :func:`min_norm_solve`), an orthonormal basis (c, c - rank) of the null
    space of ``m``, and the rank, all from one :func:`rank_revealing` QR.
    """
    return _native.least_squares(m, b, damping, tol)


def cholesky_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``a x = b`` for ``a`` (k, k) symmetric positive definite, ``b`` (k, c).

    Called on ``Z^T A Z`` with ``Z`` orthonormal. If ``a`` is not numerically
    positive definite (an inertia matrix of massless links, say), the result
    is NaN, which the callers' finiteness checks turn into a redik error.
    """
    return _native.cholesky_solve(a, b)
