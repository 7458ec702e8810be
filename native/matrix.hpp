// The dense matrix type of the kernels.
#pragma once

#include <cstdint>
#include <vector>

#include "views.hpp"

namespace redik {

// Python's max(a, b) and min(a, b): the first argument unless the second is strictly past it.
inline double py_max(double a, double b) { return b > a ? b : a; }
inline double py_min(double a, double b) { return b < a ? b : a; }

// A dense row-major matrix, zero-filled on construction.
struct Matrix {
    Index rows = 0;
    Index cols = 0;
    std::vector<double> data;

    Matrix() = default;
    Matrix(Index r, Index c, double fill = 0.0) : rows(r), cols(c), data(static_cast<size_t>(r * c), fill) {}

    double& operator()(Index i, Index j) { return data[static_cast<size_t>(i * cols + j)]; }
    double operator()(Index i, Index j) const { return data[static_cast<size_t>(i * cols + j)]; }
    double* row(Index i) { return data.data() + i * cols; }
    const double* row(Index i) const { return data.data() + i * cols; }
};

using Vector = std::vector<double>;

}  // namespace redik
