// The decompositions under every step: Eigen's pivoted Householder QR, and what is built on it.
//
// The documented home is redik/resolve/linalg.py. One decomposition serves everywhere: the
// rank-revealing QR of a matrix's transpose, M^T P = Q R, which gives the numerical rank, an
// orthonormal basis of the null space of M and its minimum-norm (damped) least-squares solutions.
#pragma once

#include <vector>

#include "../core/types.hpp"

namespace redik {

struct RankRevealing {
    Matrix q;                  // (c, c) orthogonal; empty when the null basis was not asked for
    Matrix r;                  // (c, r) upper trapezoidal, |R_00| >= |R_11| >= ...
    std::vector<Index> perm;   // (r,): m^T[:, perm] = Q R
    Index rank = 0;            // leading pivots with |R_ii| > tol
    Matrix reflectors;         // Q as Householder reflectors (Eigen's compact form), when q is empty
    Vector coefficients;
};

// Rank-revealing QR of m^T for m (r, c). Without `basis`, Q is kept as its reflectors: a solution costs
// O(c r) instead of the O(c^2 r) of forming Q, but there is no null basis.
RankRevealing rank_revealing(const ConstMatrixRef& m, double tol, bool basis = true);

// argmin |m x - b|^2 + damping^2 |x|^2 over the numerical row space of m (c,), from its factorisation.
Vector min_norm_solve(const RankRevealing& f, const ConstVectorRef& b, double damping);

struct LeastSquares {
    Vector x;     // (c,)
    Matrix null;  // (c, c - rank) orthonormal basis of the null space of m (empty unless asked for)
    Index rank = 0;
    Index nullity = 0;  // c - rank
};

LeastSquares least_squares(const ConstMatrixRef& m, const ConstVectorRef& b, double damping, double tol,
                           bool basis = true);

// a x = b for a (k, k) symmetric positive definite and b (k, c); NaN where a is not numerically so.
Matrix cholesky_solve(const ConstMatrixRef& a, const ConstMatrixRef& b);

}  // namespace redik
