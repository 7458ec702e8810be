// Redundancy resolution, one function per equation of the paper.
//
// The documented home of each function, with the equations, is
// redik/resolve/methods.py (and saturation.py, damped.py for the SNS and the
// Levenberg-Marquardt step).
#pragma once

#include "linalg.hpp"

namespace redik {

enum Method : int { BEST = 0, GRADIENT = 1, PRIORITY = 2 };

// The null-space projector N_PA of eq. (12), from an orthonormal null basis (n, D).
inline Matrix null_projector(const Matrix& null, const Matrix& weighting, bool weighted) {
    if (!weighted) return matmul(null, transpose(null));
    Matrix a_null = matmul(weighting, null);
    Matrix gram = matmul(transpose(null), a_null);
    return matmul(null, cholesky_solve(gram, transpose(a_null)));
}

// The primary increment dq_P = J_PA^+ dp of eqs. (3) and (9), with the null basis of J_P.
inline LeastSquares weighted_pseudoinverse(const Matrix& jacobian, const double* wanted,
                                           const Matrix& weighting, bool weighted, double damping,
                                           double tol) {
    LeastSquares out = least_squares(jacobian, wanted, damping, tol);
    if (weighted && out.null.cols > 0) {
        Vector projected = matvec(null_projector(out.null, weighting, true), out.x);
        for (size_t i = 0; i < out.x.size(); ++i) out.x[i] = out.x[i] - projected[i];
    }
    return out;
}

// Best projection, eqs. (24), (25) and (29): dq_N = Z (J_S Z)^+ wanted, with the basis left below.
inline LeastSquares best_projection(const Matrix& jacobian, const Matrix& null, const double* wanted,
                                    double damping, double tol) {
    Matrix reduced = matmul(jacobian, null);
    LeastSquares coordinates = least_squares(reduced, wanted, damping, tol);
    LeastSquares out;
    out.x = matvec(null, coordinates.x);
    out.null = matmul(null, coordinates.null);
    out.rank = coordinates.rank;
    return out;
}

// Gradient projection, eq. (28): dq_N = N_PA J_S^+ ds.
inline Vector gradient_projection(const Matrix& jacobian, const Matrix& projector, const double* wanted,
                                  double damping, double tol) {
    return matvec(projector, least_squares(jacobian, wanted, damping, tol).x);
}

// Task priority, eq. (16): dq_N = N_PA (J_S N_PA)^+ (ds - J_S dq_P).
inline Vector task_priority(const Matrix& jacobian, const Matrix& projector, const double* wanted,
                            double damping, double tol) {
    Matrix projected = matmul(jacobian, projector);
    return matvec(projector, least_squares(projected, wanted, damping, tol).x);
}

struct Reduced {
    Matrix null;
    Index rank = 0;
};

// The null space left below a level: a basis of {Z x : J Z x = 0} and rank(J Z).
inline Reduced reduce_null(const Matrix& jacobian, const Matrix& null, double tol) {
    RankRevealing f = rank_revealing(matmul(jacobian, null), tol);
    return {matmul(null, trailing_columns(f.q, f.rank)), f.rank};
}

struct Resolved {
    Matrix increments;            // (k, n)
    std::vector<Index> ranks;     // (k,)
    std::vector<Index> nullities; // (k,)
    Vector stationarity;          // (k,) |Z^T J^T W s| of each level, Z the null basis of the levels above
    bool finite = true;
};

// |Z^T J^T g| for a level's Jacobian J (l, n), its weighted residual g = W s (l,) and a basis Z (n, D) of
// the motions the levels above leave free (nullptr: every motion, Z = I): the norm of the cost's
// gradient projected on those motions.
inline double projected_gradient(const Matrix& jacobian, const double* weighted_residual, const Matrix* null) {
    const Index n = jacobian.cols;
    Vector gradient(static_cast<size_t>(n), 0.0);
    for (Index a = 0; a < jacobian.rows; ++a)
        for (Index i = 0; i < n; ++i) gradient[i] += jacobian(a, i) * weighted_residual[a];
    if (null == nullptr) return norm(gradient.data(), n);
    double norm2 = 0.0;
    for (Index c = 0; c < null->cols; ++c) {
        double acc = 0.0;
        for (Index i = 0; i < n; ++i) acc += (*null)(i, c) * gradient[i];
        norm2 += acc * acc;
    }
    return std::sqrt(norm2);
}

// The primary within a subspace Z (n, D): dq_P = Z x, x the Z^T A Z-shortest least-squares solution
// of (J_P Z) x = wanted; with the null basis left below (see active_set.py).
inline LeastSquares primary_within(const Matrix& jacobian, const Matrix& null, const double* wanted,
                                   const Matrix& weighting, bool weighted, double damping, double tol) {
    Matrix reduced_weighting = weighted ? matmul(transpose(null), matmul(weighting, null)) : Matrix();
    LeastSquares coordinates =
        weighted_pseudoinverse(matmul(jacobian, null), wanted, reduced_weighting, weighted, damping, tol);
    LeastSquares out;
    out.x = matvec(null, coordinates.x);
    out.null = matmul(null, coordinates.null);
    out.rank = coordinates.rank;
    return out;
}

// The joint increment of each level of a priority stack (see methods.resolve). With the weighted
// residuals W s (L,), also each level's stationarity: level 0's is |J_P^T W r_P|, a lower level's
// the norm of its gradient projected on the null space of the levels above. With `above` (the
// increment and null basis of equalities resolved above the primary), the primary is met within
// that null basis, and the increment above is counted in the primary's (see active_set.py).
inline Resolved resolve(const Matrix& jacobians, const Vector& wanted, const std::vector<Index>& dims,
                        int method, const Matrix& weighting, bool weighted, double damping, double rtol,
                        const double* weighted_residuals = nullptr, const LeastSquares* above = nullptr) {
    const Index n = jacobians.cols;
    const Index levels = static_cast<Index>(dims.size());
    Resolved out{Matrix(levels, n), std::vector<Index>(dims.size(), 0), std::vector<Index>(dims.size(), 0),
                 Vector(dims.size(), std::numeric_limits<double>::quiet_NaN())};
    Vector total = above ? above->x : Vector(static_cast<size_t>(n), 0.0);
    Matrix null(n, 0);  // replaced by the primary's null space at level 0
    Index start = 0;
    for (Index level = 0; level < levels; ++level) {
        const Index stop = start + dims[level];
        Matrix jacobian = row_block(jacobians, start, stop);
        Vector target(wanted.begin() + start, wanted.begin() + stop);
        start = stop;
        const double tol = rtol * frobenius(jacobian);
        if (weighted_residuals != nullptr)
            out.stationarity[level] = projected_gradient(jacobian, weighted_residuals + (stop - dims[level]),
                                                         level > 0 ? &null : above ? &above->null : nullptr);
        Vector dq;
        Index rank = 0;
        if (level == 0 && above) {
            Vector remaining = residual(target, jacobian, total);
            LeastSquares primary =
                primary_within(jacobian, above->null, remaining.data(), weighting, weighted, damping, tol);
            dq = std::move(primary.x);
            for (Index i = 0; i < n; ++i) dq[i] += above->x[i];
            null = std::move(primary.null);
            rank = primary.rank;
            total.assign(static_cast<size_t>(n), 0.0);  // dq_C is now part of dq, added below
        } else if (level == 0) {
            LeastSquares primary = weighted_pseudoinverse(jacobian, target.data(), weighting, weighted, damping, tol);
            dq = std::move(primary.x);
            null = std::move(primary.null);
            rank = primary.rank;
        } else if (method == BEST) {
            Vector remaining = residual(target, jacobian, total);
            LeastSquares lower = best_projection(jacobian, null, remaining.data(), damping, tol);
            dq = std::move(lower.x);
            null = std::move(lower.null);
            rank = lower.rank;
        } else {
            Matrix projector = null_projector(null, weighting, weighted);
            if (method == GRADIENT) {
                dq = gradient_projection(jacobian, projector, target.data(), damping, tol);
            } else {
                Vector remaining = residual(target, jacobian, total);
                dq = task_priority(jacobian, projector, remaining.data(), damping, tol);
            }
            Reduced reduced = reduce_null(jacobian, null, tol);
            null = std::move(reduced.null);
            rank = reduced.rank;
        }
        for (Index i = 0; i < n; ++i) {
            out.increments(level, i) = dq[i];
            total[i] += dq[i];
        }
        out.ranks[level] = rank;
        out.nullities[level] = null.cols;
    }
    out.finite = all_finite(out.increments);
    return out;
}

// J_PA^+ (n, m), an orthonormal null basis Z (n, D) and N_PA (n, n), for analysis.
struct Decomposition {
    Matrix pseudoinverse;
    Matrix null;
    Matrix projector;
};

inline Decomposition primary_decomposition(const Matrix& jacobian, const Matrix& weighting, bool weighted,
                                           double damping, double rtol) {
    const Index m = jacobian.rows, n = jacobian.cols;
    const double tol = rtol * frobenius(jacobian);
    Decomposition out{Matrix(n, m), Matrix(n, 0), Matrix()};
    for (Index column = 0; column < m; ++column) {
        Vector unit(static_cast<size_t>(m), 0.0);
        unit[column] = 1.0;
        LeastSquares primary = weighted_pseudoinverse(jacobian, unit.data(), weighting, weighted, damping, tol);
        for (Index i = 0; i < n; ++i) out.pseudoinverse(i, column) = primary.x[i];
        out.null = std::move(primary.null);
    }
    out.projector = null_projector(out.null, weighting, weighted);
    return out;
}

// The SNS choice: the free joint whose increment overshoots its bound the most; -1 if none.
struct Critical {
    Index index = -1;
    double bound = 0.0;
};

inline Critical most_critical(const double* total, const std::uint8_t* saturated, const double* lower,
                              const double* upper, Index n) {
    Critical out;
    double worst = 0.0;
    for (Index i = 0; i < n; ++i) {
        if (saturated[i]) continue;
        const double value = total[i];
        double excess, limit;
        if (value > upper[i]) {
            excess = value - upper[i];
            limit = upper[i];
        } else if (value < lower[i]) {
            excess = lower[i] - value;
            limit = lower[i];
        } else {
            continue;
        }
        const double relative = excess / py_max(std::fabs(value), excess);
        if (relative > worst) {
            out.index = i;
            worst = relative;
            out.bound = limit;
        }
    }
    return out;
}

// The sum of every level's increment (n,).
inline Vector total_increment(const Resolved& resolved) {
    const Index n = resolved.increments.cols;
    Vector total(static_cast<size_t>(n), 0.0);
    for (Index level = 0; level < resolved.increments.rows; ++level)
        for (Index i = 0; i < n; ++i) total[i] += resolved.increments(level, i);
    return total;
}

// Take column c out of a stack of rows (r, n): its motion `value` moves into the wanted increments (r,).
inline void remove_column(Matrix& rows, Vector& wanted, Index c, double value) {
    for (Index row = 0; row < rows.rows; ++row) {
        wanted[row] -= rows(row, c) * value;
        rows(row, c) = 0.0;
    }
}

// The SNS saturation of joint c at `bound`: out of every level, and decoupled in A (its row and column of I).
inline void fix_joint(Matrix& work, Vector& target, Matrix& matrix, bool weighted, Index c, double bound) {
    remove_column(work, target, c, bound);
    if (weighted) {
        const Index n = matrix.rows;
        for (Index i = 0; i < n; ++i) {
            matrix(c, i) = 0.0;
            matrix(i, c) = 0.0;
        }
        matrix(c, c) = 1.0;
    }
}

// Put the saturated joints' fixed motion back, in the primary's increment, and leave them out of the nullities.
inline void keep_fixed(Resolved& out, const std::uint8_t* saturated, const Vector& fixed, Index count) {
    if (!count) return;
    const Index levels = out.increments.rows, n = out.increments.cols;
    for (Index i = 0; i < n; ++i) {
        if (saturated[i]) {
            // Minimum-norm solutions leave only rounding on the zeroed columns.
            for (Index level = 0; level < levels; ++level) out.increments(level, i) = 0.0;
            out.increments(0, i) = fixed[i];
        }
    }
    for (Index level = 0; level < levels; ++level) out.nullities[level] -= count;
}

// resolve() with the total increment kept within lower <= dq <= upper (SNS); marks the saturated joints.
inline Resolved saturate(const Matrix& jacobians, const Vector& wanted, const std::vector<Index>& dims,
                         int method, const Matrix& weighting, bool weighted, double damping, double rtol,
                         const double* lower, const double* upper, std::uint8_t* saturated,
                         const double* weighted_residuals = nullptr) {
    const Index n = jacobians.cols;
    Matrix work = jacobians;
    Vector target = wanted;
    Matrix matrix = weighting;
    Vector fixed(static_cast<size_t>(n), 0.0);
    for (Index i = 0; i < n; ++i) saturated[i] = 0;
    Index count = 0;
    Resolved out;
    while (true) {
        out = resolve(work, target, dims, method, matrix, weighted, damping, rtol, weighted_residuals);
        if (!out.finite || count == n) break;
        const Vector total = total_increment(out);
        const Critical critical = most_critical(total.data(), saturated, lower, upper, n);
        if (critical.index < 0) break;
        fix_joint(work, target, matrix, weighted, critical.index, critical.bound);
        fixed[critical.index] = critical.bound;
        saturated[critical.index] = 1;
        ++count;
    }
    keep_fixed(out, saturated, fixed, count);
    return out;
}

// Levenberg-Marquardt step of a single task, saturated at the bounds of dq (see damped.py). The object holds
// the scratch space for n joints, so that the IK loop, which takes one step per trial, allocates nothing.
class DampedStep {
  public:
    explicit DampedStep(Index n)
        : n_(n),
          gram_(static_cast<size_t>(n * n)),
          low_(static_cast<size_t>(n * n)),
          gradient_(static_cast<size_t>(n)),
          rhs_(static_cast<size_t>(n)),
          saturated_(static_cast<size_t>(n)),
          free_(static_cast<size_t>(n)) {}

