// Lower bounds on the distances of pairs of bodies, from bounding capsules.
//
// The documented home is redik/model/collision/bounds.py, which proves the bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "../core/types.hpp"

namespace redik {

// Parameters (s, t) in [0, 1] of nearly nearest points a0 + s u and b0 + t v of two segments, u = a1 - a0,
// v = b1 - b0: the minimum of |w + s u - t v|^2 (w = a0 - b0) over the square, found as the unconstrained
// minimum in s clamped, then t best for that s clamped, then s best for that t. Only the direction between
// the two points is used, to project on (see segment_gap), so rounding here cannot break the bound.
inline void nearest_parameters(const Vector3& u, const Vector3& v, const Vector3& w, double& s, double& t) {
    const auto clamp = [](double value) { return std::min(1.0, std::max(0.0, value)); };
    const double uu = u.dot(u), vv = v.dot(v), uv = u.dot(v), uw = u.dot(w), vw = v.dot(w);
    s = t = 0.0;
    if (uu == 0.0 && vv == 0.0) return;
    if (uu == 0.0) {
        t = clamp(vw / vv);
        return;
    }
    if (vv == 0.0) {
        s = clamp(-uw / uu);
        return;
    }
    const double det = uu * vv - uv * uv;  // >= 0; 0 for parallel segments, where any s is as good
    if (det > 1e-12 * uu * vv) s = clamp((uv * vw - vv * uw) / det);
    t = (vw + s * uv) / vv;
    if (t < 0.0) {
        t = 0.0;
        s = clamp(-uw / uu);
    } else if (t > 1.0) {
        t = 1.0;
        s = clamp((uv - uw) / uu);
    }
}

// A lower bound on the distance between segments [a0, a1] and [b0, b1]: their gap along the direction n
// between the two nearly nearest points. Every point of the first lies at least that far from every point of
// the second along n, whatever n is; 0 when the points coincide.
inline double segment_gap(const Vector3& a0, const Vector3& a1, const Vector3& b0, const Vector3& b1) {
    const Vector3 u = a1 - a0, v = b1 - b0, w = a0 - b0;
    double s, t;
    nearest_parameters(u, v, w, s, t);
    const Vector3 n = w + s * u - t * v;
    const double length = n.norm();
    if (!(length > 0.0)) return 0.0;
    return (std::min(n.dot(a0), n.dot(a1)) - std::max(n.dot(b0), n.dot(b1))) / length;
}

// The gap along each face normal of a box (placement, half sides) beyond which a capsule [a0, a1] of the
// given radius lies, on either side: the largest over the three normals.
inline double box_gap(const Placement& box, const Vector3& half, const Vector3& a0, const Vector3& a1,
                      double radius) {
    double gap = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
        const Vector3 u = box.rotation.col(k);
        const double first = u.dot(a0), second = u.dot(a1), middle = u.dot(box.translation);
        const double low = std::min(first, second) - radius, high = std::max(first, second) + radius;
        gap = std::max(gap, std::max(low - (middle + half[k]), (middle - half[k]) - high));
    }
    return gap;
}

}  // namespace redik
