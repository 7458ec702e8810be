"""The decompositions under every step: Eigen's pivoted Householder QR (``native/resolve/linalg.cpp``).

The one decomposition used everywhere is the rank-revealing QR of a matrix's
transpose, ``M^T P = Q R`` (Eigen's ``ColPivHouseholderQR``). It gives at once

* the numerical rank: the leading pivots with ``|R_ii| > tol``, ``tol`` being
  ``rtol ||M||_F`` (the diagonal of ``R`` decreases in magnitude);
* an orthonormal basis of the null space of ``M`` (the trailing columns of Q);
* the minimum-norm, optionally damped, least-squares solution of ``M x = b``:
  in the basis ``Q[:, :rank]`` the system is ``R[:rank]^T y = b[perm]``, solved
  by one triangular solve at full rank without damping, else as the least
  squares of ``[R^T; lambda I] y = [b; 0]`` (divided by lambda when it exceeds
  1, so that no square of a large damping overflows). Dropping the null
  pivots, rather than dividing by them, keeps the result finite at a singularity.

That is exactly what a pseudoinverse-based step needs; no singular vectors
are required (see [`redik.resolve.methods`][redik.resolve.methods] for why eigenvectors are not
needed even by the best projection). These are the Python doors, for tests
and analysis; the steps call the same code from the compiled loop.
"""

from __future__ import annotations

from .._native.resolve import cholesky_solve, least_squares, rank_revealing

__all__ = ["cholesky_solve", "least_squares", "rank_revealing"]
