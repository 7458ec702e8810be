// Small dense linear algebra: the pivoted Householder QR and what is built on it.
//
// The documented home of each function is redik/resolve/linalg.py. Every loop
// keeps the order of operations of the reference implementation, and the
// build turns off FMA contraction, so the results are the same to the bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "lapack.hpp"
#include "matrix.hpp"

namespace redik {

// Rows [start, stop) of a matrix, copied.
inline Matrix row_block(const Matrix& a, Index start, Index stop) {
    Matrix out(stop - start, a.cols);
    for (Index i = start; i < stop; ++i)
        for (Index j = 0; j < a.cols; ++j) out(i - start, j) = a(i, j);
    return out;
}

// Columns [start, cols) of a matrix, copied.
inline Matrix trailing_columns(const Matrix& a, Index start) {
    Matrix out(a.rows, a.cols - start);
    for (Index i = 0; i < a.rows; ++i)
        for (Index j = start; j < a.cols; ++j) out(i, j - start) = a(i, j);
    return out;
}

inline Matrix transpose(const Matrix& a) {
    Matrix out(a.cols, a.rows);
    for (Index i = 0; i < a.rows; ++i)
        for (Index j = 0; j < a.cols; ++j) out(j, i) = a(i, j);
    return out;
}

inline Matrix matmul(const Matrix& a, const Matrix& b) {
    const Index r = a.rows, k = a.cols, c = b.cols;
    Matrix out(r, c);
    for (Index i = 0; i < r; ++i) {
        double* out_row = out.row(i);
        for (Index p = 0; p < k; ++p) {
            const double aip = a(i, p);
            if (aip != 0.0) {
                const double* b_row = b.row(p);
                for (Index j = 0; j < c; ++j) out_row[j] += aip * b_row[j];
            }
        }
    }
    return out;
}

inline Vector matvec(const Matrix& a, const Vector& x) {
    Vector out(static_cast<size_t>(a.rows), 0.0);
    for (Index i = 0; i < a.rows; ++i) {
        double acc = 0.0;
        for (Index j = 0; j < a.cols; ++j) acc += a(i, j) * x[j];
        out[i] = acc;
    }
    return out;
}

inline Vector residual(const Vector& b, const Matrix& a, const Vector& x) {
    Vector out(static_cast<size_t>(a.rows));
    for (Index i = 0; i < a.rows; ++i) {
        double acc = b[i];
        for (Index j = 0; j < a.cols; ++j) acc -= a(i, j) * x[j];
        out[i] = acc;
    }
    return out;
}

inline double norm(const double* x, Index n) {
    double acc = 0.0;
    for (Index i = 0; i < n; ++i) acc += x[i] * x[i];
    return std::sqrt(acc);
}

inline bool all_finite(const double* x, Index n) {
    for (Index i = 0; i < n; ++i)
        if (!std::isfinite(x[i])) return false;
    return true;
}

inline bool all_finite(const Matrix& a) { return all_finite(a.data.data(), a.rows * a.cols); }

inline double frobenius(const Matrix& a) {
    double acc = 0.0;
    for (Index i = 0; i < a.rows; ++i)
        for (Index j = 0; j < a.cols; ++j) acc += a(i, j) * a(i, j);
    return std::sqrt(acc);
}

// Householder vector zeroing work[j+1:, j]; returns 2 / (v^T v), or 0.
inline double reflector(const Matrix& work, Index j, Vector& v) {
    const Index rows = work.rows;
    double norm2 = 0.0;
    for (Index i = j; i < rows; ++i) norm2 += work(i, j) * work(i, j);
    if (norm2 == 0.0) return 0.0;
    const double length = std::sqrt(norm2);
    // Reflect onto -sign(a_jj) e_j so that forming v never cancels.
    const double alpha = work(j, j) >= 0.0 ? -length : length;
    for (Index i = j; i < rows; ++i) v[i] = work(i, j);
    v[j] -= alpha;
    double vnorm2 = 0.0;
    for (Index i = j; i < rows; ++i) vnorm2 += v[i] * v[i];
    return 2.0 / vnorm2;
}

// Apply the reflector I - scale v v^T (acting on rows j:) to matrix[:, first_col:].
inline void reflect(Matrix& matrix, Index j, const Vector& v, double scale, Index first_col) {
    for (Index col = first_col; col < matrix.cols; ++col) {
        double dot = 0.0;
        for (Index i = j; i < matrix.rows; ++i) dot += v[i] * matrix(i, col);
        dot *= scale;
        for (Index i = j; i < matrix.rows; ++i) matrix(i, col) -= dot * v[i];
    }
}

struct PivotedQR {
    Matrix q;
    std::vector<Index> perm;
};

// Householder QR with column pivoting, overwriting work with R.
inline PivotedQR qr_pivoted_in_place(Matrix& work) {
    const Index rows = work.rows, cols = work.cols;
    PivotedQR out{Matrix(rows, rows), std::vector<Index>(static_cast<size_t>(cols))};
    Matrix& q = out.q;
    for (Index i = 0; i < rows; ++i) q(i, i) = 1.0;
    for (Index j = 0; j < cols; ++j) out.perm[j] = j;
    Vector v(static_cast<size_t>(rows));
    const Index steps = rows < cols ? rows : cols;
    for (Index j = 0; j < steps; ++j) {
        double best = -1.0;
        Index best_col = j;
        for (Index col = j; col < cols; ++col) {
            double acc = 0.0;
            for (Index i = j; i < rows; ++i) acc += work(i, col) * work(i, col);
            if (acc > best) {
                best = acc;
                best_col = col;
            }
        }
        if (best_col != j) {
            for (Index i = 0; i < rows; ++i) std::swap(work(i, j), work(i, best_col));
            std::swap(out.perm[j], out.perm[best_col]);
        }
        const double scale = reflector(work, j, v);
        if (scale != 0.0) {
            reflect(work, j, v, scale, j);
            // Q = H_0 H_1 ... accumulates by reflecting its rows from the right.
            for (Index row = 0; row < rows; ++row) {
                double* q_row = q.row(row);
                double dot = 0.0;
                for (Index i = j; i < rows; ++i) dot += q_row[i] * v[i];
                dot *= scale;
                for (Index i = j; i < rows; ++i) q_row[i] -= dot * v[i];
            }
        }
    }
    for (Index j = 0; j < cols; ++j)
        for (Index i = j + 1; i < rows; ++i) work(i, j) = 0.0;
    return out;
}

// Least-squares solution of a y = b for a (r, k) of full column rank.
inline Vector tall_lstsq(const Matrix& a, const Vector& b) {
    const Index rows = a.rows, k = a.cols;
    // Carrying b as an extra column lets the same reflections reduce it.
    Matrix work(rows, k + 1);
    for (Index i = 0; i < rows; ++i) {
        for (Index j = 0; j < k; ++j) work(i, j) = a(i, j);
        work(i, k) = b[i];
    }
    Vector v(static_cast<size_t>(rows));
    for (Index j = 0; j < k; ++j) {
        const double scale = reflector(work, j, v);
        if (scale != 0.0) reflect(work, j, v, scale, j);
    }
    Vector y(static_cast<size_t>(k), 0.0);
    for (Index i = k - 1; i >= 0; --i) {
        double acc = work(i, k);
        for (Index p = i + 1; p < k; ++p) acc -= work(i, p) * y[p];
        y[i] = acc / work(i, i);
    }
    return y;
}

struct RankRevealing {
    Matrix q;       // (c, c)
    Matrix r;       // (c, r)
    std::vector<Index> perm;  // (r,)
    Index rank = 0;
};

// Rank-revealing QR of m.T (c, r): m.T[:, perm] = Q R.
inline RankRevealing rank_revealing(const Matrix& m, double tol) {
    RankRevealing out;
    if (use_lapack(m.rows, m.cols)) {
        qr_pivoted_lapack(m, out.q, out.r, out.perm);
    } else {
        out.r = transpose(m);
        PivotedQR qr = qr_pivoted_in_place(out.r);
        out.q = std::move(qr.q);
        out.perm = std::move(qr.perm);
    }
    const Index steps = m.rows < m.cols ? m.rows : m.cols;
    for (Index i = 0; i < steps; ++i) {
        if (std::fabs(out.r(i, i)) > tol)
            ++out.rank;
        else
            break;
    }
    return out;
}

// Minimum-norm damped least squares from a rank_revealing factorisation.
inline Vector min_norm_solve(const RankRevealing& f, const double* b, double damping) {
    const Matrix& q = f.q;
    const Matrix& r_factor = f.r;
    const Index rank = f.rank;
    const Index rows = r_factor.cols;
    const Index cols = q.rows;
    Vector x(static_cast<size_t>(cols), 0.0);
    if (rank == 0) return x;
    Vector y;
    // Row perm[j] of m is sum_i R[i, j] Q[:, i] over i < rank, so in the
    // basis Q[:, :rank] the system reads sum_i R[i, j] y_i = b[perm[j]].
    if (rank == rows && damping == 0.0) {
        y.assign(static_cast<size_t>(rank), 0.0);
        for (Index i = 0; i < rank; ++i) {
            double acc = b[f.perm[i]];
            for (Index p = 0; p < i; ++p) acc -= r_factor(p, i) * y[p];
            y[i] = acc / r_factor(i, i);
        }
    } else if (use_lapack(rows, rank)) {
        // The same system in column-major order; without damping its last rank rows are zeros: dropped.
        const Index height = damping == 0.0 ? rows : rows + rank;
        std::vector<double> augmented(static_cast<size_t>(height * rank), 0.0);
        Vector rhs(static_cast<size_t>(height), 0.0);
        for (Index j = 0; j < rows; ++j) {
            for (Index i = 0; i < rank; ++i) augmented[j + i * height] = r_factor(i, j);
            rhs[j] = b[f.perm[j]];
        }
        if (damping != 0.0)
            for (Index i = 0; i < rank; ++i) augmented[rows + i + i * height] = damping;
        y = tall_lstsq_lapack(augmented, static_cast<int>(height), static_cast<int>(rank), std::move(rhs));
    } else {
        Matrix augmented(rows + rank, rank);
        Vector rhs(static_cast<size_t>(rows + rank), 0.0);
        for (Index j = 0; j < rows; ++j) {
            for (Index i = 0; i < rank; ++i) augmented(j, i) = r_factor(i, j);
            rhs[j] = b[f.perm[j]];
        }
        for (Index i = 0; i < rank; ++i) augmented(rows + i, i) = damping;
        y = tall_lstsq(augmented, rhs);
    }
    for (Index i = 0; i < cols; ++i) {
        double acc = 0.0;
        for (Index p = 0; p < rank; ++p) acc += q(i, p) * y[p];
        x[i] = acc;
    }
    return x;
}

struct LeastSquares {
    Vector x;     // (c,)
    Matrix null;  // (c, c - rank)
    Index rank = 0;
};

inline LeastSquares least_squares(const Matrix& m, const double* b, double damping, double tol) {
    RankRevealing f = rank_revealing(m, tol);
    LeastSquares out;
    out.x = min_norm_solve(f, b, damping);
    out.null = trailing_columns(f.q, f.rank);
    out.rank = f.rank;
    return out;
}

// Solve a x = b for a (k, k) symmetric positive definite, b (k, c); NaN if a is not.
inline Matrix cholesky_solve(const Matrix& a, const Matrix& b) {
    const Index k = a.rows;
    Matrix low(k, k);
    for (Index j = 0; j < k; ++j) {
        double acc = a(j, j);
        for (Index p = 0; p < j; ++p) acc -= low(j, p) * low(j, p);
        if (!(acc > 0.0)) return Matrix(b.rows, b.cols, std::numeric_limits<double>::quiet_NaN());
        low(j, j) = std::sqrt(acc);
        for (Index i = j + 1; i < k; ++i) {
            acc = a(i, j);
            for (Index p = 0; p < j; ++p) acc -= low(i, p) * low(j, p);
            low(i, j) = acc / low(j, j);
        }
    }
    Matrix x = b;
    for (Index col = 0; col < b.cols; ++col) {
        for (Index i = 0; i < k; ++i) {
            double acc = x(i, col);
            for (Index p = 0; p < i; ++p) acc -= low(i, p) * x(p, col);
            x(i, col) = acc / low(i, i);
        }
        for (Index i = k - 1; i >= 0; --i) {
            double acc = x(i, col);
            for (Index p = i + 1; p < k; ++p) acc -= low(p, i) * x(p, col);
            x(i, col) = acc / low(i, i);
        }
    }
    return x;
}

}  // namespace redik
