// Clearance: a scalar cost that grows as bodies come within an influence distance of each other.
//
// The documented home is redik/tasks/clearance.py.
#pragma once

#include <mutex>
#include <vector>

#include "../collision/world.hpp"
#include "task.hpp"

namespace redik {

// s(q) = sum_k ((d_i - d_k) / d_i)^2 over the pairs closer than d_i; ds/dq = -(2/d_i) sum_k g_k dd_k/dq.
class ClearanceTask final : public Task {
  public:
    ClearanceTask(std::shared_ptr<const World> world, double influence, std::string name);
    ClearanceTask(const ClearanceTask& other) : Task(other), world_(other.world_), influence_(other.influence_) {}
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<ClearanceTask>(*this); }

  private:
    std::shared_ptr<const World> world_;
    double influence_;
    // Measurement states, lent to one caller at a time: a task may be evaluated on several threads.
    mutable std::mutex mutex_;
    mutable std::vector<std::unique_ptr<PairState>> idle_;
};

}  // namespace redik
