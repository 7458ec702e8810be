// Strided views of the callers' numpy arrays, of any layout.
#pragma once

#include <cstdint>

namespace redik {

using Index = std::int64_t;

// A strided 1-D view of a caller's vector.
template <class T>
struct Strided {
    T* data;
    Index size;
    Index stride;
    T& operator[](Index i) const { return data[i * stride]; }
};

// A strided view of a caller's matrix (numpy arrays of any layout).
struct View {
    const double* data;
    Index row_stride;
    Index col_stride;
    double operator()(Index i, Index j) const { return data[i * row_stride + j * col_stride]; }
};

struct MutableView {
    double* data;
    Index row_stride;
    Index col_stride;
    double& operator()(Index i, Index j) const { return data[i * row_stride + j * col_stride]; }
};

// A strided 3-D view of a caller's array.
struct View3 {
    const double* data;
    Index stride0, stride1, stride2;
    double operator()(Index i, Index j, Index k) const { return data[i * stride0 + j * stride1 + k * stride2]; }
};

}  // namespace redik
