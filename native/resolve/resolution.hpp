// What stays the same from one step of a stack to the next, and what one step resolves to.
//
// The documented home is redik/resolve/kernel.py: Stack builds a Resolution once from its Options.
#pragma once

#include <vector>

#include "../core/types.hpp"

namespace redik {

enum Method : int { BEST = 0, GRADIENT = 1, PRIORITY = 2 };

struct Resolution {
    std::vector<Index> dims;  // (k,) rows of each level, primary first
    Vector weights;           // (L,) the diagonal of each level's W
    Vector gains;             // (k,) kp, then the ks of each lower level
    int method = BEST;
    // The weighting A of eq. (3) at the configuration being resolved (nv, nv), or empty for A = I; a
    // stack with A = M(q) sets it at every step.
    Matrix weighting;
    double damping = 0.0;
    double rtol = 1e-10;

    Index levels() const { return static_cast<Index>(dims.size()); }
    bool weighted() const { return weighting.size() > 0; }
    Index rows() const;
    // Checks the sizes and values; throws InvalidInput.
    void check() const;
};

// The box lower <= dq <= upper that the limits allow, and the rows G dq >= h (names kept by the caller).
struct Box {
    Vector lower, upper;
};
struct Rows {
    Matrix matrix;  // (r, nv)
    Vector bounds;  // (r,)
    Index count() const { return matrix.rows(); }
};

// One step: the increments and how each level fared, the joints and rows the limits held.
struct Resolved {
    Matrix increments;  // (k + 1, nv): the total, then each level's
    Vector residual_norms, costs, stationarity;  // (k,)
    Eigen::VectorXi ranks, nullities;           // (k,)
    Eigen::Matrix<bool, Eigen::Dynamic, 1> saturated;  // (nv,)
    Eigen::Matrix<bool, Eigen::Dynamic, 1> active;     // (r,)
    double step_norm = 0.0;  // |total|, NaN when not finite
    Index bad_row = -1;      // the first input row holding NaN or inf, or -1
    bool conflict = false;   // the box left a violated row no free joint: the step was shortened
    double row_scale = 1.0;  // the fraction the conflict left of the step
    bool box_kept = true;    // the shortened step is still within the box (else the rows came first)
};

}  // namespace redik
