#include "methods.hpp"

#include <cmath>
#include <limits>

namespace redik {

Matrix null_projector(const ConstMatrixRef& null, const ConstMatrixRef& weighting, bool weighted) {
    if (!weighted) return null * null.transpose();
    const Matrix a_null = weighting * null;
    const Matrix gram = null.transpose() * a_null;
    return null * cholesky_solve(gram, a_null.transpose());
}

LeastSquares weighted_pseudoinverse(const ConstMatrixRef& jacobian, const ConstVectorRef& wanted,
                                    const ConstMatrixRef& weighting, bool weighted, double damping, double tol) {
    LeastSquares out = least_squares(jacobian, wanted, damping, tol);
    if (weighted && out.null.cols() > 0) out.x -= null_projector(out.null, weighting, true) * out.x;
    return out;
}

LeastSquares best_projection(const ConstMatrixRef& jacobian, const ConstMatrixRef& null, const ConstVectorRef& wanted,
                             double damping, double tol, bool basis) {
    const LeastSquares coordinates = least_squares(jacobian * null, wanted, damping, tol, basis);
    return {null * coordinates.x, basis ? Matrix(null * coordinates.null) : Matrix(null.rows(), 0), coordinates.rank,
            coordinates.nullity};
}

Vector gradient_projection(const ConstMatrixRef& jacobian, const ConstMatrixRef& projector,
                           const ConstVectorRef& wanted, double damping, double tol) {
    return projector * least_squares(jacobian, wanted, damping, tol, false).x;
}

Vector task_priority(const ConstMatrixRef& jacobian, const ConstMatrixRef& projector, const ConstVectorRef& wanted,
                     double damping, double tol) {
    return projector * least_squares(jacobian * projector, wanted, damping, tol, false).x;
}

LeastSquares reduce_null(const ConstMatrixRef& jacobian, const ConstMatrixRef& null, double tol, bool basis) {
    const RankRevealing f = rank_revealing(jacobian * null, tol, basis);
    const Index nullity = null.cols() - f.rank;
    return {Vector(), basis ? Matrix(null * f.q.rightCols(nullity)) : Matrix(null.rows(), 0), f.rank, nullity};
}

namespace {

// |Z^T J^T g| for a level's Jacobian J (l, n) and weighted residual g = W s (l,), Z (n, D) a basis of the
// motions the levels above leave free (nullptr: every motion): the norm of the cost's projected gradient.
double projected_gradient(const ConstMatrixRef& jacobian, const ConstVectorRef& weighted_residual, const Matrix* null) {
    const Vector gradient = jacobian.transpose() * weighted_residual;
    return null == nullptr ? gradient.norm() : (null->transpose() * gradient).norm();
}

// The primary within a subspace Z (n, D): dq_P = Z x, x the Z^T A Z-shortest least-squares solution of
// (J_P Z) x = wanted; with the null basis left below (see active_set.py).
LeastSquares primary_within(const Resolution& s, const Levels& levels, const ConstMatrixRef& jacobian,
                            const Matrix& null, const ConstVectorRef& wanted, double tol) {
    const bool weighted = s.weighted();
    const Matrix reduced_weighting = weighted ? Matrix(null.transpose() * levels.weighting * null) : Matrix();
    const LeastSquares coordinates =
        weighted_pseudoinverse(jacobian * null, wanted, reduced_weighting, weighted, s.damping, tol);
    return {null * coordinates.x, null * coordinates.null, coordinates.rank, coordinates.nullity};
}

}  // namespace

LevelSteps resolve_levels(const Resolution& s, const Levels& levels, const LeastSquares* above) {
    const Index n = levels.jacobians.cols(), count = s.levels();
    LevelSteps out{Matrix(count, n), Eigen::VectorXi::Zero(count), Eigen::VectorXi::Zero(count),
                   Vector::Constant(count, std::numeric_limits<double>::quiet_NaN()), true};
    Vector total = above ? above->x : Vector::Zero(n);
    Matrix null(n, 0);  // replaced by the primary's null space at level 0
    Index start = 0;
    for (Index level = 0; level < count; ++level) {
        const Index rows = s.dims[static_cast<size_t>(level)];
        const auto jacobian = levels.jacobians.middleRows(start, rows);
        const auto target = levels.wanted.segment(start, rows);
        const double tol = s.rtol * jacobian.norm();
        if (levels.weighted_residuals != nullptr)
            out.stationarity[level] = projected_gradient(
                jacobian, levels.weighted_residuals->segment(start, rows),
                level > 0 ? &null : (above ? &above->null : nullptr));
        start += rows;
        // The last level leaves no motion to a level below: its null space is counted, not spanned.
        const bool basis = level + 1 < count;
        Vector dq;
        Index rank = 0, nullity = 0;
        if (level == 0 && above) {
            LeastSquares primary = primary_within(s, levels, jacobian, above->null, target - jacobian * total, tol);
            dq = primary.x + above->x;
            null = std::move(primary.null);
            rank = primary.rank;
            nullity = primary.nullity;
            total.setZero();  // dq_C is now part of dq, added below
        } else if (level == 0) {
            LeastSquares primary =
                weighted_pseudoinverse(jacobian, target, levels.weighting, s.weighted(), s.damping, tol);
            dq = std::move(primary.x);
            null = std::move(primary.null);
            rank = primary.rank;
            nullity = primary.nullity;
        } else if (s.method == BEST) {
            LeastSquares lower = best_projection(jacobian, null, target - jacobian * total, s.damping, tol, basis);
            dq = std::move(lower.x);
            null = std::move(lower.null);
            rank = lower.rank;
            nullity = lower.nullity;
        } else {
            const Matrix projector = null_projector(null, levels.weighting, s.weighted());
            dq = s.method == GRADIENT
                     ? gradient_projection(jacobian, projector, target, s.damping, tol)
                     : task_priority(jacobian, projector, target - jacobian * total, s.damping, tol);
            LeastSquares reduced = reduce_null(jacobian, null, tol, basis);
            null = std::move(reduced.null);
            rank = reduced.rank;
            nullity = reduced.nullity;
        }
        out.increments.row(level) = dq.transpose();
        total += dq;
        out.ranks[level] = static_cast<int>(rank);
        out.nullities[level] = static_cast<int>(nullity);
    }
    out.finite = out.increments.allFinite();
    return out;
}

Decomposition primary_decomposition(const ConstMatrixRef& jacobian, const ConstMatrixRef& weighting, bool weighted,
                                    double damping, double rtol) {
    const Index m = jacobian.rows(), n = jacobian.cols();
    const double tol = rtol * jacobian.norm();
    Decomposition out{Matrix(n, m), Matrix(n, 0), Matrix()};
    for (Index column = 0; column < m; ++column) {
        LeastSquares primary =
            weighted_pseudoinverse(jacobian, Vector::Unit(m, column), weighting, weighted, damping, tol);
        out.pseudoinverse.col(column) = primary.x;
        out.null = std::move(primary.null);
    }
    if (m == 0) out.null = Matrix::Identity(n, n);
    out.projector = null_projector(out.null, weighting, weighted);
    return out;
}

}  // namespace redik
