// redik._native: the compiled kernels of redik, bound with nanobind.
//
// Each function is documented in the Python module that calls it (the name
// in the comment before its binding); this file only converts arrays.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include <omp.h>

namespace {
// The fewest active problems that iterate_batch spreads over threads.
constexpr long PARALLEL_FROM = 64;
}  // namespace

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "contract.hpp"
#include "kernel.hpp"
#include "lie.hpp"
#include "limits.hpp"
#include "methods.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace redik;

namespace {

template <class T, size_t N>
using In = nb::ndarray<const T, nb::ndim<N>, nb::device::cpu>;
template <class T, size_t N>
using Out = nb::ndarray<T, nb::ndim<N>, nb::device::cpu>;
// The kernel reads its inputs as dense row-major blocks; others are copied to that layout on the way in.
template <size_t N>
using Dense = nb::ndarray<const double, nb::ndim<N>, nb::c_contig, nb::device::cpu>;
template <class T>
using NumPy = nb::ndarray<nb::numpy, T>;

void require(bool condition, const std::string& message) {
    if (!condition) throw std::invalid_argument(message);
}

template <class Array>
Index size(const Array& array, size_t axis) {
    return static_cast<Index>(array.shape(axis));
}

template <class T>
Strided<const T> strided(const In<T, 1>& a) {
    return {a.data(), size(a, 0), a.stride(0)};
}
template <class T>
Strided<T> strided(const Out<T, 1>& a) {
    return {a.data(), size(a, 0), a.stride(0)};
}
View view(const In<double, 2>& a) { return {a.data(), a.stride(0), a.stride(1)}; }
MutableView view(const Out<double, 2>& a) { return {a.data(), a.stride(0), a.stride(1)}; }
View3 view(const In<double, 3>& a) { return {a.data(), a.stride(0), a.stride(1), a.stride(2)}; }

Matrix matrix(const In<double, 2>& a) {
    Matrix out(size(a, 0), size(a, 1));
    const View v = view(a);
    for (Index i = 0; i < out.rows; ++i)
        for (Index j = 0; j < out.cols; ++j) out(i, j) = v(i, j);
    return out;
}

Vector vector(const In<double, 1>& a) {
    Vector out(static_cast<size_t>(size(a, 0)));
    const Strided<const double> v = strided(a);
    for (Index i = 0; i < v.size; ++i) out[i] = v[i];
    return out;
}

std::vector<Index> indices(const In<std::int64_t, 1>& a) {
    std::vector<Index> out(static_cast<size_t>(size(a, 0)));
    const Strided<const std::int64_t> v = strided(a);
    for (Index i = 0; i < v.size; ++i) out[i] = v[i];
    return out;
}

template <class T>
NumPy<T> numpy(std::vector<T>&& values, std::initializer_list<size_t> shape) {
    auto* owned = new std::vector<T>(std::move(values));
    owned->reserve(1);  // a non-null pointer even for an empty array
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return NumPy<T>(owned->data(), shape, owner);
}

NumPy<double> numpy(Matrix&& m) {
    const size_t rows = static_cast<size_t>(m.rows), cols = static_cast<size_t>(m.cols);
    return numpy(std::move(m.data), {rows, cols});
}
NumPy<double> numpy(Vector&& v) {
    const size_t n = v.size();
    return numpy(std::move(v), {n});
}
NumPy<std::int64_t> numpy(std::vector<Index>&& v) {
    const size_t n = v.size();
    return numpy(std::move(v), {n});
}

void check_stack(const Matrix& jacobians, const Vector& wanted, const std::vector<Index>& dims) {
    Index rows = 0;
    for (Index d : dims) {
        require(d >= 0, "dims must be non-negative");
        rows += d;
    }
    require(rows == jacobians.rows && rows == static_cast<Index>(wanted.size()),
            "jacobians (L, n) and wanted (L,) must have L = sum(dims) rows");
}

void check_weighting(const Matrix& weighting, bool weighted, Index n) {
    require(!weighted || (weighting.rows == n && weighting.cols == n), "weighting must be (n, n) when weighted");
}

nb::tuple resolved(Resolved&& r) {
    return nb::make_tuple(numpy(std::move(r.increments)), numpy(std::move(r.ranks)), numpy(std::move(r.nullities)),
                          r.finite);
}

// redik.resolve._kernel.Workspace: settings and output buffers of one stack, for `count` problems.
class Workspace {
  public:
    Workspace(const In<std::int64_t, 1>& dims, const In<double, 1>& weights, const In<double, 1>& gains, int method,
              bool weighted, double damping, double rtol, bool limited, Index nv, Index count) {
        settings_.dims = indices(dims);
        settings_.weights = vector(weights);
        settings_.gains = vector(gains);
        settings_.method = method;
        settings_.weighted = weighted;
        settings_.damping = damping;
        settings_.rtol = rtol;
        settings_.limited = limited;
        settings_.nv = nv;
        for (Index d : settings_.dims) {
            require(d >= 0, "dims must be non-negative");
            settings_.rows += d;
        }
        require(!settings_.dims.empty(), "a stack has at least one level");
        require(static_cast<Index>(settings_.weights.size()) == settings_.rows, "weights must be (L,), L = sum(dims)");
        require(settings_.gains.size() == settings_.dims.size(), "gains must be (k,), one per level");
        require(nv >= 0 && count >= 1, "nv >= 0 and count >= 1");
        require_lapack(nv);
        count_ = count;
        const Index levels = settings_.levels();
        increments_.assign(static_cast<size_t>(count * (levels + 1) * nv), 0.0);
        summary_.assign(static_cast<size_t>(count * SUMMARY_ROWS * levels), 0.0);
        saturated_.assign(static_cast<size_t>(count * nv), 0);
        step_norms_.assign(static_cast<size_t>(count), 0.0);
        bad_rows_.assign(static_cast<size_t>(count), -1);
    }

