// redik._native: the compiled kernels of redik, bound with nanobind.
//
// Each function is documented in the Python module that calls it (the name
// in the comment before its binding); this file only converts arrays.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/tuple.h>

#include <omp.h>

namespace {
// The fewest active problems that iterate_batch spreads over threads.
constexpr long PARALLEL_FROM = 64;
}  // namespace

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "contract.hpp"
#include "kernel.hpp"
#include "lie.hpp"
#include "limits.hpp"
#include "methods.hpp"
#include "pairs.hpp"
#include "reach.hpp"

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


// redik.model.collision.distances.CollisionPairs.kernel: see native/pairs.hpp.
PairKernel make_pair_kernel(const In<double, 2>& placements, const In<double, 2>& results,
                            const In<double, 2>& segments, const In<double, 1>& radii, const In<double, 2>& boxes,
                            const In<std::int64_t, 2>& geometries, const In<std::int64_t, 2>& joints,
                            const In<bool, 2>& supports, const In<double, 2>& motion, double slack) {
    const Index count = size(placements, 0), pairs = size(geometries, 0), nv = size(supports, 1);
    require(size(placements, 1) == 12 && (count == 0 || placements.stride(1) == 1),
            "placements must be (g, 12), each row contiguous");
    require(size(results, 0) == pairs && size(results, 1) == 10 && (pairs == 0 || results.stride(1) == 1),
            "results must be (pairs, 10), each row contiguous");
    require(size(segments, 0) == count && size(segments, 1) == 6 && size(radii, 0) == count &&
                size(boxes, 0) == count && size(boxes, 1) == 3,
            "segments (g, 6), radii (g,) and boxes (g, 3), one per placement");
    require(size(geometries, 1) == 2 && size(joints, 0) == pairs && size(joints, 1) == 2,
            "geometries and joints must be (pairs, 2)");
    require(size(motion, 0) == pairs && size(motion, 1) == nv, "motion must be (pairs, nv)");
    std::vector<Index> first, second, joints1, joints2;
    for (Index p = 0; p < pairs; ++p) {
        first.push_back(geometries(p, 0));
        second.push_back(geometries(p, 1));
        joints1.push_back(joints(p, 0));
        joints2.push_back(joints(p, 1));
        require(0 <= first.back() && first.back() < count && 0 <= second.back() && second.back() < count,
                "geometry indices must be rows of placements");
        require(0 <= joints1.back() && joints1.back() < size(supports, 0) && 0 <= joints2.back() &&
                    joints2.back() < size(supports, 0), "joint indices must be rows of supports");
    }
    std::vector<std::uint8_t> flags;
    for (Index j = 0; j < size(supports, 0); ++j)
        for (Index v = 0; v < nv; ++v) flags.push_back(supports(j, v) ? 1 : 0);
    return PairKernel({placements.data(), placements.stride(0)}, {results.data(), results.stride(0)},
                      matrix(segments).data, vector(radii), matrix(boxes).data, first, second, joints1, joints2, flags, nv,
                      matrix(motion).data, slack);
}

template <class T>
NumPy<T> buffer(T* data, Index rows) { return NumPy<T>(data, {size_t(rows)}, nb::handle()); }

std::vector<Index> pair_indices(const PairKernel& kernel, const In<std::int64_t, 1>& pairs) {
    std::vector<Index> out = indices(pairs);
    for (const Index p : out) require(0 <= p && p < kernel.pairs(), "pair indices must be below the number of pairs");
    return out;
}

void require_jacobian(const PairKernel& kernel, const In<double, 2>& jacobian) {
    require(size(jacobian, 0) == 6 && size(jacobian, 1) == kernel.nv(), "jacobian must be (6, nv)");
}

// redik.solvers.reach: the kinematics of any Pinocchio model, computed by Python callbacks.
class PythonKinematics final : public FrameKinematics {
  public:
    PythonKinematics(nb::callable frame, nb::callable integrate, Index nq, Index nv, Vector neutral)
        : FrameKinematics(nq, nv, std::move(neutral)), frame_(std::move(frame)), integrate_(std::move(integrate)) {}

    void frame(const double* q, double* placement, double* jacobian) override {
        const nb::tuple result = nb::cast<nb::tuple>(frame_(copy(q, nq)));
        require(result.size() == 2, "the frame callback returns (placement (4, 4), jacobian (6, nv))");
        read(nb::cast<In<double, 2>>(result[0]), 4, 4, placement);
        read(nb::cast<In<double, 2>>(result[1]), 6, nv, jacobian);
    }

