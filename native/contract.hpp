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

namespace redik {

// (force; moment)^T J[:, v]: the power of a wrench on the twist of column v.
inline double dual(const View& jacobian, Index v, const double* force, const double* moment) {
    return force[0] * jacobian(0, v) + force[1] * jacobian(1, v) + force[2] * jacobian(2, v) +
           moment[0] * jacobian(3, v) + moment[1] * jacobian(4, v) + moment[2] * jacobian(5, v);
}

inline void cross(const double* a, const double* b, double* out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

// The gradients of the signed distances (see redik/model/collision/distances.py): for each reported
// pair i, out[i] = (n; p2 x n)^T J_2 - (n; p1 x n)^T J_1, J_k the columns of J (6, nv) that move body k.
struct Supports {
    const bool* data;
    Index row_stride, col_stride;
    bool operator()(Index joint, Index v) const { return data[joint * row_stride + v * col_stride]; }
};

inline void collision_gradients(const View& jacobian, Index nv, const Supports& supports,
                                const Strided<const std::int64_t>& first_joint,
                                const Strided<const std::int64_t>& second_joint, const Strided<const std::int64_t>& pair,
                                const View& point1, const View& point2, const View& normal, const MutableView& out) {
    for (Index i = 0; i < pair.size; ++i) {
        double n[3], p1[3], p2[3], moment1[3], moment2[3];
        for (int k = 0; k < 3; ++k) {
            n[k] = normal(i, k);
            p1[k] = point1(i, k);
            p2[k] = point2(i, k);
        }
        cross(p1, n, moment1);
        cross(p2, n, moment2);
        const Index body1 = first_joint[pair[i]], body2 = second_joint[pair[i]];
        for (Index v = 0; v < nv; ++v) {
            double value = 0.0;
            if (supports(body2, v)) value += dual(jacobian, v, n, moment2);
            if (supports(body1, v)) value -= dual(jacobian, v, n, moment1);
            out(i, v) = value;
        }
    }
}

}  // namespace redik
