#include "clearance.hpp"

#include <limits>

namespace redik {

ClearanceTask::ClearanceTask(std::shared_ptr<const World> world, double influence, std::string name)
    : Task(world->shared_robot(), 1, std::move(name)), world_(std::move(world)), influence_(influence) {
    require(influence_ > 0.0, "the influence distance must be > 0");
}

void ClearanceTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    std::unique_ptr<PairState> state;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!idle_.empty()) {
            state = std::move(idle_.back());
            idle_.pop_back();
        }
    }
    if (!state) state = world_->state();
    world_->place(*state, kinematics);
    world_->cull(*state, influence_, std::numeric_limits<double>::quiet_NaN());
    world_->run(*state);
    std::vector<Index> near;
    std::vector<double> distances;
    world_->read(*state, influence_, near, distances);
    Witnesses witnesses;
    world_->witness(*state, kinematics.joint_jacobians(), near, witnesses);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        idle_.push_back(std::move(state));
    }
    Vector gap(static_cast<Index>(near.size()));
    for (size_t k = 0; k < near.size(); ++k) gap[static_cast<Index>(k)] = (influence_ - distances[k]) / influence_;
    residual[0] = gap.squaredNorm();
    jacobian.row(0) = (-2.0 / influence_) * (gap.transpose() * witnesses.gradient);
    if (near.empty()) jacobian.setZero();
}

}  // namespace redik
