// The SE(3) logarithm and its Jacobian for the pose task.
//
// The documented home, with the formulas, is redik/model/lie.py.
#pragma once

#include <cmath>

#include "linalg.hpp"
#include "views.hpp"

namespace redik {

using Mat3 = double[3][3];

// Below these angles the closed forms lose digits to cancellation: use series.
constexpr double SERIES_BELOW = 0.5;
constexpr double SMALL = 0.1;
// Within this of pi, the rotation axis comes from the symmetric part of R.
constexpr double NEAR_PI = 1e-3;
constexpr double PI = 3.141592653589793;

// Taylor series of the small-angle coefficients in phi^2 (6 terms, exact to rounding below 0.5):
// kind 0: (phi - sin phi) / phi^3 = sum (-1)^k phi^2k / (2k + 3)!
// kind 1: (phi^2 + 2 cos phi - 2) / (2 phi^4) = sum (-1)^k phi^2k / (2k + 4)!
// kind 2: (2 phi - 3 sin phi + phi cos phi) / (2 phi^5) = sum (-1)^k (k + 1) phi^2k / (2k + 5)!
inline double series(double phi2, int kind) {
    // libm's tgamma, as the reference calls it: at 13, 14 and 15 it is an ulp off the factorial. The terms are
    // computed once: tgamma costs more than the rest of a pose residual.
    struct Terms {
        double values[3][6];
        Terms() {
            for (int k = 0; k < 6; ++k) {
                values[0][k] = 1.0 / std::tgamma(static_cast<double>(2 * k + 4));
                values[1][k] = 1.0 / std::tgamma(static_cast<double>(2 * k + 5));
                values[2][k] = static_cast<double>(k + 1) / std::tgamma(static_cast<double>(2 * k + 6));
            }
        }
    };
    static const Terms terms;
    double total = 0.0;
    double power = 1.0;
    for (int k = 0; k < 6; ++k) {
        const double term = terms.values[kind][k];
        total += k % 2 == 0 ? term * power : -term * power;
        power *= phi2;
    }
    return total;
}

// b(phi) = 1/phi^2 - (1 + cos phi) / (2 phi sin phi).
inline double inverse_coefficient(double phi) {
    if (phi < SMALL) {
        const double phi2 = phi * phi;
        return 1.0 / 12.0 + phi2 * (1.0 / 720.0 + phi2 * (1.0 / 30240.0 + phi2 / 1209600.0));
    }
    return 1.0 / (phi * phi) - 1.0 / (2.0 * phi * std::tan(0.5 * phi));
}

// The rotation vector w with rotation = exp3(w), |w| in [0, pi]. Below 0.1 rad,
// phi / (2 sin phi) = 1/2 + phi^2/12 + 7 phi^4/720 + 31 phi^6/30240 + 127 phi^8/1209600.
template <class M>
inline void log3(const M& rotation, double* w) {
    double vee[3];
    vee[0] = rotation(2, 1) - rotation(1, 2);
    vee[1] = rotation(0, 2) - rotation(2, 0);
    vee[2] = rotation(1, 0) - rotation(0, 1);
    const double sine2 = std::sqrt(vee[0] * vee[0] + vee[1] * vee[1] + vee[2] * vee[2]);  // 2 sin(phi)
    const double cosine = 0.5 * (rotation(0, 0) + rotation(1, 1) + rotation(2, 2) - 1.0);
    const double phi = std::atan2(0.5 * sine2, cosine);
    if (phi < SMALL) {
        const double phi2 = phi * phi;
        const double factor =
            0.5 + phi2 * (1.0 / 12.0 + phi2 * (7.0 / 720.0 + phi2 * (31.0 / 30240.0 + phi2 * 127.0 / 1209600.0)));
        for (int i = 0; i < 3; ++i) w[i] = factor * vee[i];
        return;
    }
    if (PI - phi > NEAR_PI) {
        const double factor = phi / sine2;
        for (int i = 0; i < 3; ++i) w[i] = factor * vee[i];
        return;
    }
    // Near pi, vee ~ 0: R + R^T - 2 cos(phi) I = 2 (1 - cos(phi)) n n^T gives the axis,
    // from its largest diagonal entry, and vee its sign.
    double axis[3];
    const double scale = 1.0 - cosine;
    int pivot = 0;
    for (int i = 1; i < 3; ++i)
        if (rotation(i, i) > rotation(pivot, pivot)) pivot = i;
    axis[pivot] = std::sqrt(py_max(rotation(pivot, pivot) - cosine, 0.0) / scale);
    for (int i = 0; i < 3; ++i)
        if (i != pivot) axis[i] = 0.5 * (rotation(i, pivot) + rotation(pivot, i)) / (scale * axis[pivot]);
    if (axis[0] * vee[0] + axis[1] * vee[1] + axis[2] * vee[2] < 0.0)
        for (int i = 0; i < 3; ++i) axis[i] = -axis[i];
    for (int i = 0; i < 3; ++i) w[i] = phi * axis[i];
}

inline void hat(const double* x, Mat3 out) {
    out[0][0] = out[1][1] = out[2][2] = 0.0;
    out[0][1] = -x[2];
    out[0][2] = x[1];
    out[1][0] = x[2];
    out[1][2] = -x[0];
    out[2][0] = -x[1];
    out[2][1] = x[0];
}

inline void mul3(const Mat3 a, const Mat3 b, Mat3 out) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

// I + sign/2 [w] + b [w]^2 (right inverse for sign +1, left for -1), via [w]^2 = w w^T - |w|^2 I.
inline void so3_inverse_jacobian(const double* w, double b, double sign, Mat3 out) {
    const double phi2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out[i][j] = b * w[i] * w[j];
        out[i][i] += 1.0 - b * phi2;
    }
    const double half = 0.5 * sign;
    out[0][1] -= half * w[2];
    out[0][2] += half * w[1];
    out[1][0] += half * w[2];
    out[1][2] -= half * w[0];
    out[2][0] -= half * w[1];
    out[2][1] += half * w[0];
}

