// LAPACK's pivoted QR for the larger matrices, from the LAPACK that SciPy ships.
//
// At the paper's and the arms' sizes the hand-written QR of linalg.hpp is the
// faster one (no call overhead, no layout conversion), and the only one whose
// results match the reference implementation to the bit. From LAPACK_FROM rows
// and columns on, LAPACK's blocked factorisations win (see linalg.py for the
// measurements), so rank_revealing and min_norm_solve hand those to it.
//
// The functions come from scipy.linalg.cython_lapack, whose __pyx_capi__
// capsules hold their addresses: no link-time dependency on a BLAS, and the
// same OpenBLAS that numpy and scipy use. They are looked up once, with the
// GIL held, by require_lapack() before any computation that may need them.
#pragma once

#include <Python.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "matrix.hpp"

namespace redik {

// Matrices whose both sides reach this go through LAPACK.
constexpr Index LAPACK_FROM = 32;

namespace lapack {

using dgeqp3_t = void(int*, int*, double*, int*, int*, double*, double*, int*, int*);
using dorgqr_t = void(int*, int*, int*, double*, int*, double*, double*, int*, int*);
using dgeqrf_t = void(int*, int*, double*, int*, double*, double*, int*, int*);
using dormqr_t = void(char*, char*, int*, int*, int*, double*, int*, double*, double*, int*, double*, int*, int*);
using dtrtrs_t = void(char*, char*, char*, int*, int*, double*, int*, double*, int*, int*);

struct Functions {
    dgeqp3_t* dgeqp3 = nullptr;
    dorgqr_t* dorgqr = nullptr;
    dgeqrf_t* dgeqrf = nullptr;
    dormqr_t* dormqr = nullptr;
    dtrtrs_t* dtrtrs = nullptr;
};

inline Functions functions;
inline bool loaded = false;

template <class F>
F* lookup(PyObject* capi, const char* name) {
    PyObject* capsule = PyDict_GetItemString(capi, name);  // borrowed
    if (capsule == nullptr) throw std::runtime_error(std::string("scipy.linalg.cython_lapack has no ") + name);
    void* pointer = PyCapsule_GetPointer(capsule, PyCapsule_GetName(capsule));
    if (pointer == nullptr) {
        PyErr_Clear();
        throw std::runtime_error(std::string("cannot read the address of LAPACK's ") + name);
    }
    return reinterpret_cast<F*>(pointer);
}

// Look the functions up, once; the caller holds the GIL.
inline void load() {
    if (loaded) return;
    PyObject* module = PyImport_ImportModule("scipy.linalg.cython_lapack");
    if (module == nullptr) {
        PyErr_Clear();
        throw std::runtime_error("redik needs SciPy's LAPACK for matrices of 32 rows and columns and more");
    }
    PyObject* capi = PyObject_GetAttrString(module, "__pyx_capi__");
    Py_DECREF(module);
    if (capi == nullptr) {
        PyErr_Clear();
        throw std::runtime_error("scipy.linalg.cython_lapack has no __pyx_capi__");
    }
    try {
        functions.dgeqp3 = lookup<dgeqp3_t>(capi, "dgeqp3");
        functions.dorgqr = lookup<dorgqr_t>(capi, "dorgqr");
        functions.dgeqrf = lookup<dgeqrf_t>(capi, "dgeqrf");
        functions.dormqr = lookup<dormqr_t>(capi, "dormqr");
        functions.dtrtrs = lookup<dtrtrs_t>(capi, "dtrtrs");
    } catch (...) {
        Py_DECREF(capi);
        throw;
    }
    Py_DECREF(capi);
    loaded = true;
}

}  // namespace lapack

// Whether a matrix of these sides goes through LAPACK.
inline bool use_lapack(Index rows, Index cols) { return rows >= LAPACK_FROM && cols >= LAPACK_FROM; }

// Load LAPACK if a problem whose matrices have at most `side` rows or columns may need it; GIL held.
inline void require_lapack(Index side) {
    if (side >= LAPACK_FROM) lapack::load();
}

// rank_revealing (linalg.hpp) by dgeqp3 and dorgqr: m (r, c) row-major is m.T (c, r) column-major.
inline void qr_pivoted_lapack(const Matrix& m, Matrix& q, Matrix& r_factor, std::vector<Index>& perm) {
    int rows = static_cast<int>(m.cols), cols = static_cast<int>(m.rows);
    int steps = std::min(rows, cols), lda = rows, info = 0;
    // Room for c columns too: dorgqr builds the whole (c, c) Q in place.
    std::vector<double> a(static_cast<size_t>(rows) * static_cast<size_t>(std::max(rows, cols)), 0.0);
    std::copy(m.data.begin(), m.data.end(), a.begin());
    std::vector<int> pivots(static_cast<size_t>(cols), 0);
    std::vector<double> tau(static_cast<size_t>(std::max(steps, 1)));
    double size = 0.0;
    int query = -1;
    lapack::functions.dgeqp3(&rows, &cols, a.data(), &lda, pivots.data(), tau.data(), &size, &query, &info);
    int lwork = static_cast<int>(size);
    lapack::functions.dorgqr(&rows, &rows, &steps, a.data(), &lda, tau.data(), &size, &query, &info);
    lwork = std::max(lwork, static_cast<int>(size));
    std::vector<double> work(static_cast<size_t>(std::max(lwork, 1)));
    lapack::functions.dgeqp3(&rows, &cols, a.data(), &lda, pivots.data(), tau.data(), work.data(), &lwork, &info);
    r_factor = Matrix(rows, cols);
    for (Index j = 0; j < cols; ++j)
        for (Index i = 0; i <= std::min<Index>(j, rows - 1); ++i) r_factor(i, j) = a[i + j * rows];
    perm.resize(static_cast<size_t>(cols));
    for (Index j = 0; j < cols; ++j) perm[j] = pivots[j] - 1;
    lapack::functions.dorgqr(&rows, &rows, &steps, a.data(), &lda, tau.data(), work.data(), &lwork, &info);
    q = Matrix(rows, rows);
    for (Index i = 0; i < rows; ++i)
        for (Index j = 0; j < rows; ++j) q(i, j) = a[i + j * rows];
}

// The least-squares solution y (k,) of a y = b for a (n, k) of full column rank, by dgeqrf, dormqr, dtrtrs.
inline Vector tall_lstsq_lapack(std::vector<double>& a_column_major, int n, int k, Vector b) {
    int lda = n, one = 1, info = 0, query = -1;
    std::vector<double> tau(static_cast<size_t>(k));
    double size = 0.0;
    lapack::functions.dgeqrf(&n, &k, a_column_major.data(), &lda, tau.data(), &size, &query, &info);
    int lwork = static_cast<int>(size);
    char left = 'L', transposed = 'T', upper = 'U', plain = 'N';
    lapack::functions.dormqr(&left, &transposed, &n, &one, &k, a_column_major.data(), &lda, tau.data(), b.data(),
                             &n, &size, &query, &info);
    lwork = std::max(lwork, static_cast<int>(size));
    std::vector<double> work(static_cast<size_t>(std::max(lwork, 1)));
    lapack::functions.dgeqrf(&n, &k, a_column_major.data(), &lda, tau.data(), work.data(), &lwork, &info);
    lapack::functions.dormqr(&left, &transposed, &n, &one, &k, a_column_major.data(), &lda, tau.data(), b.data(),
                             &n, work.data(), &lwork, &info);
    lapack::functions.dtrtrs(&upper, &plain, &plain, &k, &one, a_column_major.data(), &lda, b.data(), &n, &info);
    b.resize(static_cast<size_t>(k));
    return b;
}

}  // namespace redik
