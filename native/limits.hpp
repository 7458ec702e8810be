// Box bounds of the joints; the documented home is redik/limits/position.py and velocity.py.
#pragma once

#include <cmath>

#include "linalg.hpp"
#include "views.hpp"

namespace redik {

// Narrow the bounds on a step so that q (+) dq stays within [lower, upper]; index[v] < 0 is unbounded.
inline void tangent_bounds(Strided<const double> q, Strided<const double> lower, Strided<const double> upper,
                           Strided<const std::int64_t> index, Strided<double> step_lower,
                           Strided<double> step_upper) {
    for (Index v = 0; v < index.size; ++v) {
        const Index i = index[v];
        if (i >= 0) {
            step_lower[v] = py_max(step_lower[v], lower[i] - q[i]);
            step_upper[v] = py_min(step_upper[v], upper[i] - q[i]);
        }
    }
}

// Clip q into [lower, upper] in place.
inline void clamp(Strided<double> q, Strided<const double> lower, Strided<const double> upper) {
    for (Index i = 0; i < q.size; ++i) {
        if (q[i] < lower[i])
            q[i] = lower[i];
        else if (q[i] > upper[i])
            q[i] = upper[i];
    }
}

// Bring q within [lower, upper] in place: by whole turns where periodic, else by clipping.
inline void wrap(Strided<double> q, Strided<const double> lower, Strided<const double> upper,
                 Strided<const bool> periodic) {
    const double turn = 2.0 * 3.141592653589793;
    for (Index i = 0; i < q.size; ++i) {
        if (periodic[i]) {
            if (q[i] > upper[i])
                q[i] -= turn * std::ceil((q[i] - upper[i]) / turn);
            else if (q[i] < lower[i])
                q[i] += turn * std::ceil((lower[i] - q[i]) / turn);
        }
        if (q[i] < lower[i])
            q[i] = lower[i];
        else if (q[i] > upper[i])
            q[i] = upper[i];
    }
}

// Intersect [lower, upper] with [low, high] in place, never emptying the former.
inline void narrow(Strided<double> lower, Strided<double> upper, Strided<const double> low,
                   Strided<const double> high) {
    for (Index i = 0; i < lower.size; ++i) {
        const double new_lower = py_max(lower[i], py_min(low[i], upper[i]));
        const double new_upper = py_min(upper[i], py_max(high[i], lower[i]));
        lower[i] = new_lower;
        upper[i] = new_upper;
    }
}

}  // namespace redik
