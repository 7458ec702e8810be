#include <cmath>
#include <limits>

#include "resolve.hpp"

namespace redik {

Index Resolution::rows() const {
    Index total = 0;
    for (const Index d : dims) total += d;
    return total;
}

void Resolution::check() const {
    require(!dims.empty(), "a stack has at least one level");
    for (const Index d : dims) require(d >= 0, "dims must be non-negative");
    require(weights.size() == rows(), "weights must be (L,), L = sum(dims)");
    require(gains.size() == levels(), "gains must be (k,), one per level");
    require(method == BEST || method == GRADIENT || method == PRIORITY, "method must be BEST, GRADIENT or PRIORITY");
    require(std::isfinite(damping) && damping >= 0.0, "damping must be finite and >= 0");
    require(rtol > 0.0 && rtol < 1.0, "rtol must lie in (0, 1)");
    require(weighting.size() == 0 || (weighting.rows() == weighting.cols() && weighting.allFinite()),
            "weighting must be empty (A = I) or a finite square matrix");
}

Index first_non_finite_row(const ConstMatrixRef& jacobians, const ConstVectorRef& residuals) {
    if (residuals.allFinite() && jacobians.allFinite()) return -1;  // the usual case, column by column
    for (Index row = 0; row < residuals.size(); ++row)
        if (!std::isfinite(residuals[row]) || !jacobians.row(row).allFinite()) return row;
    return -1;
}

Resolved resolve(const Resolution& s, const ConstMatrixRef& jacobians, const ConstVectorRef& residuals,
                 const Box* box, const Rows* rows, const Vector* feedforward) {
    Resolved out;
    const Index k = s.levels(), nv = jacobians.cols(), count = rows ? rows->count() : 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.increments.resize(k + 1, nv);
    out.residual_norms.resize(k);
    out.costs.resize(k);
    out.saturated.setConstant(nv, false);
    out.active.setConstant(count, false);
    out.conflict = false;
    out.row_scale = 1.0;
    out.box_kept = true;
    out.bad_row = first_non_finite_row(jacobians, residuals);
    if (out.bad_row < 0 && feedforward != nullptr)
        for (Index row = 0; row < feedforward->size() && out.bad_row < 0; ++row)
            if (!std::isfinite((*feedforward)[row])) out.bad_row = row;
    if (out.bad_row >= 0) {
        out.increments.setConstant(nan);
        out.residual_norms.setConstant(nan);
        out.costs.setConstant(nan);
        out.stationarity.setConstant(k, nan);
        out.ranks.setZero(k);
        out.nullities.setZero(k);
        out.step_norm = nan;
        return out;
    }
    Levels levels;
    levels.jacobians = jacobians;
    levels.weighting = s.weighting;
    levels.wanted.resize(s.rows());
    Vector weighted_residuals(s.rows());
    levels.weighted_residuals = &weighted_residuals;
    Index start = 0;
    for (Index level = 0; level < k; ++level) {
        const Index dim = s.dims[static_cast<size_t>(level)];
        const auto r = residuals.segment(start, dim);
        const auto w = s.weights.segment(start, dim);
        weighted_residuals.segment(start, dim) = w.cwiseProduct(r);
        out.residual_norms[level] = r.norm();
        out.costs[level] = 0.5 * r.dot(weighted_residuals.segment(start, dim));
        // The law: the primary is met in full, each lower level descends its cost.
        levels.wanted.segment(start, dim) =
            -s.gains[level] * (level == 0 ? Vector(r) : Vector(weighted_residuals.segment(start, dim)));
        start += dim;
    }
    if (feedforward != nullptr) levels.wanted += *feedforward;
    LevelSteps steps;
    if (count > 0) {
        Held held;
        steps = constrain(s, std::move(levels), box, *rows, held);
        out.saturated = std::move(held.saturated);
        out.active = std::move(held.active);
        out.conflict = held.conflict.found;
        out.row_scale = held.conflict.scale;
        out.box_kept = held.conflict.box_kept;
    } else if (box != nullptr) {
        steps = saturate(s, std::move(levels), *box, out.saturated);
    } else {
        steps = resolve_levels(s, levels);
    }
    out.increments.row(0) = steps.increments.colwise().sum();
    out.increments.bottomRows(k) = steps.increments;
    out.ranks = steps.ranks;
    out.nullities = steps.nullities;
    out.stationarity = steps.stationarity;
    out.step_norm = steps.finite ? out.increments.row(0).norm() : nan;
    return out;
}

}  // namespace redik
