// Redundancy resolution, one function per equation of the paper.
//
// The documented home of each function, with the equations, is redik/resolve/methods.py.
#pragma once

#include "linalg.hpp"
#include "resolution.hpp"

namespace redik {

// The null-space projector N_PA of eq. (12), from an orthonormal null basis Z (n, D).
Matrix null_projector(const ConstMatrixRef& null, const ConstMatrixRef& weighting, bool weighted);
// The primary increment dq_P = J_PA^+ dp of eqs. (3) and (9), with the null basis of J_P.
LeastSquares weighted_pseudoinverse(const ConstMatrixRef& jacobian, const ConstVectorRef& wanted,
                                    const ConstMatrixRef& weighting, bool weighted, double damping, double tol);
// Best projection, eqs. (24), (25), (29): dq_N = Z (J_S Z)^+ wanted, with the null basis left below (without
// `basis`, for the last level, its dimension only).
LeastSquares best_projection(const ConstMatrixRef& jacobian, const ConstMatrixRef& null, const ConstVectorRef& wanted,
                             double damping, double tol, bool basis = true);
// Gradient projection, eq. (28): dq_N = N_PA J_S^+ ds.
Vector gradient_projection(const ConstMatrixRef& jacobian, const ConstMatrixRef& projector,
                           const ConstVectorRef& wanted, double damping, double tol);
// Task priority, eq. (16): dq_N = N_PA (J_S N_PA)^+ (ds - J_S dq_P).
Vector task_priority(const ConstMatrixRef& jacobian, const ConstMatrixRef& projector, const ConstVectorRef& wanted,
                     double damping, double tol);
// The null space left below a level: a basis of {Z x : J Z x = 0} (without `basis`, its dimension only), and
// rank(J Z).
LeastSquares reduce_null(const ConstMatrixRef& jacobian, const ConstMatrixRef& null, double tol, bool basis = true);

// A stack to resolve: the stacked Jacobians with the wanted increments of every level, the weighting A,
// and, for the stationarity, the weighted residuals W s (L,).
struct Levels {
    Matrix jacobians;  // (L, n)
    Vector wanted;     // (L,)
    Matrix weighting;  // (n, n) when weighted
    const Vector* weighted_residuals = nullptr;
};

struct LevelSteps {
    Matrix increments;  // (k, n)
    Eigen::VectorXi ranks, nullities;
    Vector stationarity;  // (k,) |Z^T J^T W s|, Z the null basis of the levels above; NaN without residuals
    bool finite = true;
};

// The increment of every level of the stack (see methods.resolve). With `above` (the increment and null
// basis of equalities resolved above the primary), the primary is met within that null basis, and the
// increment above is counted in the primary's (see active_set.py).
LevelSteps resolve_levels(const Resolution& s, const Levels& levels, const LeastSquares* above = nullptr);

// J_PA^+ (n, m), an orthonormal null basis Z (n, D) and N_PA (n, n) of one Jacobian, for analysis.
struct Decomposition {
    Matrix pseudoinverse, null, projector;
};
Decomposition primary_decomposition(const ConstMatrixRef& jacobian, const ConstMatrixRef& weighting, bool weighted,
                                    double damping, double rtol);

}  // namespace redik
