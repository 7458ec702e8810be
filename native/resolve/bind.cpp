// redik._native.resolve: the linear algebra of a step, and its one door, resolve().
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "resolve.hpp"

namespace redik {

namespace {

using Mask = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

Resolution make_resolution(const std::vector<Index>& dims, const Vector& weights, const Vector& gains, int method,
                           double damping, double rtol) {
    Resolution s{dims, weights, gains, method, Matrix(), damping, rtol};
    s.check();
    return s;
}

Resolved resolve_checked(const Resolution& s, const ConstMatrixRef& jacobians, const ConstVectorRef& residuals,
                         const Box* box, const Rows* rows, const std::optional<Vector>& feedforward) {
    const Index rows_count = s.rows(), nv = jacobians.cols();
    require(jacobians.rows() == rows_count && residuals.size() == rows_count,
            "jacobians (L, nv) and residuals (L,) must have L = sum(dims) rows");
    require(!s.weighted() || s.weighting.rows() == nv, "the resolution's weighting must be (nv, nv)");
    require(!box || (box->lower.size() == nv && box->upper.size() == nv), "the box must be (nv,) on both sides");
    require(!rows || rows->matrix.cols() == nv, "rows must be (r, nv)");
    require(!feedforward || feedforward->size() == rows_count, "feedforward must be (L,)");
    nb::gil_scoped_release release;
    return resolve(s, jacobians, residuals, box, rows, feedforward ? &*feedforward : nullptr);
}

}  // namespace

void bind_resolve(nb::module_& m) {
    m.attr("BEST") = static_cast<int>(BEST);
    m.attr("GRADIENT") = static_cast<int>(GRADIENT);
    m.attr("PRIORITY") = static_cast<int>(PRIORITY);

    nb::class_<Resolution>(m, "Resolution", "What stays the same from one step of a stack to the next.")
        .def(nb::new_(&make_resolution), "dims"_a, "weights"_a, "gains"_a, "method"_a, "damping"_a = 0.0,
             "rtol"_a = 1e-10,
             "dims (k,) rows of each level; weights (L,) the diagonals of the W; gains (k,) kp then ks; the method "
             "code; damping lambda of every pseudoinverse; the relative rank tolerance.")
        .def_ro("dims", &Resolution::dims)
        .def_ro("weights", &Resolution::weights)
        .def_ro("gains", &Resolution::gains)
        .def_ro("method", &Resolution::method)
        .def_ro("damping", &Resolution::damping)
        .def_ro("rtol", &Resolution::rtol)
        .def_prop_rw("weighting", [](const Resolution& s) { return s.weighting; },
                     [](Resolution& s, const Matrix& weighting) {
                         require(weighting.size() == 0 || (weighting.rows() == weighting.cols() && weighting.allFinite()),
                                 "weighting must be empty (A = I) or a finite square matrix");
                         s.weighting = weighting;
                     }, "The weighting A (nv, nv) of the step, or (0, 0) for A = I.");

    nb::class_<Box>(m, "Box", "The joint increments lower <= dq <= upper (nv,) that the limits allow.")
        .def(nb::new_([](const Vector& lower, const Vector& upper) {
            require(lower.size() == upper.size(), "lower and upper must have one size");
            return Box{lower, upper};
        }), "lower"_a, "upper"_a)
        .def_ro("lower", &Box::lower)
        .def_ro("upper", &Box::upper);
    nb::class_<Rows>(m, "Rows", "Inequality rows matrix @ dq >= bounds on a step.")
        .def(nb::new_([](const Matrix& matrix, const Vector& bounds) {
            require(matrix.rows() == bounds.size(), "matrix (r, nv) and bounds (r,)");
            require(matrix.allFinite() && bounds.allFinite(), "rows must be finite");
            return Rows{matrix, bounds};
        }), "matrix"_a, "bounds"_a)
        .def_ro("matrix", &Rows::matrix)
        .def_ro("bounds", &Rows::bounds);

    nb::class_<Resolved>(m, "Resolved", "One step: the increment of every level and how each fared.")
        .def_ro("increments", &Resolved::increments, "(k + 1, nv) the total increment, then each level's.")
        .def_ro("residual_norms", &Resolved::residual_norms, "(k,) |r| of each level.")
        .def_ro("costs", &Resolved::costs, "(k,) 1/2 r^T W r of each level.")
        .def_ro("ranks", &Resolved::ranks, "(k,) each level's rank in the null space of the levels above.")
        .def_ro("nullities", &Resolved::nullities, "(k,) the redundancy left after each level (D first).")
        .def_ro("stationarity", &Resolved::stationarity, "(k,) each level's projected gradient |Z^T J^T W s|.")
        .def_ro("saturated", &Resolved::saturated, "(nv,) the joints fixed at a bound of the box.")
        .def_ro("active", &Resolved::active, "(r,) the rows met as equalities.")
        .def_ro("step_norm", &Resolved::step_norm, "|dq|, NaN when the step is not finite.")
        .def_ro("bad_row", &Resolved::bad_row, "The first input row holding NaN or inf, or -1.")
        .def_ro("conflict", &Resolved::conflict, "The rows and the box could not both hold: the step was shortened.")
        .def_ro("row_scale", &Resolved::row_scale, "The fraction of the step that a conflict left.");

    m.def("resolve", &resolve_checked, "resolution"_a, "jacobians"_a, "residuals"_a, "box"_a = nb::none(),
          "rows"_a = nb::none(), "feedforward"_a = nb::none(),
          "Resolve one configuration's stack: jacobians (L, nv) and residuals (L,) of the levels, the box and "
          "rows of the limits, and the feed-forward term (L,) of a tracking law. The primary wants "
          "dp = -kp r_P + f_P, each lower level ds = -ks W s + f.");

    m.def("rank_revealing", [](const ConstMatrixRef& a, double tol) {
        RankRevealing f = rank_revealing(a, tol);
        return std::make_tuple(f.q, f.r, f.perm, f.rank);
    }, "m"_a, "tol"_a, "Rank-revealing QR of m.T (c, r): m.T[:, perm] = Q R; returns Q, R, perm and the rank.");
    m.def("least_squares", [](const ConstMatrixRef& a, const ConstVectorRef& b, double damping, double tol) {
        require(b.size() == a.rows(), "b must have one entry per row of m");
        LeastSquares out = least_squares(a, b, damping, tol);
        return std::make_tuple(out.x, out.null, out.rank);
    }, "m"_a, "b"_a, "damping"_a, "tol"_a,
          "Minimum-norm damped least squares of m x = b: x (c,), a null basis (c, c - rank) and the rank.");
    m.def("cholesky_solve", [](const ConstMatrixRef& a, const ConstMatrixRef& b) {
        require(a.rows() == a.cols() && b.rows() == a.rows(), "a (k, k) and b (k, c)");
        return cholesky_solve(a, b);
    }, "a"_a, "b"_a, "a x = b for a symmetric positive definite; NaN where a is not numerically so.");
    m.def("null_projector", [](const ConstMatrixRef& null, const ConstMatrixRef& weighting) {
        return null_projector(null, weighting, weighting.size() > 0);
    }, "null"_a, "weighting"_a, "The null-space projector N_PA of eq. (12), from an orthonormal basis null (n, D) of the null space of "
          "J_P. Without weighting ((0, 0): A = I) N = Z Z^T; with A (n, n) it is the oblique projector "
          "N_PA = I - J_PA^+ J_P = Z (Z^T A Z)^-1 Z^T A: same range, kernel A^-1 range(J_P^T).");
    m.def("weighted_pseudoinverse", [](const ConstMatrixRef& jacobian, const ConstVectorRef& wanted,
                                       const ConstMatrixRef& weighting, double damping, double tol) {
        LeastSquares out = weighted_pseudoinverse(jacobian, wanted, weighting, weighting.size() > 0, damping, tol);
        return std::make_tuple(out.x, out.null, out.rank);
    }, "jacobian"_a, "wanted"_a, "weighting"_a, "damping"_a, "tol"_a,
          "The primary increment dq_P = J_PA^+ dp of eqs. (3) and (9): jacobian (m, n) is J_P, wanted (m,) dp. "
          "Returns dq_P (n,), an orthonormal basis Z (n, D) of the null space of J_P and its rank. The weighted "
          "solution is the A-shortest increment with the image of the minimum-norm one: that one minus its "
          "A-projection on the null space, dq_P = (I - N_PA) J_P^+ dp.");
    m.def("best_projection", [](const ConstMatrixRef& jacobian, const ConstMatrixRef& null,
                                const ConstVectorRef& wanted, double damping, double tol) {
        LeastSquares out = best_projection(jacobian, null, wanted, damping, tol);
        return std::make_tuple(out.x, out.null, out.rank);
    }, "jacobian"_a, "null"_a, "wanted"_a, "damping"_a, "tol"_a,
          "Best projection of a wanted increment into the null space, eqs. (24), (25) and (29): jacobian (l, n) is "
          "J_S, null (n, D) an orthonormal basis of the null space of the levels above, wanted (l,) is "
          "ds - ds_P. Returns dq_N = Z (J_S Z)^+ wanted (n,), the basis Z' of what is left of the null space "
          "for the levels below, and rank(J_S Z).");
    m.def("gradient_projection", &gradient_projection, "jacobian"_a, "projector"_a, "wanted"_a, "damping"_a, "tol"_a,
          "Gradient projection, eq. (28): dq_N = N_PA J_S^+ ds, jacobian (l, n) J_S, projector (n, n) N_PA, "
          "wanted (l,) ds: mapped to joint space first and projected afterwards.");
    m.def("task_priority", &task_priority, "jacobian"_a, "projector"_a, "wanted"_a, "damping"_a, "tol"_a,
          "Task priority, eq. (16), computed literally: dq_N = N_PA (J_S N_PA)^+ wanted, jacobian (l, n) J_S, "
          "projector (n, n) N_PA, wanted (l,) ds - J_S dq_P.");
    m.def("reduce_null", [](const ConstMatrixRef& jacobian, const ConstMatrixRef& null, double tol) {
        LeastSquares out = reduce_null(jacobian, null, tol);
        return std::make_tuple(out.null, out.rank);
    }, "jacobian"_a, "null"_a, "tol"_a, "The null space left below a level: a basis of {Z x : J Z x = 0} and rank(J Z), what best_projection "
          "returns beside its increment, for the two methods that do not factor J Z themselves.");
    m.def("primary_decomposition", [](const ConstMatrixRef& jacobian, const ConstMatrixRef& weighting,
                                      double damping, double rtol) {
        Decomposition d = primary_decomposition(jacobian, weighting, weighting.size() > 0, damping, rtol);
        return std::make_tuple(d.pseudoinverse, d.null, d.projector);
    }, "jacobian"_a, "weighting"_a, "damping"_a, "rtol"_a, "J_PA^+ (n, m), an orthonormal null basis Z (n, D) and N_PA (n, n) of a primary Jacobian: the three "
          "matrices the paper builds on, column by column from weighted_pseudoinverse; for analysis, not the step.");
    m.def("most_critical", [](const ConstVectorRef& total, const Mask& saturated, const Box& box) {
        require(saturated.size() == total.size() && box.lower.size() == total.size(), "total, saturated, box (n,)");
        const Critical c = most_critical(total, saturated, box);
        return std::make_tuple(c.index, c.bound);
    }, "total"_a, "saturated"_a, "box"_a,
          "The SNS choice: the free joint whose increment overshoots its bound the most, and that bound; (-1, 0).");
    m.def("damped_step", [](const ConstMatrixRef& jacobian, const ConstVectorRef& residual, double damping,
                            const Box& box) {
        require(residual.size() == jacobian.rows() && box.lower.size() == jacobian.cols(), "J (m, n), r (m,), box (n,)");
        Vector dq(jacobian.cols());
        DampedStep(jacobian.cols())(jacobian, residual, damping, box, dq);
        return dq;
    }, "jacobian"_a, "residual"_a, "damping"_a, "box"_a,
          "The Levenberg-Marquardt step of one task, argmin |J dq + r|^2 + damping^2 |dq|^2, saturated at the box.");
}

}  // namespace redik
