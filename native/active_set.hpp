// Inequality rows G dq >= h resolved above every task: an active set, exact with the null-space methods.
//
// The documented home is redik/resolve/active_set.py.
#pragma once

#include <cmath>

#include "methods.hpp"

namespace redik {

// A row counts as violated when it misses its bound by more than this, relative to the terms of G_i dq - h_i.
constexpr double ROW_TOLERANCE = 1e-12;

// The inactive row that `total` (n,) violates the most, by its distance to the half-space in joint space; -1 if none.
inline Index most_violated(const Matrix& rows, const Vector& bounds, const double* total, const std::uint8_t* active) {
    const Index n = rows.cols;
    Index out = -1;
    double worst = 0.0;
    for (Index row = 0; row < rows.rows; ++row) {
        if (active[row]) continue;
        double change = 0.0, scale = std::fabs(bounds[row]), norm2 = 0.0;
        for (Index i = 0; i < n; ++i) {
            const double term = rows(row, i) * total[i];
            change += term;
            scale += std::fabs(term);
            norm2 += rows(row, i) * rows(row, i);
        }
        const double excess = bounds[row] - change;
        // A row without a free column cannot be met by any step: nothing to activate.
        if (norm2 == 0.0 || !(excess > ROW_TOLERANCE * scale)) continue;
        const double distance = excess / std::sqrt(norm2);
        if (distance > worst) {
            worst = distance;
            out = row;
        }
    }
    return out;
}

// The stack resolved under the equalities G_a dq = h_a of the active rows: dq_C = G_aA^+ h_a, every level in
// the null space of G_a (the primary through primary_within), dq_C counted in the primary's increment.
inline Resolved resolve_under(const Matrix& rows, const Vector& bounds, const std::uint8_t* active, Index engaged,
                              const Matrix& jacobians, const Vector& wanted, const std::vector<Index>& dims,
                              int method, const Matrix& weighting, bool weighted, double damping, double rtol,
                              const double* weighted_residuals) {
    const Index n = rows.cols;
    Matrix equalities(engaged, n);
    Vector values(static_cast<size_t>(engaged));
    for (Index row = 0, next = 0; row < rows.rows; ++row) {
        if (!active[row]) continue;
        for (Index i = 0; i < n; ++i) equalities(next, i) = rows(row, i);
        values[next++] = bounds[row];
    }
    // Hard constraints: met exactly where they can be, so never damped.
    const LeastSquares above =
        weighted_pseudoinverse(equalities, values.data(), weighting, weighted, 0.0, rtol * frobenius(equalities));
    return resolve(jacobians, wanted, dims, method, weighting, weighted, damping, rtol, weighted_residuals, &above);
}

// Where the box and the rows conflict (every free joint of a violated row saturated), the largest fraction
// s in [0, 1] of the step that meets the rows h_i <= 0 (0 meets them all); 1 if none is violated.
inline double row_fraction(const Matrix& rows, const Vector& bounds, const Vector& total) {
    const Index n = rows.cols;
    double fraction = 1.0;
    for (Index row = 0; row < rows.rows; ++row) {
        double change = 0.0, scale = std::fabs(bounds[row]);
        for (Index i = 0; i < n; ++i) {
            change += rows(row, i) * total[i];
            scale += std::fabs(rows(row, i) * total[i]);
        }
        if (bounds[row] <= 0.0 && bounds[row] - change > ROW_TOLERANCE * scale)
            fraction = py_min(fraction, bounds[row] / change);
    }
    return fraction;
}

// saturate() with the rows G dq >= h (r, n) kept too: while the step leaves the box, the most critical joint is
// fixed at its bound (SNS); else while it violates a row, the most violated row becomes an equality above the
// primary. Each round adds one joint or one row and never removes it: at most n + r rounds. Marks both.
// A row still violated then (the box left it no free joint) is met by shortening the step (row_fraction).
inline Resolved constrain(const Matrix& jacobians, const Vector& wanted, const std::vector<Index>& dims, int method,
                          const Matrix& weighting, bool weighted, double damping, double rtol, bool limited,
                          const double* lower, const double* upper, std::uint8_t* saturated, const Matrix& rows_in,
                          const Vector& bounds_in, std::uint8_t* active,
                          const double* weighted_residuals = nullptr) {
    const Index n = jacobians.cols, r = rows_in.rows;
    Matrix work = jacobians, rows = rows_in, matrix = weighting;
    Vector target = wanted, bounds = bounds_in;
    Vector fixed(static_cast<size_t>(n), 0.0);
    for (Index i = 0; i < n; ++i) saturated[i] = 0;
    for (Index row = 0; row < r; ++row) active[row] = 0;
    Index count = 0, engaged = 0;
    Resolved out;
    for (Index round = 0;; ++round) {
        out = engaged ? resolve_under(rows, bounds, active, engaged, work, target, dims, method, matrix, weighted,
                                      damping, rtol, weighted_residuals)
                      : resolve(work, target, dims, method, matrix, weighted, damping, rtol, weighted_residuals);
        if (!out.finite || round == n + r) break;
        const Vector total = total_increment(out);
        if (limited && count < n) {
            const Critical critical = most_critical(total.data(), saturated, lower, upper, n);
            if (critical.index >= 0) {
                fix_joint(work, target, matrix, weighted, critical.index, critical.bound);
                remove_column(rows, bounds, critical.index, critical.bound);
                fixed[critical.index] = critical.bound;
                saturated[critical.index] = 1;
                ++count;
                continue;
            }
        }
        const Index row = most_violated(rows, bounds, total.data(), active);
        if (row < 0) break;
        active[row] = 1;
        ++engaged;
    }
    keep_fixed(out, saturated, fixed, count);
    if (out.finite) {
        const double fraction = row_fraction(rows_in, bounds_in, total_increment(out));
        if (fraction < 1.0)
            for (double& value : out.increments.data) value *= fraction;
    }
    return out;
}

}  // namespace redik
