// Criteria on the joints themselves: a reference posture, the middle of the joint ranges, manipulability.
//
// The documented homes are redik/tasks/posture.py, joint_centring.py and manipulability.py.
#pragma once

#include <vector>

#include "task.hpp"

namespace redik {

// s(q) = q (-) q_ref, with Pinocchio's difference and its exact derivative.
class PostureTask final : public Task {
  public:
    PostureTask(std::shared_ptr<const Robot> robot, Vector reference, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<PostureTask>(*this); }
    const Vector& reference() const { return reference_; }
    void set_reference(const ConstVectorRef& reference);

  private:
    Vector reference_;
};

// s_i(q) = (q_c - a_i) / range_i for the bounded coordinates c (tangent coordinate v): a constant Jacobian.
class JointCentringTask final : public Task {
  public:
    JointCentringTask(std::shared_ptr<const Robot> robot, std::vector<Index> coordinates, std::vector<Index> tangent,
                      Vector middle, Vector inverse_range, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<JointCentringTask>(*this); }

  private:
    std::vector<Index> coordinates_, tangent_;
    Vector middle_, inverse_range_;
};

// s(q) = 1 / (w(q) + eps), w = the product of the singular values of rows [first, first + count) of a
// frame's world-aligned Jacobian (Yoshikawa's manipulability).
class ManipulabilityTask final : public Task {
  public:
    static constexpr double EPSILON = 1e-12;
    ManipulabilityTask(std::shared_ptr<const Robot> robot, Index frame, Index first, Index count, std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<ManipulabilityTask>(*this); }
    double manipulability(Kinematics& kinematics) const;

  private:
    Index frame_, first_, count_;
};

}  // namespace redik