// log6 (6,) and Jlog6 (6, 6) of a homogeneous transform given by an accessor (i, j) -> value.
template <class M>
inline void log6_and_jacobian(const M& placement, double* twist, double jacobian[6][6]) {
    double w[3];
    log3(placement, w);
    const double phi2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    const double phi = std::sqrt(phi2);
    const double b = inverse_coefficient(phi);
    Mat3 left_inverse, right_inverse, w_hat, v_hat, q, wv, vw, wvw, wwv, vww, wvww, wwvw, product;
    // t = J_l(w) v  =>  v = J_l^{-1}(w) t.
    so3_inverse_jacobian(w, b, -1.0, left_inverse);
    so3_inverse_jacobian(w, b, 1.0, right_inverse);
    for (int i = 0; i < 3; ++i) {
        twist[i] = left_inverse[i][0] * placement(0, 3) + left_inverse[i][1] * placement(1, 3) +
                   left_inverse[i][2] * placement(2, 3);
        twist[3 + i] = w[i];
    }
    double a1, a2, a3;
    if (phi < SERIES_BELOW) {
        a1 = series(phi2, 0);
        a2 = series(phi2, 1);
        a3 = series(phi2, 2);
    } else {
        const double sine = std::sin(phi), cosine = std::cos(phi);
        a1 = (phi - sine) / (phi2 * phi);
        a2 = (phi2 + 2.0 * cosine - 2.0) / (2.0 * phi2 * phi2);
        a3 = (2.0 * phi - 3.0 * sine + phi * cosine) / (2.0 * phi2 * phi2 * phi);
    }
    hat(w, w_hat);
    hat(twist, v_hat);
    mul3(w_hat, v_hat, wv);
    mul3(v_hat, w_hat, vw);
    mul3(wv, w_hat, wvw);
    mul3(w_hat, wv, wwv);
    mul3(vw, w_hat, vww);
    mul3(wvw, w_hat, wvww);
    mul3(w_hat, wvw, wwvw);
    // Q(-v, -w) of Barfoot's left Jacobian: its terms of odd degree in (v, w) change sign.
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            q[i][j] = -0.5 * v_hat[i][j] + a1 * (wv[i][j] + vw[i][j] - wvw[i][j]) -
                      a2 * (wwv[i][j] + vww[i][j] - 3.0 * wvw[i][j]) + a3 * (wvww[i][j] + wwvw[i][j]);
    mul3(right_inverse, q, product);
    mul3(product, right_inverse, q);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) jacobian[i][j] = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            jacobian[i][j] = right_inverse[i][j];
            jacobian[3 + i][3 + j] = right_inverse[i][j];
            jacobian[i][3 + j] = -q[i][j];
        }
}