    // jacobian (m, n) row-major, residual (m,), bounds and dq (n,).
    void operator()(const double* jacobian, Index m, const double* residual, double damping, const double* lower,
                    const double* upper, double* dq) {
        const Index n = n_;
        double* gram = gram_.data();
        double* low = low_.data();
        double* rhs = rhs_.data();
        Index* free = free_.data();
        std::uint8_t* saturated = saturated_.data();
        double trace = 0.0;
        for (Index i = 0; i < n; ++i) {
            for (Index j = i; j < n; ++j) {
                double acc = 0.0;
                for (Index a = 0; a < m; ++a) acc += jacobian[a * n + i] * jacobian[a * n + j];
                gram[i * n + j] = acc;
                gram[j * n + i] = acc;
            }
            trace += gram[i * n + i];
            double acc = 0.0;
            for (Index a = 0; a < m; ++a) acc += jacobian[a * n + i] * residual[a];
            gradient_[i] = acc;
        }
        for (Index i = 0; i < n; ++i) {
            dq[i] = 0.0;
            saturated[i] = 0;
        }
        if (trace == 0.0) return;  // J = 0: no joint moves the task
        const double shift = py_max(damping * damping, 1e-12 * trace);
        for (Index round = 0; round < n + 1; ++round) {
            Index count = 0;
            for (Index i = 0; i < n; ++i)
                if (!saturated[i]) free[count++] = i;
            // Cholesky of the free block, then the two triangular solves, in place.
            for (Index p = 0; p < count; ++p) {
                const Index i = free[p];
                const double* row = gram + i * n;
                double acc = -gradient_[i];
                if (round > 0)
                    for (Index j = 0; j < n; ++j)
                        if (saturated[j]) acc -= row[j] * dq[j];
                rhs[p] = acc;
                double* lp = low + p * n;
                for (Index c = 0; c < p + 1; ++c) {
                    const double* lc = low + c * n;
                    double value = row[free[c]] + (c == p ? shift : 0.0);
                    for (Index k = 0; k < c; ++k) value -= lp[k] * lc[k];
                    lp[c] = c == p ? std::sqrt(value) : value / lc[c];
                }
            }
            for (Index p = 0; p < count; ++p) {
                const double* lp = low + p * n;
                double acc = rhs[p];
                for (Index k = 0; k < p; ++k) acc -= lp[k] * rhs[k];
                rhs[p] = acc / lp[p];
            }
            for (Index p = count - 1; p >= 0; --p) {
                double acc = rhs[p];
                for (Index k = p + 1; k < count; ++k) acc -= low[k * n + p] * rhs[k];
                rhs[p] = acc / low[p * n + p];
            }
            for (Index p = 0; p < count; ++p) dq[free[p]] = rhs[p];
            const Critical critical = most_critical(dq, saturated, lower, upper, n);
            if (critical.index < 0) return;
            saturated[critical.index] = 1;
            dq[critical.index] = critical.bound;
        }
    }

  private:
    Index n_;
    Vector gram_, low_, gradient_, rhs_;
    std::vector<std::uint8_t> saturated_;
    std::vector<Index> free_;
};

inline void damped_step(const Matrix& jacobian, const double* residual, double damping, const double* lower,
                        const double* upper, double* dq) {
    DampedStep(jacobian.cols)(jacobian.data.data(), jacobian.rows, residual, damping, lower, upper, dq);
}

}  // namespace redik
