// What every room's bindings share: nanobind with its Eigen casters, and the arrays they hand back.
#pragma once

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <vector>

#include "types.hpp"

namespace redik {

namespace nb = nanobind;
using namespace nb::literals;

template <class T>
using NumPy = nb::ndarray<nb::numpy, T>;

// A NumPy array that owns a copy of `count` values, with the given shape.
template <class T>
NumPy<T> numpy_copy(const T* values, std::initializer_list<size_t> shape) {
    size_t count = 1;
    for (const size_t side : shape) count *= side;
    auto* owned = new std::vector<T>(values, values + count);
    owned->reserve(1);  // a non-null pointer even for an empty array
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return NumPy<T>(owned->data(), shape, owner);
}

// A NumPy array viewing memory that C++ owns and keeps alive while Python uses it (a callback's buffers): an
// owner that frees nothing, so that nanobind hands Python a view, not a copy.
template <class T>
NumPy<T> numpy_view(T* values, std::initializer_list<size_t> shape) {
    nb::capsule owner(values, [](void*) noexcept {});
    return NumPy<T>(values, shape, owner);
}

// A read-only NumPy view of an Eigen vector or matrix held by the Python object `owner` (a bound result), which
// the view keeps alive: a record's arrays handed out without a copy.
template <class Derived>
nb::ndarray<nb::numpy, const typename Derived::Scalar> numpy_read_only(const Eigen::PlainObjectBase<Derived>& m,
                                                                       nb::handle owner) {
    using Scalar = const typename Derived::Scalar;
    if constexpr (Derived::ColsAtCompileTime == 1) {
        const size_t shape[1] = {static_cast<size_t>(m.size())};
        return nb::ndarray<nb::numpy, Scalar>(m.data(), 1, shape, owner);
    } else {
        static_assert(!Derived::IsRowMajor, "column-major matrices only");
        const size_t shape[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
        const int64_t strides[2] = {1, static_cast<int64_t>(m.rows())};
        return nb::ndarray<nb::numpy, Scalar>(m.data(), 2, shape, owner, strides);
    }
}

// The rows (r, width) of a matrix from r vectors of one length: a history recorded step by step.
inline Matrix rows_of(const std::vector<Vector>& rows, Index width) {
    Matrix out(static_cast<Index>(rows.size()), width);
    for (size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Index>(k)) = rows[k].transpose();
    return out;
}

// The rooms, each bound into its own submodule of redik._native.
void bind_model(nb::module_& m);
void bind_resolve(nb::module_& m);
void bind_tasks(nb::module_& m);
void bind_trajectory(nb::module_& m);
void bind_limits(nb::module_& m);
void bind_collision(nb::module_& m);
void bind_solvers(nb::module_& m);
void bind_ik(nb::module_& m);
void bind_track(nb::module_& m);

}  // namespace redik
