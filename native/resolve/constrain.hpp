// Limits on the step: the box of joint increments (SNS saturation) and inequality rows (active set).
//
// The documented homes are redik/resolve/saturation.py and redik/resolve/active_set.py.
#pragma once

#include "methods.hpp"

namespace redik {

using Mask = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

// The SNS choice: the free joint whose increment overshoots its bound the most, relative to the increment.
struct Critical {
    Index index = -1;  // -1: every free joint is within its bounds
    double bound = 0.0;
};
Critical most_critical(const ConstVectorRef& total, const Mask& saturated, const Box& box);

// resolve_levels with the total increment kept within the box (SNS): marks the saturated joints.
LevelSteps saturate(const Resolution& s, Levels levels, const Box& box, Mask& saturated);

// saturate with the rows G dq >= h kept too, as equalities above the primary once violated; marks both.
// Where the box and the rows conflict, the step is shortened (Conflict).
struct Conflict {
    bool found = false;    // a row stayed violated: the box left it no free joint
    double scale = 1.0;    // the fraction of the step taken
    bool box_kept = true;  // the shortened step is still within the box
};
// What the limits held at a step: the joints fixed at a bound of the box, the rows met as equalities, and any
// conflict between the two.
struct Held {
    Mask saturated;  // (n,)
    Mask active;     // (r,)
    Conflict conflict;
};
LevelSteps constrain(const Resolution& s, Levels levels, const Box* box, const Rows& rows, Held& held);

// Levenberg-Marquardt step of a single task, saturated at the box (see damped.py). The object holds the
// scratch space for n joints, so that the IK loop, which takes one step per trial, allocates nothing for a
// point or a pose task.
class DampedStep {
  public:
    explicit DampedStep(Index n);
    // jacobian (m, n), residual (m,); writes dq (n,).
    void operator()(const ConstMatrixRef& jacobian, const ConstVectorRef& residual, double damping, const Box& box,
                    VectorRef dq);

  private:
    template <int M>
    void saturate(const ConstMatrixRef& jacobian, const ConstVectorRef& residual, double shift, const Box& box,
                  VectorRef dq);

    Index n_;
    Mask saturated_;
    std::vector<Index> free_;
};

}  // namespace redik