    double iterate(const Dense<2>& jacobians, const Dense<1>& residuals, const Dense<2>& weighting,
                   const Dense<1>& lower, const Dense<1>& upper, const Dense<2>& rows, const Dense<1>& bounds,
                   const Out<bool, 1>& active) {
        check_problem(size(jacobians, 0), size(jacobians, 1), size(residuals, 0), size(weighting, 0),
                      size(weighting, 1), size(lower, 0), size(upper, 0));
        const Index count = size(rows, 0);
        require(size(bounds, 0) == count && size(active, 0) == count && (count == 0 || size(rows, 1) == settings_.nv),
                "rows (r, nv), bounds (r,) and active (r,)");
        require(count == 0 || active.stride(0) == 1, "active must be contiguous");
        const Rows inequalities{rows.data(), bounds.data(), count};
        step_norms_[0] = run(0, jacobians.data(), residuals.data(), weighting.data(), lower.data(), upper.data(),
                             inequalities, reinterpret_cast<std::uint8_t*>(active.data()));
        return step_norms_[0];
    }

    void iterate_batch(const Dense<3>& jacobians, const Dense<2>& residuals, const Dense<3>& weighting,
                       const Dense<2>& lower, const Dense<2>& upper, const In<bool, 1>& active) {
        for (const Index batch : {size(jacobians, 0), size(residuals, 0), size(weighting, 0), size(lower, 0),
                                  size(upper, 0), size(active, 0)})
            require(batch == count_, "every argument of iterate_batch has a leading axis of size count");
        check_problem(size(jacobians, 1), size(jacobians, 2), size(residuals, 1), size(weighting, 1),
                      size(weighting, 2), size(lower, 1), size(upper, 1));
        const Index rows = settings_.rows, nv = settings_.nv;
        const Index matrix = size(weighting, 1) * size(weighting, 2);
        const Strided<const bool> is_active = strided(active);
        std::vector<Index> problems;
        for (Index b = 0; b < count_; ++b)
            if (is_active[b]) problems.push_back(b);
        const Index todo = static_cast<Index>(problems.size());
        const double *jac = jacobians.data(), *res = residuals.data(), *weights = weighting.data(),
                     *low = lower.data(), *high = upper.data();
        nb::gil_scoped_release release;
        // Threads only pay off for many problems: a problem's iteration takes microseconds, about
        // what starting a parallel region costs, and far less than one waiting for a busy core.
#pragma omp parallel for schedule(dynamic) if (todo >= PARALLEL_FROM)
        for (Index p = 0; p < todo; ++p) {
            const Index b = problems[p];
            step_norms_[b] = run(b, jac + b * rows * nv, res + b * rows, weights + b * matrix, low + b * nv,
                                 high + b * nv);
        }
    }

