// The per-iteration kernel of every solver: task residuals in, joint increments and a summary out.
//
// The documented home is redik/resolve/_kernel.py.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>

#include "active_set.hpp"

namespace redik {

// Rows of the (5, k) summary, one column per level.
enum SummaryRow : Index { RESIDUAL_NORM = 0, COST = 1, RANK = 2, NULLITY = 3, STATIONARITY = 4, SUMMARY_ROWS = 5 };

// What stays the same from one iteration of a stack to the next.
struct Settings {
    std::vector<Index> dims;  // (k,) rows of each level
    Vector weights;           // (L,) diagonal of each level's W
    Vector gains;             // (k,) kp, then ks of each lower level
    int method = BEST;
    bool weighted = false;
    double damping = 0.0;
    double rtol = 0.0;
    bool limited = false;
    Index nv = 0;
    Index rows = 0;  // L, the sum of dims

    Index levels() const { return static_cast<Index>(dims.size()); }
};

// Where one problem's iteration writes: increments (k + 1, nv), summary (4, k), saturated (nv,).
struct Outputs {
    double* increments;
    double* summary;
    std::uint8_t* saturated;
    Index* bad_row;
    std::uint8_t* active = nullptr;
};

// Inequality rows G dq >= h on the step: matrix (count, nv) and bounds (count,); none by default.
struct Rows {
    const double* matrix = nullptr;
    const double* bounds = nullptr;
    Index count = 0;
};

// The first row of the stacked residuals (L,) and Jacobians (L, nv) holding NaN or inf, or -1.
inline Index first_non_finite_row(const double* jacobians, const double* residuals, Index rows, Index nv) {
    for (Index row = 0; row < rows; ++row)
        if (!std::isfinite(residuals[row]) || !all_finite(jacobians + row * nv, nv)) return row;
    return -1;
}

// One iteration of the solver (see _kernel.py); returns the norm of the total increment, NaN if not finite.
inline double iteration(const Settings& s, const double* jacobians, const double* residuals,
                        const double* weighting, const double* lower, const double* upper, const Outputs& out,
                        const Rows& rows = Rows()) {
    const Index levels = s.levels(), nv = s.nv;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (Index i = 0; i < nv; ++i) out.saturated[i] = 0;
    *out.bad_row = first_non_finite_row(jacobians, residuals, s.rows, nv);
    if (*out.bad_row >= 0) {
        for (Index i = 0; i < (levels + 1) * nv; ++i) out.increments[i] = nan;
        for (Index i = 0; i < SUMMARY_ROWS * levels; ++i) out.summary[i] = nan;
        return nan;
    }
    Vector wanted(static_cast<size_t>(s.rows));
    Vector weighted_residuals(static_cast<size_t>(s.rows));
    Index start = 0;
    for (Index level = 0; level < levels; ++level) {
        double norm2 = 0.0;
        double cost = 0.0;
        for (Index row = start; row < start + s.dims[level]; ++row) {
            const double value = residuals[row];
            const double weighted_value = s.weights[row] * value;
            weighted_residuals[row] = weighted_value;
            norm2 += value * value;
            cost += 0.5 * value * weighted_value;
            wanted[row] = -s.gains[level] * (level == 0 ? value : weighted_value);
        }
        out.summary[RESIDUAL_NORM * levels + level] = std::sqrt(norm2);
        out.summary[COST * levels + level] = cost;
        start += s.dims[level];
    }
    Matrix jacobian_matrix(s.rows, nv);
    std::copy(jacobians, jacobians + s.rows * nv, jacobian_matrix.data.begin());
    Matrix weighting_matrix;
    if (s.weighted) {
        weighting_matrix = Matrix(nv, nv);
        std::copy(weighting, weighting + nv * nv, weighting_matrix.data.begin());
    }
    Resolved resolved;
    if (rows.count > 0) {
        Matrix row_matrix(rows.count, nv);
        std::copy(rows.matrix, rows.matrix + rows.count * nv, row_matrix.data.begin());
        const Vector bounds(rows.bounds, rows.bounds + rows.count);
        resolved = constrain(jacobian_matrix, wanted, s.dims, s.method, weighting_matrix, s.weighted, s.damping,
                             s.rtol, s.limited, lower, upper, out.saturated, row_matrix, bounds, out.active,
                             weighted_residuals.data());
    } else if (s.limited) {
        resolved = saturate(jacobian_matrix, wanted, s.dims, s.method, weighting_matrix, s.weighted, s.damping,
                            s.rtol, lower, upper, out.saturated, weighted_residuals.data());
    } else {
        resolved = resolve(jacobian_matrix, wanted, s.dims, s.method, weighting_matrix, s.weighted, s.damping,
                           s.rtol, weighted_residuals.data());
    }
    double* total = out.increments;
    for (Index i = 0; i < nv; ++i) total[i] = 0.0;
    for (Index level = 0; level < levels; ++level) {
        double* level_dq = out.increments + (level + 1) * nv;
        for (Index i = 0; i < nv; ++i) {
            level_dq[i] = resolved.increments(level, i);
            total[i] += resolved.increments(level, i);
        }
        out.summary[RANK * levels + level] = static_cast<double>(resolved.ranks[level]);
        out.summary[NULLITY * levels + level] = static_cast<double>(resolved.nullities[level]);
        out.summary[STATIONARITY * levels + level] = resolved.stationarity[level];
    }
    if (!resolved.finite) return nan;
    return norm(total, nv);
}

}  // namespace redik