    void integrate(const double* q, const double* dq, double* out) override {
        read(nb::cast<In<double, 1>>(integrate_(copy(q, nq), copy(dq, nv))), nq, out);
    }

    bool threadsafe() const override { return false; }

  private:
    static NumPy<double> copy(const double* x, Index n) { return numpy(Vector(x, x + n), {size_t(n)}); }
    static void read(const In<double, 2>& a, Index rows, Index cols, double* out) {
        require(size(a, 0) == rows && size(a, 1) == cols, "a kinematics callback returned an array of the wrong shape");
        const View v = view(a);
        for (Index i = 0; i < rows; ++i)
            for (Index j = 0; j < cols; ++j) out[i * cols + j] = v(i, j);
    }
    static void read(const In<double, 1>& a, Index n, double* out) {
        require(size(a, 0) == n, "the integrate callback returns q of shape (nq,)");
        const Strided<const double> v = strided(a);
        for (Index i = 0; i < n; ++i) out[i] = v[i];
    }

    nb::callable frame_, integrate_;
};

// redik.solvers.ik: the collision margins of ik, checked by Python callbacks.
class PythonClearance final : public Clearance {
  public:
    PythonClearance(nb::callable begin, nb::callable keeps, nb::callable clear, Index nq)
        : begin_(std::move(begin)), keeps_(std::move(keeps)), clear_(std::move(clear)), nq_(nq) {}

    void begin(const double* q) override { begin_(copy(q)); }
    bool keeps(const double* q) override { return nb::cast<bool>(keeps_(copy(q))); }
    bool clear(const double* q) override { return nb::cast<bool>(clear_(copy(q))); }
    Index nq() const { return nq_; }

  private:
    NumPy<double> copy(const double* q) const { return numpy(Vector(q, q + nq_), {size_t(nq_)}); }

    nb::callable begin_, keeps_, clear_;
    Index nq_;
};

Rigid rigid(const View& m) {
    Rigid out;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out.r[i][j] = m(i, j);
        out.p[i] = m(i, 3);
    }
    return out;
}

// A target of Reach: T^{-1} (4, 4) flattened, or a point (3,).
Target target(const Dense<1>& values) {
    require(size(values, 0) == 16 || size(values, 0) == 3, "target must be T^-1 (16,) or a point (3,)");
    return {values.data(), size(values, 0) == 16};
}

// Releases the GIL for its lifetime, unless the kinematics or the clearance calls Python.
class Unlocked {
  public:
    explicit Unlocked(const Reach& reach, const PythonClearance* clearance = nullptr) {
        if (reach.kinematics().threadsafe() && !clearance) released_.emplace();
    }

  private:
    std::optional<nb::gil_scoped_release> released_;
};

NumPy<bool> flags(std::vector<std::uint8_t>&& values) {
    auto* owned = new std::vector<std::uint8_t>(std::move(values));
    const size_t n = owned->size();
    owned->reserve(1);
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<std::uint8_t>*>(p); });
    return NumPy<bool>(reinterpret_cast<bool*>(owned->data()), {n}, owner);
}

