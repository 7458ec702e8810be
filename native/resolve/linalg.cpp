#include "linalg.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <cmath>
#include <limits>

namespace redik {

RankRevealing rank_revealing(const ConstMatrixRef& m, double tol, bool basis) {
    RankRevealing out;
    const Index rows = m.rows(), cols = m.cols();
    out.perm.resize(static_cast<size_t>(rows));
    for (Index j = 0; j < rows; ++j) out.perm[static_cast<size_t>(j)] = j;
    if (rows == 0 || cols == 0) {  // Eigen's QR needs both sides; an empty matrix has rank 0
        out.q = Matrix::Identity(cols, cols);
        out.r = Matrix::Zero(cols, rows);
        return out;
    }
    // One decomposition per thread, whose storage the next one of the same shape reuses (no allocation).
    thread_local Eigen::ColPivHouseholderQR<Matrix> qr;
    qr.compute(m.transpose());
    if (basis) {
        out.q = qr.householderQ();
    } else {
        out.reflectors = qr.matrixQR();
        out.coefficients = qr.hCoeffs();
    }
    out.r = qr.matrixQR().triangularView<Eigen::Upper>();
    for (Index j = 0; j < rows; ++j) out.perm[static_cast<size_t>(j)] = qr.colsPermutation().indices()[j];
    const Index steps = std::min(rows, cols);
    while (out.rank < steps && std::fabs(out.r(out.rank, out.rank)) > tol) ++out.rank;
    return out;
}

Vector min_norm_solve(const RankRevealing& f, const ConstVectorRef& b, double damping) {
    const Index rank = f.rank, rows = f.r.cols(), cols = f.r.rows();
    if (rank == 0) return Vector::Zero(cols);
    // Row perm[j] of m is sum_i R[i, j] Q[:, i] over i < rank, so in the basis Q[:, :rank] the system
    // reads sum_i R[i, j] y_i = b[perm[j]].
    Vector permuted(rows);
    for (Index j = 0; j < rows; ++j) permuted[j] = b[f.perm[static_cast<size_t>(j)]];
    Vector y;
    if (rank == rows && damping == 0.0) {
        y = f.r.topLeftCorner(rank, rank).transpose().triangularView<Eigen::Lower>().solve(permuted);
    } else {
        // min |R^T y - b|^2 + d^2 |y|^2 has the minimiser of min |R^T y / d - b / d|^2 + |y|^2: for d > 1
        // that form is solved, so that no square of a large damping overflows in the reflections.
        const double scale = damping > 1.0 ? 1.0 / damping : 1.0;
        const Index height = damping == 0.0 ? rows : rows + rank;
        Matrix augmented = Matrix::Zero(height, rank);
        augmented.topRows(rows) = scale * f.r.topRows(rank).transpose();
        Vector rhs = Vector::Zero(height);
        rhs.head(rows) = scale * permuted;
        if (damping != 0.0) augmented.bottomRows(rank).diagonal().setConstant(scale * damping);
        thread_local Eigen::HouseholderQR<Matrix> damped;
        y = damped.compute(augmented).solve(rhs);
    }
    if (f.q.size() > 0) return f.q.leftCols(rank) * y;
    // Q (y, 0) from the reflectors: Q is never formed.
    Vector x = Vector::Zero(cols);
    x.head(rank) = y;
    Eigen::HouseholderSequence<Matrix, Vector> q(f.reflectors, f.coefficients);
    q.setLength(f.coefficients.size());
    x.applyOnTheLeft(q);
    return x;
}

LeastSquares least_squares(const ConstMatrixRef& m, const ConstVectorRef& b, double damping, double tol,
                           bool basis) {
    const RankRevealing f = rank_revealing(m, tol, basis);
    const Index nullity = m.cols() - f.rank;
    return {min_norm_solve(f, b, damping), basis ? Matrix(f.q.rightCols(nullity)) : Matrix(m.cols(), 0), f.rank,
            nullity};
}

Matrix cholesky_solve(const ConstMatrixRef& a, const ConstMatrixRef& b) {
    Eigen::LLT<Matrix> llt(a);
    if (llt.info() != Eigen::Success) return Matrix::Constant(b.rows(), b.cols(), std::numeric_limits<double>::quiet_NaN());
    return llt.solve(b);
}

}  // namespace redik
