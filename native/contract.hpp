// Contractions of the kinematic Hessian for the torque and manipulability tasks.
//
// The documented homes are redik/tasks/torque.py and redik/tasks/manipulability.py.
#pragma once

#include "views.hpp"
#include "linalg.hpp"

namespace redik {

// torque = J^T w and out[i, k] = w . dJ[:, i]/dq_k, from derivative[k, i, :] (nv, nv, 6).
inline void torque_contract(const View& jacobian, const View3& derivative, Strided<const double> wrench,
                            Index nv, Strided<double> torque, const MutableView& out) {
    for (Index i = 0; i < nv; ++i) {
        double acc = 0.0;
        for (Index a = 0; a < 6; ++a) acc += jacobian(a, i) * wrench[a];
        torque[i] = acc;
        for (Index k = 0; k < nv; ++k) {
            acc = 0.0;
            for (Index a = 0; a < 6; ++a) acc += derivative(k, i, a) * wrench[a];
            out(i, k) = acc;
        }
    }
}

// out[k] = sum_{i, a} derivative[k, i, a] cofactor[a, i]: <dJ/dq_k, C>_F.
inline Vector manipulability_contract(const View3& derivative, Index nv, Index columns, const View& cofactor,
                                      Index rows) {
    Vector out(static_cast<size_t>(nv), 0.0);
    for (Index k = 0; k < nv; ++k) {
        double acc = 0.0;
        for (Index i = 0; i < columns; ++i)
            for (Index a = 0; a < rows; ++a) acc += derivative(k, i, a) * cofactor(a, i);
        out[k] = acc;
    }
    return out;
}

}  // namespace redik