    NumPy<double> increments() {
        return NumPy<double>(increments_.data(), {size_t(count_), size_t(settings_.levels() + 1), size_t(settings_.nv)},
                             nb::handle());
    }
    NumPy<double> summary() {
        return NumPy<double>(summary_.data(), {size_t(count_), size_t(SUMMARY_ROWS), size_t(settings_.levels())},
                             nb::handle());
    }
    NumPy<bool> saturated() {
        return NumPy<bool>(reinterpret_cast<bool*>(saturated_.data()), {size_t(count_), size_t(settings_.nv)},
                           nb::handle());
    }
    NumPy<double> step_norms() { return NumPy<double>(step_norms_.data(), {size_t(count_)}, nb::handle()); }
    NumPy<std::int64_t> bad_rows() { return NumPy<std::int64_t>(bad_rows_.data(), {size_t(count_)}, nb::handle()); }
    Index count() const { return count_; }

  private:
    void check_problem(Index rows, Index cols, Index residuals, Index weighting_rows, Index weighting_cols,
                       Index lower, Index upper) const {
        const Index nv = settings_.nv;
        require(rows == settings_.rows && cols == nv, "jacobians must be (L, nv)");
        require(residuals == settings_.rows, "residuals must be (L,)");
        require(!settings_.weighted || (weighting_rows == nv && weighting_cols == nv),
                "weighting must be (nv, nv) when weighted");
        require(!settings_.limited || (lower == nv && upper == nv), "lower and upper must be (nv,) when limited");
    }

    double run(Index b, const double* jacobians, const double* residuals, const double* weighting,
               const double* lower, const double* upper, const Rows& rows = Rows(), std::uint8_t* active = nullptr) {
        const Index levels = settings_.levels(), nv = settings_.nv;
        const Outputs out{increments_.data() + b * (levels + 1) * nv, summary_.data() + b * SUMMARY_ROWS * levels,
                          saturated_.data() + b * nv, bad_rows_.data() + b, active};
        return iteration(settings_, jacobians, residuals, weighting, lower, upper, out, rows);
    }

    Settings settings_;
    Index count_ = 1;
    std::vector<double> increments_, summary_, step_norms_;
    std::vector<std::uint8_t> saturated_;
    std::vector<Index> bad_rows_;
};

}  // namespace

