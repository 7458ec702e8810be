// The door of the resolve room: task values in, the step of every level out.
//
// The documented home is redik/resolve/kernel.py.
#pragma once

#include "constrain.hpp"

namespace redik {

// Resolve one configuration's stack: jacobians (L, nv) and residuals (L,) of the levels, the box and the rows
// of the limits (nullptr: none), and the feed-forward term (L,) of a tracking law (nullptr: none). Each level
// wants dp = -kp r_P + f_P (primary) or ds = -ks W s + f (lower levels).
// The first row of the residuals (L,) and Jacobians (L, nv) holding NaN or inf, or -1.
Index first_non_finite_row(const ConstMatrixRef& jacobians, const ConstVectorRef& residuals);

Resolved resolve(const Resolution& s, const ConstMatrixRef& jacobians, const ConstVectorRef& residuals,
                 const Box* box, const Rows* rows, const Vector* feedforward);

}  // namespace redik
