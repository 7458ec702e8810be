// Joint torques as task coordinates: a static load held at a frame, and gravity.
//
// The documented home is redik/tasks/torque.py.
#pragma once

#include <vector>

#include "task.hpp"

namespace redik {

// s(q) = J(q)^T w, w a world wrench (f, m) at a frame's origin; ds_i/dq_k = w . dJ[:, i]/dq_k (eq. (32)).
class StaticTorqueTask final : public Task {
  public:
    StaticTorqueTask(std::shared_ptr<const Robot> robot, Index frame, const Vector6& wrench, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<StaticTorqueTask>(*this); }
    const Vector6& wrench() const { return wrench_; }
    void set_wrench(const Vector6& wrench) { wrench_ = wrench; }

  private:
    Index frame_;
    Vector6 wrench_;
};

// s(q) = g(q) on the chosen tangent coordinates (those a motor drives).
class GravityTorqueTask final : public Task {
  public:
    GravityTorqueTask(std::shared_ptr<const Robot> robot, std::vector<Index> rows, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<GravityTorqueTask>(*this); }

  private:
    std::vector<Index> rows_;
};

}  // namespace redik