NB_MODULE(_native, m) {
    m.doc() = "The compiled kernels of redik; documented in the Python modules that call them.";
#if defined(__clang__)
    m.attr("compiler") = "clang " __clang_version__;
#elif defined(__GNUC__)
    m.attr("compiler") = "gcc " __VERSION__;
#else
    m.attr("compiler") = "unknown";
#endif

    // redik.resolve.linalg
    m.def("qr_pivoted", [](const In<double, 2>& a) {
        Matrix work = matrix(a);
        PivotedQR qr = qr_pivoted_in_place(work);
        return nb::make_tuple(numpy(std::move(qr.q)), numpy(std::move(work)), numpy(std::move(qr.perm)));
    });
    m.def("rank_revealing", [](const In<double, 2>& m, double tol) {
        require_lapack(std::max(size(m, 0), size(m, 1)));
        RankRevealing f = rank_revealing(matrix(m), tol);
        return nb::make_tuple(numpy(std::move(f.q)), numpy(std::move(f.r)), numpy(std::move(f.perm)), f.rank);
    });
    m.def("min_norm_solve", [](const In<double, 2>& q, const In<double, 2>& r, const In<std::int64_t, 1>& perm,
                               Index rank, const In<double, 1>& b, double damping) {
        require_lapack(std::max(size(r, 0), size(r, 1)));
        RankRevealing f{matrix(q), matrix(r), indices(perm), rank};
        require(f.q.rows == f.q.cols && f.r.rows == f.q.rows && static_cast<Index>(f.perm.size()) == f.r.cols,
                "q (c, c), r (c, r) and perm (r,) of one rank_revealing factorisation");
        require(0 <= rank && rank <= std::min(f.r.rows, f.r.cols) && size(b, 0) == f.r.cols,
                "rank within the factorisation and b of shape (r,)");
        for (Index p : f.perm) require(0 <= p && p < f.r.cols, "perm must be a permutation of range(r)");
        return numpy(min_norm_solve(f, vector(b).data(), damping));
    });
    m.def("least_squares", [](const In<double, 2>& m, const In<double, 1>& b, double damping, double tol) {
        require(size(b, 0) == size(m, 0), "m (r, c) and b (r,)");
        require_lapack(std::max(size(m, 0), size(m, 1)));
        LeastSquares s = least_squares(matrix(m), vector(b).data(), damping, tol);
        return nb::make_tuple(numpy(std::move(s.x)), numpy(std::move(s.null)), s.rank);
    });
    m.def("cholesky_solve", [](const In<double, 2>& a, const In<double, 2>& b) {
        require(size(a, 0) == size(a, 1) && size(b, 0) == size(a, 0), "a (k, k) and b (k, c)");
        return numpy(cholesky_solve(matrix(a), matrix(b)));
    });

    // redik.resolve.methods
    m.def("null_projector", [](const In<double, 2>& null, const In<double, 2>& weighting, bool weighted) {
        Matrix basis = matrix(null), a = matrix(weighting);
        check_weighting(a, weighted, basis.rows);
        return numpy(null_projector(basis, a, weighted));
    });
    m.def("weighted_pseudoinverse", [](const In<double, 2>& jacobian, const In<double, 1>& wanted,
                                       const In<double, 2>& weighting, bool weighted, double damping, double tol) {
        Matrix j = matrix(jacobian), a = matrix(weighting);
        require(size(wanted, 0) == j.rows, "jacobian (m, n) and wanted (m,)");
        require_lapack(std::max(j.rows, j.cols));
        check_weighting(a, weighted, j.cols);
        LeastSquares s = weighted_pseudoinverse(j, vector(wanted).data(), a, weighted, damping, tol);
        return nb::make_tuple(numpy(std::move(s.x)), numpy(std::move(s.null)), s.rank);
    });
    m.def("best_projection", [](const In<double, 2>& jacobian, const In<double, 2>& null,
                                const In<double, 1>& wanted, double damping, double tol) {
        Matrix j = matrix(jacobian), z = matrix(null);
        require(z.rows == j.cols && size(wanted, 0) == j.rows, "jacobian (l, n), null (n, D) and wanted (l,)");
        require_lapack(std::max(j.rows, j.cols));
        LeastSquares s = best_projection(j, z, vector(wanted).data(), damping, tol);
        return nb::make_tuple(numpy(std::move(s.x)), numpy(std::move(s.null)), s.rank);
    });
    m.def("gradient_projection", [](const In<double, 2>& jacobian, const In<double, 2>& projector,
                                    const In<double, 1>& wanted, double damping, double tol) {
        Matrix j = matrix(jacobian), p = matrix(projector);
        require(p.rows == j.cols && p.cols == j.cols && size(wanted, 0) == j.rows,
                "jacobian (l, n), projector (n, n) and wanted (l,)");
        require_lapack(std::max(j.rows, j.cols));
        return numpy(gradient_projection(j, p, vector(wanted).data(), damping, tol));
    });
    m.def("task_priority", [](const In<double, 2>& jacobian, const In<double, 2>& projector,
                              const In<double, 1>& wanted, double damping, double tol) {
        Matrix j = matrix(jacobian), p = matrix(projector);
        require(p.rows == j.cols && p.cols == j.cols && size(wanted, 0) == j.rows,
                "jacobian (l, n), projector (n, n) and wanted (l,)");
        require_lapack(std::max(j.rows, j.cols));
        return numpy(task_priority(j, p, vector(wanted).data(), damping, tol));
    });
    m.def("reduce_null", [](const In<double, 2>& jacobian, const In<double, 2>& null, double tol) {
        Matrix j = matrix(jacobian), z = matrix(null);
        require(z.rows == j.cols, "jacobian (l, n) and null (n, D)");
        require_lapack(std::max(j.rows, j.cols));
        Reduced r = reduce_null(j, z, tol);
        return nb::make_tuple(numpy(std::move(r.null)), r.rank);
    });
    m.def("resolve", [](const In<double, 2>& jacobians, const In<double, 1>& wanted, const In<std::int64_t, 1>& dims,
                        int method, const In<double, 2>& weighting, bool weighted, double damping, double rtol) {
        Matrix j = matrix(jacobians), a = matrix(weighting);
        Vector d = vector(wanted);
        std::vector<Index> levels = indices(dims);
        check_stack(j, d, levels);
        check_weighting(a, weighted, j.cols);
        require_lapack(std::max(j.rows, j.cols));
        return resolved(resolve(j, d, levels, method, a, weighted, damping, rtol));
    });
    m.def("primary_decomposition", [](const In<double, 2>& jacobian, const In<double, 2>& weighting, bool weighted,
                                      double damping, double rtol) {
        Matrix j = matrix(jacobian), a = matrix(weighting);
        check_weighting(a, weighted, j.cols);
        require_lapack(std::max(j.rows, j.cols));
        Decomposition d = primary_decomposition(j, a, weighted, damping, rtol);
        return nb::make_tuple(numpy(std::move(d.pseudoinverse)), numpy(std::move(d.null)),
                              numpy(std::move(d.projector)));
    });

    // redik.resolve.saturation
    m.def("most_critical", [](const In<double, 1>& total, const In<bool, 1>& saturated, const In<double, 1>& lower,
                              const In<double, 1>& upper) {
        const Index n = size(total, 0);
        require(size(saturated, 0) == n && size(lower, 0) == n && size(upper, 0) == n, "four vectors of shape (n,)");
        std::vector<std::uint8_t> fixed(static_cast<size_t>(n));
        for (Index i = 0; i < n; ++i) fixed[i] = strided(saturated)[i];
        const Critical c = most_critical(vector(total).data(), fixed.data(), vector(lower).data(),
                                         vector(upper).data(), n);
        return std::make_pair(c.index, c.bound);
    });
    m.def("saturate", [](const In<double, 2>& jacobians, const In<double, 1>& wanted, const In<std::int64_t, 1>& dims,
                         int method, const In<double, 2>& weighting, bool weighted, double damping, double rtol,
                         const In<double, 1>& lower, const In<double, 1>& upper) {
        Matrix j = matrix(jacobians), a = matrix(weighting);
        Vector d = vector(wanted);
        std::vector<Index> levels = indices(dims);
        check_stack(j, d, levels);
        check_weighting(a, weighted, j.cols);
        require_lapack(std::max(j.rows, j.cols));
        require(size(lower, 0) == j.cols && size(upper, 0) == j.cols, "lower and upper of shape (n,)");
        std::vector<std::uint8_t> saturated(static_cast<size_t>(j.cols));
        return resolved(saturate(j, d, levels, method, a, weighted, damping, rtol, vector(lower).data(),
                                 vector(upper).data(), saturated.data()));
    });

    // redik.resolve.active_set
    m.def("constrain", [](const In<double, 2>& jacobians, const In<double, 1>& wanted, const In<std::int64_t, 1>& dims,
                          int method, const In<double, 2>& weighting, bool weighted, double damping, double rtol,
                          const In<double, 1>& lower, const In<double, 1>& upper, const In<double, 2>& rows,
                          const In<double, 1>& bounds) {
        Matrix j = matrix(jacobians), a = matrix(weighting), g = matrix(rows);
        Vector d = vector(wanted), h = vector(bounds);
        std::vector<Index> levels = indices(dims);
        check_stack(j, d, levels);
        check_weighting(a, weighted, j.cols);
        require_lapack(std::max(j.rows + g.rows, j.cols));
        require(size(lower, 0) == j.cols && size(upper, 0) == j.cols, "lower and upper of shape (n,)");
        require(g.cols == j.cols && static_cast<Index>(h.size()) == g.rows, "rows (r, n) and bounds (r,)");
        std::vector<std::uint8_t> saturated(static_cast<size_t>(j.cols)), active(static_cast<size_t>(g.rows));
        Resolved r = constrain(j, d, levels, method, a, weighted, damping, rtol, true, vector(lower).data(),
                               vector(upper).data(), saturated.data(), g, h, active.data());
        std::vector<Index> fixed(saturated.begin(), saturated.end()), engaged(active.begin(), active.end());
        return nb::make_tuple(numpy(std::move(r.increments)), numpy(std::move(r.ranks)), numpy(std::move(r.nullities)),
                              r.finite, numpy(std::move(fixed)), numpy(std::move(engaged)));
    });

    // redik.resolve.damped
    m.def("damped_step", [](const In<double, 2>& jacobian, const In<double, 1>& residual, double damping,
                            const In<double, 1>& lower, const In<double, 1>& upper, const Out<double, 1>& dq) {
        Matrix j = matrix(jacobian);
        require(size(residual, 0) == j.rows, "jacobian (m, n) and residual (m,)");
        require(size(lower, 0) == j.cols && size(upper, 0) == j.cols && size(dq, 0) == j.cols,
                "lower, upper and dq of shape (n,)");
        Vector step(static_cast<size_t>(j.cols));
        damped_step(j, vector(residual).data(), damping, vector(lower).data(), vector(upper).data(), step.data());
        const Strided<double> out = strided(dq);
        for (Index i = 0; i < out.size; ++i) out[i] = step[i];
    }, "jacobian"_a, "residual"_a, "damping"_a, "lower"_a, "upper"_a, "dq"_a.noconvert());

    // redik.resolve._kernel
    nb::class_<Workspace>(m, "Workspace")
        .def(nb::init<const In<std::int64_t, 1>&, const In<double, 1>&, const In<double, 1>&, int, bool, double,
                      double, bool, Index, Index>(),
             "dims"_a, "weights"_a, "gains"_a, "method"_a, "weighted"_a, "damping"_a, "rtol"_a, "limited"_a, "nv"_a,
             "count"_a = 1)
        .def("iterate", &Workspace::iterate, "jacobians"_a, "residuals"_a, "weighting"_a, "lower"_a, "upper"_a,
             "rows"_a, "bounds"_a, "active"_a.noconvert())
        .def("iterate_batch", &Workspace::iterate_batch, "jacobians"_a, "residuals"_a, "weighting"_a, "lower"_a,
             "upper"_a, "active"_a)
        .def_prop_ro("increments", &Workspace::increments, nb::rv_policy::reference_internal)
        .def_prop_ro("summary", &Workspace::summary, nb::rv_policy::reference_internal)
        .def_prop_ro("saturated", &Workspace::saturated, nb::rv_policy::reference_internal)
        .def_prop_ro("step_norms", &Workspace::step_norms, nb::rv_policy::reference_internal)
        .def_prop_ro("bad_rows", &Workspace::bad_rows, nb::rv_policy::reference_internal)
        .def_prop_ro("count", &Workspace::count);
    m.def("set_threads", [](int threads) {
        require(threads >= 1, "threads must be at least 1");
        omp_set_num_threads(threads);
    });
    m.def("threads", []() { return omp_get_max_threads(); });
    m.attr("LAPACK_FROM") = LAPACK_FROM;

    // redik.model.lie
    m.def("log3", [](const In<double, 2>& rotation) {
        require(size(rotation, 0) >= 3 && size(rotation, 1) >= 3, "rotation must be (3, 3)");
        Vector w(3);
        log3(view(rotation), w.data());
        return numpy(std::move(w));
    });
    m.def("log6_and_jacobian", [](const In<double, 2>& placement) {
        require(size(placement, 0) == 4 && size(placement, 1) == 4, "placement must be (4, 4)");
        Vector twist(6);
        double jacobian[6][6];
        log6_and_jacobian(view(placement), twist.data(), jacobian);
        Matrix out(6, 6);
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) out(i, j) = jacobian[i][j];
        return nb::make_tuple(numpy(std::move(twist)), numpy(std::move(out)));
    });
    m.def("pose_error", [](const In<double, 2>& target_inverse, const In<double, 2>& placement,
                           const In<double, 2>& jacobian_world, const Out<double, 1>& residual,
                           const Out<double, 2>& jacobian) {
        const Index n = size(jacobian_world, 1);
        require(size(target_inverse, 0) == 4 && size(target_inverse, 1) == 4 && size(placement, 0) == 4 &&
                    size(placement, 1) == 4, "target_inverse and placement must be (4, 4)");
        require(size(jacobian_world, 0) == 6 && size(residual, 0) == 6 && size(jacobian, 0) == 6 &&
                    size(jacobian, 1) == n, "jacobian_world (6, n), residual (6,) and jacobian (6, n)");
        pose_error(view(target_inverse), view(placement), view(jacobian_world), n, strided(residual), view(jacobian));
    }, "target_inverse"_a, "placement"_a, "jacobian_world"_a, "residual"_a.noconvert(), "jacobian"_a.noconvert());
    m.def("pose_residual_rate", [](const In<double, 2>& target_inverse, const In<double, 2>& placement,
                                   const In<double, 1>& velocity, const Out<double, 1>& rate) {
        require(size(target_inverse, 0) == 4 && size(target_inverse, 1) == 4 && size(placement, 0) == 4 &&
                    size(placement, 1) == 4, "target_inverse and placement must be (4, 4)");
        require(size(velocity, 0) == 6 && size(rate, 0) == 6, "velocity and rate must be (6,)");
        pose_residual_rate(view(target_inverse), view(placement), strided(velocity), strided(rate));
    }, "target_inverse"_a, "placement"_a, "velocity"_a, "rate"_a.noconvert());
    m.def("rigid_inverse", [](const In<double, 2>& placement, const Out<double, 2>& inverse) {
        require(size(placement, 0) == 4 && size(placement, 1) == 4 && size(inverse, 0) == 4 &&
                    size(inverse, 1) == 4, "placement and inverse must be (4, 4)");
        return rigid_inverse(view(placement), view(inverse));
    }, "placement"_a, "inverse"_a.noconvert());

    // redik.limits.position and redik.limits.velocity
    m.def("tangent_bounds", [](const In<double, 1>& q, const In<double, 1>& lower, const In<double, 1>& upper,
                               const In<std::int64_t, 1>& index, const Out<double, 1>& step_lower,
                               const Out<double, 1>& step_upper) {
        const Index nv = size(index, 0), nq = size(q, 0);
        require(size(lower, 0) == nq && size(upper, 0) == nq, "q, lower and upper of shape (nq,)");
        require(size(step_lower, 0) == nv && size(step_upper, 0) == nv, "index, step_lower, step_upper of shape (nv,)");
        for (Index v = 0; v < nv; ++v) require(strided(index)[v] < nq, "index entries must be below nq");
        tangent_bounds(strided(q), strided(lower), strided(upper), strided(index), strided(step_lower),
                       strided(step_upper));
    }, "q"_a, "lower"_a, "upper"_a, "index"_a, "step_lower"_a.noconvert(), "step_upper"_a.noconvert());
    m.def("clamp", [](const Out<double, 1>& q, const In<double, 1>& lower, const In<double, 1>& upper) {
        require(size(lower, 0) == size(q, 0) && size(upper, 0) == size(q, 0), "q, lower and upper of shape (nq,)");
        clamp(strided(q), strided(lower), strided(upper));
    }, "q"_a.noconvert(), "lower"_a, "upper"_a);
    m.def("wrap", [](const Out<double, 1>& q, const In<double, 1>& lower, const In<double, 1>& upper,
                     const In<bool, 1>& periodic) {
        const Index nq = size(q, 0);
        require(size(lower, 0) == nq && size(upper, 0) == nq && size(periodic, 0) == nq,
                "q, lower, upper and periodic of shape (nq,)");
        wrap(strided(q), strided(lower), strided(upper), strided(periodic));
    }, "q"_a.noconvert(), "lower"_a, "upper"_a, "periodic"_a);
    m.def("narrow", [](const Out<double, 1>& lower, const Out<double, 1>& upper, const In<double, 1>& low,
                       const In<double, 1>& high) {
        const Index n = size(lower, 0);
        require(size(upper, 0) == n && size(low, 0) == n && size(high, 0) == n, "four vectors of shape (n,)");
        narrow(strided(lower), strided(upper), strided(low), strided(high));
    }, "lower"_a.noconvert(), "upper"_a.noconvert(), "low"_a, "high"_a);

    // redik.tasks.torque and redik.tasks.manipulability
    m.def("torque_contract", [](const In<double, 2>& jacobian, const In<double, 3>& derivative,
                                const In<double, 1>& wrench, const Out<double, 1>& torque,
                                const Out<double, 2>& out) {
        const Index nv = size(jacobian, 1);
        require(size(jacobian, 0) == 6 && size(wrench, 0) == 6, "jacobian (6, nv) and wrench (6,)");
        require(size(derivative, 0) == nv && size(derivative, 1) == nv && size(derivative, 2) == 6,
                "derivative must be (nv, nv, 6)");
        require(size(torque, 0) == nv && size(out, 0) == nv && size(out, 1) == nv, "torque (nv,) and out (nv, nv)");
        torque_contract(view(jacobian), view(derivative), strided(wrench), nv, strided(torque), view(out));
    }, "jacobian"_a, "derivative"_a, "wrench"_a, "torque"_a.noconvert(), "out"_a.noconvert());
    m.def("manipulability_contract", [](const In<double, 3>& derivative, const In<double, 2>& cofactor) {
        const Index rows = size(cofactor, 0), columns = size(derivative, 1);
        require(size(derivative, 2) == rows && size(cofactor, 1) == columns,
                "derivative (nv, nv, rows) and cofactor (rows, nv)");
        return numpy(manipulability_contract(view(derivative), size(derivative, 0), columns, view(cofactor), rows));
    });

    // redik.model.collision.distances
    m.def("collision_gradients", [](const In<double, 2>& jacobian, const In<bool, 2>& supports,
                                    const In<std::int64_t, 2>& joints, const In<std::int64_t, 1>& pair,
                                    const In<double, 2>& point1, const In<double, 2>& point2,
                                    const In<double, 2>& normal, const Out<double, 2>& out) {
        const Index nv = size(jacobian, 1), count = size(pair, 0), pairs = size(joints, 0);
        require(size(jacobian, 0) == 6 && size(supports, 1) == nv, "jacobian (6, nv) and supports (njoints, nv)");
        require(size(joints, 1) == 2, "joints must be (pairs, 2)");
        for (const In<double, 2>* points : {&point1, &point2, &normal})
            require(size(*points, 0) == count && size(*points, 1) == 3, "points and normals of shape (r, 3)");
        require(size(out, 0) == count && size(out, 1) == nv, "out must be (r, nv)");
        const Strided<const std::int64_t> reported = strided(pair);
        const Strided<const std::int64_t> first{joints.data(), pairs, joints.stride(0)};
        const Strided<const std::int64_t> second{joints.data() + joints.stride(1), pairs, joints.stride(0)};
        for (Index i = 0; i < count; ++i) {
            require(0 <= reported[i] && reported[i] < pairs, "pair indices must be below the number of pairs");
            for (const Index joint : {first[reported[i]], second[reported[i]]})
                require(0 <= joint && joint < size(supports, 0), "joint indices must be rows of supports");
        }
        collision_gradients(view(jacobian), nv, {supports.data(), supports.stride(0), supports.stride(1)}, first,
                            second, reported, view(point1), view(point2), view(normal), view(out));
    }, "jacobian"_a, "supports"_a, "joints"_a, "pair"_a, "point1"_a, "point2"_a, "normal"_a, "out"_a.noconvert());

    // redik.solvers.ik
    m.def("trial_step", [](const In<double, 2>& jacobian, const In<double, 1>& residual, double damping,
                           const In<double, 1>& q, const In<double, 1>& lower, const In<double, 1>& upper,
                           const In<std::int64_t, 1>& index, const Out<double, 1>& step_lower,
                           const Out<double, 1>& step_upper, const Out<double, 1>& step) {
        const Index nv = size(jacobian, 1), nq = size(q, 0);
        require(size(residual, 0) == size(jacobian, 0), "jacobian (m, nv) and residual (m,)");
        require(size(lower, 0) == nq && size(upper, 0) == nq, "q, lower and upper of shape (nq,)");
        require(size(index, 0) == nv && size(step_lower, 0) == nv && size(step_upper, 0) == nv && size(step, 0) == nv,
                "index, step_lower, step_upper and step of shape (nv,)");
        for (Index v = 0; v < nv; ++v) require(strided(index)[v] < nq, "index entries must be below nq");
        const Strided<double> low = strided(step_lower), high = strided(step_upper), out = strided(step);
        for (Index v = 0; v < nv; ++v) {
            low[v] = -std::numeric_limits<double>::infinity();
            high[v] = std::numeric_limits<double>::infinity();
        }
        tangent_bounds(strided(q), strided(lower), strided(upper), strided(index), low, high);
        Vector lower_bounds(static_cast<size_t>(nv)), upper_bounds(static_cast<size_t>(nv)), dq(static_cast<size_t>(nv));
        for (Index v = 0; v < nv; ++v) {
            lower_bounds[v] = low[v];
            upper_bounds[v] = high[v];
        }
        damped_step(matrix(jacobian), vector(residual).data(), damping, lower_bounds.data(), upper_bounds.data(),
                    dq.data());
        for (Index v = 0; v < nv; ++v) out[v] = dq[v];
    }, "jacobian"_a, "residual"_a, "damping"_a, "q"_a, "lower"_a, "upper"_a, "index"_a, "step_lower"_a.noconvert(),
       "step_upper"_a.noconvert(), "step"_a.noconvert());
}