nb::tuple attempt(Attempt&& a, Iterates&& iterates, Index nq) {
    const size_t rows = iterates.norms.size();
    return nb::make_tuple(numpy(std::move(a.q)), a.energy, a.steps, a.converged,
                          numpy(std::move(iterates.q), {rows, size_t(nq)}), numpy(std::move(iterates.norms)));
}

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
    nb::class_<PairKernel>(m, "PairKernel")
        .def(nb::new_(&make_pair_kernel), "placements"_a, "results"_a, "segments"_a, "radii"_a, "boxes"_a,
             "geometries"_a,
             "joints"_a, "supports"_a, "motion"_a, "slack"_a)
        .def("cull", &PairKernel::cull, "threshold"_a, "margin"_a = std::numeric_limits<double>::quiet_NaN())
        .def("select", [](PairKernel& k, const In<std::int64_t, 1>& pairs) {
            pair_indices(k, pairs);
            k.select(strided(pairs));
        }, "pairs"_a)
        .def_prop_ro("selected", [](const PairKernel& k) { return numpy(std::vector<Index>(k.selected())); },
                     nb::rv_policy::move)
        .def("read", [](const PairKernel& k, double within) {
            std::vector<Index> pairs;
            std::vector<double> distances;
            const Index failed = k.read(within, pairs, distances);
            return nb::make_tuple(numpy(std::move(pairs)), numpy(std::move(distances)), failed);
        }, "within"_a)
        .def("witness", [](const PairKernel& k, const In<double, 2>& jacobian, const In<std::int64_t, 1>& pairs) {
            require_jacobian(k, jacobian);
            const std::vector<Index> chosen = pair_indices(k, pairs);
            const size_t count = chosen.size();
            std::vector<double> point1(3 * count), point2(3 * count), normal(3 * count), gradient(count * k.nv());
            k.witness(view(jacobian), chosen, point1.data(), point2.data(), normal.data(), gradient.data());
            return nb::make_tuple(numpy(std::move(point1), {count, 3}), numpy(std::move(point2), {count, 3}),
                                  numpy(std::move(normal), {count, 3}),
                                  numpy(std::move(gradient), {count, size_t(k.nv())}));
        }, "jacobian"_a, "pairs"_a)
        .def("know", &PairKernel::know, "margin"_a)
        .def("damper", [](const PairKernel& k, const In<double, 2>& jacobian, double margin, double influence,
                          double xi) {
            require_jacobian(k, jacobian);
            std::vector<Index> near;
            std::vector<double> rows, lower;
            k.damper(view(jacobian), margin, influence, xi, near, rows, lower);
            const size_t count = near.size();
            return nb::make_tuple(numpy(std::move(near)), numpy(std::move(rows), {count, size_t(k.nv())}),
                                  numpy(std::move(lower)));
        }, "jacobian"_a, "margin"_a, "influence"_a, "xi"_a)
        .def("uncertified", [](PairKernel& k, const In<double, 1>& dq, double margin) {
            require(size(dq, 0) == k.nv(), "dq must be (nv,)");
            k.uncertified(strided(dq), margin);
            return static_cast<Index>(k.selected().size());
        }, "dq"_a, "margin"_a)
        .def("absorb", &PairKernel::absorb)
        .def("motion_fraction", [](PairKernel& k, double margin, double influence) {
            const double fraction = k.motion_fraction(margin, influence);
            return nb::make_tuple(fraction, static_cast<Index>(k.selected().size()));
        }, "margin"_a, "influence"_a)
        .def("landed", &PairKernel::landed)
        .def_prop_ro("map", [](PairKernel& k) {
            return NumPy<bool>(reinterpret_cast<bool*>(k.map()), {size_t(k.geometries()), size_t(k.geometries())},
                               nb::handle());
        }, nb::rv_policy::reference_internal)
        .def_prop_ro("lower", [](PairKernel& k) { return buffer(k.lower(), k.pairs()); },
                     nb::rv_policy::reference_internal)
        .def_prop_ro("distance", [](PairKernel& k) { return buffer(k.distance(), k.pairs()); },
                     nb::rv_policy::reference_internal)
        .def_prop_ro("measured", [](PairKernel& k) {
            return buffer(reinterpret_cast<bool*>(k.measured()), k.pairs());
        }, nb::rv_policy::reference_internal)
        .def_prop_ro("reach", [](PairKernel& k) { return buffer(k.reach(), k.pairs()); },
                     nb::rv_policy::reference_internal);

    // redik.solvers.reach
    nb::class_<FrameKinematics>(m, "FrameKinematics")
        .def_ro("nq", &FrameKinematics::nq)
        .def_ro("nv", &FrameKinematics::nv)
        .def_prop_ro("threadsafe", &FrameKinematics::threadsafe);
    nb::class_<Chain, FrameKinematics>(m, "Chain")
        .def("__init__", [](Chain* self, const In<std::int64_t, 1>& kinds, const In<double, 2>& axes,
                            const In<std::int64_t, 1>& q_index, const In<std::int64_t, 1>& v_index,
                            const In<double, 3>& placements, const In<std::int64_t, 1>& support,
                            const In<double, 2>& frame, const In<double, 1>& neutral, Index nv) {
            const Index count = size(kinds, 0), nq = size(neutral, 0);
            require(size(axes, 0) == count && size(axes, 1) == 3 && size(q_index, 0) == count &&
                        size(v_index, 0) == count && size(placements, 0) == count && size(placements, 1) == 4 &&
                        size(placements, 2) == 4 && size(frame, 0) == 4 && size(frame, 1) == 4,
                    "kinds, q_index, v_index (J,), axes (J, 3), placements (J, 4, 4) and frame (4, 4)");
            std::vector<ChainJoint> joints(static_cast<size_t>(count));
            const View3 placed = view(placements);
            for (Index k = 0; k < count; ++k) {
                ChainJoint& joint = joints[k];
                joint.kind = static_cast<int>(strided(kinds)[k]);
                require(joint.kind == REVOLUTE || joint.kind == PRISMATIC || joint.kind == REVOLUTE_UNBOUNDED,
                        "joint kinds are 0 (revolute), 1 (prismatic) or 2 (unbounded revolute)");
                joint.q = strided(q_index)[k];
                joint.v = strided(v_index)[k];
                require(0 <= joint.q && joint.q + (joint.kind == REVOLUTE_UNBOUNDED ? 2 : 1) <= nq && 0 <= joint.v &&
                            joint.v < nv, "joint coordinates within q (nq,) and the tangent space (nv,)");
                for (int i = 0; i < 3; ++i) joint.axis[i] = view(axes)(k, i);
                joint.placement = rigid({placements.data() + k * placed.stride0, placed.stride1, placed.stride2});
            }
            std::vector<Index> path = indices(support);
            for (Index k : path) require(0 <= k && k < count, "support entries index the joints");
            new (self) Chain(std::move(joints), std::move(path), rigid(view(frame)), nq, nv, vector(neutral));
        }, "kinds"_a, "axes"_a, "q_index"_a, "v_index"_a, "placements"_a, "support"_a, "frame"_a, "neutral"_a, "nv"_a);
    nb::class_<PythonKinematics, FrameKinematics>(m, "PythonKinematics")
        .def("__init__", [](PythonKinematics* self, nb::callable frame, nb::callable integrate,
                            const In<double, 1>& neutral, Index nv) {
            new (self) PythonKinematics(std::move(frame), std::move(integrate), size(neutral, 0), nv, vector(neutral));
        }, "frame"_a, "integrate"_a, "neutral"_a, "nv"_a);
    m.def("frame_kinematics", [](FrameKinematics& kinematics, const In<double, 1>& q) {
        require(size(q, 0) == kinematics.nq, "q must be (nq,)");
        Vector placement(16), jacobian(static_cast<size_t>(6 * kinematics.nv));
        kinematics.frame(vector(q).data(), placement.data(), jacobian.data());
        return nb::make_tuple(numpy(std::move(placement), {4, 4}),
                              numpy(std::move(jacobian), {6, size_t(kinematics.nv)}));
    });
    m.def("integrate", [](FrameKinematics& kinematics, const In<double, 1>& q, const In<double, 1>& dq) {
        require(size(q, 0) == kinematics.nq && size(dq, 0) == kinematics.nv, "q (nq,) and dq (nv,)");
        Vector out(static_cast<size_t>(kinematics.nq));
        kinematics.integrate(vector(q).data(), vector(dq).data(), out.data());
        return numpy(std::move(out));
    });
    nb::class_<PythonClearance>(m, "PythonClearance")
        .def(nb::init<nb::callable, nb::callable, nb::callable, Index>(), "begin"_a, "keeps"_a, "clear"_a, "nq"_a);
    nb::class_<Reach>(m, "Reach")
        .def("__init__", [](Reach* self, std::shared_ptr<FrameKinematics> kinematics, const In<double, 1>& lower,
                            const In<double, 1>& upper, const In<std::int64_t, 1>& index, const In<bool, 1>& periodic,
                            double tol) {
            const Index nq = kinematics->nq, nv = kinematics->nv;
            require(size(lower, 0) == nq && size(upper, 0) == nq && size(periodic, 0) == nq && size(index, 0) == nv,
                    "lower, upper, periodic (nq,) and index (nv,)");
            std::vector<Index> bounds = indices(index);
            for (Index i : bounds) require(i < nq, "index entries must be below nq");
            std::vector<std::uint8_t> wrapped(static_cast<size_t>(nq));
            for (Index i = 0; i < nq; ++i) wrapped[i] = strided(periodic)[i];
            new (self) Reach(std::move(kinematics), vector(lower), vector(upper), std::move(bounds), std::move(wrapped),
                             tol);
        }, "kinematics"_a, "lower"_a, "upper"_a, "index"_a, "periodic"_a, "tol"_a)
        .def("descend", [](const Reach& reach, const In<double, 1>& q, const Dense<1>& goal, Index max_iter,
                           PythonClearance* clearance) {
            const Index nq = reach.kinematics().nq;
            require(size(q, 0) == nq && (!clearance || clearance->nq() == nq), "q must be (nq,)");
            const Target t = target(goal);
            Vector start = vector(q);
            Iterates iterates;
            Attempt outcome;
            {
                const Unlocked unlocked(reach, clearance);
                outcome = reach.descend(std::move(start), t, max_iter, &iterates, clearance);
            }
            return attempt(std::move(outcome), std::move(iterates), nq);
        }, "q"_a, "target"_a, "max_iter"_a, "clearance"_a.none() = nb::none())
        .def("solve", [](const Reach& reach, const In<double, 1>& q, const Dense<1>& goal, Index max_iter,
                         Index restarts, std::uint64_t seed, PythonClearance* clearance) {
            const Index nq = reach.kinematics().nq;
            require(size(q, 0) == nq && (!clearance || clearance->nq() == nq), "q must be (nq,)");
            const Target t = target(goal);
            Vector start = vector(q);
            Solved solved;
            {
                const Unlocked unlocked(reach, clearance);
                solved = reach.solve(std::move(start), t, max_iter, restarts, seed, true, clearance);
            }
            Attempt& a = solved.attempt;
            const size_t rows = solved.iterates.norms.size();
            return nb::make_tuple(numpy(std::move(a.q)), a.converged, numpy(std::move(solved.iterates.q), {rows, size_t(nq)}),
                                  numpy(std::move(solved.iterates.norms)), solved.iterations, solved.restarts,
                                  solved.position_error, solved.rotation_error);
        }, "q"_a, "target"_a, "max_iter"_a, "restarts"_a, "seed"_a, "clearance"_a.none() = nb::none())
        .def("errors", [](const Reach& reach, const In<double, 1>& q, const Dense<1>& goal) {
            require(size(q, 0) == reach.kinematics().nq, "q must be (nq,)");
            const Target t = target(goal);
            const Vector at = vector(q);
            const Unlocked unlocked(reach);
            return reach.errors(at.data(), t);
        }, "q"_a, "target"_a)
        .def("solve_batch", [](const Reach& reach, const Dense<2>& starts, const Dense<2>& goals, Index max_iter,
                               Index restarts, const In<std::uint64_t, 1>& seeds, int threads) {
            const Index count = size(starts, 0), nq = reach.kinematics().nq, dim = size(goals, 1);
            require(size(starts, 1) == nq, "starts must be (n, nq)");
            require(size(goals, 0) == count && (dim == 16 || dim == 3) && size(seeds, 0) == count,
                    "targets (n, 16) or (n, 3) and seeds (n,) for starts (n, nq)");
            std::vector<std::uint64_t> streams(static_cast<size_t>(count));
            for (Index b = 0; b < count; ++b) streams[b] = strided(seeds)[b];
            Vector q(static_cast<size_t>(count * nq)), position(static_cast<size_t>(count)),
                rotation(static_cast<size_t>(count));
            std::vector<std::uint8_t> converged(static_cast<size_t>(count));
            std::vector<Index> iterations(static_cast<size_t>(count)), used(static_cast<size_t>(count));
            const double *first = starts.data(), *values = goals.data();
            auto solve_one = [&](Index b) {
                const Target t{values + b * dim, dim == 16};
                Solved solved = reach.solve(Vector(first + b * nq, first + (b + 1) * nq), t, max_iter, restarts,
                                            streams[b], false);
                std::copy(solved.attempt.q.begin(), solved.attempt.q.end(), q.begin() + b * nq);
                converged[b] = solved.attempt.converged;
                iterations[b] = solved.iterations;
                used[b] = solved.restarts;
                position[b] = solved.position_error;
                rotation[b] = solved.rotation_error;
            };
            const int team = reach.kinematics().threadsafe() ? (threads > 0 ? threads : omp_get_max_threads()) : 1;
            {
                const Unlocked unlocked(reach);
#pragma omp parallel for schedule(dynamic) num_threads(team)
                for (Index b = 0; b < count; ++b) solve_one(b);
            }
            return nb::make_tuple(numpy(std::move(q), {size_t(count), size_t(nq)}), flags(std::move(converged)),
                                  numpy(std::move(iterations)), numpy(std::move(used)), numpy(std::move(position)),
                                  numpy(std::move(rotation)));
        }, "starts"_a, "targets"_a, "max_iter"_a, "restarts"_a, "seeds"_a, "threads"_a = 0);
}
