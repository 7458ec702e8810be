// Resolved-rate tracking at a fixed period: one step per update, targets following trajectories.
//
// The documented home is redik/solvers/track.py. Each level whose target follows a trajectory wants
// dp = -kp r - dt dr/dt (or ds = -ks W s - dt ds/dt): the feed-forward term is an input of the step.
#pragma once

#include <mutex>
#include <utility>
#include <vector>

#include "stack.hpp"
#include "../trajectory/trajectory.hpp"

namespace redik {

struct Followed {
    Index level;
    TrajectoryPtr trajectory;
};

// The time series of a run of updates: q (n + 1, nq), dq (n, nv), errors and costs (n, k), saturated (n, nv).
struct Tracked {
    Matrix q, dq, errors, costs;
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> saturated;
};

class Controller {
  public:
    Controller(std::shared_ptr<const Definition> definition, double dt, std::vector<Followed> followed);
    // The step at q and time t, the followed targets moved to where their trajectories are at t; the previous
    // update's increment bounds it through an acceleration limit (zero after reset: at rest).
    StepResult update(const Vector& q, double t);
    void reset();
    Index nq() const { return definition_->robot->nq(); }
    // Updates at start + k dt, k < steps, each moving q to q (+) dq.
    Tracked track(const Vector& q0, double start, Index steps);

  private:
    const StepResult& update_locked(const Vector& q, double t);

    std::shared_ptr<const Definition> definition_;
    double dt_;
    std::vector<Followed> followed_;
    Workspace workspace_;
    Vector previous_, feedforward_;
    std::vector<Sample> samples_;  // the followed trajectories' at the last update
    std::mutex mutex_;
};

}  // namespace redik
