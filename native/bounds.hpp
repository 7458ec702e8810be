// Lower bounds on the distances of pairs of bodies, from bounding capsules.
//
// The documented home is redik/model/collision/bounds.py, which proves the bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>
#include <vector>

#include "views.hpp"

namespace redik {

inline double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline double unit_clamp(double value) { return std::min(1.0, std::max(0.0, value)); }

// Parameters (s, t) in [0, 1] of nearly nearest points a0 + s u and b0 + t v of two segments, u = a1 - a0,
// v = b1 - b0: the minimum of |w + s u - t v|^2 (w = a0 - b0) over the square, found as the unconstrained
// minimum in s clamped, then t best for that s clamped, then s best for that t. Only the direction between
// the two points is used, to project on (see segment_gap), so rounding here cannot break the bound.
inline void nearest_parameters(const double* u, const double* v, const double* w, double& s, double& t) {
    const double uu = dot3(u, u), vv = dot3(v, v), uv = dot3(u, v), uw = dot3(u, w), vw = dot3(v, w);
    s = 0.0;
    t = 0.0;
    if (uu == 0.0 && vv == 0.0) return;
    if (uu == 0.0) {
        t = unit_clamp(vw / vv);
        return;
    }
    if (vv == 0.0) {
        s = unit_clamp(-uw / uu);
        return;
    }
    const double det = uu * vv - uv * uv;  // >= 0; 0 for parallel segments, where any s is as good
    if (det > 1e-12 * uu * vv) s = unit_clamp((uv * vw - vv * uw) / det);
    t = (vw + s * uv) / vv;
    if (t < 0.0) {
        t = 0.0;
        s = unit_clamp(-uw / uu);
    } else if (t > 1.0) {
        t = 1.0;
        s = unit_clamp((uv - uw) / uu);
    }
}

// A lower bound on the distance between segments [a0, a1] and [b0, b1]: their gap along the direction n
// between the two nearly nearest points, (min(n.a0, n.a1) - max(n.b0, n.b1)) / |n|. Every point of the first
// lies at least that far from every point of the second along n, whatever n is; 0 when the points coincide.
inline double segment_gap(const double* a0, const double* a1, const double* b0, const double* b1) {
    double u[3], v[3], w[3], n[3];
    for (int k = 0; k < 3; ++k) {
        u[k] = a1[k] - a0[k];
        v[k] = b1[k] - b0[k];
        w[k] = a0[k] - b0[k];
    }
    double s, t;
    nearest_parameters(u, v, w, s, t);
    for (int k = 0; k < 3; ++k) n[k] = w[k] + s * u[k] - t * v[k];
    const double length = std::sqrt(dot3(n, n));
    if (!(length > 0.0)) return 0.0;
    return (std::min(dot3(n, a0), dot3(n, a1)) - std::max(dot3(n, b0), dot3(n, b1))) / length;
}

// The gap along each face normal u of a box (centre c, axes the columns of a column-major rotation,
// half sides h) beyond which a capsule [a0, a1] of radius r lies, on either side: the largest of
// min(u.a0, u.a1) - r - (u.c + h) and (u.c - h) - max(u.a0, u.a1) - r over the three normals.
inline double box_gap(const double* rotation, const double* center, const double* half, const double* a0,
                      const double* a1, double radius) {
    double gap = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
        const double* u = rotation + 3 * k;
        const double first = dot3(u, a0), second = dot3(u, a1), middle = dot3(u, center);
        const double low = std::min(first, second) - radius, high = std::max(first, second) + radius;
        gap = std::max(gap, std::max(low - (middle + half[k]), (middle - half[k]) - high));
    }
    return gap;
}

}  // namespace redik
