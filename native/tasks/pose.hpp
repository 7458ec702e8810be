// Placements: of a frame in the world, of one frame in another, of several frames held at once.
//
// The documented homes are redik/tasks/pose.py, relative.py and contact.py.
#pragma once

#include <vector>

#include "task.hpp"

namespace redik {

// r(q) = log6(T^{-1} M(q)) for the placement M of a frame and its target T; with frame_a >= 0, M is
// frame b's placement in frame a, X = M_a^{-1} M_b.
class PoseTask final : public Task {
  public:
    PoseTask(std::shared_ptr<const Robot> robot, Index frame_b, Index frame_a, const Placement& target,
             std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    Vector rate(Kinematics& kinematics, const ConstVectorRef& velocity) const override;
    void follow(const Sample& sample) override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<PoseTask>(*this); }

    const Placement& target() const { return target_; }
    void set_target(const Placement& target);
    // The placement that the residual compares with the target: M, or X = M_a^{-1} M_b.
    Placement placement(Kinematics& kinematics) const;

  private:
    Index frame_b_, frame_a_;
    Placement target_, target_inverse_;
};

// Several frames held at their placements, six rows each.
class ContactTask final : public Task {
  public:
    ContactTask(std::shared_ptr<const Robot> robot, std::vector<PoseTask> poses, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<ContactTask>(*this); }

  private:
    std::vector<PoseTask> poses_;
};

}  // namespace redik