// Residual log6(T^{-1} M) and Jacobian Jlog6(T^{-1} M) J_local, from the world-aligned J (6, n).
// log6 and Jlog6 of T^{-1} M, from T^{-1} and M (4, 4).
inline void relative_log(const View& target_inverse, const View& placement, double* twist, double jlog[6][6]) {
    double relative[4][4] = {};
    for (int i = 0; i < 4; ++i)
        for (int p = 0; p < 4; ++p) {
            const double aip = target_inverse(i, p);
            if (aip != 0.0)
                for (int j = 0; j < 4; ++j) relative[i][j] += aip * placement(p, j);
        }
    log6_and_jacobian([&relative](Index i, Index j) { return relative[i][j]; }, twist, jlog);
}

inline void pose_error(const View& target_inverse, const View& placement, const View& jacobian_world, Index n,
                       Strided<double> residual, const MutableView& jacobian) {
    double twist[6];
    double jlog[6][6];
    relative_log(target_inverse, placement, twist, jlog);
    for (int i = 0; i < 6; ++i) residual[i] = twist[i];
    // (Jlog6 diag(R^T, R^T)) J_world, with Jlog6 block upper triangular.
    double rotated[6][6] = {};
    for (int i = 0; i < 6; ++i)
        for (int block = i >= 3 ? 3 : 0; block < 6; block += 3)
            for (int j = 0; j < 3; ++j) {
                double acc = 0.0;
                for (int k = 0; k < 3; ++k) acc += jlog[i][block + k] * placement(j, k);
                rotated[i][block + j] = acc;
            }
    for (int i = 0; i < 6; ++i)
        for (Index j = 0; j < n; ++j) {
            double acc = 0.0;
            for (int k = i >= 3 ? 3 : 0; k < 6; ++k) acc += rotated[i][k] * jacobian_world(k, j);
            jacobian(i, j) = acc;
        }
}

// d/dt log6(T^{-1} M) when the target T moves at velocity (dp_T/dt, w_T) and M stays:
// -Jlog6(T^{-1} M) (R_M^T (dp_T/dt + w_T x (p_M - p_T)), R_M^T w_T).
inline void pose_residual_rate(const View& target_inverse, const View& placement, Strided<const double> velocity,
                               Strided<double> rate) {
    double twist[6];
    double jlog[6][6];
    relative_log(target_inverse, placement, twist, jlog);
    // p_T = -R_T (R_T^T p_T), from the blocks of T^{-1}.
    double offset[3];
    for (int i = 0; i < 3; ++i) {
        const double target = -(target_inverse(0, i) * target_inverse(0, 3) +
                                target_inverse(1, i) * target_inverse(1, 3) +
                                target_inverse(2, i) * target_inverse(2, 3));
        offset[i] = placement(i, 3) - target;
    }
    const double w[3] = {velocity[3], velocity[4], velocity[5]};
    const double point[3] = {velocity[0] + w[1] * offset[2] - w[2] * offset[1],
                             velocity[1] + w[2] * offset[0] - w[0] * offset[2],
                             velocity[2] + w[0] * offset[1] - w[1] * offset[0]};
    double seen[6];
    for (int i = 0; i < 3; ++i) {
        seen[i] = placement(0, i) * point[0] + placement(1, i) * point[1] + placement(2, i) * point[2];
        seen[3 + i] = placement(0, i) * w[0] + placement(1, i) * w[1] + placement(2, i) * w[2];
    }
    for (int i = 0; i < 6; ++i) {
        double acc = 0.0;
        for (int k = 0; k < 6; ++k) acc += jlog[i][k] * seen[k];
        rate[i] = -acc;
    }
}

// The inverse of a homogeneous transform (4, 4) into inverse; whether it is a proper rigid one:
// finite, R^T R = I within numpy.allclose's tolerances (atol 1e-9, rtol 1e-5), det R > 0.
inline bool rigid_inverse(const View& placement, const MutableView& inverse) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(placement(i, j))) return false;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const double dot = placement(0, i) * placement(0, j) + placement(1, i) * placement(1, j) +
                               placement(2, i) * placement(2, j);
            const double expected = i == j ? 1.0 : 0.0;
            if (std::abs(dot - expected) > 1e-9 + 1e-5 * expected) return false;
        }
    const View& r = placement;
    const double determinant = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                               r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                               r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
    if (!(determinant > 0.0)) return false;
    for (int i = 0; i < 3; ++i) {
        double acc = 0.0;
        for (int j = 0; j < 3; ++j) {
            inverse(i, j) = placement(j, i);
            acc -= placement(j, i) * placement(j, 3);
        }
        inverse(i, 3) = acc;
        inverse(3, i) = 0.0;
    }
    inverse(3, 3) = 1.0;
    return true;
}

}  // namespace redik
